"""Experiment 3 (arena_experiments/robustness.py): the door's placement on hand-made crumbs, and
scripts/robustness --quick end to end with the real arena-trial (run once for the module)."""
import json
import math
import os
import subprocess
import sys

import pytest

from arena_experiments import results as res
from arena_experiments import robustness as R
from arena_experiments.stats import compare
from conftest import REPO_ROOT, needs_real

SCRIPT = os.path.join(REPO_ROOT, "scripts", "robustness")
HOME, GOAL, EXTENT = (2.5, 2.5), (30.83, 30.83), (0.0, 33.33, 0.0, 33.33)
GOALWARD = math.pi / 4


def test_the_door_sits_on_the_goalward_crumb_nearest_the_middle_of_the_route():
    # a trail along the diagonal (goal-ward), plus crumbs that do not count: pointing home, or
    # outside the middle band of the home-goal axis
    trail = [[x, x, GOALWARD] for x in (14.0, 16.0, 18.0)]
    ignored = [[16.5, 16.5, GOALWARD + math.pi], [3.0, 3.0, GOALWARD], [30.0, 30.0, GOALWARD]]
    rect, info = R.door_rects(trail + ignored, HOME, GOAL, EXTENT)
    assert info["centre_m"] == [16.0, 16.0]
    assert rect == [[16.0 - R.DOOR_SIDE_M / 2] * 2, [16.0 + R.DOOR_SIDE_M / 2] * 2]


def test_without_a_trail_in_the_band_the_door_is_at_the_axis_midpoint_and_inside_the_map():
    rect, info = R.door_rects([], HOME, GOAL, EXTENT)
    assert info["centre_m"] == pytest.approx([16.665, 16.665])
    assert "midpoint" in info["from"]
    # a trail crumb near the top edge: the square is cut at the map's border
    rect, info = R.door_rects([[16.5, 32.8, 0.0]], (0.0, 31.0), (33.0, 33.0), EXTENT)
    assert info["centre_m"] == [16.5, 32.8]
    assert rect[1][1] == EXTENT[3] and rect[0][1] == pytest.approx(32.8 - R.DOOR_SIDE_M / 2)


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    import arena_run

    trial = str(arena_run.built("arena-trial"))
    out = tmp_path_factory.mktemp("robustness")
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("ARENA_TRIAL_CMD", None)
    argv = [SCRIPT, "--quick", "--jobs", "2", "--out", str(out), "--no-progress", "--trial-cmd", trial]
    p = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    return out, argv


def _rows(out, name):
    rows, bad = res.load_rows(os.path.join(out, name, "results.jsonl"))
    assert bad == 0 and rows and all(r["status"] == "ok" for r in rows)
    return {(r["controller"], r["seed"]): r for r in rows}


@needs_real
def test_disturbed_trials_repeat_their_first_pass_until_the_window_starts(quick_run):
    out, _ = quick_run
    base = _rows(out, "base")
    for name in ("fail50", "door"):
        for (c, s), r in _rows(out, name).items():
            b = base[(c, s)]
            # the same run up to the first goal: the window starts where the first pass's did
            assert r["time_to_first_goal_s"] == b["time_to_first_goal_s"], (name, c, s)
            if name == "fail50":
                assert r["disruptions"]["failures"] == 5 and r["disruptions"]["failed_at_end"] == 5
            else:
                assert r["disruptions"]["map_events_applied"] == 1
                assert r["disruptions"]["map_events_pending"] == 0
            assert r["state_hash"] != b["state_hash"]


@needs_real
def test_the_radio_conditions_apply_their_model_to_ants(quick_run):
    out, _ = quick_run
    for (c, s), r in _rows(out, "loss50").items():
        assert c == "ant"
        radio = r["radio"]
        assert radio["lost"] + radio["delivered"] == radio["offered"] > 0 and radio["lost"] > 0
    for (c, s), r in _rows(out, "range5").items():
        assert r["radio"]["out_of_range"] > 0


@needs_real
def test_directed_is_untouched_by_the_radio_so_its_first_pass_stands_in(quick_run, tmp_path):
    out, _ = quick_run
    b = _rows(out, "base")[("directed", 1)]
    argv = b["argv"][:b["argv"].index("--out") + 1] + [str(tmp_path)] + \
        b["argv"][b["argv"].index("--out") + 2:] + ["--radio", "{loss: 0.5, range_m: 5}"]
    subprocess.run(argv, check=True, cwd=REPO_ROOT, capture_output=True, timeout=300)
    with open(tmp_path / "metrics.json") as f:
        m = json.load(f)
    assert m["state_hash"] == b["state_hash"] and m["deliveries"] == b["deliveries"]


@needs_real
def test_the_report_holds_what_the_results_files_give(quick_run):
    out, _ = quick_run
    with open(os.path.join(out, "robustness.json")) as f:
        summary = json.load(f)
    base, fail = _rows(out, "base"), _rows(out, "fail50")
    cell = next(r for r in summary["rows"] if r["condition"] == "fail50")
    ant = [fail[("ant", s)]["deliveries"] for s in (1, 2)]
    directed = [fail[("directed", s)]["deliveries"] for s in (1, 2)]
    cm = compare(ant, directed)
    assert cell["ant_mean"] == pytest.approx(cm.mean1) and cell["directed_mean"] == pytest.approx(cm.mean2)
    assert (cell["deliv_p"] is None and math.isnan(cm.ttest.p)) or \
        cell["deliv_p"] == pytest.approx(cm.ttest.p)
    bd = sum(base[("directed", s)]["deliveries"] for s in (1, 2))
    if bd:
        assert cell["directed_kept"] == pytest.approx(sum(directed) / bd)
    for key, d in summary["doors"].items():  # the door is centred on a crumb of the first trail
        _, n, s = key.split("/")
        route = _rows(out, "route")[("ant", int(s))]
        with open(os.path.join(out, "route", route["trial_dir"], "crumbs.json")) as f:
            crumbs = json.load(f)
        assert any(c[:2] == d["centre_m"] for c in crumbs) or "midpoint" in d["from"]
    with open(os.path.join(out, "robustness.md")) as f:
        md = f.read()
    assert "## Verdicts" in md and "robot failures" in md and "crumb loss" in md
    for name in ("robust_failures", "robust_door", "robust_radio"):
        assert os.path.getsize(os.path.join(out, "figures", f"{name}.png")) > 10_000


@needs_real
def test_a_rerun_resumes_and_runs_nothing(quick_run):
    out, argv = quick_run
    p = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "robustness: 0 trials run" in p.stdout
