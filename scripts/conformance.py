#!/usr/bin/env python3
"""Protocol conformance checks for Arena clients and servers (protocol/PROTOCOL.md is the contract).

Client mode drives any controller through the protocol: this script plays a fake arena-server on 127.0.0.1 port
0 (TCP, plus a UDP crumb channel), launches the client command with ``{server}`` replaced by HOST:PORT, and checks
what the client sends: ``join`` first with protocol "1.0", one demand per sensor message answering the right tick
with finite numbers, survival of non-fatal errors, exit on fatal ones and on ``end``, lockstep crumb exactness
(only announced datagrams applied, ``fetch`` for the ones UDP lost, broadcast datagrams attached to the demand)::

    scripts/conformance.py --client "build/bin/arena-controller --type ant --server {server}"
    scripts/conformance.py --client "node clients/js/controller.js --server {server}" --client "..."

Server mode starts a real arena-server and checks its answers: every malformed client line of
protocol/examples/cases.json must get an ``error`` with the documented code (and the field named), plus the
session rules of sections 3, 4, 8, 10 and 12 (not_joined, already_joined, robot_taken, no_such_robot, not_owner,
stale_tick, future ticks, broken robots, fetch, bye, end, server_full, rate_limited)::

    scripts/conformance.py --server build/bin/arena-server

Prints one PASS / FAIL / WARN / SKIP line per case; exits 1 if any case failed.  WARN marks advisory checks
(robustness the spec implies but does not spell out as a MUST); they never fail the run.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import select
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "clients" / "python"))

from arena_client import codec  # noqa: E402
from arena_client import _json as J  # noqa: E402
from arena_client.errors import DecodeError, ErrorCode  # noqa: E402
from arena_client.framer import TOO_LONG, LineFramer  # noqa: E402
from arena_client.messages import (Bye, Crumb, CrumbDatagram, Demand, Error, Fetch, Join, Report,  # noqa: E402
                                   Sensor, Datagrams, End, Hello, Welcome)

CASES = ROOT / "protocol" / "examples" / "cases.json"
RUN = "conformance-7f3a"


# --- results ------------------------------------------------------------------------------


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


# --- line transport -----------------------------------------------------------------------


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


# --- client mode: a fake server -----------------------------------------------------------


class ClientProcess:
    """The client under test, started with {server} (and {seed}, {robot}, {index}) substituted."""

    def __init__(self, command: str, address: str):
        cmd = command.replace("{server}", address).replace("{seed}", "1").replace("{robot}", "0") \
            .replace("{index}", "0")
        self.log = tempfile.TemporaryFile(mode="w+")
        self.proc = subprocess.Popen(["/bin/sh", "-c", "exec " + cmd], stdout=self.log, stderr=subprocess.STDOUT,
                                     cwd=ROOT, start_new_session=True)

    def wait(self, timeout_s: float) -> Optional[int]:
        try:
            return self.proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            return None

    def output_tail(self, lines: int = 8) -> str:
        self.log.seek(0)
        text = self.log.read().strip().splitlines()
        return " | ".join(text[-lines:])

    def stop(self) -> None:
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except OSError:
                pass
            self.proc.wait()
        self.log.close()


class FakeServer:
    """A TCP listener on 127.0.0.1:0 and a UDP crumb channel socket, for one client session."""

    def __init__(self):
        self.listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(4)
        self.port = self.listener.getsockname()[1]
        self.udp = udp_socket(0)
        self.udp_port = self.udp.getsockname()[1]
        self.address = f"127.0.0.1:{self.port}"

    def accept(self, timeout_s: float, proc: Optional[ClientProcess] = None) -> Optional[Peer]:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            ready, _, _ = select.select([self.listener], [], [], 0.05)
            if ready:
                sock, _ = self.listener.accept()
                return Peer(sock)
            if proc is not None and proc.proc.poll() is not None:
                return None
        return None

    def broadcast(self, data: bytes) -> None:
        self.udp.sendto(data, ("127.255.255.255", self.udp_port))

    def close(self) -> None:
        self.listener.close()
        self.udp.close()


def hello(mode: str, udp_port: int, robots: int = 8, tick_s: float = 0.5, protocol: str = "1.0",
          extra: Optional[dict] = None) -> dict:
    h = Hello(protocol=protocol, server="conformance-fake 1.0", capabilities=["lockstep", "realtime", "crumbs",
                                                                              "laser", "multi_robot"],
              mode=mode, tick_s=tick_s, robots=robots, free_robots=list(range(robots)), crumb_port=udp_port,
              crumb_address="127.255.255.255", run=RUN).to_wire()
    h.update(extra or {})
    return h


def read_client(peer: Peer, timeout_s: float) -> Tuple[str, Any]:
    """Next client message: ('message', msg), ('bad', DecodeError), ('too_long'|'closed'|'timeout', None)."""
    kind, line = peer.read(timeout_s)
    if kind != "line":
        return kind, None
    try:
        return "message", codec.decode_client(line)
    except DecodeError as e:
        return "bad", e


def await_join(peer: Peer, res: Results, timeout_s: float = 10.0, case: str = "join") -> Optional[Join]:
    kind, m = read_client(peer, timeout_s)
    if kind == "message" and isinstance(m, Join):
        if m.protocol != "1.0":
            res.fail(case, f'join.protocol is "{m.protocol}", expected "1.0"')
            return None
        return m
    if kind == "message":
        res.fail(case, f"the first client message is {m.type}, not join")
    elif kind == "bad":
        res.fail(case, f"the first client line does not decode: {e_text(m)}")
    else:
        res.fail(case, f"no join within {timeout_s:g} s ({kind})")
    return None


def e_text(e: DecodeError) -> str:
    return f"{e.code.value}: {e.message}"


def claimed(join: Join, free: Sequence[int]) -> Optional[List[int]]:
    if join.robots is not None:
        return sorted(join.robots) if all(r in free for r in join.robots) else None
    return list(free[: join.count]) if join.count <= len(free) else None


class World:
    """A toy kinematic world for the fake server's sensor messages."""

    def __init__(self, robots: Sequence[int], tick_s: float):
        self.tick_s = tick_s
        self.state = {r: [3.0 + r, 3.0 + 0.5 * r, 0.7, 0.0, 0.0] for r in robots}  # x, y, heading, v, w

    def sensor(self, r: int, tick: int, loaded: bool, due: Optional[List[Tuple[int, int]]],
               extra: Optional[dict] = None) -> dict:
        x, y, h, v, w = self.state[r]
        # sonar: open space, with an obstacle ahead now and then so controllers turn
        near = 0.6 + 0.1 * (tick % 5) if tick % 9 in (3, 4) else 5.0
        sonar = [5.0, 3.2, 5.0, near, 4.1, 5.0, 0.5 if tick % 13 == 0 else 5.0]
        s = Sensor(robot=r, tick=tick, time_s=tick * self.tick_s, position_m=[x, y],
                   heading_rad=h, speed_mps=v, turn_rate_radps=w, sonar_m=sonar,
                   home_bearing_rad=round(wrap_angle(math.atan2(2.5 - y, 2.5 - x) - h), 6),
                   goal_bearing_rad=round(wrap_angle(math.atan2(30.8 - y, 30.8 - x) - h), 6),
                   loaded=loaded, stalled=near < 0.7 and v > 0, deliveries=0, crumbs_due=due)
        if tick % 2 == 0:
            s.laser_m = [min(8.0, 2.0 + 0.01 * i) for i in range(361)]
            s.regions = [x < 5 and y < 5, x > 28.33 and y > 28.33] + [False] * 6
        wire = s.to_wire()
        wire.update(extra or {})
        return wire

    def apply(self, r: int, speed: float, turn: float) -> None:
        x, y, h, _, _ = self.state[r]
        speed = max(-4.0, min(4.0, speed))
        turn = max(-5.236, min(5.236, turn))
        h = wrap_angle(h + turn * self.tick_s)
        x = max(0.5, min(32.8, x + speed * self.tick_s * math.cos(h)))
        y = max(0.5, min(32.8, y + speed * self.tick_s * math.sin(h)))
        self.state[r] = [x, y, h, speed, turn]


