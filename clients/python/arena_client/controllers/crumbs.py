"""Crumb lists (paper, section 4): the global list of crumbs announced by every robot, which evaporate after a
lifetime, and the circular mean of headings.  A twin of clients/cpp/controllers/crumbs.{h,cpp}."""
from __future__ import annotations

import math
from bisect import bisect_left
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from ..messages import Crumb

_CELL_M = 2.0  # the grid's cell (ours): the Ant's 2 m radius covers 3 x 3 cells
_FAR_M = 1e9  # beyond this a coordinate has no cell
_MAX_CELLS = 64  # a query covering more cells scans the whole list instead


def _cell_of(v: float) -> Optional[int]:
    return math.floor(v / _CELL_M) if abs(v) < _FAR_M else None


def circular_mean(headings_rad: Sequence[float]) -> Optional[float]:
    """Circular mean of headings (radians): the direction of the sum of unit vectors; None when there are none or
    they cancel out.  (The mean of 179 and -179 degrees is 180, not 0.)"""
    sx = 0.0
    sy = 0.0
    for h in headings_rad:
        sx += math.cos(h)
        sy += math.sin(h)
    if math.hypot(sx, sy) < 1e-9 * max(1, len(headings_rad)):
        return None
    return math.atan2(sy, sx)


class GlobalCrumbs:
    """The global crumb list: crumbs live `lifetime_s` (simulated seconds) after they were received (or, from_drop,
    after they were dropped: their own timestamp)."""

    def __init__(self, lifetime_s: float, from_drop: bool = False):
        self.lifetime_s = lifetime_s
        self.from_drop = from_drop
        self._now_s = -1e300  # the last expire(): from_drop expiries are not in arrival order
        # (crumb, expires_s, cos and sin of its heading), in order of arrival
        self._crumbs: List[Tuple[Crumb, float, float, float]] = []
        self._first_live = 0
        # The crumbs by cell of a grid: each cell holds its crumbs' indices into _crumbs in order of arrival, so that
        # a query reads the cells its radius covers, sorts their indices, and sums the same crumbs in the same order as
        # a scan of the whole list: the same mean, bit for bit.  Crumbs at coordinates beyond _FAR_M (or not finite)
        # are in _far, which every query reads.  (The C++ twin scans: there a crumb's test costs less than a cell's
        # lookup, here 50-100 times more.)
        self._cells: Dict[Tuple[int, int], List[int]] = {}
        self._far: List[int] = []

    def add(self, crumbs: Iterable[Crumb], now_s: float) -> None:
        """Adds received crumbs at simulated time `now_s`."""
        for c in crumbs:
            expires = (c.time_s if self.from_drop else now_s) + self.lifetime_s
            h = c.heading_rad
            finite = math.isfinite(h)  # math.cos(inf) raises, where the C++ twin's std::cos gives NaN
            self._crumbs.append((c, expires, math.cos(h) if finite else math.nan, math.sin(h) if finite else math.nan))
            self._index(len(self._crumbs) - 1)

    def _index(self, i: int) -> None:
        c = self._crumbs[i][0]
        cx, cy = _cell_of(c[0]), _cell_of(c[1])
        if cx is None or cy is None:
            self._far.append(i)
        else:
            self._cells.setdefault((cx, cy), []).append(i)

    def expire(self, now_s: float) -> None:
        """Drops the crumbs older than the lifetime."""
        self._now_s = now_s
        crumbs = self._crumbs
        while self._first_live < len(crumbs) and crumbs[self._first_live][1] <= now_s:
            self._first_live += 1
        # compact now and then so the list does not grow without bound
        if self._first_live > 1024 and self._first_live * 2 > len(crumbs):
            del crumbs[: self._first_live]
            self._first_live = 0
            self._cells.clear()
            self._far.clear()
            for i in range(len(crumbs)):
                self._index(i)

    def mean_heading_near(self, x_m: float, y_m: float, radius_m: float) -> Optional[float]:
        """Circular mean heading of the live crumbs within `radius_m` of (x, y), if any."""
        sx = 0.0
        sy = 0.0
        n = 0
        r2 = radius_m * radius_m
        crumbs = self._crumbs
        first = self._first_live
        # the cells within the radius, widened far beyond the distance test's rounding, so that they hold every crumb
        # the test takes
        reach = abs(radius_m) + 1e-9 * (1 + abs(x_m) + abs(y_m) + abs(radius_m))
        x0, x1, y0, y1 = _cell_of(x_m - reach), _cell_of(x_m + reach), _cell_of(y_m - reach), _cell_of(y_m + reach)
        found: Iterable[int]
        if x0 is None or x1 is None or y0 is None or y1 is None or (x1 - x0 + 1) * (y1 - y0 + 1) > _MAX_CELLS:
            found = range(first, len(crumbs))
        else:
            indices: List[int] = []
            cells = self._cells
            for cx in range(x0, x1 + 1):
                for cy in range(y0, y1 + 1):
                    cell = cells.get((cx, cy))
                    if cell:
                        indices.extend(cell[bisect_left(cell, first):])
            indices.extend(self._far[bisect_left(self._far, first):])
            indices.sort()
            found = indices
        for i in found:
            c, expires, cos_h, sin_h = crumbs[i]
            if expires <= self._now_s:  # from_drop: an expired crumb behind a live one
                continue
            dx = c[0] - x_m
            dy = c[1] - y_m
            if dx * dx + dy * dy > r2:
                continue
            sx += cos_h
            sy += sin_h
            n += 1
        if n == 0 or math.hypot(sx, sy) < 1e-9 * n:
            return None
        return math.atan2(sy, sx)

    def live(self) -> List[Crumb]:
        """The crumbs alive at the last expire(), in order of arrival."""
        return [c for c, e, _, _ in self._crumbs[self._first_live:] if e > self._now_s]

    def __len__(self) -> int:
        """How many crumbs the list holds (as the C++ size(): including expired ones not yet compacted)."""
        return len(self._crumbs)
