"""DIR/report.md: the paper's claims against our numbers, figures, Tables 2-5, timing, machine."""
from __future__ import annotations

import datetime as dt
import json
import math
import os

import pandas as pd

from . import params
from .analysis import CONTROLLER_LABEL, markdown_table
from .claims import CONFIRMED, NOT, PARTLY, UNTESTABLE
from .trial import PACKED

VERDICT_ORDER = (CONFIRMED, PARTLY, NOT, UNTESTABLE)


def timing_breakdown(df: pd.DataFrame) -> dict:
    """Where the time goes: mean trial wall time by controller x group size (all trials), and
    by noise for Ant."""
    if df.empty:
        return {"by_controller_size": {}, "total_trial_s": 0.0}
    g = df.groupby(["controller", "robots"])["runner_wall_s"]
    by = {f"{c}/{int(n)}": {"mean_s": float(m), "n": int(k)}
          for (c, n), m, k in zip(g.mean().index, g.mean().values, g.count().values)}
    ant = df[df["controller"] == "ant"].groupby("noise_variance")["runner_wall_s"].mean()
    sim = df["simulated_s"].sum()
    return {"by_controller_size": by,
            "ant_by_noise": {f"{v:g}": float(m) for v, m in ant.items()},
            "total_trial_s": float(df["runner_wall_s"].sum()),
            "total_simulated_s": float(sim) if not math.isnan(sim) else None,
            "mean_real_time_factor": float(df["real_time_factor"].mean())
            if df["real_time_factor"].notna().any() else None}


def timing_table_md(df: pd.DataFrame) -> str:
    if df.empty:
        return "(no trials)"
    p = df.pivot_table(index="controller", columns="robots", values="runner_wall_s",
                       aggfunc="mean")
    sizes = list(p.columns)
    body = [[CONTROLLER_LABEL.get(c, c)] + [f"{p.loc[c, n]:.2f}" if not math.isnan(p.loc[c, n])
                                            else "-" for n in sizes] for c in p.index]
    return markdown_table(["mean trial wall s"] + [f"{int(n)} robots" for n in sizes], body)


def _summary_md(s: pd.DataFrame, keys: list[str]) -> str:
    if s.empty:
        return "(no data)"
    cols = keys + ["n", "deliveries_mean", "deliveries_sd", "first_goal_n", "first_goal_mean_s",
                   "first_goal_sd_s", "random_walk_mean"]
    hdr = keys + ["n", "deliveries mean", "sd", "reached goal", "first goal mean s", "sd",
                  "RandomWalk"]

    def f(x, c):
        if isinstance(x, float):
            if math.isnan(x):
                return "-"
            if c == "random_walk_mean":
                return f"{100 * x:.1f}%"
            if c in ("noise_variance",):
                return f"{x:g}"
            return f"{x:.2f}"
        return str(x)

    body = [[f(r[c], c) for c in cols] for _, r in s.iterrows()]
    return markdown_table(hdr, body)


def _fig(rel: str, alt: str) -> str:
    return f"![{alt}]({rel})"


