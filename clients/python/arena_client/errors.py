"""Error codes of the Arena protocol (PROTOCOL.md section 13) and the exceptions of this package."""
from __future__ import annotations

import enum
from typing import Optional


class ErrorCode(str, enum.Enum):
    """The protocol's error codes, by wire spelling; a code this build does not know reads as INTERNAL."""

    MALFORMED_JSON = "malformed_json"
    UNKNOWN_TYPE = "unknown_type"
    MISSING_FIELD = "missing_field"
    BAD_FIELD = "bad_field"
    LINE_TOO_LONG = "line_too_long"
    VERSION_MISMATCH = "version_mismatch"
    NO_SUCH_ROBOT = "no_such_robot"
    ROBOT_TAKEN = "robot_taken"
    NOT_JOINED = "not_joined"
    ALREADY_JOINED = "already_joined"
    NOT_OWNER = "not_owner"
    RATE_LIMITED = "rate_limited"
    SERVER_FULL = "server_full"
    STALE_TICK = "stale_tick"
    ROBOT_FAILED = "robot_failed"
    INTERNAL = "internal"

    @classmethod
    def parse(cls, text: str) -> "ErrorCode":
        """Returns the code spelled `text`, or INTERNAL for a code from a newer peer (section 1)."""
        try:
            return cls(text)
        except ValueError:
            return cls.INTERNAL

    def __str__(self) -> str:  # the wire spelling, e.g. in messages
        return self.value


class ArenaError(Exception):
    """Base class of every exception this package raises."""


class DecodeError(ArenaError):
    """A line or datagram that does not decode: `code` is the protocol error code, `message` names the field.

    Decoders raise it; e.g. ``DecodeError(ErrorCode.BAD_FIELD, "demand.speed_mps: expected a number, got string")``.
    """

    def __init__(self, code: ErrorCode, message: str):
        super().__init__(f"{code.value}: {message}")
        self.code = code
        self.message = message


class ClientError(ArenaError):
    """A failure talking to the server.

    `code` is the protocol error code when the server sent an ``error`` (or when one of its lines did not decode),
    and None for transport failures (cannot connect, connection closed during the handshake, timeouts).
    `robot` is the robot the server blamed, if any; `fatal` tells whether the server closed the session.
    """

    def __init__(self, code: Optional[ErrorCode], message: str, robot: Optional[int] = None, fatal: bool = True):
        super().__init__(message if code is None else f"{message} [{code.value}]")
        self.code = code
        self.message = message
        self.robot = robot
        self.fatal = fatal
