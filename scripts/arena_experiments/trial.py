"""Runs one trial through build/bin/arena-trial and turns its metrics.json into a results row."""
from __future__ import annotations

import ctypes
import hashlib
import json
import os
import shlex
import signal
import socket
import subprocess
import time
from dataclasses import asdict

from .params import controller_args
from .plan import Task

REPO_ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT_TRIAL_BIN = os.path.join(REPO_ROOT, "build", "bin", "arena-trial")
TRIAL_CMD_ENV = "ARENA_TRIAL_CMD"
ROW_SCHEMA = 1
# metrics.json keys not copied into the row (bulky and not metrics; metrics.json keeps them)
_DROP_KEYS = ("commands",)


def resolve_trial_cmd(cli_value: str | None) -> list[str]:
    """The trial command: --trial-cmd, else $ARENA_TRIAL_CMD, else build/bin/arena-trial.
    A value with spaces is split like a shell would (e.g. "python3 fake_trial.py")."""
    value = cli_value or os.environ.get(TRIAL_CMD_ENV) or DEFAULT_TRIAL_BIN
    return shlex.split(value)


def fingerprint(cmd: list[str]) -> str:
    """sha256 (first 16 hex) of what a trial executes, so rows from different builds can be told
    apart: arena-trial together with the arena-server and arena-controller beside it (it runs
    them); for an interpreter command (python3 script.py), the script."""
    target = cmd[-1] if len(cmd) > 1 and os.path.isfile(cmd[-1]) else cmd[0]
    files = [target]
    if os.path.basename(target) == "arena-trial":
        d = os.path.dirname(os.path.abspath(target))
        files += [os.path.join(d, n) for n in ("arena-server", "arena-controller")
                  if os.path.exists(os.path.join(d, n))]
    h = hashlib.sha256()
    try:
        for path in files:
            with open(path, "rb") as f:
                for chunk in iter(lambda: f.read(1 << 20), b""):
                    h.update(chunk)
    except OSError:
        return "unknown"
    return h.hexdigest()[:16]


def world_path(world: str, repo_root: str = REPO_ROOT) -> str:
    if world.endswith(".yaml"):
        return world
    return os.path.join(repo_root, "maps", f"{world}.yaml")


# sweeps pack a trial's controllers into one process over one connection: lockstep makes it the very
# run of one process per robot (tested), without the per-tick wake-ups of as many processes
PACKED = "all robots of a trial in one controller process (arena-trial --robots-per-process)"


def trial_argv(task: Task, cmd: list[str], out_dir: str, repo_root: str = REPO_ROOT) -> list[str]:
    return cmd + ["--world", world_path(task.world, repo_root), "--controller", task.controller,
                  "--robots", str(task.robots), "--robots-per-process", str(task.robots),
                  "--seed", str(task.seed), "--mode", "lockstep",
                  "--noise-variance", repr(float(task.noise_variance)), "--out", out_dir,
                  "--window", repr(float(task.window_s)),
                  "--time-limit", repr(float(task.time_limit_s)), "--quiet"] + controller_args(task.settings) \
        + list(task.extra_args)


def set_pdeathsig(parent: int, signo: int = signal.SIGTERM) -> None:
    """Get signo when the parent dies, so a sweep killed with SIGKILL leaves no orphan worker or
    trial. The death signal only comes for a parent that dies after prctl: if `parent` (the pid
    the caller had before forking) is already gone, the process has been reparented and ends
    itself now."""
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, signo)  # PR_SET_PDEATHSIG = 1
    except OSError:
        pass
    if os.getppid() != parent:
        os._exit(1)


def _tail(path: str, n: int = 2000) -> str:
    try:
        with open(path, "rb") as f:
            f.seek(0, os.SEEK_END)
            size = f.tell()
            f.seek(max(0, size - n))
            return f.read().decode("utf-8", "replace").strip()
    except OSError:
        return ""


