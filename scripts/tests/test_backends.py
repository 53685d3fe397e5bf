"""Beyond one machine: the Dask backend (LocalCluster), Ray's missing-package error, and the
SLURM job array with its run_one entry."""
import importlib.util
import json
import os
import shlex
import subprocess
import sys

import pytest

from arena_experiments import results as res
from arena_experiments.plan import SweepSpec, build_plan, task_key

HAVE_DASK = importlib.util.find_spec("distributed") is not None
HAVE_RAY = importlib.util.find_spec("ray") is not None


def _small_plan():
    return build_plan(SweepSpec.make(quick=True, worlds=["easy"], controllers=["directed", "ant"],
                                     experiments=["exp1"]))


@pytest.mark.skipif(not HAVE_DASK, reason="dask.distributed is not installed "
                    "(pip install 'dask[distributed]' to test the dask backend)")
def test_dask_backend_local_cluster(tmp_path, fake_cmd, monkeypatch):
    from arena_experiments.sweep import run_sweep

    scripts = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    monkeypatch.setenv("PYTHONPATH", scripts + os.pathsep + os.environ.get("PYTHONPATH", ""))
    plan = _small_plan()
    results = str(tmp_path / "results.jsonl")
    stats = run_sweep(plan, results, str(tmp_path), shlex.split(fake_cmd), backend="dask",
                      jobs=2, progress=False)
    assert stats.ok == len(plan) and stats.failed == 0
    rows, bad = res.load_rows(results)
    assert bad == 0 and {task_key(r) for r in rows} == {t.key for t in plan}
    assert all(os.path.exists(tmp_path / r["trial_dir"] / "metrics.json") for r in rows)


@pytest.mark.skipif(HAVE_RAY, reason="ray is installed: the missing-package error cannot be shown")
def test_ray_backend_missing_is_a_clear_error(tmp_path, cli_env, fake_cmd):
    r = subprocess.run([sys.executable, "-m", "arena_experiments", "--quick", "--backend", "ray",
                        "--trial-cmd", fake_cmd, "--out", str(tmp_path)], env=cli_env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert "needs the 'ray' package" in r.stderr and "pip install" in r.stderr


def test_slurm_array_and_run_one(tmp_path, cli_env, fake_cmd):
    out = tmp_path / "out"
    args = ["--quick", "--worlds", "easy", "--controllers", "directed,ant", "--experiments",
            "exp1", "--trial-cmd", fake_cmd, "--out", str(out)]
    r = subprocess.run([sys.executable, "-m", "arena_experiments", *args, "--slurm"],
                       env=cli_env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    sdir = out / "slurm"
    plan = _small_plan()
    tasks = (sdir / "tasks.jsonl").read_text().splitlines()
    assert len(tasks) == len(plan)
    sbatch = (sdir / "sweep.sbatch").read_text()
    assert f"#SBATCH --array=0-{len(plan) - 1}" in sbatch
    assert "arena_experiments.run_one --task-file" in sbatch and "$SLURM_ARRAY_TASK_ID" in sbatch
    for name in ("sweep.sbatch", "analyze.sbatch", "submit.sh"):
        assert subprocess.run(["bash", "-n", str(sdir / name)]).returncode == 0, name
    assert "--analyze-only" in (sdir / "analyze.sbatch").read_text()
    assert not (out / "results.jsonl").exists()  # --slurm runs nothing
    # run two array tasks the way SLURM would (same env var, same command)
    results = out / "results.jsonl"
    for i in (0, 3, 0):  # the third run finds task 0 done
        env = dict(cli_env, SLURM_ARRAY_TASK_ID=str(i))
        rr = subprocess.run(["bash", str(sdir / "sweep.sbatch")], env=env, capture_output=True,
                            text=True, timeout=60, cwd=str(tmp_path))
        assert rr.returncode == 0, rr.stderr
    assert "already done" in rr.stdout
    rows, _ = res.load_rows(str(results))
    assert len(rows) == 2 and all(x["status"] == "ok" for x in rows)
    from arena_experiments.plan import Task
    want = {Task.from_dict(json.loads(tasks[i])["task"]).key for i in (0, 3)}
    assert {task_key(x) for x in rows} == want
    # a rewrite lists only what is still pending
    r = subprocess.run([sys.executable, "-m", "arena_experiments", *args, "--slurm"],
                       env=cli_env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0
    assert len((sdir / "tasks.jsonl").read_text().splitlines()) == len(plan) - 2


def test_run_one_failure_exit_code(tmp_path, cli_env, fake_cmd):
    plan = _small_plan()
    t = [x for x in plan if x.seed == 2][0]
    task_file = tmp_path / "tasks.jsonl"
    task_file.write_text(json.dumps({"task": json.loads(t.to_json()), "out_root": str(tmp_path),
                                     "results": str(tmp_path / "results.jsonl"),
                                     "cmd": shlex.split(fake_cmd), "timeout_s": 60}) + "\n")
    env = dict(cli_env, FAKE_TRIAL_FAIL_SEEDS="2")
    r = subprocess.run([sys.executable, "-m", "arena_experiments.run_one", "--task-file",
                        str(task_file), "--index", "0"], env=env, capture_output=True, text=True)
    assert r.returncode == 1 and "failed" in r.stdout
    rows, _ = res.load_rows(str(tmp_path / "results.jsonl"))
    assert rows[0]["status"] == "failed" and "seed 2 is set to fail" in rows[0]["error"]
    r = subprocess.run([sys.executable, "-m", "arena_experiments.run_one", "--task-file",
                        str(task_file), "--index", "5"], env=env, capture_output=True, text=True)
    assert r.returncode == 2
