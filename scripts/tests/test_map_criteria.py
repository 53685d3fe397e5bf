"""The hard map's route criterion (maps/README.md), a property of the map files themselves: greedy
'steer for the goal, slide along obstacles' rollouts from 200 uniform home starts, on the shipped
PNGs. Easy has no significant dead end; on hard about half the routes (the paper's 'approximately
50% of possible routes', 5.2.1) meet the dead end and stay there."""
import importlib.util
import os

import pytest

from conftest import REPO_ROOT

_spec = importlib.util.spec_from_file_location("make_maps", os.path.join(REPO_ROOT, "scripts", "make_maps.py"))
make_maps = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_maps)


def stuck_fraction(png: str) -> float:
    w, h, occ = make_maps.read_png(png)
    assert (w, h) == (make_maps.N, make_maps.N)
    starts = make_maps.home_starts(make_maps.dilate(occ, make_maps.ROBOT_HALF_DIAG_M))
    free_at = make_maps.clearance_fn(occ)
    stuck = sum(1 for s in starts if not make_maps.greedy_rollout(free_at, s)[0])
    return stuck / len(starts)


@pytest.mark.parametrize("name,lo,hi", [("easy", 0.0, 0.05), ("hard", 0.40, 0.60)])
def test_greedy_routes_meeting_the_dead_end(name, lo, hi):
    f = stuck_fraction(os.path.join(REPO_ROOT, "maps", f"{name}.png"))
    assert lo <= f <= hi, f"{name}: {100 * f:.1f}% of greedy routes stuck, the criterion is {lo:.0%}-{hi:.0%}"