def wrap_angle(a: float) -> float:
    a = math.remainder(a, 2 * math.pi)
    return a + 2 * math.pi if a <= -math.pi else a


def finish_session(peer: Peer, proc: ClientProcess, res: Results, case: str, end_tick: int,
                   expect_status: Optional[int] = 0) -> None:
    """Sends end, closes, and checks the client exits (status 0) within 5 s; only bye/report may follow end."""
    peer.send(End(reason="conformance_over", tick=end_tick))
    deadline = time.monotonic() + 1.0
    after: List[str] = []
    while time.monotonic() < deadline:
        kind, m = read_client(peer, max(0.0, deadline - time.monotonic()))
        if kind == "message":
            if not isinstance(m, (Bye, Report)):
                after.append(m.type)
            if isinstance(m, Bye):
                break
        elif kind in ("closed", "timeout"):
            break
    peer.close()
    status = proc.wait(5.0)
    if after:
        res.fail(case, f"the client sent {', '.join(after)} after end")
    elif status is None:
        res.fail(case, "the client did not exit within 5 s of end (unknown end reason: it MUST accept any)")
    elif expect_status is not None and status != expect_status:
        res.fail(case, f"the client exited with status {status} after end; {proc.output_tail()}")
    else:
        res.ok(case, f"exited with status {status} after end")


@contextlib.contextmanager
def client_under_test(command: str):
    """A fake server and the client process under test, both torn down however the scenario ends."""
    fs = FakeServer()
    proc = ClientProcess(command, fs.address)
    try:
        yield fs, proc
    finally:
        proc.stop()
        fs.close()


def accept_client(fs: FakeServer, proc: ClientProcess, res: Results, case: str) -> Optional[Peer]:
    """The client's connection, or None (and `case` failed) when it does not connect within 10 s."""
    peer = fs.accept(10.0, proc)
    if peer is None:
        res.fail(case, "the client did not connect")
    return peer


def accept_join(fs: FakeServer, proc: ClientProcess, res: Results, case: str) -> Optional[tuple[Peer, Join]]:
    """Accepts the client, greets it in lockstep and reads its join: (peer, join), or None with
    `case` failed."""
    peer = accept_client(fs, proc, res, case)
    if peer is None:
        return None
    peer.send(hello("lockstep", fs.udp_port))
    join = await_join(peer, res, case=case)
    return None if join is None else (peer, join)


def expect_failure_exit(proc: ClientProcess, res: Results, case: str, if_hung: str, ok_format: str,
                        if_zero: str) -> None:
    """After a refusal the client must exit within 5 s, and with a non-zero status."""
    status = proc.wait(5.0)
    if status is None:
        res.fail(case, if_hung)
    else:
        res.check(status != 0, case, ok_format.format(status), if_zero)


