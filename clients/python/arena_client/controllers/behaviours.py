"""The four basis behaviours of the paper (section 5.1), each turning the latest readings into a Command.

A line-by-line twin of clients/cpp/controllers/behaviours.{h,cpp}: the same parameters and defaults, the same
decisions, the same floating-point operations in the same order.  Time is simulated time from the sensor
messages, so lockstep runs repeat exactly.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional

from ..messages import SONAR_BEAMS
from ..rng import Rng

RANDOM_WALK_STREAM = 0x52574B
"""The Rng stream id of RandomWalk ("RWK")."""


@dataclass
class Command:
    """A (speed, turn rate) demand: m/s forward, rad/s left positive."""

    speed_mps: float = 0.0
    turn_rate_radps: float = 0.0


def wrap(a: float) -> float:
    """Wraps an angle into (-pi, pi]."""
    a = math.remainder(a, 2.0 * math.pi)
    return a + 2.0 * math.pi if a <= -math.pi else a


@dataclass
class Percept:
    """What the behaviours read: the parts of a sensor message they use."""

    time_s: float = 0.0
    heading_rad: float = 0.0  # compass
    speed_mps: float = 0.0  # measured forward speed
    sonar_m: List[float] = field(default_factory=lambda: [0.0] * SONAR_BEAMS)  # -90, -30, -15, 0, 15, 30, 90 deg


@dataclass
class MotionParams:
    """Motion parameters shared by the behaviours (defaults as in the C++ MotionParams)."""

    cruise_speed_mps: float = 4.0  # forward speed when the way is clear
    max_turn_radps: float = 5.0  # fastest turn the behaviours ask for
    heading_tolerance_rad: float = 0.25  # FollowHeading: turn in place above this error
    heading_gain: float = 3.0  # FollowHeading: turn rate per radian of error
    obstacle_near_m: float = 1.0  # RandomWalk: an obstacle this close in front is "nearby"
    avoid_range_m: float = 1.5  # SteerToAvoid: obstacles within this on a side steer away
    side_range_m: float = 0.7  # SteerToAvoid: the +-90 deg beams' range for "to the side"
    stop_range_m: float = 0.8  # SteerToAvoid: stop for an obstacle this close in front
    avoid_turn_radps: float = 2.5  # SteerToAvoid: turn rate away from an obstacle
    avoid_speed_fraction: float = 0.5  # SteerToAvoid: steer at this fraction of cruise speed
    steer_stop: bool = False  # SteerToAvoid: stop while steering (the paper's words, 5.1)


def front_range(s: Percept) -> float:
    """The nearest reading of the front fan: -30, -15, 0, 15, 30 degrees."""
    return min(s.sonar_m[1:6])


class RandomWalk:
    """RandomWalk: if there is an obstacle nearby, turn (in place) to a random heading; otherwise move forward."""

    def __init__(self, params: MotionParams, seed: int):
        self.p = params
        self.rng = Rng(seed, RANDOM_WALK_STREAM)
        self.target: Optional[float] = None  # random heading being turned to

    def step(self, s: Percept) -> Command:
        p = self.p
        # an obstacle nearby: pick a random heading, unless already turning to one
        if front_range(s) < p.obstacle_near_m and self.target is None:
            self.target = self.rng.uniform(-math.pi, math.pi)
        if self.target is not None:
            error = wrap(self.target - s.heading_rad)
            if abs(error) > p.heading_tolerance_rad:
                return Command(0.0, math.copysign(p.max_turn_radps, error))
            self.target = None
        return Command(p.cruise_speed_mps, 0.0)

    def reset(self) -> None:
        """Forgets the heading it was turning to (when another behaviour had control)."""
        self.target = None


class FollowHeading:
    """FollowHeading: turn towards the desired heading until the error is small, then move straight forward
    (with a small proportional correction)."""

    def __init__(self, params: MotionParams):
        self.p = params

    def step(self, s: Percept, desired_heading_rad: float) -> Command:
        p = self.p
        error = wrap(desired_heading_rad - s.heading_rad)
        turn = _clamp(p.heading_gain * error, -p.max_turn_radps, p.max_turn_radps)
        if abs(error) > p.heading_tolerance_rad:
            return Command(0.0, turn)
        return Command(p.cruise_speed_mps, turn)


def _clamp(v: float, lo: float, hi: float) -> float:
    # std::clamp
    return lo if v < lo else hi if hi < v else v


class SteerToAvoid:
    """SteerToAvoid: obstacle to the left, steer right; to the right, steer left; close in front, stop.
    Modifies the command of the behaviour below it."""

    def __init__(self, params: MotionParams):
        self.p = params

    def apply(self, s: Percept, c: Command) -> Command:
        p = self.p
        r = s.sonar_m
        c = Command(c.speed_mps, c.turn_rate_radps)
        left_near = min(r[4], r[5])
        right_near = min(r[1], r[2])
        left = left_near < p.avoid_range_m or r[6] < p.side_range_m
        right = right_near < p.avoid_range_m or r[0] < p.side_range_m
        # steering is turning while moving on: past the obstacle, FollowHeading turns back
        if left or right:
            turn_right = left and (not right or left_near < right_near)
            c.turn_rate_radps = (-1.0 if turn_right else 1.0) * p.avoid_turn_radps
            floor = p.avoid_speed_fraction * p.cruise_speed_mps
            c.speed_mps = 0.0 if p.steer_stop else floor if c.speed_mps < floor else c.speed_mps  # std::max
        if r[3] < p.stop_range_m:
            c.speed_mps = 0.0
        return c


@dataclass
class FrustrationParams:
    """Frustration parameters (defaults as in the C++ FrustrationParams)."""

    slow_speed_mps: float = 0.15  # "very low" speed
    patience_s: float = 1.0  # how long slow counts as stuck ("a short time")
    latch_s: float = 3.0  # RandomWalk for this long (the paper's 3 seconds)


class Frustration:
    """Frustration: monitors the speed; when it has been very low for a short time, latches RandomWalk for
    3 seconds."""

    def __init__(self, params: FrustrationParams):
        self.p = params
        self.slow_since: Optional[float] = None
        self.latched_until: Optional[float] = None

    def latched(self, time_s: float) -> bool:
        """True while RandomWalk is latched at `time_s`."""
        return self.latched_until is not None and time_s < self.latched_until

    def update(self, time_s: float, speed_mps: float) -> bool:
        """Feeds one reading; returns True while RandomWalk is latched."""
        p = self.p
        if self.latched(time_s):
            return True
        if self.latched_until is not None:  # the latch just ran out: start watching afresh
            self.latched_until = None
            self.slow_since = None
        if abs(speed_mps) >= p.slow_speed_mps:
            self.slow_since = None
            return False
        if self.slow_since is None:
            self.slow_since = time_s
        if time_s - self.slow_since >= p.patience_s:
            self.latched_until = time_s + p.latch_s
            self.slow_since = None
            return True
        return False
