"""The paper's three controllers (section 5.1, Figure 2), composed from the basis behaviours:

- Random:   RandomWalk alone.
- Directed: FollowHeading + SteerToAvoid + Frustration, toward the goal zone's centre (home when loaded) from the
  landmark sensor; no position estimate needed.
- Ant:      as Directed, but the desired heading is the circular mean of the global crumbs near the position
  estimate (its opposite when loaded); none near: RandomWalk.

A twin of clients/cpp/controllers/controller.{h,cpp}: same parameters, same decisions, same report keys.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence

from ..messages import SONAR_BEAMS, SONAR_MAX_RANGE_M, Crumb, CrumbDatagram, Sensor
from .behaviours import (Command, FollowHeading, Frustration, FrustrationParams, MotionParams, Percept, RandomWalk,
                         SteerToAvoid, wrap)
from .crumbs import GlobalCrumbs


class Kind(enum.Enum):
    """Which of the paper's controllers."""

    RANDOM = "random"
    DIRECTED = "directed"
    ANT = "ant"


def parse_kind(name: str) -> Kind:
    """Parses "random", "directed" or "ant"; raises ValueError."""
    try:
        return Kind(name)
    except ValueError:
        raise ValueError(f"unknown controller type '{name}' (random, directed, ant)") from None


@dataclass
class AntParams:
    """Ant parameters (defaults as in the C++ AntParams)."""

    crumb_interval_s: float = 0.5  # drop a crumb this often (ours: the paper says "regular intervals")
    radius_m: float = 2.0  # crumbs within this of the position estimate count (ours)
    lifetime_s: float = 20.0  # a crumb lives this long on the global list (the paper's 20 s)
    # the lifetime counts from the crumb's arrival on the global list (the paper: it "stays on the global crumb
    # list"), or, with this set, from when it was dropped (its timestamp)
    lifetime_from_drop: bool = False
    # an announcement carries the crumbs of the last this many seconds of path (ours: so that the copies a lockstep
    # demand carries fit in one 64 KB line; 300 s = 600 crumbs at 0.5 s); 0: the complete private list, as the paper
    announce_span_s: float = 300.0


@dataclass
class ControllerParams:
    """All parameters of a controller."""

    motion: MotionParams = field(default_factory=MotionParams)
    frustration: FrustrationParams = field(default_factory=FrustrationParams)
    ant: AntParams = field(default_factory=AntParams)


@dataclass
class ControllerStats:
    """Time shares for the paper's Figure 7: RandomWalk split by why it ran."""

    ticks: int = 0
    random_walk_ticks: int = 0  # all ticks in RandomWalk
    frustration_ticks: int = 0  # ... because Frustration latched it
    no_crumb_ticks: int = 0  # ... because no crumb was near (Ant)
    crumbs_dropped: int = 0
    announcements: int = 0  # private lists broadcast
    crumbs_announced: int = 0  # crumbs in them
    crumbs_received: int = 0


@dataclass
class Output:
    """One step's result: the command, and the private crumb list to broadcast now (empty: nothing)."""

    command: Command
    announce: List[Crumb] = field(default_factory=list)


