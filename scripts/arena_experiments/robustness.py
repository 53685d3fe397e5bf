"""scripts/robustness: experiment 3, the robustness the paper motivates trail following with
(section 1): Ant against Directed, Random as the floor, under robot failures, a door closing on the
first trail's route, and a lossy, short-range radio on the crumb channel. The trials run through
the reproduction's sweep (backends, resume, progress); tables, figures and DIR/robustness.md.

Every disruption is placed relative to a first pass: the undisturbed trial of the same world,
controller, group size and seed. Lockstep is exact and the disruptions draw from generators of
their own, so a disturbed trial is that first pass until its first disruption; the first pass's
time to the first goal is therefore the disturbed trial's window start, and its deliveries are
the condition "none" (0 % failing, no door, loss 0, unlimited range).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

from . import machine as mach
from . import results as res
from .plan import Task, norm_float
from .stats import compare, format_p
from .trial import REPO_ROOT, fingerprint, resolve_trial_cmd

FULL = {"worlds": ("easy", "hard"), "controllers": ("ant", "directed", "random"), "robots": (10, 20),
        "seeds": tuple(range(1, 13)), "window_s": 120.0, "time_limit_s": 600.0, "spread_s": 60.0,
        "fail": (0.25, 0.5), "loss": (0.25, 0.5, 0.75), "range": (5.0, 10.0, 20.0)}
QUICK = {"worlds": ("easy",), "controllers": ("ant", "directed"), "robots": (10,), "seeds": (1, 2),
         "window_s": 20.0, "time_limit_s": 80.0, "spread_s": 10.0, "fail": (0.5,), "loss": (0.5,),
         "range": (5.0,)}
DOOR_SIDE_M = 4.0  # ours: a square block, wider than a gap between two boulders of maps/*.png
ROUTE_AFTER_S = 1.0  # ours: the first robot announces its trip's crumbs on reaching the goal
BAND = (0.35, 0.65)  # ours: the middle of the home-goal axis, where the door goes
ALPHA = 0.05
# the radio model touches only the crumb channel: Directed and Random send no crumbs, so their
# radio cells are their first pass (test_robustness.py checks this on a Directed trial)
RADIO_CONTROLLERS = ("ant",)


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="scripts/robustness", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="easy, 10 robots, Ant and Directed, 2 seeds, 20 s window (tests, CI)")
    ap.add_argument("--jobs", type=int, default=mach.usable_cpus())
    ap.add_argument("--out", default=os.path.join(REPO_ROOT, "out", "robustness"))
    ap.add_argument("--backend", choices=("local", "ray", "dask"), default="local")
    ap.add_argument("--address", default=None, help="Ray HOST:PORT or Dask tcp://HOST:PORT")
    ap.add_argument("--trial-cmd", default=None)
    ap.add_argument("--trial-timeout", type=float, default=1800.0)
    ap.add_argument("--seeds", type=int, default=None, help="seeds 1..N (default 12; quick 2)")
    ap.add_argument("--worlds", default=None, help="e.g. easy,hard")
    ap.add_argument("--robots", default=None, help="group sizes, e.g. 10,20")
    ap.add_argument("--conditions", default=None,
                    help="a subset of failures,door,radio (default all)")
    ap.add_argument("--analyze-only", action="store_true", help="run no trial")
    ap.add_argument("--no-progress", action="store_true")
    return ap.parse_args(argv)


def grid_of(a) -> dict:
    g = dict(QUICK if a.quick else FULL)
    if a.seeds:
        g["seeds"] = tuple(range(1, a.seeds + 1))
    if a.worlds:
        g["worlds"] = tuple(x.strip() for x in a.worlds.split(",") if x.strip())
    if a.robots:
        g["robots"] = tuple(int(x) for x in a.robots.split(",") if x.strip())
    g["conditions"] = tuple(x.strip() for x in (a.conditions or "failures,door,radio").split(","))
    bad = set(g["conditions"]) - {"failures", "door", "radio"}
    if bad:
        raise SystemExit(f"robustness: unknown --conditions {sorted(bad)}; choose from "
                         "failures, door, radio")
    g["quick"] = bool(a.quick)
    return g


def _task(g, w, c, n, s, extra=(), time_limit=None, window=None) -> Task:
    return Task(world=w, controller=c, robots=n, noise_variance=0.0, seed=s,
                window_s=norm_float(g["window_s"] if window is None else window),
                time_limit_s=norm_float(g["time_limit_s"] if time_limit is None else time_limit),
                experiments=("robustness",), extra_args=tuple(extra))


def _yaml(d) -> str:
    return json.dumps(d)  # JSON is YAML: the server's parser reads it


# ---------------------------------------------------------------- the conditions

def conditions(g) -> list[dict]:
    """Each disturbed condition: its name, family, level and the controllers it runs."""
    out = []
    if "failures" in g["conditions"]:
        out += [{"name": f"fail{int(round(100 * f))}", "family": "failures", "level": f,
                 "controllers": g["controllers"]} for f in g["fail"]]
    if "door" in g["conditions"]:
        out.append({"name": "door", "family": "door", "level": 1.0, "controllers": g["controllers"]})
    if "radio" in g["conditions"]:
        ctl = tuple(c for c in g["controllers"] if c in RADIO_CONTROLLERS)
        out += [{"name": f"loss{int(round(100 * p))}", "family": "loss", "level": p,
                 "controllers": ctl} for p in g["loss"]]
        out += [{"name": f"range{r:g}", "family": "range", "level": r, "controllers": ctl}
                for r in g["range"]]
    return out


def door_rects(crumbs, home, goal, extent) -> tuple[list, dict]:
    """The door on the first trail's route: a DOOR_SIDE_M square centred on a crumb of the first
    trail (the crumbs alive just after Ant's first goal: the first robot's trip, announced on
    arrival): of the crumbs in the middle band of the home-goal axis that point goal-ward, the one
    nearest their median position. Without such crumbs, the centre is the axis' midpoint."""
    u = np.subtract(goal, home)
    length = float(np.hypot(*u))
    u = u / length
    c = np.asarray(crumbs, float).reshape(-1, 3)
    s = (c[:, :2] - home) @ u
    goalward = np.cos(c[:, 2] - math.atan2(u[1], u[0])) > 0.0
    sel = c[(s >= BAND[0] * length) & (s <= BAND[1] * length) & goalward]
    if len(sel):
        med = np.median(sel[:, :2], axis=0)
        centre = sel[int(np.argmin(np.hypot(*(sel[:, :2] - med).T))), :2]
        how = f"crumb nearest the median of {len(sel)}"
    else:
        centre, how = np.asarray(home) + 0.5 * length * u, "axis midpoint (no crumbs in the band)"
    h = DOOR_SIDE_M / 2
    x0, x1, y0, y1 = extent
    lo = [max(x0, float(centre[0]) - h), max(y0, float(centre[1]) - h)]
    hi = [min(x1, float(centre[0]) + h), min(y1, float(centre[1]) + h)]
    return [lo, hi], {"centre_m": [float(centre[0]), float(centre[1])], "from": how}


