"""The Dask and Ray backends as a cluster user runs them: `dask scheduler` and `dask worker
--nworkers 2` started as separate processes, each in a working directory of its own (or a local
Ray cluster started with `ray start`), and the sweep driven against the cluster's address. Real
trials (build/bin/arena-trial): the results are the local pool's, trial by trial; a worker that
cannot see the trial's files is named before any trial runs."""
import importlib.util
import json
import os
import socket
import subprocess
import sys
import time

import pytest

from arena_experiments import results as res
from arena_experiments.plan import task_key
from conftest import REPO_ROOT, SCRIPTS_DIR, needs_real

needs_dask = pytest.mark.skipif(importlib.util.find_spec("distributed") is None,
                                reason="dask.distributed is not installed (scripts/setup installs it)")
needs_ray = pytest.mark.skipif(importlib.util.find_spec("ray") is None,
                               reason="ray is not installed (docs/experiments.md: pip install 'ray[default]')")

# a subset of the quick sweep: easy, two controllers, one seed, 5 robots (3 trials)
SUBSET = ["--quick", "--worlds", "easy", "--controllers", "directed,ant", "--seeds", "1", "--robots", "5",
          "--no-progress", "--no-analysis"]
COMPARED = ("state_hash", "ticks", "deliveries", "deliveries_total", "time_to_first_goal_s", "crumbs_received",
            "end_reason")


def _env():
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PYTHONPATH"] = SCRIPTS_DIR + os.pathsep + env.get("PYTHONPATH", "")
    env.pop("ARENA_TRIAL_CMD", None)
    return env


def _start(args, cwd, log):
    return subprocess.Popen([sys.executable, "-m", "dask", *args], cwd=cwd, stdout=log, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, env=dict(os.environ, PYTHONPATH=""), start_new_session=True)


@pytest.fixture(scope="module")
def dask_cluster(tmp_path_factory):
    """A scheduler and a worker process with 2 worker processes, each in a directory of its own; the module's
    tests share it (a start and a graceful stop take about 10 s)."""
    tmp_path = tmp_path_factory.mktemp("dask")
    dirs = {name: tmp_path / name for name in ("scheduler", "worker")}
    for d in dirs.values():
        d.mkdir()
    scheduler_file = tmp_path / "scheduler.json"
    logs = {name: open(tmp_path / f"{name}.log", "wb") for name in dirs}
    procs = [_start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file",
                     str(scheduler_file)], dirs["scheduler"], logs["scheduler"])]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            assert procs[0].poll() is None, (tmp_path / "scheduler.log").read_text()
            time.sleep(0.2)
        address = json.loads(scheduler_file.read_text())["address"]
        procs.append(_start(["worker", address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard",
                             "--local-directory", str(dirs["worker"])], dirs["worker"], logs["worker"]))
        from distributed import Client

        with Client(address, timeout=60) as c:
            c.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for log in logs.values():
            log.close()


def _sweep(out, *backend):
    r = subprocess.run([sys.executable, "-m", "arena_experiments", *SUBSET, "--out", str(out), *backend],
                       cwd=out.parent, env=_env(), capture_output=True, text=True, timeout=300)
    return r


def _same_as_local(tmp_path, name, *backend):
    """Runs the subset on the local pool and on `backend`; checks the rows identical trial by trial."""
    local = _sweep(tmp_path / "local", "--backend", "local", "--jobs", "2")
    assert local.returncode == 0, local.stderr
    other = _sweep(tmp_path / name, *backend)
    assert other.returncode == 0, other.stderr
    rows = {}
    for which in ("local", name):
        got, bad = res.load_rows(str(tmp_path / which / "results.jsonl"))
        assert bad == 0
        rows[which] = {task_key(r): r for r in got}
    assert len(rows["local"]) == 3 and rows[name].keys() == rows["local"].keys()
    for key, row in rows["local"].items():
        assert row["status"] == "ok" and rows[name][key]["status"] == "ok", rows[name][key].get("error")
        for field in COMPARED:
            assert rows[name][key].get(field) == row.get(field), (key, field)
    # the workers ran the trials from their own directories, on the driver's absolute paths
    assert all(os.path.isabs(r["argv"][0]) for r in rows[name].values())


@needs_dask
@needs_real
def test_sweep_on_separately_started_dask_workers_matches_the_local_pool(tmp_path, dask_cluster):
    _same_as_local(tmp_path, "dask", "--backend", "dask", "--address", dask_cluster)


@needs_ray
@needs_real
def test_sweep_on_a_ray_cluster_started_with_ray_start_matches_the_local_pool(tmp_path, monkeypatch):
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    ray = [sys.executable, "-m", "ray.scripts.scripts"]
    # a cluster of this test's own on loopback: no token to share between nodes
    monkeypatch.setenv("RAY_AUTH_MODE", "disabled")
    subprocess.run([*ray, "start", "--head", "--node-ip-address", "127.0.0.1", "--port", str(port), "--num-cpus", "2",
                    "--include-dashboard", "false", "--disable-usage-stats"], check=True, capture_output=True,
                   timeout=120, cwd=tmp_path)
    try:
        _same_as_local(tmp_path, "ray", "--backend", "ray", "--address", f"127.0.0.1:{port}")
    finally:
        subprocess.run([*ray, "stop"], capture_output=True, timeout=120)


@needs_dask
def test_a_worker_that_cannot_see_the_files_is_named_up_front(tmp_path, dask_cluster):
    """A trial command the workers cannot see: a clear error naming the path, before any trial."""
    missing = tmp_path / "elsewhere" / "arena-trial"
    r = subprocess.run([sys.executable, "-m", "arena_experiments", *SUBSET, "--out", str(tmp_path / "out"),
                        "--backend", "dask", "--address", dask_cluster, "--trial-cmd", str(missing)],
                       cwd=tmp_path, env=_env(), capture_output=True, text=True, timeout=120)
    assert r.returncode != 0
    assert "cannot see the trial's files" in r.stderr and str(missing) in r.stderr, r.stderr
    assert not (tmp_path / "out" / "results.jsonl").exists() or \
        not (tmp_path / "out" / "results.jsonl").read_text().strip()
