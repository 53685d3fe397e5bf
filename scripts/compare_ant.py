#!/usr/bin/env python3
"""All-C++ Ant versus all-Python Ant: the same trials, seed by seed.

Runs build/bin/arena-trial for each seed twice on the same world (10 robots, lockstep, the default 120 s window):
once with the C++ arena-controller driving every robot, once with ``python -m arena_client.controllers`` driving
every robot (through ``--custom``, with the very same per-robot ``--robot`` and ``--seed`` the trial gives its C++
controllers).  Reports the deliveries in the window per seed, whether the two runs are identical (same
deliveries and the same server ``state_hash``), and a Welch t-test on the deliveries (scipy).

    .venv/bin/python scripts/compare_ant.py [--seeds 12] [--robots 10] [--world maps/easy.yaml] [--out DIR]

Writes DIR/compare_ant.json and DIR/<language>-seed<N>/ (each trial's metrics.json, final.png, logs).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TRIAL = ROOT / "build" / "bin" / "arena-trial"


def run_trial(language: str, seed: int, args: argparse.Namespace) -> dict:
    """One trial; returns its metrics."""
    out = Path(args.out) / f"{language}-seed{seed}"
    cmd = [str(TRIAL), "--world", args.world, "--controller", "ant", "--robots", str(args.robots), "--seed",
           str(seed), "--mode", "lockstep", "--out", str(out), "--quiet"]
    if language == "python":
        cmd += ["--custom", f"{args.robots}:{args.python} -m arena_client.controllers --type ant --server {{server}} "
                            f"--robot {{robot}} --seed {{seed}} --name py-ant"]
    t0 = time.monotonic()
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if done.returncode != 0:
        raise RuntimeError(f"{language} seed {seed}: arena-trial failed ({done.returncode}): {done.stderr[-800:]}")
    m = json.loads((out / "metrics.json").read_text())
    m["_wall_s"] = time.monotonic() - t0
    return m


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=12, help="seeds 1..N (default 12)")
    ap.add_argument("--robots", type=int, default=10)
    ap.add_argument("--world", default=str(ROOT / "maps" / "easy.yaml"))
    ap.add_argument("--out", default=str(ROOT / "out" / "compare_ant"))
    ap.add_argument("--jobs", type=int, default=2, help="trials run at once (lockstep results do not depend on it)")
    ap.add_argument("--python", default=sys.executable, help="the Python that runs arena_client")
    args = ap.parse_args(argv)
    if not TRIAL.exists():
        print(f"compare_ant: {TRIAL} is not built", file=sys.stderr)
        return 2
    from scipy import stats

    seeds = list(range(1, args.seeds + 1))
    jobs = [(lang, s) for s in seeds for lang in ("cpp", "python")]
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        results = dict(zip(jobs, pool.map(lambda j: run_trial(j[0], j[1], args), jobs)))

    rows = []
    print(f"{'seed':>4} {'C++':>5} {'Python':>6}  identical  first goal (s)  wall C++/Py (s)")
    for s in seeds:
        c, p = results[("cpp", s)], results[("python", s)]
        identical = c["deliveries"] == p["deliveries"] and c["state_hash"] == p["state_hash"]
        rows.append({"seed": s, "cpp_deliveries": c["deliveries"], "python_deliveries": p["deliveries"],
                     "identical": identical, "cpp_state_hash": c["state_hash"], "python_state_hash": p["state_hash"],
                     "cpp_first_goal_s": c["time_to_first_goal_s"], "python_first_goal_s": p["time_to_first_goal_s"],
                     "cpp_wall_s": round(c["_wall_s"], 2), "python_wall_s": round(p["_wall_s"], 2),
                     "broken": [c["broken_robots"], p["broken_robots"]]})
        goal = lambda m: "never" if m["time_to_first_goal_s"] is None else f"{m['time_to_first_goal_s']:.1f}"  # noqa
        print(f"{s:>4} {c['deliveries']:>5} {p['deliveries']:>6}  {'yes' if identical else 'NO':>9}  "
              f"{goal(c):>6} / {goal(p):<6} {c['_wall_s']:6.1f} / {p['_wall_s']:.1f}")
    cpp = [r["cpp_deliveries"] for r in rows]
    py = [r["python_deliveries"] for r in rows]
    welch = stats.ttest_ind(cpp, py, equal_var=False)
    p_value = float(welch.pvalue) if welch.pvalue == welch.pvalue else 1.0  # identical constant samples: nan
    mean = lambda xs: sum(xs) / len(xs)  # noqa: E731
    summary = {"seeds": seeds, "robots": args.robots, "world": args.world, "mode": "lockstep", "window_s": 120,
               "cpp_mean": mean(cpp), "python_mean": mean(py), "identical_seeds": sum(r["identical"] for r in rows),
               "welch_t": None if welch.statistic != welch.statistic else float(welch.statistic),
               "welch_p": p_value, "rows": rows}
    print(f"mean deliveries: C++ {summary['cpp_mean']:.2f}, Python {summary['python_mean']:.2f}; "
          f"identical runs: {summary['identical_seeds']}/{len(seeds)}; Welch t-test p = {p_value:.4g}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "compare_ant.json").write_text(json.dumps(summary, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