def scenario_lockstep(command: str, res: Results, crumbs_mode: str) -> None:
    """The main session: handshake, 60 lockstep ticks with non-fatal errors, crumbs and fetches, then end."""
    fs = FakeServer()
    proc = ClientProcess(command, fs.address)
    peer = None
    try:
        peer = fs.accept(10.0, proc)
        if peer is None:
            res.fail("connect", f"the client did not connect within 10 s; {proc.output_tail()}")
            return
        res.ok("connect")
        tick_s = 0.5  # so that an Ant drops a crumb every tick and its announcements need several datagrams
        h = hello("lockstep", fs.udp_port, tick_s=tick_s)
        peer.send(h)
        join = await_join(peer, res)
        if join is None:
            return
        owned = claimed(join, h["free_robots"])
        if not owned:
            res.fail("join", f"the join asks for robots that are not free: {join.to_wire()}")
            return
        res.ok("join", f"join {json.dumps(join.to_wire())}")
        peer.send(Welcome(robots=owned, mode="lockstep", tick=0, run=RUN, deadline_s=5.0))
        other = next(i for i in range(8) if i not in owned)  # a robot of some other controller
        world = World(owned, tick_s)

        # the plan: ticks of errors, datagrams from another robot, loaded flips
        T, E1, E2, F, L1, L2 = 60, 4, 6, 10, 30, 50
        dg = {seq: CrumbDatagram(run=RUN, sender=other, seq=seq, part=seq, parts=3,
                                 crumbs=[Crumb(4.0 + i + seq, 4.5 + i, 0.7 + 0.01 * i, 1.0 * i) for i in range(4)])
              for seq in range(3)}
        held: Dict[Tuple[int, int], CrumbDatagram] = {d.id: d for d in dg.values()}  # what "the server" keeps
        due_at: Dict[int, List[Tuple[int, int]]] = {F: [(other, 0), (other, 1)], F + 3: [(other, 2)]}
        fetches: List[Tuple[int, List[Tuple[int, int]]]] = []
        attached: List[Tuple[int, CrumbDatagram]] = []
        reports: List[Tuple[int, Report]] = []
        problems: Dict[str, List[str]] = {"demand": [], "fetch": [], "own": [], "report": []}
        demands = 0
        uses_channel = None
        last_tick = -1
        for k in range(T):
            if k == E1:
                peer.send(Error(code=ErrorCode.RATE_LIMITED, message="conformance: a non-fatal error", fatal=False))
            if k == E2:
                peer.send({"type": "error", "code": "quota_exceeded", "message": "a code from a newer server",
                           "robot": owned[0], "fatal": False, "hint": "unknown fields are ignored"})
            if k == F:
                n = udp_sockets_on_port(fs.udp_port)
                uses_channel = (n > 1) if n >= 0 else None
                # (other, 0) and (other, 2) arrive by UDP; (other, 1) is "lost"; decoys that must not be applied
                fs.broadcast(codec.encode_datagram(dg[0]).encode())
                fs.broadcast(codec.encode_datagram(dg[2]).encode())
                decoy = CrumbDatagram(run="another-run", sender=other, seq=1, part=1, parts=3,
                                      crumbs=[Crumb(9.0, 9.0, -2.0, 0.0)] * 50)
                fs.broadcast(codec.encode_datagram(decoy).encode())
                fs.broadcast(b'{"type":"crumbs","v":1,"run":"' + RUN.encode() + b'","sender":')
                fs.broadcast(codec.encode_datagram(CrumbDatagram(run=RUN, sender=other, seq=1, part=1, parts=3,
                                                                 crumbs=[Crumb(0.0, 0.0, 0.0, 0.0)] * 150)).encode())
                fs.broadcast(b'{"type":"crumbs","v":2,"run":"' + RUN.encode() +
                             b'","sender":%d,"seq":1,"part":0,"parts":1,"crumbs":[[1,1,1,1]]}' % other)
                time.sleep(0.02)
            due = sorted(due_at.get(k, []))
            loaded = L1 <= k < L2
            for r in owned:
                extra = {"future_field": {"nested": [1, 2, {"x": None}]}} if k == 1 else None
                peer.send(world.sensor(r, k, loaded, due, extra))
            answered: Dict[int, Demand] = {}
            deadline = time.monotonic() + 5.0
            flagged = len(problems["demand"])
            while len(answered) < len(owned):
                if len(problems["demand"]) > flagged:  # already wrong this tick: do not wait the full 5 s
                    deadline = min(deadline, time.monotonic() + 1.0)
                kind, m = read_client(peer, max(0.0, deadline - time.monotonic()))
                if kind == "timeout":
                    before = "; ".join(problems["demand"][-3:])
                    res.fail("lockstep", f"no demand for tick {k} from robots "
                                         f"{sorted(set(owned) - set(answered))}"
                                         f"{'; before that: ' + before if before else ''}; {proc.output_tail()}")
                    return
                if kind == "closed":
                    res.fail("lockstep", f"the client closed the connection at tick {k}; {proc.output_tail()}")
                    return
                if kind == "too_long":
                    problems["demand"].append(f"tick {k}: a line over 65536 bytes")
                    continue
                if kind == "bad":
                    problems["demand"].append(f"tick {k}: a line that does not decode ({e_text(m)})")
                    continue
                if isinstance(m, Demand):
                    if m.robot not in owned:
                        problems["demand"].append(f"tick {k}: demand for robot {m.robot}, not one of {owned}")
                    elif m.tick != k:
                        problems["demand"].append(f"tick {k}: robot {m.robot}'s demand answers tick {m.tick}")
                    elif m.robot in answered:
                        problems["demand"].append(f"tick {k}: a second demand for robot {m.robot}")
                    else:
                        answered[m.robot] = m
                        demands += 1
                        for d in m.crumbs or []:
                            attached.append((k, d))
                            if d.run != RUN:
                                problems["own"].append(f"tick {k}: attached datagram of run '{d.run}'")
                                continue
                            held.setdefault(d.id, d)
                            due_at.setdefault(k + 1, []).append(d.id)
                        last_tick = k
                elif isinstance(m, Fetch):
                    fetches.append((k, list(m.ids)))
                    stray = [i for i in m.ids if tuple(i) not in due]
                    if stray:
                        problems["fetch"].append(f"tick {k}: fetch of {stray}, not announced in this tick's "
                                                 f"crumbs_due {due}")
                    peer.send(Datagrams(items=[held[tuple(i)] for i in m.ids if tuple(i) in held]))
                elif isinstance(m, Report):
                    reports.append((last_tick, m))
                    if m.robot not in owned:
                        problems["report"].append(f"report for robot {m.robot}, not one of {owned}")
                elif isinstance(m, Bye):
                    res.fail("lockstep", f"the client said bye at tick {k}, before end")
                    return
                elif isinstance(m, Join):
                    problems["demand"].append(f"tick {k}: a second join")
            for r, d in answered.items():
                world.apply(r, d.speed_mps, d.turn_rate_radps)

        # demands
        res.check(not problems["demand"], "demands",
                  f"{demands} demands for {T} ticks x {len(owned)} robot(s), each answering its tick, finite",
                  "; ".join(problems["demand"][:5]))
        res.ok("nonfatal_errors", f"kept answering after non-fatal errors at ticks {E1} and {E2} (one with an "
                                  "unknown code and unknown fields)")
        res.ok("unknown_fields", "kept answering sensor messages with unknown fields")

        # crumbs: fetch of the datagram UDP lost, nothing else
        need_fetch = crumbs_mode == "yes" or (crumbs_mode == "auto" and bool(uses_channel))
        fetched_at_f = sorted({tuple(i) for t, ids in fetches if t == F for i in ids})
        if problems["fetch"]:
            res.fail("fetch", "; ".join(problems["fetch"][:5]))
        elif need_fetch:
            res.check((other, 1) in fetched_at_f, "fetch",
                      f"fetched {fetched_at_f} at tick {F} (announced {due_at[F]}, ({other}, 1) lost by UDP)",
                      f"announced datagram ({other}, 1) never arrived by UDP and was not fetched at tick {F} "
                      f"(fetched: {fetched_at_f})")
        elif fetches:
            res.ok("fetch", f"fetched {fetched_at_f} at tick {F}")
        else:
            res.skip("fetch", "the client does not use the crumb channel (no UDP socket on the crumb port), so "
                              "it has nothing to apply or fetch")

        # the client's own broadcasts: attached copies, valid, numbered, and really broadcast
        time.sleep(0.3)
        heard: Dict[Tuple[int, int], CrumbDatagram] = {}
        for data in udp_drain(fs.udp):
            try:
                d = codec.decode_datagram(data)
            except DecodeError:
                continue
            if d.run == RUN and d.sender in owned:
                heard[d.id] = d
                if len(data) > 1400:
                    problems["own"].append(f"datagram {d.id} is {len(data)} bytes")
        by_sender: Dict[int, List[CrumbDatagram]] = {}
        for _, d in attached:
            by_sender.setdefault(d.sender, []).append(d)
            if d.id not in heard:
                problems["own"].append(f"attached datagram {d.id} was never broadcast on the crumb channel")
            elif heard[d.id] != d:
                problems["own"].append(f"attached datagram {d.id} differs from the one broadcast")
            if len(codec.encode_datagram(d).encode()) > 1400:
                problems["own"].append(f"attached datagram {d.id} encodes to more than 1400 bytes")
        for sender, ds in by_sender.items():
            seqs = [d.seq for d in ds]
            if seqs != list(range(len(seqs))):
                problems["own"].append(f"robot {sender}'s seqs are {seqs}, expected 0, 1, 2, ...")
        for t in sorted({t for t, _ in attached}):
            ds = [d for tt, d in attached if tt == t]
            if [d.part for d in ds] != list(range(len(ds))) or any(d.parts != len(ds) for d in ds):
                problems["own"].append(f"tick {t}: parts/part of the attached chunks are "
                                       f"{[(d.part, d.parts) for d in ds]}")
        unattached = sorted(set(heard) - {d.id for _, d in attached})
        if unattached:
            problems["own"].append(f"broadcast datagrams {unattached} were not attached to a demand (section 10)")
        if problems["own"]:
            res.fail("own_crumbs", "; ".join(problems["own"][:5]))
        elif attached:
            res.ok("own_crumbs", f"{len(attached)} datagram(s) broadcast and attached at ticks "
                                 f"{sorted({t for t, _ in attached})} (loaded flips at {L1} and {L2}), seq from 0, "
                                 f"<= 1400 bytes")
        else:
            res.ok("own_crumbs", "the client broadcast no crumbs (nothing to attach)")

        # reports: finite values (checked by the decoder); crumbs_received counts only announced datagrams
        def expected_received(t: int) -> int:
            return sum(len(held[i].crumbs) for tt, ids in due_at.items() if tt <= t for i in ids if i in held)

        wrong = [(t, r.values["crumbs_received"], expected_received(t)) for t, r in reports
                 if "crumbs_received" in r.values and t >= 0 and r.values["crumbs_received"] != expected_received(t)]
        if problems["report"]:
            res.fail("reports", "; ".join(problems["report"][:5]))
        elif wrong:
            res.fail("reports", "crumbs_received does not count exactly the announced datagrams' crumbs "
                                f"(tick, reported, expected): {wrong[:4]}; decoys by UDP (another run, "
                                "malformed, too long, another version) must be dropped")
        elif any("crumbs_received" in r.values for _, r in reports):
            res.ok("reports", f"{len(reports)} reports; crumbs_received matches the announced crumbs at every "
                              "report (decoys of another run / malformed / too long / v 2 dropped, "
                              "unannounced ones held)")
        else:
            res.ok("reports", f"{len(reports)} reports, all well-formed")
        finish_session(peer, proc, res, "end", T - 1)
    finally:
        if peer:
            peer.close()
        proc.stop()
        fs.close()


