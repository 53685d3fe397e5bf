"""Runs the pending trials of a plan on a backend, appending each finished trial to the results
file as it arrives; a rerun skips what is done, so an interrupted sweep resumes."""
from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass, field

from tqdm import tqdm

from . import results as res
from .backends import make_backend
from .plan import Task


MAX_FAILURES_SHOWN = 10


@dataclass
class SweepStats:
    planned: int = 0
    skipped: int = 0  # already done before this run
    ran: int = 0
    ok: int = 0
    failed: int = 0
    wall_s: float = 0.0
    jobs: int = 0
    backend: str = "local"
    interrupted: bool = False
    failures: list = field(default_factory=list)

    @property
    def trials_per_s(self) -> float:
        return self.ran / self.wall_s if self.wall_s > 0 else 0.0

    def as_dict(self) -> dict:
        d = dict(self.__dict__)
        d["trials_per_s"] = self.trials_per_s
        return d


def pending_tasks(tasks: list[Task], results_path: str) -> tuple[list[Task], int]:
    rows, _ = res.load_rows(results_path)
    done = res.done_keys(rows)
    pending = [t for t in tasks if t.key not in done]
    return pending, len(tasks) - len(pending)


def run_sweep(tasks: list[Task], results_path: str, out_root: str, cmd: list[str],
              backend: str = "local", jobs: int = 1, address: str | None = None,
              binary_hash: str = "", trial_timeout_s: float = 3600.0,
              progress: bool = True) -> SweepStats:
    os.makedirs(os.path.dirname(os.path.abspath(results_path)), exist_ok=True)
    if res.repair_tail(results_path):
        print(f"reproduce: {results_path} ended in a torn line (a killed writer); it is skipped",
              file=sys.stderr)
    pending, skipped = pending_tasks(tasks, results_path)
    stats = SweepStats(planned=len(tasks), skipped=skipped, jobs=jobs, backend=backend)
    if not pending:
        return stats
    run_kwargs = {"out_root": os.path.abspath(out_root), "cmd": cmd, "binary_hash": binary_hash,
                  "timeout_s": trial_timeout_s}
    t0 = time.monotonic()
    bar = tqdm(total=len(pending), unit="trial", dynamic_ncols=True, disable=not progress,
               desc=f"trials ({skipped} done before)" if skipped else "trials", file=sys.stderr,
               mininterval=0.5)
    gen = make_backend(backend, pending, jobs, address, run_kwargs)
    try:
        for row in gen:
            res.append_row(results_path, row)
            stats.ran += 1
            if row.get("status") == "ok":
                stats.ok += 1
            else:
                stats.failed += 1
                stats.failures.append({"trial": Task.from_dict(row).label(),
                                       "error": row.get("error", "")[-500:]})
                if stats.failed <= MAX_FAILURES_SHOWN:
                    bar.write(f"FAILED {Task.from_dict(row).label()}: "
                              f"{row.get('error', '')[-300:]}")
                if stats.failed == MAX_FAILURES_SHOWN:
                    bar.write(f"(further failures are counted, not shown: see {results_path})")
            bar.set_postfix(failed=stats.failed, refresh=False)
            bar.update(1)
    except KeyboardInterrupt:
        stats.interrupted = True
    finally:
        gen.close()
        bar.close()
        stats.wall_s = time.monotonic() - t0
    return stats


def record_invocation(out_dir: str, info: dict) -> None:
    """Each invocation's timing, appended to DIR/runs.jsonl (the report sums them)."""
    res.append_row_raw(os.path.join(out_dir, "runs.jsonl"), json.dumps(info, sort_keys=True))
