"""scripts/compare-planner: Ant trials stopped at several times and noise levels, their crumbs'
direction field (Figure 8) against a wavefront planner's (planner.py), as a table, figures and
DIR/planner.md. The trials run through the reproduction's sweep (backends, resume, progress);
lockstep makes a trial stopped at 60 s the first 60 s of the same trial stopped at 240 s."""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import machine as mach  # noqa: E402
from . import planner as P  # noqa: E402
from .figures import _crumbs_of, _save, direction_field, load_world  # noqa: E402
from .plan import Task, norm_float  # noqa: E402
from .trial import REPO_ROOT, fingerprint, resolve_trial_cmd  # noqa: E402

FULL = {"worlds": ("easy", "hard"), "noise": (0.0, 2.0, 8.0), "times": (60.0, 120.0, 240.0),
        "seeds": (1, 2, 3), "robots": 10}
QUICK = {"worlds": ("easy",), "noise": (0.0,), "times": (40.0, 80.0), "seeds": (1,), "robots": 10}
NEVER_S = 1e6  # the goal window never ends a trial: the time limit does
SPACING_M, RADIUS_M = 1.0, 2.0  # Figure 8's grid and averaging radius
ROBOT_HALF_M = 0.3  # the planner's obstacles grow by half the 0.6 m footprint


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="scripts/compare-planner", description=__doc__)
    ap.add_argument("--quick", action="store_true", help="easy, noise 0, 40 and 80 s, one seed (CI)")
    ap.add_argument("--jobs", type=int, default=mach.usable_cpus())
    ap.add_argument("--out", default=os.path.join(REPO_ROOT, "out", "planner"))
    ap.add_argument("--backend", choices=("local", "ray", "dask"), default="local")
    ap.add_argument("--trial-cmd", default=None)
    ap.add_argument("--no-progress", action="store_true")
    return ap.parse_args(argv)


def planner_field(world: str) -> dict:
    wd = load_world(world)
    res = wd["resolution"]
    occ = P.inflate(P.occupancy_from_image(wd["image"]), ROBOT_HALF_M / res)
    x0, _, y0, _ = wd["extent"]
    h, w = occ.shape
    cx = x0 + (np.arange(w) + 0.5) * res
    cy = y0 + (np.arange(h) + 0.5) * res
    name, lo, hi = next(z for z in wd["zones"] if z[0] == "goal")
    goal = (cy[:, None] >= lo[1]) & (cy[:, None] < hi[1]) & (cx[None, :] >= lo[0]) & (cx[None, :] < hi[0])
    dist = P.goal_distance(occ, goal, res)
    return {"wd": wd, "heading": P.descent_direction(dist), "origin": (x0, y0), "res": res}


def errors_of(crumbs: np.ndarray, field: dict):
    X, Y, U, V, _ = direction_field(crumbs, field["wd"]["extent"], SPACING_M, RADIUS_M)
    return X, Y, P.compare_fields(X, Y, U, V, field["heading"], field["origin"], field["res"])


def main(argv=None) -> int:
    a = parse_args(sys.argv[1:] if argv is None else argv)
    from .sweep import run_sweep

    grid = QUICK if a.quick else FULL
    out = os.path.abspath(a.out)
    cmd = resolve_trial_cmd(a.trial_cmd)
    t0 = time.monotonic()
    failed = 0
    for t in grid["times"]:
        # one directory tree per stopping time: a trial's directory does not name its time limit
        root = os.path.join(out, f"t{int(t):04d}")
        tasks = [Task(world=w, controller="ant", robots=grid["robots"], noise_variance=norm_float(v), seed=s,
                      window_s=NEVER_S, time_limit_s=norm_float(t), experiments=("planner",))
                 for w in grid["worlds"] for v in grid["noise"] for s in grid["seeds"]]
        stats = run_sweep(tasks, os.path.join(root, "results.jsonl"), root, cmd, backend=a.backend,
                          jobs=a.jobs, binary_hash=fingerprint(cmd), progress=not a.no_progress)
        failed += stats.failed
    sweep_s = time.monotonic() - t0
    rows, examples = [], {}
    for w in grid["worlds"]:
        field = planner_field(w)
        for v in grid["noise"]:
            for t in grid["times"]:
                pooled = []
                for s in grid["seeds"]:
                    task = Task(world=w, controller="ant", robots=grid["robots"], noise_variance=norm_float(v),
                                seed=s, window_s=NEVER_S, time_limit_s=norm_float(t))
                    crumbs = _crumbs_of(os.path.join(out, f"t{int(t):04d}"), task.relative_dir())
                    if crumbs is None:
                        continue
                    X, Y, e = errors_of(crumbs, field)
                    pooled.append(e)
                    if s == grid["seeds"][0]:
                        examples[(w, v, t)] = (X, Y, e, len(crumbs))
                e = np.concatenate(pooled) if pooled else np.empty(0)
                rows.append({"world": w, "noise_variance": v, "time_s": t, "trials": len(pooled),
                             **P.summarize(e)})
    with open(os.path.join(out, "planner.json"), "w") as f:
        json.dump({"rows": rows, "sweep_wall_s": sweep_s, "failed_trials": failed, "grid": grid}, f,
                  indent=1, default=list)
    figure(rows, examples, grid, out)
    report(rows, grid, out, sweep_s, failed)
    print(f"compare-planner: {len(rows)} cells, report in {os.path.join(out, 'planner.md')}")
    return 1 if failed else 0