def write_report(out_dir: str, *, spec, argv, machine, sweep, runs, df, info, tables, figures,
                 claims, timing, replays=None) -> str:
    L = []
    now = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    mode = "--quick (indicative only: 3 seeds, 30 s window)" if spec.quick else "full"
    L.append("# Reproduction of *Whistling in the Dark* (Vaughan et al.): experiments 1 and 2\n")
    L.append(f"Generated {now} by `scripts/reproduce {' '.join(argv)}` — mode: **{mode}**.\n")
    L.append(f"Sweep: worlds {', '.join(spec.worlds)}; controllers {', '.join(spec.controllers)}; "
             f"group sizes {', '.join(map(str, spec.group_sizes))}; noise variances "
             f"{', '.join(f'{v:g}' for v in spec.noise_levels)} m²; seeds "
             f"{spec.seeds[0]}..{spec.seeds[-1]} ({len(spec.seeds)}); window {spec.window_s:g} s "
             f"after the first goal; time limit {spec.time_limit_s:g} simulated s; lockstep.\n")
    L.append(f"Controller preset: **{spec.preset}** ({params.label(tuple(map(tuple, spec.settings)))}; "
             "see the parameter table at the end).\n")

    # ---- run summary
    L.append("## Run\n")
    nfail = len(info["failed"])
    nmiss = len(info["missing"])
    L.append(f"- trials in the plan: **{info['planned']}**, with results: **{info['ok']}**, "
             f"failed: **{nfail}**, not run: **{nmiss}**")
    if sweep is not None:
        L.append(f"- this invocation: ran {sweep.ran} trials ({sweep.ok} ok, {sweep.failed} failed; "
                 f"{sweep.skipped} already done) in **{sweep.wall_s:.1f} s** wall = "
                 f"**{sweep.trials_per_s:.2f} trials/s**, backend {sweep.backend}, jobs "
                 f"{sweep.jobs}" + (" — INTERRUPTED" if sweep.interrupted else ""))
        L.append(f"- controllers: {PACKED}; lockstep makes a packed trial the same run as one process "
                 "per robot")
        L.append("- recordings: " + ("every trial's (`--record`)" if getattr(spec, "record", False) else
                                     "none in the sweep (`arena-trial --no-record`); the Figure 3 trials "
                                     "were run again with one (below)"))
    if runs:
        tot = sum(r.get("sweep_wall_s", 0.0) for r in runs)
        tr = sum(r.get("ran", 0) for r in runs)
        L.append(f"- all invocations on this directory ({len(runs)}): {tr} trials run in "
                 f"{tot:.1f} s of sweep wall time")
    L.append(f"- sum of trial wall times: {timing['total_trial_s']:.1f} s; simulated "
             f"{(timing.get('total_simulated_s') or 0):.0f} s in all; mean real-time factor "
             f"{(timing.get('mean_real_time_factor') or float('nan')):.0f}x")
    m = machine
    L.append(f"- machine: {m['nproc']} usable CPUs (nproc), {m['cpu_model']}, "
             f"{m['mem_gib']} GiB, {m['os']}, Python {m['python']}, host {m['host']}")
    L.append(f"- code: git {m['git']['commit'][:12]}{' (with uncommitted changes)' if m['git']['dirty'] else ''}; "
             f"trial binary sha256 {', '.join(info['binary_hashes']) or '-'}"
             + (" — **rows from more than one build are mixed**" if len(info["binary_hashes"]) > 1 else ""))
    changed = [r for r in runs if r.get("binary_hash_after") and
               r.get("binary_hash_after") != r.get("binary_hash")]
    if changed:
        L.append(f"- **WARNING: the trial binaries were rebuilt during {len(changed)} "
                 "invocation(s)** (build hash at start and end differ): some rows may come from "
                 "a build other than their label says; rerun into a fresh --out for clean numbers")
    if info["bad_lines"]:
        L.append(f"- {info['bad_lines']} unparseable line(s) in results.jsonl were skipped "
                 "(a writer killed mid-line); those trials were rerun")
    L.append("")

    # ---- claims
    L.append("## The paper's claims against our data\n")
    counts = {v: sum(1 for c in claims if c.verdict == v) for v in VERDICT_ORDER}
    L.append(", ".join(f"{v}: {k}" for v, k in counts.items()) + "\n")
    L.append(markdown_table(["#", "claim (paper section)", "verdict", "our numbers"],
                            [[c.id, f"{c.text} ({c.section})", f"**{c.verdict}**",
                              c.numbers.replace("|", "/")] for c in claims]))
    L.append("")
    L.append("### Criteria, and where we disagree what was measured\n")
    for c in claims:
        L.append(f"- **{c.id} {c.verdict}** — {c.text}  \n  *Criterion:* {c.criterion}"
                 + (f"  \n  *Not confirmed:* {c.reason}" if c.reason else ""))
    L.append("")
    if spec.quick:
        L.append("> --quick runs 3 seeds per cell with a 30 s window: the verdicts above are a "
                 "smoke test of the pipeline, not evidence. Run without --quick for the paper's "
                 "12 trials and 2-minute window.\n")

    # ---- figures
    L.append("## Figures\n")
    for key, alt, caption in (
            ("fig3", "Figure 3", "Figure 3: screenshots of typical Ant trials (easy left, hard "
             "right) at the end of the window; light dashes are crumbs on the global list."),
            ("fig4", "Figure 4", "Figure 4: units delivered in the window vs group size, mean ± "
             "sd of the trials, per controller (easy left, hard right)."),
            ("fig5", "Figure 5", "Figure 5: time for the first robot to reach the goal vs group "
             "size, Ant and Directed; trials that never reached the goal are left out and "
             "counted on the plot."),
            ("fig6", "Figure 6", "Figure 6: Ant's deliveries vs localization noise variance, per "
             "group size."),
            ("fig7", "Figure 7", "Figure 7: fraction of time in RandomWalk vs noise and group "
             "size; the lower rows split it into Frustration-latched and no-crumb-nearby time."),
            ("fig8", "Figure 8", "Figure 8: direction field — the circular mean heading of the "
             "crumbs within 2 m (the Ant controller's radius) at each point of a 1 m grid, over "
             "the map.")):
        f = figures.get(key)
        if not f:
            continue
        rel = os.path.relpath(f["paths"]["png"], out_dir)
        L.append(_fig(rel, alt) + "\n")
        L.append(f"*{caption}* ([SVG]({os.path.relpath(f['paths']['svg'], out_dir)}))\n")
    f3 = figures.get("fig3", {}).get("chosen", {})
    if f3:
        L.append("Figure 3 trials (deliveries nearest the median of noiseless Ant at the largest "
                 "group size): " + "; ".join(
                     f"{w}: `{v['trial_dir']}` (deliveries: {v['deliveries']})" for w, v in f3.items()) + "\n")
        # their recordings (the sweep's, or a rerun's: replays.py) open in the viewer
        shown = [(w, v) for w, v in (replays or {}).items() if v.get("path")]
        if shown:
            L.append("Watch them in the browser viewer (docs/viewer.md); a recording under `replay/` is "
                     "the trial run again with a recording, its state hash checked against the sweep's:\n")
            L += [f"- {w}: `build/bin/arena-replay {v['path']}`"
                  + ("" if v["same"] else f" — **not the sweep's run: {v['error']}**") for w, v in shown]
            L.append("")
        for w, v in (replays or {}).items():
            if not v.get("path"):
                L.append(f"- {w}: no recording: {v['error']}\n")
    f8 = figures.get("fig8", {}).get("info", {})
    if f8:
        parts = []
        for w, v in f8.items():
            if v.get("source"):
                parts.append(f"{w}: {v['crumbs']} crumbs from `{v['source']['trial_dir']}/crumbs.json`, "
                             f"{v.get('grid_points_with_crumbs', 0)} grid points covered")
            else:
                parts.append(f"{w}: **no crumbs.json found in any Ant trial — no field drawn**")
        L.append("Figure 8 data: " + "; ".join(parts) + ". The crumbs are those on the controllers' global lists at the end "
                 "of the trial (received within the crumb lifetime), so the field covers the trails in use at the end, "
                 "not every place ever visited.\n")

    # ---- tables
    L.append("## Parameters and their provenance\n")
    L.append("From `scripts/arena_experiments/parameters.yaml` (a test compares it with the binaries' "
             "defaults); the preset above changes the controller settings it names.\n")
    L.append(params.markdown())
    L.append("## Tables 2-5: F-tests and t-tests of the deliveries\n")
    L.append("Two-tailed variance-ratio F-test (F = s1²/s2², p = 2·min(cdf, sf) of F(n1-1, n2-1)); "
             "then Student's t-test if p(F) ≥ 0.05, else Welch's. Zero variance in both samples: "
             "p(F) = 1, and p(t) = 1 for equal means, 0 for different ones (see "
             "docs/experiments.md).\n")
    for key in sorted(tables["markdown"], key=lambda k: (k[0], k[1])):
        L.append(tables["markdown"][key] + "\n")
    L.append("All the numbers behind them: [tables/tests_detail.md](tables/tests_detail.md); "
             "cell summaries [tables/summary_experiment1.csv](tables/summary_experiment1.csv), "
             "[tables/summary_experiment2.csv](tables/summary_experiment2.csv); every trial "
             "[tables/trials.csv](tables/trials.csv); raw rows `results.jsonl`.\n")

    L.append("## Cell summaries\n")
    L.append("Experiment 1 (noiseless):\n")
    L.append(_summary_md(tables["summary1"], ["world", "controller", "robots"]) + "\n")
    L.append("Experiment 2 (Ant):\n")
    L.append(_summary_md(tables["summary2"], ["world", "robots", "noise_variance"]) + "\n")

    # ---- timing
    L.append("## Where the time goes\n")
    L.append(timing_table_md(df) + "\n")
    if timing.get("ant_by_noise"):
        L.append("Ant, mean trial wall s by noise variance: " + ", ".join(
            f"{k}: {v:.2f}" for k, v in timing["ant_by_noise"].items()) + "\n")
    if runs:
        body = [[r.get("started", ""), str(r.get("ran", 0)), str(r.get("failed", 0)),
                 f"{r.get('sweep_wall_s', 0):.1f}", f"{r.get('trials_per_s', 0):.2f}",
                 str(r.get("jobs", "")), r.get("backend", "")] for r in runs]
        L.append(markdown_table(["invocation", "trials run", "failed", "sweep wall s",
                                 "trials/s", "jobs", "backend"], body) + "\n")

    # ---- problems
    if info["failed"] or info["mismatches"] or nmiss or info.get("incomplete"):
        L.append("## Problems\n")
        if info.get("incomplete"):
            L.append(f"- {len(info['incomplete'])} trials did not complete their window (no goal, or "
                     "the time limit came first: `window_complete: false`); their deliveries are left "
                     "out of the statistics (`scored_n` in the summaries): "
                     + ", ".join(info["incomplete"][:30]) + (" …" if len(info["incomplete"]) > 30 else ""))
        for r in info["failed"][:50]:
            L.append(f"- FAILED {r.get('world')}/{r.get('controller')}/r{r.get('robots')}/"
                     f"v{r.get('noise_variance')}/s{r.get('seed')}: `{str(r.get('error', ''))[-300:]}`")
        if len(info["failed"]) > 50:
            L.append(f"- … and {len(info['failed']) - 50} more failed trials")
        for lab, mm in info["mismatches"][:20]:
            L.append(f"- metrics disagree with the request in {lab}: {'; '.join(mm)}")
        if nmiss:
            L.append(f"- {nmiss} planned trials have no row yet (interrupted or --analyze-only)")
        L.append("")
    text = "\n".join(L) + "\n"
    path = os.path.join(out_dir, "report.md")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
    return path


def load_runs(out_dir: str) -> list[dict]:
    p = os.path.join(out_dir, "runs.jsonl")
    out = []
    try:
        with open(p) as f:
            for line in f:
                try:
                    out.append(json.loads(line))
                except ValueError:
                    pass
    except FileNotFoundError:
        pass
    return out
