"""Every message of the Arena wire protocol 1.2 as a dataclass whose fields carry the wire names (PROTOCOL.md).

Units are SI and radians; angles are counter-clockwise (left) positive.  Optional wire fields are ``None`` when
absent (a JSON ``null`` means the same).  ``to_wire()`` gives the message as a JSON-ready dict in the field order
of the C++ encoder.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, NamedTuple, Optional, Tuple, Union

from .errors import ErrorCode

# the shared constants below are copies of protocol/constants.json; tests/python/test_constants.py keeps them equal
VERSION = "1.3"
"""The protocol version this package speaks, as sent in ``join``."""
VERSION_MAJOR = 1
VERSION_MINOR = 3
MAX_LINE_BYTES = 65536
"""Longest line, in bytes, excluding the terminating "\\n" (or "\\r\\n")."""
MAX_DATAGRAM_BYTES = 1400
CRUMB_KEY_BYTES = 32  # welcome's crumb_key is their 64 hex digits
MAC_FIELD_BYTES = 73  # ',"mac":"' + 64 hex digits + '"', inserted before a datagram's closing brace
MAX_UNSIGNED_DATAGRAM_BYTES = MAX_DATAGRAM_BYTES - MAC_FIELD_BYTES  # senders chunk to this
"""Largest crumb datagram, in bytes of JSON text, that senders produce and receivers accept."""
DATAGRAM_VERSION = 1
"""Version of the datagram format, sent as "v"."""
SONAR_BEAMS = 7
SONAR_ANGLES_DEG = (-90.0, -30.0, -15.0, 0.0, 15.0, 30.0, 90.0)
"""Sonar beam directions relative to the heading, degrees, left positive (index 0 is the right-hand beam)."""
LASER_BEAMS = 361
"""Laser beams per scan: beam i points at LASER_FIRST_DEG + i LASER_STEP_DEG degrees."""
LASER_FIRST_DEG = -90.0
LASER_STEP_DEG = 0.5
REGION_COUNT = 8
SONAR_MIN_RANGE_M = 0.5
SONAR_MAX_RANGE_M = 5.0
LASER_MAX_RANGE_M = 8.0
TICK_S = 0.1
"""Default simulated time per tick, seconds."""
SLOW_SENSOR_PERIOD_TICKS = 2
"""The laser and the region detectors read every this many ticks."""
MODES = ("lockstep", "realtime")

DatagramId = Tuple[int, int]
"""Names one crumb datagram: (sender, seq); tuples order by sender, then seq (the canonical order)."""


class Crumb(NamedTuple):
    """One landmark in localization space (paper, section 4): a pose estimate and when it was recorded."""

    x_m: float
    y_m: float
    heading_rad: float
    time_s: float


@dataclass
class CrumbDatagram:
    """One crumb datagram: chunk `part` of the `parts` chunks of a robot's announced crumb list."""

    run: str
    sender: int
    seq: int
    part: int = 0
    parts: int = 1
    crumbs: List[Crumb] = field(default_factory=list)
    type: str = "crumbs"
    v: int = DATAGRAM_VERSION

    @property
    def id(self) -> DatagramId:
        """(sender, seq)."""
        return (self.sender, self.seq)

    def to_wire(self) -> Dict[str, Any]:
        return {"type": "crumbs", "v": DATAGRAM_VERSION, "run": self.run, "sender": self.sender, "seq": self.seq,
                "part": self.part, "parts": self.parts, "crumbs": [list(c) for c in self.crumbs]}


# server -> client

@dataclass
class Hello:
    """First line the server sends on every connection."""

    protocol: str
    server: str
    capabilities: List[str]
    mode: str
    tick_s: float
    robots: int
    free_robots: List[int]
    crumb_port: int
    crumb_address: str
    run: str
    max_line_bytes: int = MAX_LINE_BYTES
    type: str = "hello"

    def to_wire(self) -> Dict[str, Any]:
        return {"type": "hello", "protocol": self.protocol, "server": self.server,
                "capabilities": list(self.capabilities), "mode": self.mode, "tick_s": float(self.tick_s),
                "robots": self.robots, "free_robots": list(self.free_robots), "crumb_port": self.crumb_port,
                "crumb_address": self.crumb_address, "run": self.run, "max_line_bytes": self.max_line_bytes}


@dataclass
class Welcome:
    """Answer to a successful join: the robots this connection drives, ascending."""

    robots: List[int]
    mode: str
    tick: int
    run: str
    deadline_s: float
    crumb_key: str = ""  # 64 hex digits that sign crumb datagrams (PROTOCOL.md section 9); "" when absent
    type: str = "welcome"

    def to_wire(self) -> Dict[str, Any]:
        w = {"type": "welcome", "robots": list(self.robots), "mode": self.mode, "tick": self.tick,
             "run": self.run, "deadline_s": float(self.deadline_s)}
        if self.crumb_key:
            w["crumb_key"] = self.crumb_key
        return w