def _zone_centres(world):
    from .figures import load_world

    wd = load_world(world)
    z = {name: (np.add(lo, hi) / 2.0) for name, lo, hi in wd["zones"]}
    return z["home"], z["goal"], wd["extent"]


def extra_args(cond, g, first_goal_s, door=None) -> list[str]:
    f = cond["family"]
    if f == "failures":
        return ["--failures", _yaml({"schedule": [{"time_s": first_goal_s, "fraction": cond["level"],
                                                   "spread_s": g["spread_s"]}]})]
    if f == "door":
        lo, hi = door
        return ["--map-events", _yaml([{"time_s": first_goal_s, "min_m": lo, "max_m": hi,
                                        "occupied": True}])]
    if f == "loss":
        return ["--radio", _yaml({"loss": cond["level"]})]
    if f == "range":
        return ["--radio", _yaml({"range_m": cond["level"]})]
    raise ValueError(f)


# ---------------------------------------------------------------- running

def _ok_rows(path) -> dict:
    rows, _ = res.load_rows(path)
    return {k: r for k, r in res.latest_by_key(rows).items() if r.get("status") == "ok"}


def _sweep(tasks, root, cmd, a, totals):
    from .sweep import record_invocation, run_sweep

    if not tasks or a.analyze_only:
        return
    bhash = fingerprint(cmd)
    st = run_sweep(tasks, os.path.join(root, "results.jsonl"), root, cmd, backend=a.backend,
                   jobs=a.jobs, address=a.address, binary_hash=bhash,
                   trial_timeout_s=a.trial_timeout, progress=not a.no_progress)
    record_invocation(root, {"ran": st.ran, "ok": st.ok, "failed": st.failed, "skipped": st.skipped,
                             "sweep_wall_s": st.wall_s, "jobs": a.jobs, "backend": a.backend,
                             "binary_hash": bhash, "interrupted": st.interrupted})
    for k in ("ran", "ok", "failed", "skipped"):
        totals[k] += getattr(st, k)
    totals["sweep_wall_s"] += st.wall_s
    if st.interrupted:
        raise KeyboardInterrupt


