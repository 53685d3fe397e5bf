"""scripts/sensitivity: which of the paper's claims hold under which of the choices it leaves open.

One-at-a-time sweeps over every swept parameter of parameters.yaml (its `range`) and the presets,
around the defaults, on easy and hard, at one group size; then, for the two parameters that move
Ant/Directed most, the other group sizes and their pairwise grid. Every cell is a set of seeds of
Random, Directed and Ant (a controller a parameter does not affect reuses the baseline's trials).
Each setting's claims are judged by the paper's rule (two-tailed F-test, then Student's or Welch's
t-test, p < 0.05). Resumable: the trials go to DIR/results.jsonl through the reproduction's sweep.
"""
from __future__ import annotations

import argparse
import csv
import datetime as dt
import json
import math
import os
import signal
import sys
import time
from dataclasses import dataclass

import numpy as np

from . import figures
from . import machine as mach
from . import params
from .analysis import load_frame, markdown_table
from .plan import Task, norm_float, settings_label
from .stats import compare
from .trial import DEFAULT_TRIAL_BIN, REPO_ROOT, TRIAL_CMD_ENV, fingerprint, resolve_trial_cmd

CONTROLLERS = ("random", "directed", "ant")
WORLDS = ("easy", "hard")


@dataclass
class Spec:
    robots: int = 10
    extra_robots: tuple = (5, 20)
    seeds: tuple = tuple(range(1, 13))
    window_s: float = 120.0
    time_limit_s: float = 720.0
    values: dict | None = None  # parameter -> swept values (None: parameters.yaml's ranges)
    quick: bool = False

    @staticmethod
    def make(quick: bool, seeds: int | None = None) -> "Spec":
        if quick:
            # two parameters (one Ant-only, one motion), 4 and 6 robots, 2 seeds: tests the pipeline;
            # the full study's time limit, so that Ant's slow first goal still opens its window
            s = Spec(robots=4, extra_robots=(6,), seeds=(1, 2), window_s=20.0,
                     values={"crumb_radius": [3.0], "steer_stop": [True]}, quick=True)
        else:
            s = Spec()
        if seeds:
            s.seeds = tuple(range(1, seeds + 1))
        return s

    def swept(self) -> dict:
        if self.values is not None:
            return dict(self.values)
        return {p["name"]: list(p["range"]) for p in params.table()["controller"] if p.get("range")}


def _priority(name: str) -> tuple:
    """The order the sweep runs the parameters in, so that a study cut short has the ones that
    matter for the paper's claims: fitted to the paper's results first, then the paper's words
    against them (steer_stop), then the crumb parameters (Ant only, the cheapest), then
    Frustration's (the paper's escape from dead ends), then the rest in table order."""
    p = params.controller_params()[name]
    fitted = bool(p["provenance"].get("fitted")) or name == "steer_stop"
    frustration = name in ("slow_speed", "patience", "frustration_latch")
    return (not fitted, p["affects"] != ["ant"], not frustration)


def one_at_a_time(spec: Spec) -> list[tuple]:
    """Baseline, the presets, and each parameter at each of its values (normalized settings)."""
    out = [()] + [params.preset_settings(p) for p in params.presets()]
    for name, values in sorted(spec.swept().items(), key=lambda kv: _priority(kv[0])):
        out += [params.normalize({name: v}) for v in values]
    seen, uniq = set(), []
    for s in out:
        if s not in seen:
            seen.add(s)
            uniq.append(s)
    return uniq


def tasks_for(spec: Spec, settings_list, robots: int) -> list[Task]:
    out, seen = [], set()
    for settings in settings_list:
        for w in WORLDS:
            for c in CONTROLLERS:
                for seed in spec.seeds:
                    t = Task(world=w, controller=c, robots=robots, noise_variance=0.0, seed=seed,
                             window_s=norm_float(spec.window_s), time_limit_s=norm_float(spec.time_limit_s),
                             settings=params.for_controller(settings, c))
                    if t.key not in seen:
                        seen.add(t.key)
                        out.append(t)
    return out


# ---- the claims, per setting ---------------------------------------------------------------

