"""Crumb lists (paper, section 4): the global list of crumbs announced by every robot, which evaporate after a
lifetime, and the circular mean of headings.  A twin of clients/cpp/controllers/crumbs.{h,cpp}."""
from __future__ import annotations

import math
from typing import Iterable, List, Optional, Sequence, Tuple

from ..messages import Crumb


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
        self._crumbs: List[Tuple[Crumb, float]] = []  # (crumb, expires_s), in order of arrival
        self._first_live = 0

    def add(self, crumbs: Iterable[Crumb], now_s: float) -> None:
        """Adds received crumbs at simulated time `now_s`."""
        if self.from_drop:
            self._crumbs.extend((c, c.time_s + self.lifetime_s) for c in crumbs)
            return
        expires = now_s + self.lifetime_s
        for c in crumbs:
            self._crumbs.append((c, expires))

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

    def mean_heading_near(self, x_m: float, y_m: float, radius_m: float) -> Optional[float]:
        """Circular mean heading of the live crumbs within `radius_m` of (x, y), if any."""
        sx = 0.0
        sy = 0.0
        n = 0
        r2 = radius_m * radius_m
        cos, sin = math.cos, math.sin
        crumbs = self._crumbs
        for i in range(self._first_live, len(crumbs)):
            c, expires = crumbs[i]
            if expires <= self._now_s:  # from_drop: an expired crumb behind a live one
                continue
            dx = c[0] - x_m
            dy = c[1] - y_m
            if dx * dx + dy * dy > r2:
                continue
            h = c[2]
            sx += cos(h)
            sy += sin(h)
            n += 1
        if n == 0 or math.hypot(sx, sy) < 1e-9 * n:
            return None
        return math.atan2(sy, sx)

    def live(self) -> List[Crumb]:
        """The crumbs alive at the last expire(), in order of arrival."""
        return [c for c, e in self._crumbs[self._first_live:] if e > self._now_s]

    def __len__(self) -> int:
        """How many crumbs the list holds (as the C++ size(): including expired ones not yet compacted)."""
        return len(self._crumbs)