def run_all(g, a, out) -> dict:
    """The three phases: first passes, Ant's route passes (stopped at the first goal, for the
    door), then every disturbed condition in a results file of its own. Returns the data."""
    cmd = resolve_trial_cmd(a.trial_cmd)
    totals = {"ran": 0, "ok": 0, "failed": 0, "skipped": 0, "sweep_wall_s": 0.0}
    cells = [(w, c, n, s) for w in g["worlds"] for c in g["controllers"] for n in g["robots"]
             for s in g["seeds"]]
    base_root = os.path.join(out, "base")
    _sweep([_task(g, *k) for k in cells], base_root, cmd, a, totals)
    base = _ok_rows(os.path.join(base_root, "results.jsonl"))

    def first_goal(w, c, n, s):
        r = base.get(_task(g, w, c, n, s).key)
        return None if r is None else r.get("time_to_first_goal_s")

    doors = {}
    conds = conditions(g)
    if any(cd["family"] == "door" for cd in conds) and "ant" in g["controllers"]:
        route_root = os.path.join(out, "route")
        route = {}
        for w, c, n, s in cells:
            t = first_goal(w, "ant", n, s)
            if c == "ant" and t is not None:
                # stopped just after Ant's first goal: its crumbs.json holds the first trail
                route[(w, n, s)] = _task(g, w, "ant", n, s, time_limit=t + ROUTE_AFTER_S,
                                         window=1e6)
        _sweep(list(route.values()), route_root, cmd, a, totals)
        route_ok = _ok_rows(os.path.join(route_root, "results.jsonl"))
        for (w, n, s), t in route.items():
            r = route_ok.get(t.key)
            if r is None:
                continue
            with open(os.path.join(route_root, r["trial_dir"], "crumbs.json")) as f:
                crumbs = json.load(f)
            home, goal, extent = _zone_centres(w)
            rect, info = door_rects(crumbs, home, goal, extent)
            doors[(w, n, s)] = {"rect": rect, **info}
    plans = {}
    for cd in conds:
        tasks = []
        for w, c, n, s in cells:
            if c not in cd["controllers"]:
                continue
            t = first_goal(w, c, n, s)
            if t is None:
                continue  # no first pass, or no window (the goal never reached): nothing to disturb
            if cd["family"] == "door":
                if (w, n, s) not in doors:
                    continue
                extra = extra_args(cd, g, t, doors[(w, n, s)]["rect"])
            else:
                extra = extra_args(cd, g, t)
            tasks.append(_task(g, w, c, n, s, extra))
        plans[cd["name"]] = tasks
        _sweep(tasks, os.path.join(out, cd["name"]), cmd, a, totals)
    data = {"base": base, "doors": doors, "conds": conds, "cells": cells,
            "rows": {cd["name"]: _ok_rows(os.path.join(out, cd["name"], "results.jsonl"))
                     for cd in conds},
            "totals": totals}
    return data


# ---------------------------------------------------------------- analysis

def values(data, g, cond, w, c, n) -> dict:
    """seed -> deliveries in the window of condition cond ("none": the first pass). A cell whose
    first pass never reached the goal scores its first pass's 0 in every condition."""
    out = {}
    for s in g["seeds"]:
        k = _task(g, w, c, n, s).key
        b = data["base"].get(k)
        if b is None:
            continue
        if cond == "none" or b.get("time_to_first_goal_s") is None:
            out[s] = float(b["deliveries"])
            continue
        cd = next(x for x in data["conds"] if x["name"] == cond)
        if c not in cd["controllers"]:
            out[s] = float(b["deliveries"])  # radio on a controller without crumbs: its first pass
            continue
        r = data["rows"][cond].get(k)
        if r is not None:
            out[s] = float(r["deliveries"])
    return out