CLAIMS = [
    ("S1", "5.3.1", "Random performs worst in both environments",
     "Random's mean below Directed's and Ant's on both maps, each t-test p < 0.05"),
    ("S2", "5.3.1, 5.4", "easy: Directed performs better than Ant",
     "Directed's mean above Ant's on easy, t-test p < 0.05"),
    ("S3", "5.3.1", "easy: Ant achieves about 85% of Directed",
     "Ant/Directed mean deliveries on easy within 0.75-0.95"),
    ("S4", "5.3.1, 5.4", "hard: Ant performs better than Directed (the central claim)",
     "Ant's mean above Directed's on hard, t-test p < 0.05"),
    ("S5", "5.3.1", "hard: Ant is less affected by the changed environment",
     "Directed's relative loss easy -> hard larger than Ant's"),
    ("S6", "5.3.2", "easy: Directed reaches the goal in about 10 s",
     "Directed's mean first-goal time on easy within 7-13 s"),
    ("S7", "5.3.2", "hard: a longer start-up than easy (small groups)",
     "Directed's first-goal time longer on hard than on easy, t-test p < 0.05"),
    ("S8", "5.3.2", "Ant takes longer than Directed to reach the goal",
     "Ant's first-goal time on easy above Directed's, t-test p < 0.05"),
]


def _cell(df, world, controller, robots, settings, column="deliveries") -> np.ndarray:
    s = params.for_controller(settings, controller)
    sel = df[(df["world"] == world) & (df["controller"] == controller) & (df["robots"] == robots)
             & (df["settings_key"] == settings_label(s))]
    return sel[column].dropna().to_numpy(dtype=float)


def _greater(x, y) -> bool | None:
    """The paper's rule: mean x above mean y and the t-test rejects equal means at 0.05."""
    if len(x) < 2 or len(y) < 2:
        return None
    c = compare(x, y)
    return bool(c.mean1 > c.mean2 and not math.isnan(c.ttest.p) and c.ttest.p < 0.05)


def evaluate(df, settings, robots) -> dict:
    """The claims' verdicts (True, False, or None when the cells are missing) and the numbers."""
    v, num = {}, {}
    d = {(w, c): _cell(df, w, c, robots, settings) for w in WORLDS for c in CONTROLLERS}
    fg = {(w, c): _cell(df, w, c, robots, settings, "time_to_first_goal_s") for w in WORLDS for c in CONTROLLERS}
    mean = {k: float(np.mean(x)) if len(x) else math.nan for k, x in d.items()}
    for w in WORLDS:
        num[f"ant_dir_{w}"] = mean[(w, "ant")] / mean[(w, "directed")] if mean[(w, "directed")] > 0 else math.nan
        for c in CONTROLLERS:
            num[f"{c}_{w}"] = mean[(w, c)]
            num[f"first_goal_{c}_{w}"] = float(np.mean(fg[(w, c)])) if len(fg[(w, c)]) else math.nan
    s1 = [_greater(d[(w, o)], d[(w, "random")]) for w in WORLDS for o in ("directed", "ant")]
    v["S1"] = None if None in s1 else all(s1)
    v["S2"] = _greater(d[("easy", "directed")], d[("easy", "ant")])
    r = num["ant_dir_easy"]
    v["S3"] = None if math.isnan(r) else 0.75 <= r <= 0.95
    v["S4"] = _greater(d[("hard", "ant")], d[("hard", "directed")])
    try:
        loss_d = 1 - mean[("hard", "directed")] / mean[("easy", "directed")]
        loss_a = 1 - mean[("hard", "ant")] / mean[("easy", "ant")]
        v["S5"] = None if math.isnan(loss_d + loss_a) else loss_d > loss_a
        num["loss_directed"], num["loss_ant"] = loss_d, loss_a
    except ZeroDivisionError:
        v["S5"] = None
    m = num["first_goal_directed_easy"]
    v["S6"] = None if math.isnan(m) else 7.0 <= m <= 13.0
    v["S7"] = _greater(fg[("hard", "directed")], fg[("easy", "directed")])
    v["S8"] = _greater(fg[("easy", "ant")], fg[("easy", "directed")])
    # seeds per cell of the controllers the setting is about (a Random that never completes a
    # window leaves S1 untestable, not the setting)
    return {"verdicts": v, "numbers": num,
            "n": min(len(d[(w, c)]) for w in WORLDS for c in ("directed", "ant"))}


