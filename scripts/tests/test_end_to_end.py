"""A quick sweep end to end: every figure (PNG and SVG), Tables 2-5 and the report."""
import json
import os
import re
import subprocess
import sys

import pytest

import arena_run
from conftest import REPO_ROOT, needs_real

FIGURES = ["fig3_screenshots", "fig4_deliveries", "fig5_first_goal", "fig6_noise_deliveries",
           "fig7_random_walk", "fig8_direction_field"]
TABLES = ["table2_ftest_easy.md", "table3_ttest_easy.md", "table4_ftest_hard.md",
          "table5_ttest_hard.md", "tests_detail.md", "summary_experiment1.csv",
          "summary_experiment2.csv", "trials.csv"]
CLAIMS = [f"C{i}" for i in range(1, 14)]


def _check_outputs(out, expect_trials):
    for f in FIGURES:
        for ext in ("png", "svg"):
            p = os.path.join(out, "figures", f"{f}.{ext}")
            assert os.path.getsize(p) > 1000, p
    for t in TABLES:
        assert os.path.getsize(os.path.join(out, "tables", t)) > 0, t
    report = open(os.path.join(out, "report.md")).read()
    for f in FIGURES:  # embedded by relative path
        assert f"](figures/{f}.png)" in report, f
    for c in CLAIMS:
        assert re.search(rf"\| {c} \| .* \| \*\*(CONFIRMED|PARTLY|NOT CONFIRMED|NOT TESTABLE)\*\* \|",
                         report), c
    for n in (2, 3, 4, 5):
        assert f"**Table {n}**" in report
    assert "trials/s" in report and "usable CPUs (nproc)" in report
    assert "Where the time goes" in report
    timing = json.load(open(os.path.join(out, "timing.json")))
    assert timing["trials_ok"] == expect_trials and timing["total_wall_s"] > 0
    assert timing["machine"]["nproc"] >= 1 and timing["machine"]["cpu_model"]
    assert timing["by_controller_size"]
    claims = json.load(open(os.path.join(out, "claims.json")))
    assert [c["id"] for c in claims] == CLAIMS
    return report, claims


def test_quick_sweep_fake_end_to_end(tmp_path, cli_env, fake_cmd):
    out = str(tmp_path / "out")
    r = subprocess.run([sys.executable, "-m", "arena_experiments", "--quick", "--jobs", "2",
                        "--trial-cmd", fake_cmd, "--out", out, "--no-progress"], env=cli_env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "== claims:" in r.stdout and "trials/s" in r.stdout
    report, claims = _check_outputs(out, 48)
    # the fake's numbers are built so these hold: a check that the claim logic reads the data
    verdicts = {c["id"]: c["verdict"] for c in claims}
    assert verdicts["C1"] == "CONFIRMED"  # random worst
    assert verdicts["C2"] == "CONFIRMED"  # easy: directed > ant
    assert verdicts["C4"] == "CONFIRMED"  # hard: ant > directed
    assert verdicts["C7"] == "CONFIRMED"  # directed ~10 s
    assert verdicts["C6"] in ("PARTLY", "CONFIRMED")  # diminishing returns untestable with 2
    assert "no crumbs.json" not in report
    # --analyze-only reuses the rows and runs nothing
    r2 = subprocess.run([sys.executable, "-m", "arena_experiments", "--quick", "--out", out,
                         "--analyze-only"], env=cli_env, capture_output=True, text=True,
                        timeout=300)
    assert r2.returncode == 0, r2.stderr[-3000:]
    assert "48/48 trials with results" in r2.stdout


@needs_real
def test_quick_sweep_real_end_to_end(tmp_path, cli_env):
    out = str(tmp_path / "out")
    r = subprocess.run([os.path.join(REPO_ROOT, "scripts", "reproduce"), "--quick", "--jobs", "2",
                        "--out", out, "--no-progress"], env=cli_env, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:] + r.stdout[-3000:]
    report, _ = _check_outputs(out, 48)
    assert "no crumbs.json" not in report  # arena-trial writes crumbs.json for Figure 8
    assert "FAILED" not in r.stderr
    # the report's command for each Figure 3 trial opens its recording (here: renders from it)
    replays = re.findall(r"`build/bin/arena-replay (\S+)`", report)
    assert len(replays) == 2, report
    # the sweep records no trial: the Figure 3 trials were run again with a recording, the same runs
    assert all(os.sep + "replay" + os.sep in p for p in replays), replays
    assert "not the sweep's run" not in report and "no recording" not in report
    assert not any(name == "recording.jsonl.gz" and os.path.basename(d) != "replay"
                   for d, _, names in os.walk(os.path.join(out, "trials")) for name in names)
    for i, path in enumerate(replays):
        shot = str(tmp_path / f"replay{i}.png")
        done = subprocess.run([str(arena_run.BIN / "arena-replay"), path, "--screenshot", "1", shot],
                              capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr
        assert os.path.getsize(shot) > 1000


def test_missing_trial_binary_is_a_clear_error(tmp_path, monkeypatch, capsys):
    from arena_experiments import cli

    monkeypatch.delenv("ARENA_TRIAL_CMD", raising=False)
    monkeypatch.setattr(cli, "DEFAULT_TRIAL_BIN", str(tmp_path / "no" / "arena-trial"))
    rc = cli.main(["--quick", "--out", str(tmp_path / "out")])
    assert rc == 2
    err = capsys.readouterr().err
    assert "not found" in err and "builds nothing" in err