def run_trial(task: Task, out_root: str, cmd: list[str], binary_hash: str = "",
              timeout_s: float = 3600.0, repo_root: str = REPO_ROOT,
              pdeathsig: bool = False) -> dict:
    """Runs the trial (blocking) and returns its results row (status "ok" or "failed").
    Never raises for a failing trial: the failure is the row."""
    out_dir = os.path.join(out_root, task.relative_dir())
    os.makedirs(out_dir, exist_ok=True)
    metrics_path = os.path.join(out_dir, "metrics.json")
    if os.path.exists(metrics_path):
        os.remove(metrics_path)  # a stale file from an interrupted attempt must not be read
    argv = trial_argv(task, cmd, out_dir, repo_root)
    # a worker that cannot see the trial's files says which, instead of a failing trial's log
    unseen = [p for p in (argv[0], os.path.join(repo_root, world_path(task.world, repo_root)))
              if os.path.isabs(p) and not os.path.exists(p)]
    row = asdict(task)
    row["experiments"] = list(task.experiments)
    row["settings"] = [list(x) for x in task.settings]
    row.update({"schema": ROW_SCHEMA, "trial_dir": os.path.relpath(out_dir, out_root),
                "argv": argv, "binary_hash": binary_hash, "host": socket.gethostname(),
                "started_at": time.time()})
    log_path = os.path.join(out_dir, "runner.log")
    t0 = time.monotonic()
    error = None
    # a trial whose worker died is not wanted any more: SIGKILL, not a clean stop that writes
    # metrics nobody reads (arena-trial's watchdog then kills its server and controllers at once)
    me = os.getpid()
    if unseen:
        row.update({"status": "failed", "finished_at": time.time(), "runner_wall_s": 0.0, "returncode": None,
                    "error": f"host {socket.gethostname()} cannot see {', '.join(unseen)}"})
        return row
    try:
        with open(log_path, "wb") as log:
            proc = subprocess.Popen(argv, stdout=log, stderr=log, stdin=subprocess.DEVNULL,
                                    cwd=repo_root, start_new_session=True,
                                    preexec_fn=(lambda: set_pdeathsig(me, signal.SIGKILL)) if pdeathsig else None)
            try:
                rc = proc.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                _kill_tree(proc)
                rc = None
                error = f"timed out after {timeout_s:g} s wall"
            except BaseException:  # KeyboardInterrupt etc.: take the trial down with us
                _kill_tree(proc)
                raise
    except OSError as e:
        rc, error = None, f"could not start {argv[0]}: {e}"
    row["runner_wall_s"] = time.monotonic() - t0
    row["finished_at"] = time.time()
    row["returncode"] = rc
    if error is None and rc != 0:
        error = f"exit code {rc}: {_tail(log_path) or '(no output)'}"
    metrics = None
    if error is None:
        try:
            with open(metrics_path) as f:
                metrics = json.load(f)
            if not isinstance(metrics, dict):
                raise ValueError("metrics.json is not an object")
        except (OSError, ValueError) as e:
            error = f"exit code 0 but no readable metrics.json: {e}"
    if error is not None:
        row["status"] = "failed"
        row["error"] = error[-4000:]
        return row
    row.update(merge_metrics(task, metrics))
    row["status"] = "ok"
    return row


def merge_metrics(task: Task, metrics: dict) -> dict:
    """The metrics as row fields. The task's own fields stay the key (world is the name, not the
    path; the metrics' world file goes to world_file); disagreements are listed in 'mismatch'."""
    out = {k: v for k, v in metrics.items() if k not in _DROP_KEYS}
    out["world_file"] = metrics.get("world")
    for k in ("world", "controller", "robots", "seed", "noise_variance", "window_s",
              "time_limit_s", "experiments", "settings"):
        out.pop(k, None)
    mismatch = []
    checks = {"controller": task.controller, "robots": task.robots, "seed": task.seed,
              "noise_variance": task.noise_variance, "window_s": task.window_s}
    for k, want in checks.items():
        if k in metrics and metrics[k] is not None:
            got = metrics[k]
            same = (abs(float(got) - float(want)) < 1e-9) if isinstance(want, float) else got == want
            if not same:
                mismatch.append(f"{k}: asked {want!r}, metrics say {got!r}")
    if "world" in metrics and not str(metrics["world"]).endswith(f"{task.world}.yaml"):
        mismatch.append(f"world: asked {task.world!r}, metrics say {metrics['world']!r}")
    if mismatch:
        out["mismatch"] = mismatch
    return out


def _kill_tree(proc: subprocess.Popen, grace_s: float = 5.0) -> None:
    """SIGTERM the trial's process group, SIGKILL it if it has not ended after grace_s."""
    for sig, wait in ((signal.SIGTERM, grace_s), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=wait)
            return
        except subprocess.TimeoutExpired:
            continue