# ---- analysis ------------------------------------------------------------------------------

def _frame(results_path, tasks):
    df, info = load_frame(results_path, tasks)
    df["settings_key"] = [settings_label(tuple(map(tuple, s))) if isinstance(s, list) else "default"
                          for s in df["settings"]]
    return df, info


def influence(rows_by_setting: dict) -> list[tuple]:
    """Parameters ranked by the largest change of Ant/Directed (either map) any of their values
    makes, from the one-at-a-time rows: [(name, largest |change|), ...]."""
    base = rows_by_setting.get(())
    if not base:
        return []
    score = {}
    for s, r in rows_by_setting.items():
        if len(s) != 1:
            continue
        name = s[0][0]
        for w in WORLDS:
            a, b = r["numbers"][f"ant_dir_{w}"], base["numbers"][f"ant_dir_{w}"]
            if not (math.isnan(a) or math.isnan(b)):
                score[name] = max(score.get(name, 0.0), abs(a - b))
    return sorted(score.items(), key=lambda kv: -kv[1])


def second_stage(spec: Spec, top: list[str]) -> tuple[list, list]:
    """The settings for the other group sizes (baseline, presets, the top parameters' values) and
    the pairwise grid of the top two."""
    swept = spec.swept()
    sizes = [()] + [params.preset_settings(p) for p in params.presets()]
    for name in top:
        sizes += [params.normalize({name: v}) for v in swept[name]]
    grid = []
    if len(top) >= 2:
        a, b = top[:2]
        grid = [params.normalize({a: x, b: y}) for x in swept[a] for y in swept[b]]
    return list(dict.fromkeys(sizes)), grid


def _fmt(x, pct=False):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    return f"{100 * x:.0f}%" if pct else f"{x:.1f}"


def _yn(v):
    return {True: "holds", False: "**fails**", None: "n/a"}[v]


def robustness(rows: dict, default_key=()) -> list[dict]:
    """Per claim: its verdict at the defaults, in how many settings it holds, and the settings
    that flip it."""
    out = []
    base = rows.get(default_key)
    for cid, section, text, criterion in CLAIMS:
        vals = {s: r["verdicts"][cid] for s, r in rows.items() if r["verdicts"][cid] is not None}
        d = base["verdicts"][cid] if base else None
        flips = [settings_label(s) for s, v in vals.items() if d is not None and v != d]
        out.append({"claim": cid, "section": section, "text": text, "criterion": criterion,
                    "at_default": d, "holds": sum(1 for v in vals.values() if v), "settings": len(vals),
                    "flipped_by": flips})
    return out


def tornado(rows: dict, robots: int, out_dir: str) -> dict:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = rows.get(())
    if not base:
        return {}
    names = []
    for s in rows:
        if len(s) == 1 and s[0][0] not in names:
            names.append(s[0][0])
    fig, axes = plt.subplots(1, 2, figsize=(11, 0.35 * max(4, len(names)) + 1.5), sharey=True)
    for ax, w in zip(axes, WORLDS):
        b = base["numbers"][f"ant_dir_{w}"]
        for i, name in enumerate(names):
            for s, r in rows.items():
                if len(s) == 1 and s[0][0] == name:
                    x = r["numbers"][f"ant_dir_{w}"]
                    if math.isnan(x):
                        continue
                    ax.barh(i, x - b, left=b, color="tab:red" if x < b else "tab:blue", alpha=0.6, height=0.7)
                    ax.text(x, i, f" {s[0][1]}", va="center", ha="left" if x >= b else "right", fontsize=7)
        ax.axvline(b, color="k", lw=1)
        ax.axvline(1.0, color="grey", ls=":", lw=1)
        ax.set_title(f"{w}: Ant / Directed deliveries, {robots} robots (default {b:.2f})")
        ax.set_xlabel("Ant / Directed (dotted: equal)")
        ax.set_yticks(range(len(names)))
        ax.set_yticklabels(names)
    fig.tight_layout()
    return figures._save(fig, os.path.join(out_dir, "figures"), "tornado_ant_directed")


