"""The Python client: connect to arena-server, join, read typed sensor messages, send demands and reports.

Blocking, one thread, plain sockets (a controller is a plain loop), a twin of the C++ ``arena::client::Client``::

    from arena_client import Client

    with Client.connect("127.0.0.1:47000", name="wander") as link:
        while (sensor := link.next_sensor()) is not None:
            link.send_demand(sensor.robot, sensor.tick, 0.4, 0.0)

Reading uses ``recv`` with this module's own line framer, never a buffered file object, so no received line is
lost between calls.
"""
from __future__ import annotations

import re
import select
import socket
import time
from collections import deque
from dataclasses import dataclass
from typing import Deque, Iterable, List, Mapping, Optional, Sequence

from . import codec
from .errors import ClientError, DecodeError, ErrorCode
from .framer import TOO_LONG, LineFramer
from .messages import (Bye, CrumbDatagram, DatagramId, Datagrams, Demand, End, Error, Fetch, Hello, Join, Report,
                       VERSION, Sensor, ServerMessage, Welcome)

_TCP = re.compile(r"tcp=([^ :]+):(\d+)")
_PLAIN = re.compile(r"^([^ :]+):(\d+)$")
_UNIX_FIELD = re.compile(r"(?:^| )unix=(\S+)")
_UNIX = re.compile(r"^(?:unix|shm):(.+)$")


@dataclass
class ServerAddress:
    """Where to find a server."""

    host: str
    port: int
    unix_path: str = ""
    """Non-empty: a Unix-domain socket (PROTOCOL.md, transports)."""

    def __str__(self) -> str:
        return f"unix:{self.unix_path}" if self.unix_path else f"{self.host}:{self.port}"


def parse_address(text: str) -> ServerAddress:
    """Parses "HOST:PORT", "unix:PATH", or the first line arena-server prints (its unix=PATH when it has one,
    else its tcp=HOST:PORT); raises ClientError. "shm:PATH" (the shared-memory transport, which this client
    does not speak) is read as the Unix-domain socket at PATH: the lines go through the socket."""
    u = _UNIX_FIELD.search(text) or _UNIX.match(text.strip())
    if u:
        return ServerAddress("", 0, u.group(1))
    m = _TCP.search(text) or _PLAIN.match(text.strip())
    if not m or int(m.group(2)) > 65535:
        raise ClientError(None, f"not a server address (HOST:PORT): '{text}'")
    return ServerAddress(m.group(1), int(m.group(2)))