def figure(rows, examples, grid, out):
    worlds, t_last, v0 = grid["worlds"], grid["times"][-1], grid["noise"][0]
    fig, axes = plt.subplots(1, len(worlds) + 1, figsize=(5.6 * (len(worlds) + 1), 4.4), squeeze=False,
                             constrained_layout=True)
    for ax, w in zip(axes[0], worlds):
        wd = load_world(w)
        ax.imshow(wd["image"], extent=wd["extent"], cmap="gray", vmin=0, vmax=1)
        if (w, v0, t_last) in examples:
            X, Y, e, n = examples[(w, v0, t_last)]
            ok = np.isfinite(e)
            sc = ax.scatter(X[ok], Y[ok], c=np.degrees(e[ok]), cmap="inferno_r", vmin=0, vmax=180,
                            marker="s", s=18)
            fig.colorbar(sc, ax=ax, label="angular error, deg")
        ax.set_title(f"{w}: crumb field vs planner, noise {v0:g}, t = {t_last:g} s", fontsize=9)
        ax.set_xlabel("x, m")
    ax = axes[0][-1]
    for w in worlds:
        for v in grid["noise"]:
            pts = [(r["time_s"], r["mean_deg"]) for r in rows
                   if r["world"] == w and r["noise_variance"] == v and r["mean_deg"] is not None]
            if pts:
                ax.plot(*zip(*pts), marker="o", label=f"{w}, noise {v:g}")
    ax.set_xlabel("trial time, s")
    ax.set_ylabel("mean angular error, deg")
    ax.set_ylim(0, 180)
    ax.legend(fontsize=7)
    ax.set_title("mean error against time and noise", fontsize=9)
    _save(fig, os.path.join(out, "figures"), "planner_comparison")


def report(rows, grid, out, sweep_s, failed):
    lines = ["# Trails as maps: the crumb field against a wavefront planner", "",
             "Ant trials of 10 robots, stopped at each time (lockstep: the same trial seen at several "
             "times); the crumbs alive then (the last 20 s) give Figure 8's direction field (1 m grid, "
             "2 m radius); the planner's goal-ward heading (planner.py) is read in the map cell under "
             "each grid point. Error: the absolute angle between the two, 0-180 degrees. A direction "
             "field that pointed at random would average 90.", "",
             "| world | noise, m² | time, s | trials | points | mean, deg | median, deg | p90, deg |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        f = (lambda k: "—" if r[k] is None else f"{r[k]:.1f}")
        lines.append(f"| {r['world']} | {r['noise_variance']:g} | {r['time_s']:g} | {r['trials']} | "
                     f"{r['points']} | {f('mean_deg')} | {f('median_deg')} | {f('p90_deg')} |")
    lines += ["", f"Trials: wall {sweep_s:.0f} s for the sweep this invocation ran"
              f"{'' if not failed else f'; {failed} failed'}.",
              "Figure: `figures/planner_comparison.png`."]
    with open(os.path.join(out, "planner.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    sys.exit(main())