def scenario_fatal_join(command: str, res: Results) -> None:
    """The join is refused with a fatal version_mismatch: the client must exit non-zero."""
    with client_under_test(command) as (fs, proc):
        joined = accept_join(fs, proc, res, "fatal_error")
        if joined is None:
            return
        peer, _ = joined
        peer.send(Error(code=ErrorCode.VERSION_MISMATCH, message="join.protocol: conformance refuses", fatal=True))
        peer.close()
        expect_failure_exit(proc, res, "fatal_error", "the client did not exit within 5 s of a fatal error",
                            "exited with status {} after a fatal version_mismatch",
                            "the client exited with status 0 after its join was refused fatally")


def scenario_refused_join(command: str, res: Results) -> None:
    """The join is refused with a non-fatal robot_taken: the client may retry or give up, but must not hang."""
    with client_under_test(command) as (fs, proc):
        joined = accept_join(fs, proc, res, "refused_join")
        if joined is None:
            return
        peer, _ = joined
        peer.send(Error(code=ErrorCode.ROBOT_TAKEN, message="robot 0 is driven by another connection", robot=0,
                        fatal=False))
        kind, m = read_client(peer, 5.0)
        if kind == "message" and isinstance(m, Join):
            peer.send(Welcome(robots=[1], mode="lockstep", tick=0, run=RUN, deadline_s=5))
            res.ok("refused_join", "the client retried the join after a non-fatal robot_taken")
            finish_session(peer, proc, res, "refused_join_end", 0)
            return
        expect_failure_exit(proc, res, "refused_join",
                            "after a refused join the client neither retried nor exited within 5 s",
                            "gave up with status {} after a refused join",
                            "the client exited with status 0 although it never joined")


