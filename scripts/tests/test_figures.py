"""Figure 8's direction field and map placement on synthetic data."""
import math

import numpy as np

from arena_experiments.figures import _free_at, direction_field, load_world


def test_direction_field_mean_heading_and_radius():
    crumbs = np.array([[10.0, 10.0, 0.0], [10.5, 10.0, math.pi / 2], [30.0, 30.0, math.pi]])
    X, Y, U, V, n = direction_field(crumbs, (0, 33.33, 0, 33.33), spacing=1.0, radius=2.0)
    # only grid points within 2 m of some crumb
    for x, y in zip(X, Y):
        assert min(math.hypot(x - c[0], y - c[1]) for c in crumbs) <= 2.0 + 1e-9
    # a point near both of the first two crumbs averages 0 and pi/2: heading pi/4
    i = np.argmin((X - 10.5) ** 2 + (Y - 10.5) ** 2)
    assert n[i] == 2
    assert math.atan2(V[i], U[i]) == __import__("pytest").approx(math.pi / 4)
    # near the third only: pointing -x
    j = np.argmin((X - 29.5) ** 2 + (Y - 29.5) ** 2)
    assert n[j] == 1 and U[j] < -0.99
    assert np.allclose(U ** 2 + V ** 2, 1.0)


def test_direction_field_empty():
    X, Y, U, V, n = direction_field(np.empty((0, 3)), (0, 10, 0, 10))
    assert len(X) == 0


def test_map_placement_image_top_is_plus_y():
    wd = load_world("easy")
    x0, x1, y0, y1 = wd["extent"]
    assert abs(x1 - 33.33) < 0.01 and abs(y1 - 33.33) < 0.01 and x0 == 0 and y0 == 0
    # the zones are free, the 1-pixel border is not
    assert _free_at(wd, np.array([2.5, 30.8]), np.array([2.5, 30.8])).all()
    assert not _free_at(wd, np.array([0.02]), np.array([10.0])).any()
    # boulder B5 is centred at (14.9, 25.9) (maps/README.md): occupied; its mirror in y is free
    assert not _free_at(wd, np.array([14.9]), np.array([25.9])).any()
    assert _free_at(wd, np.array([14.9]), np.array([33.33 - 25.9])).all()
