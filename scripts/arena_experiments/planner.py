"""Trails as maps, compared with a planner (paper section 6: "compare them with those produced by
more formal path planning methods"): a wavefront planner's goal-ward direction against the
direction field of Figure 8 (figures.direction_field), point by point.

The planner: the world's occupancy grid (dark pixels occupied, as arena-server reads the map),
obstacles grown by the robot's half footprint, a goal-distance field by Dijkstra from the goal
zone's free cells over 16 neighbour moves (8 king moves and 8 knight moves, none cutting an
occupied cell; within 2% of Euclidean distance in open space), and its direction of descent by
central differences (one-sided next to obstacles).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

# (dx, dy, cells the move passes besides its ends)
_MOVES = [(1, 0, ()), (-1, 0, ()), (0, 1, ()), (0, -1, ()),
          (1, 1, ((1, 0), (0, 1))), (1, -1, ((1, 0), (0, -1))), (-1, 1, ((-1, 0), (0, 1))),
          (-1, -1, ((-1, 0), (0, -1)))]
for _sx in (1, -1):
    for _sy in (1, -1):
        _MOVES.append((2 * _sx, _sy, ((_sx, 0), (_sx, _sy))))
        _MOVES.append((_sx, 2 * _sy, ((0, _sy), (_sx, _sy))))


def occupancy_from_image(img: np.ndarray) -> np.ndarray:
    """Occupied cells (True), row 0 at the bottom (+y up), from an image whose top row is +y;
    below mid-grey is occupied, as the server reads a plain bitmap."""
    grey = img if img.ndim == 2 else img[..., :3].mean(axis=2)
    grey = grey.astype(float) / (1.0 if grey.dtype.kind == "f" else 255.0)
    return (grey < 0.5)[::-1, :]


def inflate(occ: np.ndarray, radius_cells: float) -> np.ndarray:
    """Grows the obstacles by a disc of radius_cells (the robot's configuration space)."""
    if radius_cells <= 0:
        return occ.copy()
    r = int(math.ceil(radius_cells))
    out = occ.copy()
    h, w = occ.shape
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            if dx * dx + dy * dy > radius_cells * radius_cells:
                continue
            src = occ[max(0, -dy):h - max(0, dy), max(0, -dx):w - max(0, dx)]
            out[max(0, dy):h - max(0, -dy), max(0, dx):w - max(0, -dx)] |= src
    return out


def goal_distance(occ: np.ndarray, goal: np.ndarray, resolution_m: float) -> np.ndarray:
    """Shortest path length (m) from each free cell to the nearest free goal cell; inf where
    occupied or cut off."""
    h, w = occ.shape
    free = ~occ
    idx = np.arange(h * w).reshape(h, w)
    rows, cols, costs = [], [], []
    for dx, dy, via in _MOVES:
        # a move from (x, y) needs its end and the cells it passes free
        ok = free & _shifted(free, dx, dy)
        for vx, vy in via:
            ok &= _shifted(free, vx, vy)
        src = idx[ok]
        dst = src + dy * w + dx
        rows.append(src)
        cols.append(dst)
        costs.append(np.full(src.shape, resolution_m * math.hypot(dx, dy)))
    graph = coo_matrix((np.concatenate(costs), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(h * w, h * w)).tocsr()
    sources = idx[goal & free]
    if sources.size == 0:
        return np.full((h, w), np.inf)
    d = dijkstra(graph, directed=True, indices=sources, min_only=True)
    return d.reshape(h, w)


def _shifted(a: np.ndarray, dx: int, dy: int) -> np.ndarray:
    """s[y, x] = a[y + dy, x + dx], False outside."""
    h, w = a.shape
    s = np.zeros_like(a)
    s[max(0, -dy):h - max(0, dy), max(0, -dx):w - max(0, dx)] = \
        a[max(0, dy):h - max(0, -dy), max(0, dx):w - max(0, -dx)]
    return s


def descent_direction(dist: np.ndarray) -> np.ndarray:
    """The planner's goal-ward heading (rad) per cell: the negative gradient of dist by central
    differences, one-sided where a neighbour is not reachable; nan where there is none."""
    finite = np.isfinite(dist)
    d = np.where(finite, dist, np.nan)

    def derivative(axis):
        fwd = np.roll(d, -1, axis=axis)
        back = np.roll(d, 1, axis=axis)
        # np.roll wraps: the wrapped edge row or column has no neighbour there
        if axis == 0:
            fwd[-1, :] = np.nan
            back[0, :] = np.nan
        else:
            fwd[:, -1] = np.nan
            back[:, 0] = np.nan
        central = (fwd - back) / 2.0
        return np.where(np.isfinite(central), central,
                        np.where(np.isfinite(fwd), fwd - d, np.where(np.isfinite(back), d - back, 0.0)))

    gx, gy = derivative(1), derivative(0)
    heading = np.arctan2(-gy, -gx)
    stuck = ~finite | ((gx == 0) & (gy == 0))
    return np.where(stuck, np.nan, heading)


def wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def compare_fields(X, Y, U, V, heading: np.ndarray, origin, resolution_m: float) -> np.ndarray:
    """Angular error (rad, 0..pi) between the direction field's vectors (U, V) at (X, Y) and the
    planner's heading in the cell under each point; nan where the planner has none."""
    col = np.floor((np.asarray(X) - origin[0]) / resolution_m).astype(int)
    row = np.floor((np.asarray(Y) - origin[1]) / resolution_m).astype(int)
    h, w = heading.shape
    inside = (col >= 0) & (col < w) & (row >= 0) & (row < h)
    planner = np.full(len(col), np.nan)
    planner[inside] = heading[row[inside], col[inside]]
    return np.abs(wrap(np.arctan2(V, U) - planner))


def summarize(errors: np.ndarray) -> dict:
    """Mean, median and 90th percentile (degrees) of the finite errors, and their count."""
    e = np.degrees(errors[np.isfinite(errors)])
    if e.size == 0:
        return {"points": 0, "mean_deg": None, "median_deg": None, "p90_deg": None}
    return {"points": int(e.size), "mean_deg": float(e.mean()), "median_deg": float(np.median(e)),
            "p90_deg": float(np.percentile(e, 90))}