def scenario_server_full(command: str, res: Results) -> None:
    """The server is full: a fatal server_full error instead of hello; the client must exit non-zero."""
    with client_under_test(command) as (fs, proc):
        peer = accept_client(fs, proc, res, "server_full")
        if peer is None:
            return
        peer.send(Error(code=ErrorCode.SERVER_FULL, message="at most 64 connections", fatal=True))
        peer.close()
        expect_failure_exit(proc, res, "server_full", "the client did not exit within 5 s of server_full",
                            "exited with status {}", "the client exited with status 0 though it was refused")


def scenario_realtime(command: str, res: Results) -> None:
    """A realtime session: sensors at 20 Hz without crumbs_due; demands must answer published ticks."""
    with client_under_test(command) as (fs, proc):
        peer = accept_client(fs, proc, res, "realtime")
        if peer is None:
            return
        peer.send(hello("realtime", fs.udp_port, tick_s=0.1))
        join = await_join(peer, res, case="realtime")
        if join is None:
            return
        owned = claimed(join, list(range(8))) or [0]
        first = 1524
        peer.send(Welcome(robots=owned, mode="realtime", tick=first - 1, run=RUN, deadline_s=0))
        world = World(owned, 0.1)
        problems: List[str] = []
        answered = set()
        n = 20
        sent = first - 1
        next_at = time.monotonic()
        end_at = next_at + n * 0.05 + 0.3
        while time.monotonic() < end_at:
            if sent < first + n - 1 and time.monotonic() >= next_at:
                sent += 1
                for r in owned:
                    peer.send(world.sensor(r, sent, False, None))
                next_at += 0.05
            kind, m = read_client(peer, max(0.0, min(next_at, end_at) - time.monotonic()))
            if kind == "message" and isinstance(m, Demand):
                if m.robot not in owned or not (first <= m.tick <= sent):
                    problems.append(f"demand robot {m.robot} tick {m.tick} (published {first}..{sent})")
                answered.add(m.tick)
                world.apply(m.robot, m.speed_mps, m.turn_rate_radps)
            elif kind == "bad":
                problems.append(f"a line that does not decode ({e_text(m)})")
            elif kind == "closed":
                problems.append("the client closed the connection")
                break
        if problems:
            res.fail("realtime", "; ".join(problems[:5]))
        else:
            res.check(len(answered) >= n // 2, "realtime",
                      f"answered {len(answered)} of {n} realtime ticks (no crumbs_due), all published ones",
                      f"answered only {len(answered)} of {n} realtime ticks")
        finish_session(peer, proc, res, "realtime_end", sent)


def scenario_newer_minor(command: str, res: Results, unknown_type: bool) -> None:
    """A server of a newer MINOR (1.7): unknown hello/welcome fields and capabilities (required), and, when
    `unknown_type`, a message of a type 1.0 does not know (advisory)."""
    case = "newer_minor_message_type" if unknown_type else "newer_minor"
    with client_under_test(command) as (fs, proc):
        peer = accept_client(fs, proc, res, case)
        if peer is None:
            return
        h = hello("lockstep", fs.udp_port, protocol="1.7", extra={"motd": "from the future", "compression": None})
        h["capabilities"] = ["lockstep", "crumbs", "teleport"]
        peer.send(h)
        join = await_join(peer, res, case=case)
        if join is None:
            return
        owned = claimed(join, list(range(8))) or [0]
        welcome = Welcome(robots=owned, mode="lockstep", tick=0, run=RUN, deadline_s=5).to_wire()
        welcome["session_token"] = "abc"
        peer.send(welcome)
        world = World(owned, 0.5)
        for k in range(6):
            if unknown_type and k == 2:
                peer.send({"type": "notice", "text": "a message type of protocol 1.7", "robot": owned[0]})
            for r in owned:
                peer.send(world.sensor(r, k, False, [], {"battery_v": 12.1}))
            got = set()
            while len(got) < len(owned):
                kind, m = read_client(peer, 5.0)
                if kind == "message" and isinstance(m, Demand) and m.tick == k:
                    got.add(m.robot)
                elif kind in ("closed", "timeout"):
                    detail = f"no demand for tick {k} ({kind}); {proc.output_tail(3)}"
                    if unknown_type:
                        res.warn(case, "the client stopped after a message of an unknown type from a newer-MINOR "
                                       f"server (section 1: MINOR versions add message types); {detail}")
                    else:
                        res.fail(case, detail)
                    return
        res.ok(case, "kept answering a 1.7 server" + (" that sent a message of an unknown type" if unknown_type
                                                        else " with unknown fields and capabilities"))
        finish_session(peer, proc, res, case + "_end", 5)


def scenario_closed(command: str, res: Results) -> None:
    """The server closes the connection without end (a crash): the client should exit (advisory)."""
    with client_under_test(command) as (fs, proc):
        joined = accept_join(fs, proc, res, "closed_without_end")
        if joined is None:
            return
        peer, join = joined
        owned = claimed(join, list(range(8))) or [0]
        peer.send(Welcome(robots=owned, mode="lockstep", tick=0, run=RUN, deadline_s=5))
        world = World(owned, 0.5)
        for r in owned:
            peer.send(world.sensor(r, 0, False, []))
        read_client(peer, 2.0)
        peer.close()
        status = proc.wait(5.0)
        if status is None:
            res.warn("closed_without_end", "the client did not exit within 5 s after the server closed the "
                                           "connection without end (section 3: the session has ended)")
        else:
            res.ok("closed_without_end", f"exited with status {status} after the server closed the connection")