class Controller:
    """One robot's brain: ``step(sensor, received)`` applies the crumbs received for this tick, then decides.

    `seed` is the robot's seed, ``seed * 1000003 + robot_id`` as arena-controller computes it.
    """

    def __init__(self, kind: Kind, params: ControllerParams, seed: int):
        self.kind = kind
        self.p = params
        self.random_walk = RandomWalk(params.motion, seed)
        self.follow = FollowHeading(params.motion)
        self.avoid = SteerToAvoid(params.motion)
        self.frustration = Frustration(params.frustration)
        self.global_crumbs = GlobalCrumbs(params.ant.lifetime_s, params.ant.lifetime_from_drop)
        self.private: List[Crumb] = []
        self.last_drop_s: Optional[float] = None
        self.was_loaded: Optional[bool] = None
        self.walking = False  # RandomWalk had control last tick
        self.stats = ControllerStats()

    def step(self, s: Sensor, received: Sequence[CrumbDatagram] = ()) -> Output:
        """One step: apply the crumbs received for this tick (in order), then decide."""
        out = Output(Command())
        heading = s.heading_rad if s.heading_rad is not None else 0.0
        speed = s.speed_mps if s.speed_mps is not None else 0.0
        sonar = list(s.sonar_m) if s.sonar_m is not None else [SONAR_MAX_RANGE_M] * SONAR_BEAMS
        percept = Percept(time_s=s.time_s, heading_rad=heading, speed_mps=speed, sonar_m=sonar)
        self.stats.ticks += 1
        kind = self.kind

        if kind is Kind.ANT:
            # every robot, the sender included, adds announced crumbs to its global list
            for d in received:
                self.global_crumbs.add(d.crumbs, s.time_s)
                self.stats.crumbs_received += len(d.crumbs)
            self.global_crumbs.expire(s.time_s)
            x = s.position_m[0] if s.position_m is not None else 0.0
            y = s.position_m[1] if s.position_m is not None else 0.0
            # crumb dropping at regular intervals; crumbs always point goal-ward, so those dropped on the way home
            # are stored reversed (followers reverse them again when loaded).  The trip a crumb belongs to is the
            # one that ends on this tick when the loaded flag flips.
            homeward = self.was_loaded if self.was_loaded is not None else s.loaded
            if self.last_drop_s is None or s.time_s - self.last_drop_s >= self.p.ant.crumb_interval_s - 1e-9:
                h = wrap(heading + math.pi) if homeward else heading
                self.private.append(Crumb(x, y, h, s.time_s))
                self.last_drop_s = s.time_s
                self.stats.crumbs_dropped += 1
            # on reaching the goal (loaded turns on) or home (loaded turns off): announce and clear
            if self.was_loaded is not None and self.was_loaded != s.loaded and self.private:
                span = self.p.ant.announce_span_s
                oldest = s.time_s - span + 1e-6
                out.announce = [c for c in self.private if c.time_s > oldest] if span > 0 else self.private
                self.private = []
                self.stats.announcements += 1
                self.stats.crumbs_announced += len(out.announce)
        self.was_loaded = s.loaded

        # which behaviour has control
        walk = kind is Kind.RANDOM
        frustrated = False
        desired: Optional[float] = None
        if not walk:
            frustrated = self.frustration.update(s.time_s, percept.speed_mps)
            if kind is Kind.DIRECTED:
                bearing = s.home_bearing_rad if s.loaded else s.goal_bearing_rad
                if bearing is not None:
                    desired = wrap(percept.heading_rad + bearing)
            elif s.position_m is not None:
                mean = self.global_crumbs.mean_heading_near(s.position_m[0], s.position_m[1], self.p.ant.radius_m)
                if mean is not None:
                    desired = wrap(mean + math.pi) if s.loaded else mean
            walk = frustrated or desired is None
        if walk:
            if not self.walking:
                self.random_walk.reset()
            out.command = self.random_walk.step(percept)
            self.stats.random_walk_ticks += 1
            if frustrated:
                self.stats.frustration_ticks += 1
            elif kind is Kind.ANT:
                self.stats.no_crumb_ticks += 1
        else:
            out.command = self.avoid.apply(percept, self.follow.step(percept, desired))
        self.walking = walk
        return out

    def report(self) -> Dict[str, float]:
        """The statistics as report values (fractions of ticks and counts), the C++ Report()'s keys."""
        st = self.stats
        ticks = float(max(1, st.ticks))
        return {"ticks": float(st.ticks),
                "random_walk_fraction": st.random_walk_ticks / ticks,
                "random_walk_frustration_fraction": st.frustration_ticks / ticks,
                "random_walk_no_crumbs_fraction": st.no_crumb_ticks / ticks,
                "crumbs_dropped": float(st.crumbs_dropped),
                "announcements": float(st.announcements),
                "crumbs_announced": float(st.crumbs_announced),
                "crumbs_received": float(st.crumbs_received),
                "global_crumbs": float(len(self.global_crumbs))}

    @property
    def global_crumb_count(self) -> int:
        """Crumbs on the global list."""
        return len(self.global_crumbs)
