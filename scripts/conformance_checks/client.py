"""The client checker: plays a fake arena-server (TCP plus a UDP crumb channel) and checks what a
controller sends (protocol/PROTOCOL.md is the contract)."""
from __future__ import annotations

import contextlib
import json
import math
import os
import select
import secrets
import signal
import socket
import subprocess
import tempfile
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from .common import (Bye, codec, Crumb, CrumbDatagram, Datagrams, DecodeError, Demand, e_text, End, Error,
                     ErrorCode, Fetch, Hello, Join, LASER_BEAMS, LASER_MAX_RANGE_M, MAX_DATAGRAM_BYTES, Peer,
                     REGION_COUNT, Report, Results, ROOT, RUN, Sensor, udp_drain, udp_socket, udp_sockets_on_port,
                     VERSION, Welcome)


KEY = secrets.token_hex(32)  # the crumb key the fake server gives in welcome
OTHER_KEY = secrets.token_hex(32)  # a key no joined client holds: what an outsider could sign with


def signed(d: CrumbDatagram, key: str = KEY) -> bytes:
    return codec.sign_datagram(codec.encode_datagram(d), key)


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


def hello(mode: str, udp_port: int, robots: int = 8, tick_s: float = 0.5, protocol: str = VERSION,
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
        if m.protocol.split(".")[0] != VERSION.split(".")[0]:
            res.fail(case, f'join.protocol is "{m.protocol}", expected MAJOR {VERSION.split(".")[0]} ("{VERSION}")')
            return None
        return m
    if kind == "message":
        res.fail(case, f"the first client message is {m.type}, not join")
    elif kind == "bad":
        res.fail(case, f"the first client line does not decode: {e_text(m)}")
    else:
        res.fail(case, f"no join within {timeout_s:g} s ({kind})")
    return None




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
            s.laser_m = [min(LASER_MAX_RANGE_M, 2.0 + 0.01 * i) for i in range(LASER_BEAMS)]
            s.regions = [x < 5 and y < 5, x > 28.33 and y > 28.33] + [False] * (REGION_COUNT - 2)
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
        peer.send(Welcome(robots=owned, mode="lockstep", tick=0, run=RUN, deadline_s=5.0, crumb_key=KEY))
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
        reports: List[Tuple[int, int, Report]] = []  # (last tick answered, tick being handled, report)
        headings: Dict[Tuple[int, int], float] = {}  # (robot, tick): the heading its sensor message gave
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
                fs.broadcast(signed(dg[0]))
                fs.broadcast(signed(dg[2]))
                decoy = CrumbDatagram(run="another-run", sender=other, seq=1, part=1, parts=3,
                                      crumbs=[Crumb(9.0, 9.0, -2.0, 0.0)] * 50)
                fs.broadcast(signed(decoy))
                fs.broadcast(b'{"type":"crumbs","v":1,"run":"' + RUN.encode() + b'","sender":')
                fs.broadcast(signed(CrumbDatagram(run=RUN, sender=other, seq=1, part=1, parts=3,
                                                  crumbs=[Crumb(0.0, 0.0, 0.0, 0.0)] * 150)))
                fs.broadcast(codec.sign_datagram(b'{"type":"crumbs","v":2,"run":"' + RUN.encode() +
                                                 b'","sender":%d,"seq":1,"part":0,"parts":1,"crumbs":[[1,1,1,1]]}'
                                                 % other, KEY))
                # forgeries of the lost (other, 1), well-formed and of this run: unsigned, and under another key
                forged = CrumbDatagram(run=RUN, sender=other, seq=1, part=1, parts=3, crumbs=[Crumb(7.0, 7.0, 0, 0)])
                fs.broadcast(codec.encode_datagram(forged).encode())
                fs.broadcast(signed(forged, OTHER_KEY))
                time.sleep(0.02)
            due = sorted(due_at.get(k, []))
            loaded = L1 <= k < L2
            for r in owned:
                extra = {"future_field": {"nested": [1, 2, {"x": None}]}} if k == 1 else None
                headings[(r, k)] = world.state[r][2]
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
                    reports.append((last_tick, k, m))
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
            text = codec.verify_datagram(data, KEY)
            try:
                d = codec.decode_datagram(text if text is not None else data)
            except DecodeError:
                continue
            if d.run == RUN and d.sender in owned and text is None:
                problems["own"].append(f"datagram {d.id} is not signed with welcome's crumb_key (section 9)")
                continue
            if d.run == RUN and d.sender in owned:
                heard[d.id] = d
                if len(data) > MAX_DATAGRAM_BYTES:
                    problems["own"].append(f"datagram {d.id} is {len(data)} bytes")
        by_sender: Dict[int, List[CrumbDatagram]] = {}
        for _, d in attached:
            by_sender.setdefault(d.sender, []).append(d)
            if d.id not in heard:
                problems["own"].append(f"attached datagram {d.id} was never broadcast on the crumb channel")
            elif heard[d.id] != d:
                problems["own"].append(f"attached datagram {d.id} differs from the one broadcast")
            if len(codec.encode_datagram(d).encode()) > MAX_DATAGRAM_BYTES:
                problems["own"].append(f"attached datagram {d.id} encodes to more than {MAX_DATAGRAM_BYTES} bytes")
        # section 9: a crumb points goal-ward, the dropping robot's heading, reversed on the way home (loaded);
        # the ticks where loaded flips may count for either trip
        for _, d in attached:
            for c in d.crumbs:
                t = round(c.time_s / tick_s)
                if (d.sender, t) not in headings or t in (L1, L2):
                    continue
                want = wrap_angle(headings[(d.sender, t)] + (math.pi if L1 < t < L2 else 0.0))
                if abs(wrap_angle(c.heading_rad - want)) > 1e-3:
                    problems["own"].append(f"crumb of tick {t} in datagram {d.id}: heading {c.heading_rad:.4f}, "
                                           f"expected {want:.4f} (the robot's heading"
                                           f"{', reversed: it was loaded' if L1 < t < L2 else ''})")
                    break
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
                                 f"<= {MAX_DATAGRAM_BYTES} bytes")
        else:
            res.ok("own_crumbs", "the client broadcast no crumbs (nothing to attach)")

        # reports: finite values (checked by the decoder); crumbs_received counts the crumbs of the announced
        # datagrams the client applied (its own included, section 11); a client that applies none reports 0
        def expected_received(t: int) -> int:
            if not need_fetch:
                return 0
            return sum(len(held[i].crumbs) for tt, ids in due_at.items() if tt <= t for i in ids if i in held)

        # a report describes the last tick answered (sent after its demand) or the tick being handled (before it)
        wrong = [(k, r.values["crumbs_received"], expected_received(k)) for t, k, r in reports
                 if "crumbs_received" in r.values and k >= 0
                 and r.values["crumbs_received"] not in (expected_received(t), expected_received(k))]
        if problems["report"]:
            res.fail("reports", "; ".join(problems["report"][:5]))
        elif wrong:
            res.fail("reports", "crumbs_received does not count exactly the crumbs of the announced datagrams "
                                f"the client applied (tick, reported, expected): {wrong[:4]}; decoys by UDP "
                                "(another run, malformed, too long, another version) must be dropped, and a "
                                "client that does not use the crumb channel applies none")
        elif any("crumbs_received" in r.values for _, _, r in reports):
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
            peer.send(Welcome(robots=[1], mode="lockstep", tick=0, run=RUN, deadline_s=5, crumb_key=KEY))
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
        peer.send(Welcome(robots=owned, mode="realtime", tick=first - 1, run=RUN, deadline_s=0, crumb_key=KEY))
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
        elif len(answered) >= n // 2:
            res.ok("realtime", f"answered {len(answered)} of {n} realtime ticks (no crumbs_due), all published ones")
        else:  # section 7: SHOULD, since the newest demand stands until the next one
            res.warn("realtime", f"answered only {len(answered)} of {n} realtime ticks")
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
        welcome = Welcome(robots=owned, mode="lockstep", tick=0, run=RUN, deadline_s=5, crumb_key=KEY).to_wire()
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
        peer.send(Welcome(robots=owned, mode="lockstep", tick=0, run=RUN, deadline_s=5, crumb_key=KEY))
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