def retention(dist: dict, base: dict) -> list[float]:
    """Per seed, the disturbed deliveries as a share of the same seed's first pass (seeds whose
    first pass delivered nothing have no share)."""
    return [dist[s] / base[s] for s in dist if s in base and base[s] > 0]


def _verdict(cmp, label_hi, label_lo) -> str:
    p = cmp.ttest.p
    if math.isnan(p):
        return "n/a"
    if p >= ALPHA:
        return "no significant difference"
    return label_hi if cmp.mean1 > cmp.mean2 else label_lo


def analyze(data, g, out) -> dict:
    """Per (world, robots, condition): each controller's mean ± sd and its retention of the first
    pass; Ant against Directed on deliveries and on retention (the paper's F-test / t-test rule);
    for the radio, Ant against its own first pass."""
    rows = []
    for w in g["worlds"]:
        for n in g["robots"]:
            base = {c: values(data, g, "none", w, c, n) for c in g["controllers"]}
            for cd in [{"name": "none", "family": "none", "level": 0.0}] + data["conds"]:
                r = {"world": w, "robots": n, "condition": cd["name"], "family": cd["family"],
                     "level": cd["level"]}
                v = {c: values(data, g, cd["name"], w, c, n) for c in g["controllers"]}
                for c in g["controllers"]:
                    x = list(v[c].values())
                    r[f"{c}_n"] = len(x)
                    r[f"{c}_mean"] = float(np.mean(x)) if x else math.nan
                    r[f"{c}_sd"] = float(np.std(x, ddof=1)) if len(x) > 1 else math.nan
                    bm = np.mean(list(base[c].values())) if base[c] else math.nan
                    r[f"{c}_kept"] = r[f"{c}_mean"] / bm if bm and bm > 0 else math.nan
                if "ant" in v and "directed" in v:
                    cm = compare(list(v["ant"].values()), list(v["directed"].values()))
                    r["deliv_test"] = cm.ttest.kind
                    r["deliv_p"] = cm.ttest.p
                    r["deliv_verdict"] = _verdict(cm, "Ant delivers more",
                                                  "Directed delivers more")
                    if cd["name"] != "none" and "ant" in cd.get("controllers", ()) and \
                            "directed" in cd.get("controllers", ()):
                        ra = retention(v["ant"], base["ant"])
                        rd = retention(v["directed"], base["directed"])
                        cr = compare(ra, rd)
                        r["kept_ant"], r["kept_dir"] = cr.mean1, cr.mean2
                        r["kept_test"], r["kept_p"] = cr.ttest.kind, cr.ttest.p
                        r["kept_verdict"] = _verdict(cr, "Ant more robust",
                                                     "Directed more robust")
                    if cd["name"] != "none" and "ant" in cd.get("controllers", ()):
                        ca = compare(list(v["ant"].values()), list(base["ant"].values()))
                        r["ant_vs_base_p"] = ca.ttest.p
                        r["ant_vs_base_verdict"] = _verdict(ca, "Ant rises", "Ant falls")
                rows.append(r)
    return {"rows": rows}


# ---------------------------------------------------------------- figures