def conclusion(rob: list[dict], ranking: list[tuple], presets_rows: dict) -> list[str]:
    """The study's plain-language conclusion, computed from the robustness table."""
    lines = []
    robust = [r["claim"] for r in rob if r["settings"] and r["holds"] == r["settings"]]
    never = [r["claim"] for r in rob if r["settings"] and r["holds"] == 0]
    hinge = [r for r in rob if r["settings"] and 0 < r["holds"] < r["settings"]]
    if robust:
        lines.append("Hold in every setting measured: " + ", ".join(robust) + ".")
    if never:
        lines.append("Hold in no setting measured: " + ", ".join(never) + ".")
    for r in hinge:
        flips = r["flipped_by"]
        lines.append(f"{r['claim']} ({r['text']}) holds in {r['holds']}/{r['settings']} settings; "
                     f"{'holds' if r['at_default'] else 'fails'} at the defaults and is flipped by: "
                     + (", ".join(flips[:12]) + (" …" if len(flips) > 12 else "") if flips else "—") + ".")
    if ranking:
        lines.append("Largest change of Ant/Directed by one parameter: " + ", ".join(
            f"{n} ({v:.2f})" for n, v in ranking[:5]) + ".")
    for name, r in presets_rows.items():
        held = [k for k, v in r["verdicts"].items() if v]
        lines.append(f"Preset {name}: holds {', '.join(held) or 'none'}; Ant/Directed easy "
                     f"{_fmt(r['numbers']['ant_dir_easy'], True)}, hard {_fmt(r['numbers']['ant_dir_hard'], True)}.")
    return lines


