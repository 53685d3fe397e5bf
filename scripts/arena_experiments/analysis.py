"""From the results rows to data frames, cell summaries and the paper's Tables 2-5."""
from __future__ import annotations

import math
import os

import numpy as np
import pandas as pd

from . import results as res
from .plan import Task, task_key
from .stats import compare, format_p

CONTROLLER_LABEL = {"random": "Random", "directed": "Directed", "ant": "Ant"}
SHORT = {"random": "Ran", "directed": "Dir", "ant": "Ant"}
PAIRS = (("ant", "directed"), ("random", "directed"), ("ant", "random"))
TABLE_NUMBERS = {("easy", "f"): 2, ("easy", "t"): 3, ("hard", "f"): 4, ("hard", "t"): 5}

# The paper's Tables 2-5 (p-values; 0.0009 stands for "< 0.001"), for side-by-side comparison.
PAPER_TABLES = {
    ("easy", "f"): {5: (0.024, 0.025, 0.0009), 10: (0.010, 0.095, 0.009),
                    15: (0.420, 0.013, 0.006), 20: (0.029, 0.308, 0.0009)},
    ("easy", "t"): {5: (0.018, 0.0009, 0.0009), 10: (0.013, 0.0009, 0.0009),
                    15: (0.334, 0.0009, 0.0009), 20: (0.001, 0.0009, 0.0009)},
    ("hard", "f"): {5: (0.016, 0.059, 0.0009), 10: (0.268, 0.004, 0.0009),
                    15: (0.297, 0.006, 0.0009), 20: (0.074, 0.130, 0.001)},
    ("hard", "t"): {5: (0.001, 0.0009, 0.0009), 10: (0.004, 0.0009, 0.0009),
                    15: (0.002, 0.0009, 0.0009), 20: (0.0009, 0.0009, 0.0009)},
}

COLUMNS = ["world", "controller", "robots", "noise_variance", "seed", "window_s", "time_limit_s",
           "deliveries", "deliveries_total", "time_to_first_goal_s", "random_walk_fraction",
           "random_walk_frustration_fraction", "random_walk_no_crumbs_fraction", "crumbs_sent",
           "crumbs_received", "broken_robots", "simulated_s", "wall_s", "trial_wall_s",
           "runner_wall_s", "real_time_factor", "end_reason", "state_hash", "trial_dir",
           "binary_hash", "experiments", "mismatch", "window_complete", "settings"]


def load_frame(results_path: str, tasks: list[Task]) -> tuple[pd.DataFrame, dict]:
    """The ok rows of the plan's trials (the latest per key), and bookkeeping about the rest."""
    rows, bad = res.load_rows(results_path)
    latest = res.latest_by_key(rows)
    keys = [t.key for t in tasks]
    chosen, failed, missing = [], [], []
    for t in tasks:
        row = latest.get(t.key)
        if row is None:
            missing.append(t)
        elif row.get("status") == "ok":
            r = dict(row)
            r["experiments"] = ",".join(t.experiments)
            chosen.append(r)
        else:
            failed.append(row)
    df = pd.DataFrame(chosen)
    for c in COLUMNS:
        if c not in df.columns:
            df[c] = np.nan
    df = df[COLUMNS] if len(df) else pd.DataFrame(columns=COLUMNS)
    num = ["robots", "noise_variance", "seed", "deliveries", "deliveries_total",
           "time_to_first_goal_s", "random_walk_fraction", "random_walk_frustration_fraction",
           "random_walk_no_crumbs_fraction", "crumbs_sent", "crumbs_received", "broken_robots",
           "simulated_s", "wall_s", "trial_wall_s", "runner_wall_s", "real_time_factor"]
    for c in num:
        df[c] = pd.to_numeric(df[c], errors="coerce")
    # a trial whose window the time limit cut (or that never reached the goal) has no success
    # score: it is flagged and left out of the delivery statistics, not counted as 0
    cut = df["window_complete"].map(lambda v: v is False) if len(df) else pd.Series(dtype=bool)
    incomplete = [Task.from_dict(r).label() for r, c in zip(chosen, cut) if c]
    if len(df):
        df.loc[cut, "deliveries"] = np.nan
    info = {"rows_in_file": len(rows), "bad_lines": bad, "planned": len(keys), "ok": len(chosen),
            "failed": failed, "missing": missing,
            "other_rows": len(set(latest) - set(keys)), "incomplete": incomplete,
            "binary_hashes": sorted({str(r.get("binary_hash")) for r in chosen}),
            "mismatches": [(Task.from_dict(r).label(), r["mismatch"]) for r in chosen
                           if isinstance(r.get("mismatch"), list) and r["mismatch"]]}
    return df, info


def exp1(df: pd.DataFrame) -> pd.DataFrame:
    return df[df["noise_variance"] == 0.0]


def exp2(df: pd.DataFrame) -> pd.DataFrame:
    return df[df["controller"] == "ant"]