def figures(data, g, an, out) -> dict:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .analysis import CONTROLLER_LABEL
    from .figures import COLORS, MARKERS, _legend_below, _panels, _save, _size_colors

    fdir = os.path.join(out, "figures")
    rows = an["rows"]
    paths = {}
    styles = dict(zip(sorted(g["robots"]), ("-", "--", ":", "-.")))

    def pick(w, n, fam):
        return sorted([r for r in rows if r["world"] == w and r["robots"] == n and
                       (r["family"] == fam or r["condition"] == "none")], key=lambda r: r["level"])

    if any(cd["family"] == "failures" for cd in data["conds"]):  # Figure 4's style
        fig, axes = _panels(g["worlds"])
        for ax, w in zip(axes, g["worlds"]):
            for c in g["controllers"]:
                for i, n in enumerate(sorted(g["robots"])):
                    rs = pick(w, n, "failures")
                    x = [100 * r["level"] + (i - 0.5) * 1.2 for r in rs]
                    ax.errorbar(x, [r[f"{c}_mean"] for r in rs],
                                yerr=[0 if math.isnan(r[f"{c}_sd"]) else r[f"{c}_sd"] for r in rs],
                                color=COLORS[c], marker=MARKERS[c], ls=styles[n], capsize=3,
                                label=f"{CONTROLLER_LABEL[c]}, {n} robots")
            ax.set_title(w)
            ax.set_xlabel(f"share of the team failing in the first {g['spread_s']:g} s of the window, %")
            ax.set_xticks([0] + [int(round(100 * f)) for f in g["fail"]])
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("units delivered in the window (mean ± sd)")
        _legend_below(fig, axes[0])
        fig.suptitle("Robustness (a): deliveries vs robot failures")
        paths["failures"] = _save(fig, fdir, "robust_failures")
    if any(cd["family"] == "door" for cd in data["conds"]):  # Figure 4's axes, undisturbed dashed
        fig, axes = _panels(g["worlds"])
        for ax, w in zip(axes, g["worlds"]):
            for c in g["controllers"]:
                for cond, ls, dx in (("none", ":", -0.2), ("door", "-", 0.2)):
                    rs = [r for r in rows if r["world"] == w and r["condition"] == cond]
                    rs.sort(key=lambda r: r["robots"])
                    ax.errorbar([r["robots"] + dx for r in rs], [r[f"{c}_mean"] for r in rs],
                                yerr=[0 if math.isnan(r[f"{c}_sd"]) else r[f"{c}_sd"] for r in rs],
                                color=COLORS[c], marker=MARKERS[c], ls=ls, capsize=4,
                                label=f"{CONTROLLER_LABEL[c]}, "
                                      f"{'door closed' if cond == 'door' else 'no door'}")
            ax.set_title(w)
            ax.set_xlabel("robots")
            ax.set_xticks(sorted(g["robots"]))
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("units delivered in the window (mean ± sd)")
        _legend_below(fig, axes[0])
        fig.suptitle("Robustness (b): a door closing on the first trail's route at the window start")
        paths["door"] = _save(fig, fdir, "robust_door")
    fams = [f for f in ("loss", "range") if any(cd["family"] == f for cd in data["conds"])]
    if fams:  # Figure 6's style: Ant's deliveries, one line per group size
        colors = _size_colors(g["robots"])
        fig, axes = plt.subplots(len(fams), len(g["worlds"]), squeeze=False, sharey=True,
                                 figsize=(5.2 * len(g["worlds"]), 3.6 * len(fams)))
        for i, fam in enumerate(fams):
            for ax, w in zip(axes[i], g["worlds"]):
                for n in sorted(g["robots"]):
                    rs = pick(w, n, fam)
                    if fam == "range":  # unlimited (the first pass) drawn right of the largest range
                        top = 2 * max(g["range"])
                        xs = [top if r["condition"] == "none" else r["level"] for r in rs]
                    else:
                        xs = [100 * r["level"] for r in rs]
                    order = np.argsort(xs)
                    ax.errorbar(np.asarray(xs)[order], [rs[j]["ant_mean"] for j in order],
                                yerr=[0 if math.isnan(rs[j]["ant_sd"]) else rs[j]["ant_sd"]
                                      for j in order], color=colors[n], marker="o", capsize=3,
                                label=f"Ant, {n} robots")
                    if "directed" in g["controllers"]:
                        b = next(r for r in rows if r["world"] == w and r["robots"] == n and
                                 r["condition"] == "none")
                        ax.axhline(b["directed_mean"], color=COLORS["directed"], ls=styles[n], lw=1,
                                   label=f"Directed, {n} robots (no crumbs)")
                if fam == "range":
                    ticks = sorted(g["range"]) + [2 * max(g["range"])]
                    ax.set_xticks(ticks)
                    ax.set_xticklabels([f"{t:g}" for t in ticks[:-1]] + ["∞"])
                    ax.set_xlabel("radio range, m")
                else:
                    ax.set_xticks([0] + [int(round(100 * p)) for p in g["loss"]])
                    ax.set_xlabel("crumb datagram loss, %")
                ax.set_title(w)
                ax.grid(alpha=0.3)
            axes[i][0].set_ylabel("units delivered (mean ± sd)")
        fig.subplots_adjust(hspace=0.45)
        _legend_below(fig, axes[0][0])
        fig.suptitle("Robustness (c): Ant's success vs the radio on the crumb channel")
        paths["radio"] = _save(fig, fdir, "robust_radio")
    return paths