class Client:
    """One connection to arena-server, joined: the handshake (hello, join, welcome) is done by the constructor.

    Args:
        host, port: the server's TCP address.
        name: the controller's name, shown in the server's logs and metrics.
        robots: ids to claim; empty or None claims `count` free robots.
        count: how many free robots to claim when `robots` is not given.
        timeout_s: for connecting and for each step of the handshake.

    Raises:
        ClientError: the connection failed (``code`` None), or the server refused (``code`` is the protocol error
            code, e.g. ``ErrorCode.ROBOT_TAKEN`` or ``ErrorCode.VERSION_MISMATCH``).
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 0, name: str = "python-client",
                 robots: Optional[Sequence[int]] = None, count: int = 1, timeout_s: float = 10.0,
                 protocol: str = VERSION, unix_path: str = ""):
        self._framer = LineFramer()
        self._unsent: List[bytes] = []
        self._backlog: Deque[ServerMessage] = deque()
        self.errors: List[Error] = []
        """Non-fatal errors the server sent, oldest first."""
        self.end: Optional[End] = None
        """Why the run ended, once it has."""
        self.ignored: int = 0
        """Server lines of a message type this build does not know (a newer MINOR), skipped."""
        self._sock: Optional[socket.socket] = None
        if unix_path:
            try:
                self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                self._sock.settimeout(timeout_s)
                self._sock.connect(unix_path)
            except OSError as e:
                if self._sock is not None:
                    self._sock.close()
                self._sock = None
                raise ClientError(None, f"cannot connect to unix:{unix_path}: {e.strerror or e}") from None
        else:
            try:
                self._sock = socket.create_connection((host, port), timeout=timeout_s)
            except OSError as e:
                raise ClientError(None, f"cannot connect to {host}:{port}: {e.strerror or e}") from None
            self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._sock.settimeout(None)
        try:
            self._handshake(name, robots, count, timeout_s, protocol)
        except BaseException:
            self.close()
            raise

    @classmethod
    def connect(cls, address: str, **kwargs) -> "Client":
        """Connects to "HOST:PORT" (or an arena-server 'listening' line) and joins; see the class for kwargs."""
        a = parse_address(address)
        return cls(a.host, a.port, unix_path=a.unix_path, **kwargs)

    def _handshake(self, name: str, robots: Optional[Sequence[int]], count: int, timeout_s: float,
                   protocol: str) -> None:
        first = self._read_message(timeout_s)
        if first is None:
            raise ClientError(None, "no hello from the server")
        if isinstance(first, Error):
            raise ClientError(first.code, f"server refused: {first.message}", first.robot, first.fatal)
        if not isinstance(first, Hello):
            raise ClientError(None, "server did not start with hello")
        self.hello: Hello = first
        """The server's hello: mode, tick_s, crumb_port, crumb_address, run, ..."""
        join = Join(protocol=protocol, name=name)
        if robots:
            join.robots = list(robots)
        else:
            join.count = count
        self.send_raw(codec.encode(join))
        while True:
            reply = self._read_message(timeout_s)
            if reply is None:
                raise ClientError(None, "no welcome from the server")
            if isinstance(reply, Welcome):
                self.welcome: Welcome = reply
                """The server's welcome: the robots this connection drives, mode, deadline_s."""
                return
            if isinstance(reply, Error):
                raise ClientError(reply.code, f"join refused: {reply.message}", reply.robot, reply.fatal)
            self._backlog.append(reply)

    # properties

    @property
    def lockstep(self) -> bool:
        """True when the server runs in lockstep mode."""
        return self.welcome.mode == "lockstep"

    @property
    def robots(self) -> List[int]:
        """The ids this connection drives."""
        return list(self.welcome.robots)

    @property
    def closed(self) -> bool:
        """True once the connection is closed (by either side) and every received line has been handed out."""
        return self._sock is None and not self._backlog and not self._framer.has_events()

    # reading

    def _read_message(self, timeout_s: Optional[float]) -> Optional[ServerMessage]:
        deadline = None if timeout_s is None or timeout_s < 0 else time.monotonic() + timeout_s
        while True:
            while True:
                event = self._framer.pop()
                if event is None:
                    break
                kind, line = event
                if kind == TOO_LONG:
                    raise ClientError(ErrorCode.LINE_TOO_LONG, "the server sent an over-long line")
                try:
                    return codec.decode_server(line)
                except DecodeError as e:
                    if e.code == ErrorCode.UNKNOWN_TYPE and e.message.startswith("type:"):
                        # a newer MINOR may add message types: skip them (PROTOCOL.md section 1)
                        self.ignored += 1
                        continue
                    raise ClientError(e.code, f"bad message from the server: {e.message}") from None
            if self._sock is None:
                return None
            if self._unsent:
                self._flush()  # never wait for the server with an answer unsent
            wait = None
            if deadline is not None:
                wait = deadline - time.monotonic()
                if wait < 0:
                    return None
            try:
                ready, _, _ = select.select([self._sock], [], [], wait)
            except InterruptedError:
                continue
            if not ready:
                return None
            try:
                data = self._sock.recv(65536)
            except InterruptedError:
                continue
            except OSError:
                data = b""
            if not data:
                # hand out what is already framed, then report the close
                self._sock.close()
                self._sock = None
                continue
            self._framer.feed(data)

    def next_message(self, timeout_s: Optional[float] = None) -> Optional[ServerMessage]:
        """Blocks for the next server message of any type; None on close or timeout (None waits for ever)."""
        if self._backlog:
            return self._backlog.popleft()
        return self._read_message(timeout_s)

    def next_sensor(self, timeout_s: Optional[float] = None) -> Optional[Sensor]:
        """Blocks for the next sensor message (of any owned robot).

        Returns None when the run ended (see ``end``), the server closed the connection (see ``closed``), or
        `timeout_s` passed.  Non-fatal errors are kept in ``errors``; a fatal error raises ClientError.
        """
        while True:
            message = self.next_message(timeout_s)
            if message is None:
                return None
            if isinstance(message, Sensor):
                return message
            if isinstance(message, Error):
                if message.fatal:
                    raise ClientError(message.code, f"server: {message.message}", message.robot, True)
                self.errors.append(message)
                continue
            if isinstance(message, End):
                self.end = message
                return None

    # writing

    def send_raw(self, line: str) -> None:
        """Sends one raw line (terminator included); raises ClientError when the connection is gone."""
        self._unsent.append(line.encode("utf-8"))
        self._flush()

    def _flush(self) -> None:
        if self._sock is None:
            self._unsent.clear()
            raise ClientError(None, "send: the connection is closed")
        data = b"".join(self._unsent)
        self._unsent.clear()
        try:
            self._sock.sendall(data)
        except OSError as e:
            raise ClientError(None, f"send: {e.strerror or e}") from None

    def send_demand(self, robot: int, tick: int, speed_mps: float, turn_rate_radps: float,
                    crumbs: Sequence[CrumbDatagram] = ()) -> None:
        """Sends a demand answering the sensor message of `tick`; in lockstep, `crumbs` are the datagrams this
        robot broadcast while handling that tick (attached as section 10 asks; ignored in realtime)."""
        demand = Demand(robot=robot, tick=tick, speed_mps=float(speed_mps), turn_rate_radps=float(turn_rate_radps))
        if self.lockstep and crumbs:
            demand.crumbs = list(crumbs)
        # demands (and reports) are written together once no received message is left to handle, or before
        # the client blocks: a connection driving several robots answers a tick in one write
        self._unsent.append(codec.encode(demand).encode("utf-8"))
        if not self._backlog and not self._framer.has_events():
            self._flush()

    def send_report(self, robot: int, values: Mapping[str, float]) -> None:
        """Sends controller statistics (finite numbers by name) for the server's metrics; written with the next
        demand, or before the client blocks."""
        self._unsent.append(codec.encode(Report(robot=robot, values=dict(values))).encode("utf-8"))

    def fetch(self, ids: Iterable[DatagramId], timeout_s: float = 5.0) -> List[CrumbDatagram]:
        """Asks the server for datagrams UDP lost and blocks for the answer; other messages that arrive meanwhile
        are kept, in order, for next_sensor.  Returns [] if no answer came within `timeout_s`."""
        self.send_raw(codec.encode(Fetch(ids=[tuple(i) for i in ids])))
        kept: List[ServerMessage] = []
        result: List[CrumbDatagram] = []
        while True:
            m = self._read_message(timeout_s)
            if m is None:
                break
            if isinstance(m, Datagrams):
                result = m.items
                break
            kept.append(m)
        # messages that overtook the answer stay in order for next_sensor
        for m in reversed(kept):
            self._backlog.appendleft(m)
        return result

    def bye(self) -> None:
        """Says goodbye (the server closes the connection); safe to call more than once."""
        if self._sock is None:
            return
        try:
            self.send_raw(codec.encode(Bye()))
            self._sock.shutdown(socket.SHUT_WR)
        except (ClientError, OSError):
            pass

    def close(self) -> None:
        """Closes the connection without a goodbye."""
        if self._sock is not None:
            try:
                self._sock.close()
            finally:
                self._sock = None

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.bye()
        self.close()
