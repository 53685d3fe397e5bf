"""Kill a sweep with SIGKILL mid-way, rerun it, and check that nothing is duplicated or lost;
failed trials are recorded and retried."""
import collections
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from arena_experiments import results as res
from arena_experiments.plan import SweepSpec, build_plan, task_key
from conftest import REAL_TRIAL, needs_real


def _lines(path):
    try:
        with open(path, "rb") as f:
            return f.read().splitlines()
    except FileNotFoundError:
        return []


def _procs_mentioning(marker):
    """pids of live processes whose command line mentions marker (our out dir)."""
    out = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode("utf-8", "replace")
            with open(f"/proc/{pid}/stat") as f:
                state = f.read().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if marker in cmd and state != "Z":
            out.append(int(pid))
    return out


def _driver(args, env):
    return subprocess.Popen([sys.executable, "-m", "arena_experiments", *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _kill_resume(tmp_path, cli_env, args, min_rows, plan):
    out = str(tmp_path / "out")
    results = os.path.join(out, "results.jsonl")
    p = _driver(args + ["--out", out, "--no-analysis", "--no-progress"], cli_env)
    deadline = time.time() + 60
    while len(_lines(results)) < min_rows:
        assert p.poll() is None, f"the sweep ended before it could be killed: {p.communicate()}"
        assert time.time() < deadline, "the sweep wrote too few rows in 60 s"
        time.sleep(0.02)
    p.send_signal(signal.SIGKILL)  # the driver only: its pool and trials must die with it
    p.wait()
    p.stdout.close()
    p.stderr.close()
    before = _lines(results)
    assert min_rows <= len(before) < len(plan), "killed too late to test a resume"
    # no orphaned workers or trials left behind (they die with the driver: PDEATHSIG)
    deadline = time.time() + 15
    while _procs_mentioning(out) and time.time() < deadline:
        time.sleep(0.1)
    left = _procs_mentioning(out)
    for pid in left:  # clean up what this test started, then fail
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    assert not left, f"processes survived the driver's SIGKILL: {left}"
    # rerun to the end
    r = subprocess.run([sys.executable, "-m", "arena_experiments", *args, "--out", out,
                        "--no-analysis", "--no-progress"], env=cli_env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    after = _lines(results)
    assert after[:len(before)] == before, "rows written before the kill were changed"
    rows, bad = res.load_rows(results)
    assert bad == 0
    counts = collections.Counter(task_key(r) for r in rows if r["status"] == "ok")
    want = {t.key for t in plan}
    assert set(counts) == want, "trials lost"
    assert max(counts.values()) == 1, "trials duplicated"
    assert f"{len(before)} done before" in r.stderr or "already done" in r.stderr
    return rows, before, r


def test_death_signal_comes_too_late_for_a_gone_parent():
    """set_pdeathsig ends the process when its parent is not the one it was forked from (the parent
    died before prctl, so no death signal will ever come), and keeps it alive otherwise."""
    code = "import sys; from arena_experiments.trial import set_pdeathsig; set_pdeathsig(int(sys.argv[1])); print('alive')"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    gone = subprocess.run([sys.executable, "-c", code, "1"], capture_output=True, text=True, env=env, timeout=60)
    assert gone.returncode == 1 and "alive" not in gone.stdout, gone.stderr
    here = subprocess.run([sys.executable, "-c", code, str(os.getpid())], capture_output=True, text=True, env=env,
                          timeout=60)
    assert here.returncode == 0 and here.stdout.strip() == "alive", here.stderr


def test_sigkill_and_resume_fake(tmp_path, cli_env, fake_cmd):
    cli_env["FAKE_TRIAL_SLEEP"] = "0.25"
    args = ["--quick", "--jobs", "2", "--trial-cmd", fake_cmd]
    plan = build_plan(SweepSpec.make(quick=True))
    rows, before, r = _kill_resume(tmp_path, cli_env, args, 4, plan)
    assert len(rows) == len(plan)  # no failed rows either: exactly one row per trial
    # a third run has nothing to do
    r3 = subprocess.run([sys.executable, "-m", "arena_experiments", *args, "--out",
                         str(tmp_path / "out"), "--no-analysis", "--no-progress"], env=cli_env,
                        capture_output=True, text=True, timeout=120)
    assert r3.returncode == 0 and f"ran 0 trials (0 ok, 0 failed, {len(plan)} already done)" in r3.stderr
    assert len(_lines(str(tmp_path / "out" / "results.jsonl"))) == len(plan)


def test_torn_line_then_resume(tmp_path, cli_env, fake_cmd):
    out = tmp_path / "out"
    out.mkdir()
    results = out / "results.jsonl"
    spec = SweepSpec.make(quick=True, worlds=["easy"], controllers=["directed"],
                          experiments=["exp1"])
    plan = build_plan(spec)
    first = plan[0]
    row = json.loads(first.to_json())
    row.update(status="ok", deliveries=1)
    res.append_row(str(results), row)
    with open(results, "ab") as f:
        f.write(b'{"world":"easy","controller":"dir')  # a writer killed inside write()
    args = ["--quick", "--worlds", "easy", "--controllers", "directed", "--experiments", "exp1",
            "--jobs", "2", "--trial-cmd", fake_cmd, "--out", str(out), "--no-analysis",
            "--no-progress"]
    r = subprocess.run([sys.executable, "-m", "arena_experiments", *args], env=cli_env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "torn line" in r.stderr
    rows, bad = res.load_rows(str(results))
    assert bad == 1 and len(rows) == len(plan)
    assert {task_key(x) for x in rows} == {t.key for t in plan}


def test_failed_trials_are_recorded_then_retried(tmp_path, cli_env, fake_cmd):
    out = str(tmp_path / "out")
    args = ["--quick", "--worlds", "hard", "--controllers", "ant", "--jobs", "2",
            "--trial-cmd", fake_cmd, "--out", out, "--no-analysis", "--no-progress"]
    cli_env["FAKE_TRIAL_FAIL_ONCE"] = str(tmp_path / "markers")
    r = subprocess.run([sys.executable, "-m", "arena_experiments", *args], env=cli_env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 1  # trials failed
    rows, _ = res.load_rows(os.path.join(out, "results.jsonl"))
    assert rows and all(x["status"] == "failed" for x in rows)
    assert all("first attempt fails" in x["error"] and "exit code 4" in x["error"] for x in rows)
    n = len(rows)
    r = subprocess.run([sys.executable, "-m", "arena_experiments", *args], env=cli_env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    rows, _ = res.load_rows(os.path.join(out, "results.jsonl"))
    assert len(rows) == 2 * n
    latest = res.latest_by_key(rows)
    assert len(latest) == n and all(x["status"] == "ok" for x in latest.values())


@needs_real
def test_sigkill_and_resume_real(tmp_path, cli_env):
    args = ["--quick", "--worlds", "easy", "--controllers", "directed,ant", "--experiments",
            "exp1", "--jobs", "2"]
    plan = build_plan(SweepSpec.make(quick=True, worlds=["easy"],
                                     controllers=["directed", "ant"], experiments=["exp1"]))
    rows, _, _ = _kill_resume(tmp_path, cli_env, args, 2, plan)
    ok = [x for x in rows if x["status"] == "ok"]
    assert all(isinstance(x.get("state_hash"), str) and x["state_hash"] for x in ok)
    assert all("mismatch" not in x for x in ok), [x.get("mismatch") for x in ok]


@needs_real
def test_real_trial_is_deterministic(tmp_path):
    from arena_experiments.plan import Task
    from arena_experiments.trial import run_trial

    t = Task("hard", "ant", 5, 2.0, 7, 20.0, 90.0, ("exp2",))
    a = run_trial(t, str(tmp_path / "a"), [REAL_TRIAL])
    b = run_trial(t, str(tmp_path / "b"), [REAL_TRIAL])
    assert a["status"] == b["status"] == "ok", (a.get("error"), b.get("error"))
    for k in ("state_hash", "deliveries", "deliveries_total", "time_to_first_goal_s",
              "random_walk_fraction", "crumbs_sent", "simulated_s"):
        assert a[k] == b[k], k