# ---------------------------------------------------------------- report

def _f(x, nd=1):
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{nd}f}"


def report(data, g, an, figs, out, wall) -> str:
    rows = an["rows"]
    ctl = g["controllers"]
    L = ["# Experiment 3: robustness", "",
         f"Worlds {', '.join(g['worlds'])}; {', '.join(map(str, g['robots']))} robots; seeds "
         f"{g['seeds'][0]}–{g['seeds'][-1]} ({len(g['seeds'])} per cell); lockstep, noiseless; "
         f"deliveries in the {g['window_s']:g} s window after the first goal (time limit "
         f"{g['time_limit_s']:g} s)." + (" **--quick: a pipeline check, not evidence.**"
                                         if g["quick"] else ""), "",
         "Each disturbed trial repeats its first pass (the same world, controller, robots and "
         "seed, undisturbed) until its first disruption, so the first pass's first-goal time T "
         "is its window start. (a) round(share × robots) robots fail at uniform times in "
         f"[T, T + {g['spread_s']:g} s], never repaired. (b) a {DOOR_SIDE_M:g} m square becomes "
         "occupied at T (it waits while a robot is in it); it is centred on a crumb of the first "
         f"trail (Ant's run of the same seed stopped {ROUTE_AFTER_S:g} s after its first goal, when "
         "the first robot has announced its trip): of its goal-ward crumbs between "
         f"{BAND[0]:.0%} and {BAND[1]:.0%} of the way along the home–goal axis, the one nearest "
         "their median position; every controller of that world, group size and seed gets the same door. "
         "(c) the radio model on the crumb channel from the start (Ant only: Directed and Random "
         "send no crumbs, their cells there are their first pass).", "",
         "Tests: Ant against Directed with the paper's rule (F-test, then Student or Welch, "
         f"α = {ALPHA}), on the deliveries and on the retention (per seed, disturbed deliveries "
         "over the first pass's; seeds whose first pass delivered nothing left out).", ""]
    head = ["world", "robots", "condition"] + [f"{c} mean ± sd (kept)" for c in ctl] + \
        ["Ant vs Dir deliveries", "p", "retention Ant / Dir", "p (radio: Ant vs its first pass)",
         "verdict"]
    L += ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for r in rows:
        cells = [r["world"], str(r["robots"]), r["condition"]]
        for c in ctl:
            cells.append(f"{_f(r[c + '_mean'])} ± {_f(r[c + '_sd'])} ({_f(r[c + '_kept'], 2)})")
        cells += [r.get("deliv_verdict", "—"), format_p(r.get("deliv_p", math.nan))]
        if "kept_p" in r:
            cells += [f"{_f(r['kept_ant'], 2)} / {_f(r['kept_dir'], 2)}", format_p(r["kept_p"]),
                      r["kept_verdict"]]
        elif "ant_vs_base_p" in r:
            cells += ["—", format_p(r["ant_vs_base_p"]), f"vs Ant's first pass: {r['ant_vs_base_verdict']}"]
        else:
            cells += ["—", "—", "—"]
        L.append("| " + " | ".join(cells) + " |")
    L += ["", "## Verdicts", ""]
    L += verdicts(rows, g)
    if data["doors"]:
        L += ["", "## Doors", "", "| world | robots | seed | rectangle (m) | centre from |",
              "| --- | --- | --- | --- | --- |"]
        for (w, n, s), d in sorted(data["doors"].items()):
            lo, hi = d["rect"]
            L.append(f"| {w} | {n} | {s} | [{lo[0]:.1f}, {lo[1]:.1f}]–[{hi[0]:.1f}, {hi[1]:.1f}] | "
                     f"{d['from']} |")
        pend = sum(1 for r in data["rows"].get("door", {}).values()
                   if (r.get("disruptions") or {}).get("map_events_pending", 0))
        L.append(f"\nDoor trials whose door was still waiting (a robot in it) at the end: {pend}.")
    L += ["", "## Figures", ""] + [f"![{k}](figures/{os.path.basename(p['png'])})"
                                   for k, p in figs.items()]
    t = data["totals"]
    L += ["", "## Timing", "",
          f"This invocation: {t['ran']} trials run ({t['ok']} ok, {t['failed']} failed, "
          f"{t['skipped']} already done), sweep wall {t['sweep_wall_s']:.0f} s, total wall "
          f"{wall:.0f} s on {mach.describe()['nproc']} CPUs."]
    path = os.path.join(out, "robustness.md")
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")
    return path


