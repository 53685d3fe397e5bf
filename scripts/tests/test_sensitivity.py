"""scripts/sensitivity: the claims' rule on known data, and --quick end to end with the real
binaries (the claim-robustness table in Markdown and CSV, the tornado chart, the report), resumed."""
import csv
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd

from conftest import REPO_ROOT, needs_real
from arena_experiments import sensitivity as sens


def _frame(ant_hard, directed_hard, settings_key="default"):
    rows = []
    for w in ("easy", "hard"):
        for c, base in (("random", 1.0), ("directed", 20.0), ("ant", 15.0)):
            if w == "hard" and c == "ant":
                base = ant_hard
            if w == "hard" and c == "directed":
                base = directed_hard
            for k in range(12):
                rows.append({"world": w, "controller": c, "robots": 10, "settings_key": settings_key,
                             "deliveries": base + (k % 4) - 1.5,
                             "time_to_first_goal_s": {"random": 200.0, "directed": 10.0, "ant": 40.0}[c]
                             + (k % 3) + (3.0 if w == "hard" and c == "directed" else 0.0)})
    return pd.DataFrame(rows)


def test_claims_follow_the_papers_rule():
    v = sens.evaluate(_frame(ant_hard=18.0, directed_hard=12.0), (), 10)["verdicts"]
    assert v["S1"] and v["S2"] and v["S4"] and v["S5"] and v["S6"] and v["S7"] and v["S8"]
    assert v["S3"] is True  # 15/20 = 0.75
    v = sens.evaluate(_frame(ant_hard=12.5, directed_hard=12.0), (), 10)["verdicts"]
    assert v["S4"] is False, "a difference the t-test does not find is no win"
    empty = sens.evaluate(_frame(18.0, 12.0).iloc[0:0], (), 10)
    assert empty["n"] == 0 and empty["verdicts"]["S4"] is None


def test_robustness_names_the_settings_that_flip_a_claim():
    rows = {(): {"verdicts": {c[0]: True for c in sens.CLAIMS}},
            (("crumb_radius", 5.0),): {"verdicts": {**{c[0]: True for c in sens.CLAIMS}, "S4": False}}}
    rob = {r["claim"]: r for r in sens.robustness(rows)}
    assert rob["S4"]["holds"] == 1 and rob["S4"]["settings"] == 2 and rob["S4"]["flipped_by"] == ["crumb_radius=5.0"]
    assert rob["S1"]["flipped_by"] == []
    lines = sens.conclusion(list(rob.values()), [("crumb_radius", 0.3)], {})
    assert any("S4" in x and "crumb_radius=5.0" in x for x in lines)


@needs_real
def test_quick_study_end_to_end_and_resumed(tmp_path, cli_env):
    out = str(tmp_path / "sens")
    cmd = [sys.executable, "-m", "arena_experiments.sensitivity", "--quick", "--jobs", "2", "--out", out,
           "--no-progress"]
    r = subprocess.run(cmd, env=cli_env, capture_output=True, text=True, timeout=600, cwd=REPO_ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    for f in ("claims_robustness.md", "claims_robustness.csv", "report.md", "settings.csv",
              "figures/tornado_ant_directed.png", "figures/tornado_ant_directed.svg"):
        assert os.path.getsize(os.path.join(out, f)) > 100, f
    with open(os.path.join(out, "claims_robustness.csv")) as f:
        table = list(csv.DictReader(f))
    assert [t["claim"] for t in table] == [c[0] for c in sens.CLAIMS]
    assert all(int(t["settings"]) >= 1 for t in table if t["claim"] in ("S2", "S3", "S6"))
    report = open(os.path.join(out, "report.md")).read()
    assert "## Conclusion (computed from the table below)" in report and "## Claim robustness" in report
    assert "steer_stop" in report and "crumb_radius" in report and "paper-text" in report
    summary = json.load(open(os.path.join(out, "sensitivity.json")))
    assert summary["failed"] == 0 and summary["trials_ok"] == summary["trials_planned"] > 0
    # resumed: nothing left to run
    r = subprocess.run(cmd, env=cli_env, capture_output=True, text=True, timeout=300, cwd=REPO_ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    runs = [json.loads(x) for x in open(os.path.join(out, "runs.jsonl"))]
    assert sum(x["ran"] for x in runs[-2:]) == 0
