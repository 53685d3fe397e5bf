"""The server checker: starts a real arena-server and checks its answers to every malformed line of
protocol/examples/cases.json and to the session rules (protocol/PROTOCOL.md is the contract)."""
from __future__ import annotations

import json
import re
import socket
import subprocess
import time
from typing import Any, List, Optional

from .common import (codec, Crumb, CrumbDatagram, Datagrams, DecodeError, Demand, e_text, End, Error, Hello,
                     load_cases, Peer, Results, ROOT, Sensor, VERSION, Welcome)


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
        msg = {"type": "join", "protocol": VERSION, "name": "conformance"}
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
        if not (isinstance(h, Hello) and h.protocol == "1.3" and h.mode == "lockstep" and h.robots == 3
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
        # section 10 rule 5: copies are compared with what the server heard by UDP as decoded values, not bytes,
        # and the owner's copy overrules a different one heard by UDP (section 9: signed with welcome's key)
        key = w.crumb_key
        same = CrumbDatagram(run=srv.run, sender=0, seq=1, crumbs=[Crumb(3.0, 3.5, 0.5, 0.1)])
        changed = CrumbDatagram(run=srv.run, sender=0, seq=2, crumbs=[Crumb(4.0, 4.5, 0.5, 0.1)])
        udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        udp.sendto(codec.sign_datagram(('{"crumbs":[[3.000,35e-1,0.50,0.1]],"parts":1,"part":0,"seq":1,"sender":0,'
                                        '"run":"%s","v":1.0,"type":"crumbs"}' % srv.run), key),
                   ("127.0.0.1", srv.udp_port))
        udp.sendto(codec.sign_datagram(codec.encode_datagram(CrumbDatagram(run=srv.run, sender=0, seq=2,
                                                                           crumbs=[Crumb(4.0, 4.5, 0.5, 0.2)])), key),
                   ("127.0.0.1", srv.udp_port))
        # an unsigned, well-formed datagram with a future id of robot 0: the server must not keep it
        udp.sendto(codec.encode_datagram(CrumbDatagram(run=srv.run, sender=0, seq=3,
                                                       crumbs=[Crumb(8.0, 8.0, 0.5, 0.2)])).encode(),
                   ("127.0.0.1", srv.udp_port))
        udp.close()
        unsigned_future = CrumbDatagram(run=srv.run, sender=0, seq=3, crumbs=[Crumb(5.0, 5.0, 0.5, 0.1)])
        time.sleep(0.2)
        # robot 2 stops answering: broken after the 0.5 s deadline; robot 0 and 1 go on
        a.send(Demand(robot=0, tick=1, speed_mps=0.4, turn_rate_radps=0, crumbs=[same, changed, unsigned_future]))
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
            if tick == 2:
                want = [(0, 1), (0, 2), (0, 3)]
                res.check(sa.crumbs_due == want and sb.crumbs_due == want, "copies_compared_decoded",
                          "a copy equal in value to the datagram heard by UDP (other bytes) is announced, and so is "
                          "the owner's copy that differs from the one heard",
                          f"tick 2 crumbs_due: {sa.crumbs_due} / {sb.crumbs_due}, expected {want}")
                b.send({"type": "fetch", "ids": [[0, 2], [0, 3]]})
                got = b.read_non_sensor()
                res.check(isinstance(got, Datagrams) and [d.to_wire() for d in got.items] ==
                          [changed.to_wire(), unsigned_future.to_wire()], "owner_copy_wins",
                          "the owner's attached copies are the datagrams, not the copy heard by UDP nor an unsigned "
                          "one (sections 9, 10)", f"fetch answered {describe(got)}")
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