def verdicts(rows, g) -> list[str]:
    """One line per disturbed condition family, counted over its (world, robots, level) cells."""
    out = []
    for fam, what in (("failures", "robot failures"), ("door", "the door"),
                      ("loss", "crumb loss"), ("range", "a limited radio range")):
        rs = [r for r in rows if r["family"] == fam]
        if not rs:
            continue
        if fam in ("failures", "door"):
            tally = {}
            for r in rs:
                tally[r.get("kept_verdict", "n/a")] = tally.get(r.get("kept_verdict", "n/a"), 0) + 1
            ka = [r["kept_ant"] for r in rs if "kept_ant" in r and not math.isnan(r["kept_ant"])]
            kd = [r["kept_dir"] for r in rs if "kept_dir" in r and not math.isnan(r["kept_dir"])]
            top = max(tally.values())
            leaders = [k for k, v in tally.items() if v == top]
            overall = leaders[0] if len(leaders) == 1 else "split: " + " / ".join(sorted(leaders))
            out.append(f"- **{what}**: over {len(rs)} cells, Ant keeps on average "
                       f"{_f(100 * np.mean(ka) if ka else math.nan, 0)} % of its first pass's "
                       f"deliveries, Directed {_f(100 * np.mean(kd) if kd else math.nan, 0)} %; "
                       "retention test: " + ", ".join(f"{v} in {k}" for v, k in
                                                      sorted(tally.items(), key=lambda x: -x[1]))
                       + f" → **{overall}**" + (" (in most cells)" if len(leaders) == 1 and
                                                top < len(rs) else ""))
        else:
            falls = sum(1 for r in rs if r.get("ant_vs_base_verdict") == "Ant falls")
            kept = [r["ant_kept"] for r in rs if not math.isnan(r["ant_kept"])]
            beats = sum(1 for r in rs if r.get("deliv_verdict") == "Ant delivers more")
            below = sum(1 for r in rs if r.get("deliv_verdict") == "Directed delivers more")
            out.append(f"- **{what}**: Ant keeps {_f(100 * min(kept), 0) if kept else '—'}–"
                       f"{_f(100 * max(kept), 0) if kept else '—'} % of its first pass's deliveries; "
                       f"significantly fewer than its first pass in {falls} of {len(rs)} cells; "
                       f"against the (unaffected) Directed: Ant delivers more in {beats}, Directed "
                       f"more in {below}, no significant difference in {len(rs) - beats - below}.")
    return out


def main(argv=None) -> int:
    a = parse_args(sys.argv[1:] if argv is None else argv)
    g = grid_of(a)
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    t0 = time.monotonic()
    try:
        data = run_all(g, a, out)
    except KeyboardInterrupt:
        print("robustness: interrupted; finished trials are saved, rerun to resume", file=sys.stderr)
        return 130
    an = analyze(data, g, out)
    figs = figures(data, g, an, out)
    wall = time.monotonic() - t0
    path = report(data, g, an, figs, out, wall)
    with open(os.path.join(out, "robustness.json"), "w") as f:
        json.dump(res._clean({"grid": g, "rows": an["rows"], "totals": data["totals"],
                              "total_wall_s": wall,
                              "doors": {f"{w}/{n}/{s}": d for (w, n, s), d in data["doors"].items()}}),
                  f, indent=1)
    print(f"robustness: {data['totals']['ran']} trials run ({data['totals']['failed']} failed) in "
          f"{wall:.0f} s; report {path}")
    return 1 if data["totals"]["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