SCENARIOS: Dict[str, Callable[[str, Results, str], None]] = {
    "lockstep": scenario_lockstep,
    "fatal_join": lambda c, r, m: scenario_fatal_join(c, r),
    "refused_join": lambda c, r, m: scenario_refused_join(c, r),
    "server_full": lambda c, r, m: scenario_server_full(c, r),
    "realtime": lambda c, r, m: scenario_realtime(c, r),
    "newer_minor": lambda c, r, m: scenario_newer_minor(c, r, unknown_type=False),
    "unknown_message_type": lambda c, r, m: scenario_newer_minor(c, r, unknown_type=True),
    "closed_without_end": lambda c, r, m: scenario_closed(c, r),
}


def check_client(command: str, res: Results, crumbs_mode: str, only: Optional[Sequence[str]] = None) -> None:
    """Runs the client scenarios (all, or those named in `only`) against one client command."""
    res.prefix = f"[{command if len(command) <= 48 else command[:45] + '...'}] "
    for name, scenario in SCENARIOS.items():
        if not only or name in only:
            scenario(command, res, crumbs_mode)
    res.prefix = ""


# --- server mode: a real arena-server -----------------------------------------------------


class ServerUnderTest:
    """A real arena-server started on port 0."""

    def __init__(self, binary: str, *args: str, robots: int = 3):
        cmd = [binary, "--world", str(ROOT / "maps" / "easy.yaml"), "--robots", str(robots), "--port", "0",
               "--log-level", "off", *args]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, cwd=ROOT)
        line = self.proc.stdout.readline()
        m = re.search(r"tcp=([^ :]+):(\d+) udp=(\d+) run=(\S+)", line)
        if not m:
            self.stop()
            raise RuntimeError(f"{binary} did not print its listening line: {line!r}")
        self.host, self.port, self.udp_port, self.run = m.group(1), int(m.group(2)), int(m.group(3)), m.group(4)

    def connect(self) -> "Conn":
        return Conn(self.host, self.port)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.proc.stdout.close()


class Conn:
    """A client connection to the real server, decoding what it sends; sensor messages can be set aside."""

    def __init__(self, host: str, port: int):
        self.peer = Peer(socket.create_connection((host, port), timeout=5))
        self.hello: Optional[Any] = None
        self.queue: List[Any] = []  # messages read but not yet asked for

    def _read(self, timeout_s: float) -> Any:
        kind, line = self.peer.read(timeout_s)
        if kind != "line":
            return kind
        try:
            return codec.decode_server(line)
        except DecodeError as e:
            return e

    def read(self, timeout_s: float = 2.0) -> Any:
        """The next server message, 'closed', 'timeout' or a DecodeError."""
        if self.queue:
            return self.queue.pop(0)
        return self._read(timeout_s)

    def read_non_sensor(self, timeout_s: float = 2.0) -> Any:
        """The next message that is not a sensor message (those stay queued)."""
        for m in self.queue:
            if not isinstance(m, Sensor):
                self.queue.remove(m)
                return m
        deadline = time.monotonic() + timeout_s
        while True:
            m = self._read(max(0.0, deadline - time.monotonic()))
            if not isinstance(m, Sensor):
                return m
            self.queue.append(m)

    def sensor(self, robot: int, tick: int, timeout_s: float = 3.0) -> Optional[Sensor]:
        """The sensor message of robot at tick; older sensor messages are dropped, others stay queued."""
        for m in list(self.queue):
            if isinstance(m, Sensor) and m.robot == robot and m.tick == tick:
                self.queue.remove(m)
                return m
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            m = self._read(max(0.0, deadline - time.monotonic()))
            if m in ("closed", "timeout"):
                return None
            if isinstance(m, Sensor) and m.robot == robot and m.tick == tick:
                return m
            if not (isinstance(m, Sensor) and m.tick < tick):
                self.queue.append(m)
        return None

    def send(self, message: Any) -> None:
        self.peer.send(message)

    def start(self) -> Any:
        self.hello = self.read(3.0)
        return self.hello

    def join(self, **fields: Any) -> Any:
        msg = {"type": "join", "protocol": "1.0", "name": "conformance"}
        msg.update(fields)
        self.send(msg)
        return self.read_non_sensor(3.0)

    def close(self) -> None:
        self.peer.close()


def expect_error(res: Results, case: str, got: Any, code: str, fatal: Optional[bool] = False,
                 field: Optional[str] = None, robot: Optional[int] = None) -> bool:
    if not isinstance(got, Error):
        res.fail(case, f"expected error {code}, got {describe(got)}")
        return False
    problems = []
    if got.code.value != code:
        problems.append(f"code {got.code.value} (expected {code})")
    if fatal is not None and got.fatal != fatal:
        problems.append(f"fatal {got.fatal} (expected {fatal})")
    if field and field not in got.message:
        problems.append(f"message '{got.message}' does not name {field}")
    if robot is not None and got.robot != robot:
        problems.append(f"robot {got.robot} (expected {robot})")
    if problems:
        res.fail(case, "; ".join(problems))
        return False
    res.ok(case, f"{code}{' (fatal)' if got.fatal else ''}: {got.message}")
    return True


def describe(m: Any) -> str:
    if isinstance(m, DecodeError):
        return f"an undecodable line ({e_text(m)})"
    if isinstance(m, str):
        return m
    return json.dumps(m.to_wire())[:200]


def load_cases() -> List[dict]:
    cases = json.loads(CASES.read_text())["cases"]
    for c in cases:
        line = c["line"]
        if "repeat" in c:
            line = line.replace("<REPEAT>", c["repeat"]["unit"] * c["repeat"]["count"])
        c["full_line"] = line
    return cases


def probe(conn: Conn) -> bool:
    """True when the session still answers (a fetch of nothing gets an empty datagrams reply)."""
    conn.send({"type": "fetch", "ids": []})
    m = conn.read_non_sensor(2.0)
    return isinstance(m, Datagrams) and not m.items


