"""What the client checker and the server checker share: case outcomes, a line-framed TCP peer,
crumb-channel sockets, and the golden cases of protocol/examples/cases.json."""
from __future__ import annotations

import json
import select
import socket
import sys
import time
from pathlib import Path
from typing import Any, List, Optional, Tuple

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "clients" / "python"))

from arena_client import codec  # noqa: E402
from arena_client import _json as J  # noqa: E402
from arena_client.errors import DecodeError, ErrorCode  # noqa: E402
from arena_client.framer import TOO_LONG, LineFramer  # noqa: E402
from arena_client.messages import (  # noqa: E402, F401 (re-exported to client.py and server.py)
    LASER_BEAMS, LASER_MAX_RANGE_M, MAX_DATAGRAM_BYTES, REGION_COUNT, VERSION, Bye, Crumb, CrumbDatagram, Datagrams,
    Demand, End, Error, Fetch, Hello, Join, Report, Sensor, Welcome)

CASES = ROOT / "protocol" / "examples" / "cases.json"
RUN = "conformance-7f3a"


class Results:
    """Collects and prints case outcomes."""

    def __init__(self, verbose: bool = False):
        self.verbose = verbose
        self.counts = {"PASS": 0, "FAIL": 0, "WARN": 0, "SKIP": 0}
        self.prefix = ""

    def _line(self, status: str, case: str, detail: str) -> None:
        self.counts[status] += 1
        text = f"{status} {self.prefix}{case}"
        if detail:
            text += f": {detail}"
        print(text, flush=True)

    def ok(self, case: str, detail: str = "") -> None:
        self._line("PASS", case, detail)

    def fail(self, case: str, detail: str = "") -> None:
        self._line("FAIL", case, detail)

    def warn(self, case: str, detail: str = "") -> None:
        self._line("WARN", case, detail)

    def skip(self, case: str, detail: str = "") -> None:
        self._line("SKIP", case, detail)

    def check(self, cond: bool, case: str, detail_ok: str = "", detail_fail: str = "") -> bool:
        (self.ok if cond else self.fail)(case, detail_ok if cond else detail_fail)
        return cond


class Peer:
    """One TCP connection read with a line framer (no buffered file objects)."""

    def __init__(self, sock: socket.socket):
        self.sock = sock
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.framer = LineFramer()
        self.closed = False

    def send(self, message: Any) -> None:
        """Sends a dict (encoded compactly), a message dataclass, or a raw str/bytes line."""
        if isinstance(message, dict):
            data = (J.dumps(message) + "\n").encode()
        elif isinstance(message, str):
            data = message.encode("utf-8", "surrogatepass")
        elif isinstance(message, (bytes, bytearray)):
            data = bytes(message)
        else:
            data = codec.encode(message).encode()
        try:
            self.sock.sendall(data)
        except OSError:
            self.closed = True

    def read(self, timeout_s: float) -> Tuple[str, Optional[bytes]]:
        """Next event: ('line', bytes), ('too_long', None), ('closed', None) or ('timeout', None)."""
        deadline = time.monotonic() + timeout_s
        while True:
            event = self.framer.pop()
            if event is not None:
                kind, line = event
                return ("too_long", None) if kind == TOO_LONG else ("line", line)
            if self.closed:
                return "closed", None
            left = deadline - time.monotonic()
            if left <= 0:
                return "timeout", None
            ready, _, _ = select.select([self.sock], [], [], left)
            if not ready:
                return "timeout", None
            try:
                data = self.sock.recv(65536)
            except OSError:
                data = b""
            if not data:
                self.closed = True
                continue
            self.framer.feed(data)

    def close(self) -> None:
        try:
            self.sock.close()
        except OSError:
            pass
        self.closed = True


def udp_socket(port: int = 0) -> socket.socket:
    """A crumb-channel socket: SO_REUSEADDR and SO_BROADCAST, bound to 0.0.0.0:port."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
    s.bind(("0.0.0.0", port))
    s.setblocking(False)
    return s


def udp_drain(s: socket.socket) -> List[bytes]:
    out = []
    while True:
        try:
            out.append(s.recv(65536))
        except (BlockingIOError, InterruptedError):
            return out


def udp_sockets_on_port(port: int) -> int:
    """How many UDP sockets on this host are bound to `port` (Linux /proc/net/udp; -1 if unknown)."""
    try:
        lines = Path("/proc/net/udp").read_text().splitlines()[1:]
    except OSError:
        return -1
    return sum(1 for line in lines if line.split()[1].split(":")[1] == f"{port:04X}")

def e_text(e: DecodeError) -> str:
    return f"{e.code.value}: {e.message}"


def load_cases() -> List[dict]:
    cases = json.loads(CASES.read_text())["cases"]
    for c in cases:
        line = c["line"]
        if "repeat" in c:
            line = line.replace("<REPEAT>", c["repeat"]["unit"] * c["repeat"]["count"])
        c["full_line"] = line
    return cases