@dataclass
class Sensor:
    """One robot's readings for one tick; None fields are sensors the robot lacks or that did not update."""

    robot: int
    tick: int
    time_s: float
    loaded: bool = False
    stalled: bool = False
    deliveries: int = 0
    failed: bool = False  # the robot has failed (since 1.2; on the wire only when true): demands are refused
    position_m: Optional[List[float]] = None  # the robot's estimate [x, y], metres
    heading_rad: Optional[float] = None  # compass, (-pi, pi], 0 = +x
    speed_mps: Optional[float] = None
    turn_rate_radps: Optional[float] = None
    sonar_m: Optional[List[float]] = None  # 7 ranges at SONAR_ANGLES_DEG
    laser_m: Optional[List[float]] = None  # 361 ranges, even ticks only
    regions: Optional[List[bool]] = None  # 8 flags, even ticks only
    home_bearing_rad: Optional[float] = None
    goal_bearing_rad: Optional[float] = None
    crumbs_due: Optional[List[DatagramId]] = None  # lockstep: datagrams to apply first, canonical order
    type: str = "sensor"

    def to_wire(self) -> Dict[str, Any]:
        w: Dict[str, Any] = {"type": "sensor", "robot": self.robot, "tick": self.tick, "time_s": float(self.time_s)}
        for key in ("position_m", "heading_rad", "speed_mps", "turn_rate_radps", "sonar_m", "laser_m", "regions",
                    "home_bearing_rad", "goal_bearing_rad"):
            value = getattr(self, key)
            if value is not None:
                if key == "regions":
                    w[key] = [bool(v) for v in value]
                elif isinstance(value, (list, tuple)):
                    w[key] = [float(v) for v in value]
                else:
                    w[key] = float(value)
        w["loaded"] = bool(self.loaded)
        w["stalled"] = bool(self.stalled)
        w["deliveries"] = self.deliveries
        if self.failed:
            w["failed"] = True
        if self.crumbs_due is not None:
            w["crumbs_due"] = [[s, q] for s, q in self.crumbs_due]
        return w


@dataclass
class Error:
    """A typed error from the server; when `fatal` the server closes the session after sending it."""

    code: ErrorCode
    message: str
    fatal: bool
    robot: Optional[int] = None
    type: str = "error"

    def to_wire(self) -> Dict[str, Any]:
        w: Dict[str, Any] = {"type": "error", "code": ErrorCode(self.code).value, "message": self.message}
        if self.robot is not None:
            w["robot"] = self.robot
        w["fatal"] = bool(self.fatal)
        return w


@dataclass
class Datagrams:
    """Answer to fetch: the requested datagrams the server holds, in the order of the request."""

    items: List[CrumbDatagram] = field(default_factory=list)
    type: str = "datagrams"

    def to_wire(self) -> Dict[str, Any]:
        return {"type": "datagrams", "items": [d.to_wire() for d in self.items]}


@dataclass
class End:
    """The run is over after `tick`; the server closes the session after this.  Any reason string is valid."""

    reason: str
    tick: int
    type: str = "end"

    def to_wire(self) -> Dict[str, Any]:
        return {"type": "end", "reason": self.reason, "tick": self.tick}


# client -> server

@dataclass
class Join:
    """Claims robots: the listed ids, or the `count` lowest free ids (exactly one of the two is set)."""

    protocol: str = VERSION
    name: str = ""
    robots: Optional[List[int]] = None
    count: Optional[int] = None
    type: str = "join"

    def to_wire(self) -> Dict[str, Any]:
        w: Dict[str, Any] = {"type": "join", "protocol": self.protocol, "name": self.name}
        if self.robots is not None:
            w["robots"] = list(self.robots)
        if self.count is not None:
            w["count"] = self.count
        return w


@dataclass
class Demand:
    """Speed and turn-rate demand for one robot, answering the sensor message of `tick`."""

    robot: int
    tick: int
    speed_mps: float
    turn_rate_radps: float
    crumbs: Optional[List[CrumbDatagram]] = None  # lockstep: datagrams broadcast while handling `tick`
    type: str = "demand"

    def to_wire(self) -> Dict[str, Any]:
        w: Dict[str, Any] = {"type": "demand", "robot": self.robot, "tick": self.tick,
                             "speed_mps": float(self.speed_mps), "turn_rate_radps": float(self.turn_rate_radps)}
        if self.crumbs is not None:
            w["crumbs"] = [d.to_wire() for d in self.crumbs]
        return w


@dataclass
class Fetch:
    """Asks the server for crumb datagrams the crumb channel lost (lockstep)."""

    ids: List[DatagramId] = field(default_factory=list)
    type: str = "fetch"

    def to_wire(self) -> Dict[str, Any]:
        return {"type": "fetch", "ids": [[s, q] for s, q in self.ids]}


@dataclass
class Report:
    """Controller statistics (finite numbers by name) that the server copies into its metrics."""

    robot: int
    values: Dict[str, float] = field(default_factory=dict)
    type: str = "report"

    def to_wire(self) -> Dict[str, Any]:
        # sorted by name, as the C++ encoder (a std::map) writes them
        return {"type": "report", "robot": self.robot,
                "values": {k: float(self.values[k]) for k in sorted(self.values)}}


@dataclass
class Bye:
    """Clean goodbye; the server closes the connection without a reply."""

    type: str = "bye"

    def to_wire(self) -> Dict[str, Any]:
        return {"type": "bye"}


ServerMessage = Union[Hello, Welcome, Sensor, Error, Datagrams, End]
ClientMessage = Union[Join, Demand, Fetch, Report, Bye]


def parse_version(text: str) -> Optional[Tuple[int, int]]:
    """Parses "MAJOR.MINOR" (1 to 9 decimal digits each); None when the text is not of that form."""
    major, dot, minor = text.partition(".")
    if not dot:
        return None
    for part in (major, minor):
        if not part or len(part) > 9 or not all("0" <= c <= "9" for c in part):
            return None
    return int(major), int(minor)