def check_server(binary: str, res: Results, slow: bool) -> None:
    """Every malformed client case of cases.json, then the session rules, against a real arena-server."""
    res.prefix = "[server] "
    cases = [c for c in load_cases() if c["direction"] == "client" and c["expect"] != "ok"]
    srv = ServerUnderTest(binary, "--mode", "lockstep", "--deadline", "0.5", "--time-limit", "2", robots=3)
    try:
        # the handshake
        a = srv.connect()
        h = a.start()
        if not (isinstance(h, Hello) and h.protocol == "1.0" and h.mode == "lockstep" and h.robots == 3
                and h.free_robots == [0, 1, 2] and h.run == srv.run and h.crumb_port == srv.udp_port):
            res.fail("hello", f"unexpected hello {describe(h)}")
            return
        res.ok("hello", f"hello protocol {h.protocol}, {h.robots} robots free {h.free_robots}, "
                        f"crumbs {h.crumb_address}:{h.crumb_port}")
        # before joining: join-shaped cases on an unjoined connection, others get not_joined or their decode error
        pre = srv.connect()
        pre.start()
        expect_error(res, "not_joined", (pre.send({"type": "fetch", "ids": []}), pre.read())[1], "not_joined")
        expect_error(res, "not_joined_report", (pre.send({"type": "report", "robot": 0, "values": {}}),
                                                pre.read())[1], "not_joined")
        for c in cases:
            if not c["name"].startswith("join_") or c["expect"] == "version_mismatch":
                continue
            pre.send(c["full_line"] + "\n")
            expect_error(res, f"case_{c['name']}", pre.read(), c["expect"], False, c.get("field"))
        pre.send({"type": "bye"})
        res.check(pre.read(2.0) == "closed", "bye_before_join", "closed without a reply",
                  "the server did not close after bye")
        pre.close()
        for c in cases:
            if c["expect"] != "version_mismatch":
                continue
            v = srv.connect()
            v.start()
            v.send(c["full_line"] + "\n")
            if expect_error(res, f"case_{c['name']}", v.read(), "version_mismatch", True, c.get("field")):
                res.check(v.read(2.0) == "closed", f"case_{c['name']}_closes", "the session was closed",
                          "the session stayed open after a fatal error")
            v.close()

        # joined: every other malformed case on one connection
        w = a.join(count=1)
        if not (isinstance(w, Welcome) and w.robots == [0] and w.mode == "lockstep" and w.run == srv.run):
            res.fail("welcome", f"unexpected answer to join count 1: {describe(w)}")
            return
        res.ok("welcome", f"welcome robots {w.robots} tick {w.tick} deadline_s {w.deadline_s:g}")
        for c in cases:
            if c["name"].startswith("join_"):
                continue
            a.send(c["full_line"] + "\n")
            if c["name"] == "empty_line":
                # the framer ignores empty lines (section 1): no answer at all, the session goes on
                res.check(probe(a), "case_empty_line", "ignored, as section 1 says receivers MUST (the codec "
                                                       "case says malformed_json for the decoder alone)",
                          "an empty line was answered or broke the session")
                continue
            expect_error(res, f"case_{c['name']}", a.read(), c["expect"], False, c.get("field"))
        res.check(probe(a), "session_survives_errors", "the session still answers after every non-fatal error",
                  "the session stopped answering")

        # section 3 and 4 rules
        expect_error(res, "already_joined", a.join(count=1), "already_joined")
        b = srv.connect()
        b.start()
        expect_error(res, "robot_taken", b.join(robots=[0]), "robot_taken", robot=0)
        expect_error(res, "no_such_robot", b.join(robots=[7]), "no_such_robot", robot=7)
        expect_error(res, "robot_taken_count", b.join(count=3), "robot_taken")
        expect_error(res, "not_owner_demand", (a.send({"type": "demand", "robot": 1, "tick": 0, "speed_mps": 0,
                                                       "turn_rate_radps": 0}), a.read())[1], "not_owner", robot=1)
        expect_error(res, "not_owner_report", (a.send({"type": "report", "robot": 2, "values": {"x": 1}}),
                                               a.read())[1], "not_owner", robot=2)
        expect_error(res, "no_such_robot_demand", (a.send({"type": "demand", "robot": 9, "tick": 0, "speed_mps": 0,
                                                           "turn_rate_radps": 0}), a.read())[1], "no_such_robot")

        # lockstep: the run starts once every robot is claimed
        w2 = b.join(count=2)
        res.check(isinstance(w2, Welcome) and w2.robots == [1, 2], "join_count", f"welcome robots [1, 2]",
                  f"unexpected answer to join count 2: {describe(w2)}")
        s0 = a.sensor(0, 0)
        if s0 is None:
            res.fail("lockstep_start", "no sensor for tick 0 once every robot was claimed")
            return
        res.check(s0.crumbs_due == [] and s0.time_s == 0, "lockstep_start",
                  "sensor tick 0 with crumbs_due [] once every robot is claimed",
                  f"unexpected tick 0 sensor {describe(s0)}")
        c = srv.connect()
        c.start()
        expect_error(res, "robot_taken_after_start", c.join(count=1), "robot_taken")
        c.close()
        expect_error(res, "future_tick", (a.send({"type": "demand", "robot": 0, "tick": 5, "speed_mps": 0.4,
                                                  "turn_rate_radps": 0}), a.read_non_sensor())[1], "bad_field",
                     robot=0)
        # robot 0 answers tick 0 attaching one datagram of its own and one of another run
        mine = CrumbDatagram(run=srv.run, sender=0, seq=0, crumbs=[Crumb(2.5, 2.5, 0.785, 0.0)])
        foreign = CrumbDatagram(run="another-run", sender=0, seq=1, crumbs=[Crumb(1.0, 1.0, 0.0, 0.0)])
        a.send(Demand(robot=0, tick=0, speed_mps=0.4, turn_rate_radps=0, crumbs=[mine, foreign]))
        expect_error(res, "stale_tick_second_demand", (a.send({"type": "demand", "robot": 0, "tick": 0,
                                                               "speed_mps": 0, "turn_rate_radps": 0}),
                                                       a.read_non_sensor())[1], "stale_tick", robot=0)
        for r in (1, 2):
            b.sensor(r, 0)
            b.send({"type": "demand", "robot": r, "tick": 0, "speed_mps": 0.3, "turn_rate_radps": 0.1})
        s1 = a.sensor(0, 1)
        s1b = b.sensor(1, 1)
        res.check(s1 is not None and s1.crumbs_due == [(0, 0)] and s1b is not None and s1b.crumbs_due == [(0, 0)],
                  "crumbs_due", "tick 1 announces the attached datagram [0, 0] to every robot, not the copy of "
                                "another run",
                  f"tick 1 crumbs_due: {s1 and s1.crumbs_due} / {s1b and s1b.crumbs_due}")
        b.send({"type": "fetch", "ids": [[0, 0], [0, 1], [5, 5]]})
        got = b.read_non_sensor()
        res.check(isinstance(got, Datagrams) and [d.to_wire() for d in got.items] == [mine.to_wire()], "fetch",
                  "fetch returns the announced datagram and leaves out ids it does not hold",
                  f"fetch answered {describe(got)}")
        expect_error(res, "stale_tick_closed", (a.send({"type": "demand", "robot": 0, "tick": 0, "speed_mps": 0,
                                                        "turn_rate_radps": 0}), a.read_non_sensor())[1],
                     "stale_tick", robot=0)
        # robot 2 stops answering: broken after the 0.5 s deadline; robot 0 and 1 go on
        a.send({"type": "demand", "robot": 0, "tick": 1, "speed_mps": 0.4, "turn_rate_radps": 0})
        b.send({"type": "demand", "robot": 1, "tick": 1, "speed_mps": 0.4, "turn_rate_radps": 0})
        broken = b.read_non_sensor(3.0)
        expect_error(res, "broken_robot", broken, "not_owner", robot=2)
        expect_error(res, "broken_robot_demand", (b.send({"type": "demand", "robot": 2, "tick": 2, "speed_mps": 0,
                                                          "turn_rate_radps": 0}), b.read_non_sensor())[1],
                     "not_owner", robot=2)
        # the others play on until the time limit: end, then the server closes
        end = None
        for tick in range(2, 100):
            sa, sb = a.sensor(0, tick, 2.0), b.sensor(1, tick, 2.0)
            if sa is None or sb is None:
                break
            a.send({"type": "demand", "robot": 0, "tick": tick, "speed_mps": 0.4, "turn_rate_radps": 0})
            b.send({"type": "demand", "robot": 1, "tick": tick, "speed_mps": 0.4, "turn_rate_radps": 0})
        for conn in (a, b):
            m = conn.read_non_sensor(3.0)
            end = m
            if not (isinstance(m, End) and m.reason == "time_limit" and m.tick == 20):
                res.fail("end", f"expected end time_limit at tick 20, got {describe(m)}")
                break
        else:
            res.ok("end", f"end {end.reason} at tick {end.tick} on every session")
            res.check(a.read(2.0) == "closed", "end_closes", "the server closed the session after end",
                      "the session stayed open after end")
        a.close()
        b.close()
    finally:
        srv.stop()

    # limits: server_full and rate_limited on a second server
    srv = ServerUnderTest(binary, "--mode", "lockstep", "--max-connections", "1", robots=2)
    try:
        first = srv.connect()
        first.start()
        second = srv.connect()
        expect_error(res, "server_full", second.read(2.0), "server_full", True)
        second.close()
        first.join(count=1)
        for _ in range(260):
            first.send({"type": "fetch", "ids": []})
        limited = None
        for _ in range(300):
            m = first.read(2.0)
            if isinstance(m, Error) or m in ("closed", "timeout"):
                limited = m
                break
        expect_error(res, "rate_limited", limited, "rate_limited")
        first.close()
    finally:
        srv.stop()
    if slow:
        srv = ServerUnderTest(binary, "--mode", "lockstep", robots=2)
        try:
            idle = srv.connect()
            idle.start()
            t0 = time.monotonic()
            m = idle.read(12.0)
            expect_error(res, "not_joined_timeout", m, "not_joined", True)
            res.check(9.0 <= time.monotonic() - t0 <= 11.5, "not_joined_after_10s",
                      f"after {time.monotonic() - t0:.1f} s", f"after {time.monotonic() - t0:.1f} s")
            idle.close()
        finally:
            srv.stop()
    else:
        res.skip("not_joined_timeout", "takes 10 s; run with --slow")
    res.prefix = ""


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--client", action="append", default=[], metavar="CMD",
                    help="client command line with {server} for HOST:PORT (repeatable)")
    ap.add_argument("--server", nargs="?", const=str(ROOT / "build" / "bin" / "arena-server"), metavar="BIN",
                    help="check a real arena-server binary (default build/bin/arena-server)")
    ap.add_argument("--crumbs", choices=["auto", "yes", "no"], default="auto",
                    help="whether the client must apply crumbs (fetch what UDP lost): auto = if it binds the "
                         "crumb port")
    ap.add_argument("--slow", action="store_true", help="also run the slow checks (the 10 s join timeout)")
    ap.add_argument("--only", action="append", choices=sorted(SCENARIOS), metavar="SCENARIO",
                    help=f"client mode: run only these scenarios (repeatable): {', '.join(SCENARIOS)}")
    args = ap.parse_args(argv)
    if not args.client and not args.server:
        ap.error("give --client CMD and/or --server [BIN]")
    res = Results()
    for command in args.client:
        check_client(command, res, args.crumbs, args.only)
    if args.server:
        check_server(args.server, res, args.slow)
    c = res.counts
    print(f"conformance: {c['PASS']} passed, {c['FAIL']} failed, {c['WARN']} warnings, {c['SKIP']} skipped",
          flush=True)
    return 1 if c["FAIL"] else 0


if __name__ == "__main__":
    sys.exit(main())
