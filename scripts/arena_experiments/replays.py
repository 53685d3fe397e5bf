"""Recordings for the report's Figure 3 trials. Sweeps record no trial (arena-trial --no-record:
the recording is about a sixth of a packed trial's CPU, bench/trial-cpu); the few trials the
report links to the viewer are run again with a recording, into TRIAL_DIR/replay. Lockstep makes the rerun the
same run, and its state hash is checked against the sweep's."""
from __future__ import annotations

import json
import os
import subprocess

from . import results as res
from .trial import REPO_ROOT

NO_RECORD = "--no-record"


def _state_hash(trial_dir: str) -> str | None:
    try:
        with open(os.path.join(trial_dir, "metrics.json")) as f:
            h = json.load(f).get("state_hash")
    except (OSError, ValueError):
        return None
    return None if h is None else str(h)


def rerun_argv(argv: list[str], out: str) -> list[str]:
    """The trial's command with a recording, writing into `out`."""
    rerun = [x for x in argv if x != NO_RECORD]
    if "--out" in rerun:
        rerun[rerun.index("--out") + 1] = out
    else:
        rerun += ["--out", out]
    return rerun


def record_chosen(out_dir: str, results_path: str, chosen: dict, timeout_s: float = 600.0) -> dict:
    """{world: {"path": recording or None, "same": bool, "error": str or None}} for the chosen
    trials ({world: {"trial_dir": ...}}): their own recording if the sweep kept one, else a rerun's."""
    rows, _ = res.load_rows(results_path)
    by_dir = {r.get("trial_dir"): r for r in rows if r.get("status") == "ok"}
    out = {}
    for world, pick in chosen.items():
        trial_dir = os.path.join(out_dir, pick["trial_dir"])
        own = os.path.join(trial_dir, "recording.jsonl.gz")
        if os.path.exists(own):
            out[world] = {"path": own, "same": True, "error": None}
            continue
        row = by_dir.get(pick["trial_dir"])
        if not row or not row.get("argv"):
            out[world] = {"path": None, "same": False, "error": "no command on record for the trial"}
            continue
        replay = os.path.join(trial_dir, "replay")
        path = os.path.join(replay, "recording.jsonl.gz")
        if os.path.exists(path) and _state_hash(replay) == str(row.get("state_hash")):
            out[world] = {"path": path, "same": True, "error": None}  # an earlier analysis's rerun
            continue
        os.makedirs(replay, exist_ok=True)
        if os.path.exists(os.path.join(replay, "metrics.json")):
            os.remove(os.path.join(replay, "metrics.json"))  # a failed rerun must not read an old one
        try:
            with open(os.path.join(replay, "runner.log"), "wb") as log:
                rc = subprocess.run(rerun_argv(row["argv"], replay), stdout=log, stderr=log,
                                    stdin=subprocess.DEVNULL, cwd=REPO_ROOT,
                                    timeout=timeout_s).returncode
        except (OSError, subprocess.TimeoutExpired) as e:
            out[world] = {"path": None, "same": False, "error": f"rerun failed: {e}"}
            continue
        state_hash = _state_hash(replay)
        same = rc == 0 and state_hash is not None and state_hash == str(row.get("state_hash"))
        recorded = os.path.exists(path)
        error = None
        if not same:
            error = f"rerun exit {rc}, state hash {state_hash} against {row.get('state_hash')} in the sweep"
        elif not recorded:
            error = "the rerun wrote no recording"
        out[world] = {"path": path if recorded else None, "same": same, "error": error}
    return out