def summarize(df: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Per cell: n, mean/sd of the success score and start-up time, RandomWalk shares, wall."""
    if df.empty:
        return pd.DataFrame()
    g = df.groupby(by, sort=True)
    out = pd.DataFrame({
        "n": g.size(),
        "scored_n": g["deliveries"].count(),
        "deliveries_mean": g["deliveries"].mean(),
        "deliveries_sd": g["deliveries"].std(ddof=1),
        "deliveries_median": g["deliveries"].median(),
        "first_goal_n": g["time_to_first_goal_s"].count(),
        "first_goal_mean_s": g["time_to_first_goal_s"].mean(),
        "first_goal_sd_s": g["time_to_first_goal_s"].std(ddof=1),
        "random_walk_mean": g["random_walk_fraction"].mean(),
        "random_walk_sd": g["random_walk_fraction"].std(ddof=1),
        "rw_frustration_mean": g["random_walk_frustration_fraction"].mean(),
        "rw_no_crumbs_mean": g["random_walk_no_crumbs_fraction"].mean(),
        "trial_wall_mean_s": g["runner_wall_s"].mean(),
    })
    return out.reset_index()


def cell_values(df: pd.DataFrame, world: str, controller: str, robots: int,
                column: str = "deliveries", noise: float = 0.0) -> np.ndarray:
    sel = df[(df["world"] == world) & (df["controller"] == controller) & (df["robots"] == robots)
             & (df["noise_variance"] == noise)]
    return sel[column].dropna().to_numpy(dtype=float)


def pair_tests(df: pd.DataFrame, worlds, group_sizes) -> dict:
    """(world, robots, pair) -> Comparison of the deliveries of experiment 1's cells."""
    d = exp1(df)
    out = {}
    for w in worlds:
        for n in group_sizes:
            for a, b in PAIRS:
                x, y = cell_values(d, w, a, n), cell_values(d, w, b, n)
                if len(x) == 0 or len(y) == 0:
                    continue
                out[(w, n, (a, b))] = compare(x, y)
    return out


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def paper_tables_md(tests: dict, worlds, group_sizes) -> dict:
    """Tables 2-5 as markdown, ours beside the paper's: {(world, 'f'|'t'): markdown}."""
    out = {}
    pair_labels = [f"{SHORT[a]}, {SHORT[b]}" for a, b in PAIRS]
    for w in worlds:
        for kind in ("f", "t"):
            num = TABLE_NUMBERS.get((w, kind))
            paper = PAPER_TABLES.get((w, kind), {})
            header = [f"{kind}-test"] + [f"{p} (ours)" for p in pair_labels] + \
                     [f"{p} (paper)" for p in pair_labels]
            body = []
            for n in group_sizes:
                ours = []
                for pair in PAIRS:
                    c = tests.get((w, n, pair))
                    if c is None:
                        ours.append("n/a")
                    elif kind == "f":
                        ours.append(format_p(c.ftest.p))
                    else:
                        ours.append(format_p(c.ttest.p) + (" W" if c.ttest.kind == "welch" else ""))
                pp = paper.get(n)
                theirs = [format_p(v) for v in pp] if pp else ["-"] * 3
                body.append([str(n)] + ours + theirs)
            what = "equal variance" if kind == "f" else "equal mean"
            title = (f"**Table {num}** ({w}): probabilities of {what} of the deliveries of "
                     f"controller pairs, ours and the paper's." if num else f"({w}) {what}")
            note = ""
            if kind == "t":
                note = ("\n\n`W`: Welch's t-test (the F-test rejected equal variances at 0.05); "
                        "otherwise Student's t-test with pooled variance.")
            out[(w, kind)] = title + "\n\n" + markdown_table(header, body) + note
    return out


def detail_table_md(tests: dict, worlds, group_sizes) -> str:
    header = ["env", "robots", "pair", "n", "mean a", "sd a", "mean b", "sd b", "F", "p(F)",
              "test", "t", "df", "p(t)"]
    body = []

    def f3(x):
        return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3g}"

    for w in worlds:
        for n in group_sizes:
            for a, b in PAIRS:
                c = tests.get((w, n, (a, b)))
                if c is None:
                    continue
                body.append([w, str(n), f"{SHORT[a]}-{SHORT[b]}", f"{c.n1}/{c.n2}", f3(c.mean1),
                             f3(c.sd1), f3(c.mean2), f3(c.sd2), f3(c.ftest.f), format_p(c.ftest.p),
                             c.ttest.kind, f3(c.ttest.t), f3(c.ttest.df), format_p(c.ttest.p)])
    return markdown_table(header, body)


def write_tables(out_dir: str, df: pd.DataFrame, worlds, group_sizes) -> dict:
    tdir = os.path.join(out_dir, "tables")
    os.makedirs(tdir, exist_ok=True)
    tests = pair_tests(df, worlds, group_sizes)
    md = paper_tables_md(tests, worlds, group_sizes)
    names = {}
    for (w, kind), text in md.items():
        num = TABLE_NUMBERS.get((w, kind), 0)
        name = f"table{num}_{'ftest' if kind == 'f' else 'ttest'}_{w}.md"
        with open(os.path.join(tdir, name), "w") as f:
            f.write(text + "\n")
        names[(w, kind)] = name
    detail = detail_table_md(tests, worlds, group_sizes)
    with open(os.path.join(tdir, "tests_detail.md"), "w") as f:
        f.write(detail + "\n")
    s1 = summarize(exp1(df), ["world", "controller", "robots"])
    s2 = summarize(exp2(df), ["world", "robots", "noise_variance"])
    s1.to_csv(os.path.join(tdir, "summary_experiment1.csv"), index=False)
    s2.to_csv(os.path.join(tdir, "summary_experiment2.csv"), index=False)
    df.to_csv(os.path.join(tdir, "trials.csv"), index=False)
    return {"tests": tests, "markdown": md, "detail": detail, "files": names,
            "summary1": s1, "summary2": s2}


def rows_for_keys(results_path: str, keys) -> list[dict]:
    rows, _ = res.load_rows(results_path)
    want = set(keys)
    return [r for r in rows if task_key(r) in want]
