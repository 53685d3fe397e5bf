"""Runs one trial of a task file (a SLURM array task): python -m arena_experiments.run_one
--task-file DIR/slurm/tasks.jsonl --index $SLURM_ARRAY_TASK_ID. Appends the row to the shared
results file; exits 0 if the trial is (or already was) done, 1 if it failed, 2 on bad input."""
from __future__ import annotations

import argparse
import json
import sys

from . import results as res
from .plan import Task
from .trial import REPO_ROOT, run_trial


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m arena_experiments.run_one", description=__doc__)
    ap.add_argument("--task-file", required=True)
    ap.add_argument("--index", required=True, type=int, help="0-based line of the task file")
    args = ap.parse_args(argv)
    entry = None
    with open(args.task_file) as f:
        for i, line in enumerate(f):
            if i == args.index:
                entry = json.loads(line)
                break
    if entry is None:
        print(f"run_one: no task {args.index} in {args.task_file}", file=sys.stderr)
        return 2
    task = Task.from_dict(entry["task"])
    results_path = entry["results"]
    rows, _ = res.load_rows(results_path)
    if task.key in res.done_keys(rows):
        print(f"run_one: {task.label()} already done")
        return 0
    row = run_trial(task, entry["out_root"], entry["cmd"], entry.get("binary_hash", ""),
                    timeout_s=float(entry.get("timeout_s", 3600.0)),
                    repo_root=entry.get("repo_root") or REPO_ROOT,
                    pdeathsig=True)
    res.append_row(results_path, row)
    print(f"run_one: {task.label()} {row['status']}"
          + (f": {row.get('error', '')}" if row["status"] != "ok" else ""))
    return 0 if row["status"] == "ok" else 1


if __name__ == "__main__":
    sys.exit(main())
