"""The wavefront planner and the field comparison (arena_experiments/planner.py) on maps small
enough to check by hand."""
import math

import numpy as np

from arena_experiments import planner as P


def l_corridor():
    # 10 x 10 cells of 1 m: the bottom row and the right column are free, the goal is the top-right cell
    occ = np.ones((10, 10), bool)
    occ[0, :] = False
    occ[:, 9] = False
    goal = np.zeros_like(occ)
    goal[9, 9] = True
    return occ, goal


def test_distances_along_an_l_corridor_are_the_path_lengths():
    occ, goal = l_corridor()
    d = P.goal_distance(occ, goal, 1.0)
    # along the bottom row: to the corner (9 - x), then up 9; no diagonal cuts the corner's walls
    assert list(d[0, :]) == [18 - x for x in range(10)]
    assert list(d[:, 9]) == [9 - y for y in range(10)]
    assert np.isinf(d[5, 5]) and np.isinf(d[1, 0])


def test_the_planner_points_along_each_leg():
    occ, goal = l_corridor()
    h = P.descent_direction(P.goal_distance(occ, goal, 1.0))
    for x in range(0, 9):
        assert abs(h[0, x]) < 1e-12, x  # +x toward the corner
    for y in range(1, 9):
        assert abs(h[y, 9] - math.pi / 2) < 1e-12, y  # +y toward the goal
    assert math.isnan(h[5, 5])


def test_in_open_space_the_planner_heads_straight_for_the_goal():
    occ = np.zeros((50, 50), bool)
    goal = np.zeros_like(occ)
    goal[25, 49] = True  # the cell centred at (4.95, 2.55) m
    d = P.goal_distance(occ, goal, 0.1)
    assert abs(d[25, 0] - 4.9) < 1e-9
    assert abs(d[0, 0] - math.hypot(4.9, 2.5)) < 0.02 * math.hypot(4.9, 2.5)  # 16 moves: within 2%
    h = P.descent_direction(d)
    assert abs(h[0, 0] - math.atan2(2.5, 4.9)) < math.radians(2)


def test_inflation_grows_obstacles_by_a_disc():
    occ = np.zeros((9, 9), bool)
    occ[4, 4] = True
    grown = P.inflate(occ, 2.0)
    assert grown.sum() == 13  # the cells within 2 of the centre: 1 + 4 + 4 + 4
    assert grown[4, 6] and grown[6, 4] and not grown[6, 6]


def test_the_angular_error_compares_each_point_with_the_cell_under_it():
    occ, goal = l_corridor()
    h = P.descent_direction(P.goal_distance(occ, goal, 1.0))
    # a field 0.1 rad off in the bottom row, reversed in the right column, one point in a wall
    X = np.array([2.5, 5.5, 9.5, 4.5])
    Y = np.array([0.5, 0.5, 5.5, 5.5])
    ang = np.array([0.1, -0.1, -math.pi / 2, 0.0])
    e = P.compare_fields(X, Y, np.cos(ang), np.sin(ang), h, (0.0, 0.0), 1.0)
    assert np.allclose(e[:3], [0.1, 0.1, math.pi])
    assert math.isnan(e[3])
    s = P.summarize(e)
    assert s["points"] == 3
    assert abs(s["median_deg"] - math.degrees(0.1)) < 1e-9
    assert abs(s["mean_deg"] - (2 * math.degrees(0.1) + 180) / 3) < 1e-9


def test_occupancy_reads_the_image_top_row_as_plus_y():
    img = np.ones((3, 4))
    img[0, 1] = 0.0  # top row, second column: dark
    occ = P.occupancy_from_image(img)
    assert occ[2, 1] and occ.sum() == 1


def test_compare_planner_runs_end_to_end(tmp_path):
    # the fake trial's crumbs lie along the easy map's diagonal, pointing goal-ward (45 deg +- 0.3 rad)
    import json
    import os

    from arena_experiments import planner_run
    from conftest import FAKE_TRIAL

    out = tmp_path / "planner"
    code = planner_run.main(["--quick", "--out", str(out), "--jobs", "1", "--no-progress",
                             "--trial-cmd", f"python3 {FAKE_TRIAL}"])
    assert code == 0
    rows = json.loads((out / "planner.json").read_text())["rows"]
    assert [(r["world"], r["time_s"]) for r in rows] == [("easy", 40.0), ("easy", 80.0)]
    for r in rows:
        assert r["trials"] == 1 and r["points"] > 10
        assert r["median_deg"] < 60, r  # along the open diagonal the planner heads goal-ward too
    assert "| easy | 0 | 40 |" in (out / "planner.md").read_text()
    assert os.path.getsize(out / "figures" / "planner_comparison.png") > 1000