def analyze(out_dir: str, spec: Spec, tasks_all: list[Task], stage1: list, sizes_settings: list, grid: list,
            runs_wall: float) -> dict:
    results_path = os.path.join(out_dir, "results.jsonl")
    df, info = _frame(results_path, tasks_all)
    rows = {s: evaluate(df, s, spec.robots) for s in stage1}
    rows = {s: r for s, r in rows.items() if r["n"] > 0}
    rank = influence(rows)
    rob = robustness(rows)
    figs = tornado(rows, spec.robots, out_dir)
    preset_rows = {}
    for name in params.presets():
        key = params.preset_settings(name)
        for n in [spec.robots, *spec.extra_robots]:
            r = evaluate(df, key, n)
            if r["n"]:
                preset_rows[(name, n)] = r
    grid_rows = {s: evaluate(df, s, spec.robots) for s in grid}
    grid_rows = {s: r for s, r in grid_rows.items() if r["n"]}
    size_rows = {(s, n): evaluate(df, s, n) for s in sizes_settings for n in spec.extra_robots}
    size_rows = {k: r for k, r in size_rows.items() if r["n"]}
    # claims table (Markdown + CSV)
    ids = [c[0] for c in CLAIMS]
    with open(os.path.join(out_dir, "claims_robustness.csv"), "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["claim", "section", "text", "criterion", "at_default", "holds", "settings", "flipped_by"])
        for r in rob:
            wr.writerow([r["claim"], r["section"], r["text"], r["criterion"], r["at_default"], r["holds"],
                         r["settings"], ";".join(r["flipped_by"])])
    rob_md = markdown_table(
        ["claim", "paper", "criterion (paper's rule)", "at defaults", "holds in", "flipped by"],
        [[f"{r['claim']}: {r['text']}", r["section"], r["criterion"], _yn(r["at_default"]),
          f"{r['holds']}/{r['settings']}", ", ".join(r["flipped_by"]) or "—"] for r in rob])
    with open(os.path.join(out_dir, "claims_robustness.md"), "w") as f:
        f.write(rob_md + "\n")

    def setting_rows(items):
        body = []
        for label, r in items:
            nb = r["numbers"]
            body.append([label, str(r["n"])] + [_fmt(nb["directed_easy"]), _fmt(nb["ant_easy"]),
                                                _fmt(nb["ant_dir_easy"], True), _fmt(nb["directed_hard"]),
                                                _fmt(nb["ant_hard"]), _fmt(nb["ant_dir_hard"], True),
                                                _fmt(nb["first_goal_directed_easy"]),
                                                _fmt(nb["first_goal_directed_hard"])]
                        + ["✓" if r["verdicts"][c] else ("✗" if r["verdicts"][c] is False else "–") for c in ids])
        return markdown_table(["setting", "seeds", "D easy", "A easy", "A/D easy", "D hard", "A hard", "A/D hard",
                               "D 1st goal easy s", "D 1st goal hard s"] + ids, body)

    settings_md = setting_rows([(settings_label(s), r) for s, r in rows.items()])
    with open(os.path.join(out_dir, "settings.csv"), "w", newline="") as f:
        wr = csv.writer(f)
        keys = sorted({k for r in rows.values() for k in r["numbers"]})
        wr.writerow(["setting", "robots", "seeds"] + keys + ids)
        for (s, n), r in [((s, spec.robots), r) for s, r in rows.items()] + list(size_rows.items()) + \
                [((s, spec.robots), r) for s, r in grid_rows.items()]:
            wr.writerow([settings_label(s), n, r["n"]] + [r["numbers"].get(k) for k in keys]
                        + [r["verdicts"][c] for c in ids])
    concl = conclusion(rob, rank, {f"{k[0]} ({k[1]} robots)": r for k, r in preset_rows.items()})
    L = ["# Sensitivity of the paper's claims to the choices it leaves open\n",
         f"Generated {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC by `scripts/sensitivity` "
         f"({'quick: tests the pipeline, not evidence' if spec.quick else 'full study'}). "
         f"{spec.robots} robots, seeds {spec.seeds[0]}..{spec.seeds[-1]}, window {spec.window_s:g} s, "
         f"time limit {spec.time_limit_s:g} s, lockstep. Trials with results: {info['ok']}/{info['planned']}"
         f"; failed: {len(info['failed'])}; window not complete (left out): {len(info['incomplete'])}. "
         f"Sweep wall time (all invocations): {runs_wall:.0f} s.\n",
         "## Conclusion (computed from the table below)\n", *[f"- {x}" for x in concl], "",
         "## Claim robustness\n",
         "Each claim is judged per setting by the paper's rule: a two-tailed F-test on the variances, "
         "then Student's t-test (equal variances) or Welch's (F-test p < 0.05), p < 0.05. A setting is "
         "the defaults with one parameter changed (or a preset).\n", rob_md, "",
         "## Every setting\n", settings_md, ""]
    if figs:
        L += ["## Tornado chart\n", f"![tornado](figures/tornado_ant_directed.png)\n",
              "Bars: Ant/Directed at each swept value (label) against the defaults (black line); "
              "blue: Ant gains on Directed, red: it loses.\n"]
    if rank:
        L += ["## Influence ranking\n", markdown_table(["parameter", "largest change of Ant/Directed (either map)"],
                                                       [[n, f"{v:.3f}"] for n, v in rank]), ""]
    if preset_rows:
        L += ["## Presets across group sizes\n", setting_rows([(f"{k[0]}, {k[1]} robots", r)
                                                               for k, r in preset_rows.items()]), ""]
    if size_rows:
        L += ["## The most influential parameters at other group sizes\n",
              setting_rows([(f"{settings_label(s)}, {n} robots", r) for (s, n), r in size_rows.items()]), ""]
    if grid_rows:
        L += ["## Pairwise grid of the two most influential parameters\n",
              setting_rows([(settings_label(s), r) for s, r in grid_rows.items()]), ""]
    L += ["## Parameters and their provenance\n", params.markdown()]
    with open(os.path.join(out_dir, "report.md"), "w") as f:
        f.write("\n".join(L) + "\n")
    summary = {"robustness": rob, "ranking": rank, "conclusion": concl, "trials_ok": info["ok"],
               "trials_planned": info["planned"], "incomplete": len(info["incomplete"]),
               "failed": len(info["failed"]), "sweep_wall_s": runs_wall}
    with open(os.path.join(out_dir, "sensitivity.json"), "w") as f:
        json.dump(summary, f, indent=1, default=str)
    return summary


# ---- the command ----------------------------------------------------------------------------

def parse_args(argv):
    ap = argparse.ArgumentParser(prog="scripts/sensitivity", description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="two parameters, 4 and 6 robots, 2 seeds, 20 s window (CI)")
    ap.add_argument("--jobs", type=int, default=mach.usable_cpus())
    ap.add_argument("--backend", choices=("local", "ray", "dask"), default="local")
    ap.add_argument("--address", default=None)
    ap.add_argument("--out", default=os.path.join(REPO_ROOT, "out", "sensitivity"))
    ap.add_argument("--seeds", type=int, default=None, help="seeds 1..N (default 12; quick 3)")
    ap.add_argument("--trial-cmd", default=None)
    ap.add_argument("--trial-timeout", type=float, default=1800.0)
    ap.add_argument("--analyze-only", action="store_true")
    ap.add_argument("--no-progress", action="store_true")
    return ap.parse_args(argv)


def _run(tasks, out_dir, cmd, a) -> tuple[object, bool]:
    from .sweep import record_invocation, run_sweep

    started = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S")
    st = run_sweep(tasks, os.path.join(out_dir, "results.jsonl"), out_dir, cmd, backend=a.backend, jobs=a.jobs,
                   address=a.address, binary_hash=fingerprint(cmd), trial_timeout_s=a.trial_timeout,
                   progress=not a.no_progress)
    record_invocation(out_dir, {"started": started, "ran": st.ran, "ok": st.ok, "failed": st.failed,
                                "skipped": st.skipped, "sweep_wall_s": st.wall_s, "jobs": a.jobs,
                                "backend": a.backend, "interrupted": st.interrupted, "planned": st.planned})
    print(f"sensitivity: ran {st.ran} trials ({st.ok} ok, {st.failed} failed, {st.skipped} done before) in "
          f"{st.wall_s:.0f} s", file=sys.stderr)
    return st, st.interrupted


def _runs_wall(out_dir) -> float:
    total = 0.0
    try:
        with open(os.path.join(out_dir, "runs.jsonl")) as f:
            for line in f:
                try:
                    total += float(json.loads(line).get("sweep_wall_s", 0))
                except ValueError:
                    pass
    except FileNotFoundError:
        pass
    return total


def main(argv=None) -> int:
    a = parse_args(sys.argv[1:] if argv is None else argv)
    out_dir = os.path.abspath(a.out)
    os.makedirs(out_dir, exist_ok=True)
    spec = Spec.make(a.quick, a.seeds)
    cmd = resolve_trial_cmd(a.trial_cmd)
    if not a.analyze_only and not a.trial_cmd and not os.environ.get(TRIAL_CMD_ENV) and \
            not os.access(DEFAULT_TRIAL_BIN, os.X_OK):
        print(f"sensitivity: {DEFAULT_TRIAL_BIN} not found: build first (scripts/setup)", file=sys.stderr)
        return 2
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, lambda s, f: (_ for _ in ()).throw(KeyboardInterrupt()))
    stage1 = one_at_a_time(spec)
    t1 = tasks_for(spec, stage1, spec.robots)
    with open(os.path.join(out_dir, "plan.json"), "w") as f:
        json.dump({"quick": spec.quick, "robots": spec.robots, "extra_robots": list(spec.extra_robots),
                   "seeds": list(spec.seeds), "settings": [settings_label(s) for s in stage1],
                   "stage1_trials": len(t1)}, f, indent=1)
    failed = 0
    if not a.analyze_only:
        st, stop = _run(t1, out_dir, cmd, a)
        failed += st.failed
        if stop:
            return 130
    df, _ = _frame(os.path.join(out_dir, "results.jsonl"), t1)
    rows = {s: evaluate(df, s, spec.robots) for s in stage1}
    top = [n for n, _ in influence({s: r for s, r in rows.items() if r["n"]})][:2]
    sizes_settings, grid = second_stage(spec, top)
    t2 = [t for n in spec.extra_robots for t in tasks_for(spec, sizes_settings, n)] + tasks_for(spec, grid, spec.robots)
    seen = {t.key for t in t1}
    t2 = [t for t in t2 if t.key not in seen and not seen.add(t.key)]
    if not a.analyze_only and t2:
        print(f"sensitivity: stage 2: {', '.join(top)} at {spec.extra_robots} robots and their grid: "
              f"{len(t2)} trials", file=sys.stderr)
        st, stop = _run(t2, out_dir, cmd, a)
        failed += st.failed
        if stop:
            return 130
    summary = analyze(out_dir, spec, t1 + t2, stage1, sizes_settings, grid, _runs_wall(out_dir))
    print("\n".join(["== conclusion:"] + [f"   {x}" for x in summary["conclusion"]]
                    + [f"== report: {os.path.join(out_dir, 'report.md')}"]))
    return 1 if failed or summary["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
