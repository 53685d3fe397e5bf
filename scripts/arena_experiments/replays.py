"""Recordings for the report's Figure 3 trials. Sweeps record no trial (arena-trial --no-record:
the recording was about an eighth of a packed trial's CPU); the few trials the report links to
the viewer are run again with a recording, into TRIAL_DIR/replay. Lockstep makes the rerun the
same run, and its state hash is checked against the sweep's."""
from __future__ import annotations

import json
import os
import subprocess

from . import results as res
from .trial import REPO_ROOT

NO_RECORD = "--no-record"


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
        os.makedirs(replay, exist_ok=True)
        try:
            with open(os.path.join(replay, "runner.log"), "wb") as log:
                rc = subprocess.run(rerun_argv(row["argv"], replay), stdout=log, stderr=log,
                                    stdin=subprocess.DEVNULL, cwd=REPO_ROOT,
                                    timeout=timeout_s).returncode
            with open(os.path.join(replay, "metrics.json")) as f:
                state_hash = json.load(f).get("state_hash")
        except (OSError, ValueError, subprocess.TimeoutExpired) as e:
            out[world] = {"path": None, "same": False, "error": f"rerun failed: {e}"}
            continue
        path = os.path.join(replay, "recording.jsonl.gz")
        same = rc == 0 and state_hash is not None and str(state_hash) == str(row.get("state_hash"))
        out[world] = {"path": path if os.path.exists(path) else None, "same": same,
                      "error": None if same else f"rerun exit {rc}, state hash {state_hash} against "
                                                 f"{row.get('state_hash')} in the sweep"}
    return out
