"""The Python client against a real arena-server on 127.0.0.1 port 0: handshake, typed errors, the crumb channel,
and lockstep determinism with Python controller processes (and their twin-ness with the C++ ones)."""
from __future__ import annotations

import socket
import subprocess
import threading
import time

import pytest

import arena_run as R
from arena_client import (Client, ClientError, Crumb, CrumbChannel, CrumbInbox, ErrorCode, Sensor, codec,
                          parse_address)


@pytest.fixture
def server(server_bin, tmp_path):
    """A lockstep server for 2 robots (not started until both are claimed)."""
    s = R.start_server("--time-limit", "5", robots=2, metrics=tmp_path / "metrics.json")
    yield s
    s.stop()


def test_parse_address():
    assert str(parse_address("127.0.0.1:4700")) == "127.0.0.1:4700"
    a = parse_address("arena-server listening tcp=127.0.0.1:47000 udp=47001 run=x")
    assert (a.host, a.port) == ("127.0.0.1", 47000)
    with pytest.raises(ClientError) as info:
        parse_address("nonsense")
    assert info.value.code is None
    # a Unix-domain socket: named directly, or preferred when the listening line has one
    assert parse_address("unix:run/a.sock").unix_path == "run/a.sock"
    u = parse_address("arena-server listening tcp=127.0.0.1:47000 udp=47001 run=x unix=run/a.sock")
    assert u.unix_path == "run/a.sock" and str(u) == "unix:run/a.sock"
    # the shared-memory transport's address: this client keeps to the socket it names
    assert parse_address("shm:run/a.sock").unix_path == "run/a.sock"


def test_unix_domain_socket_beside_tcp(server_bin, tmp_path):
    """--listen unix:PATH: one client over the socket, one over TCP, lockstep to the end; a client driving two
    robots answers both with one write (the server sees both demands of every tick)."""
    path = tmp_path / "arena.sock"
    s = R.start_server("--time-limit", "2", "--listen", f"unix:{path}", robots=3, metrics=tmp_path / "m.json")
    try:
        a = Client.connect(f"unix:{path}", name="py-unix", robots=[0, 1])
        b = Client.connect(s.address, name="py-tcp", robots=[2])
        assert a.welcome.robots == [0, 1] and b.welcome.robots == [2]
        seen = {0: 0, 1: 0, 2: 0}

        def drive(link):
            while (sensor := link.next_sensor(5.0)) is not None:
                seen[sensor.robot] += 1
                link.send_demand(sensor.robot, sensor.tick, 0.3, 0.0)

        threads = [threading.Thread(target=drive, args=(link,)) for link in (a, b)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert s.wait(10) == 0
        m = s.metrics()
        assert m["ticks"] == 20 and m["broken_robots"] == 0, m["per_robot"]
        assert seen == {0: 20, 1: 20, 2: 20}
        assert not path.exists()
    finally:
        s.stop()


def test_handshake_demands_fetch_report_bye(server):
    a = Client.connect(server.address, name="py-a")
    assert a.hello.protocol == "1.3" and a.hello.mode == "lockstep" and a.hello.run == server.run
    assert a.hello.crumb_port == server.udp_port and a.hello.free_robots == [0, 1]
    assert a.welcome.robots == [0] and a.lockstep and a.welcome.deadline_s > 0
    b = Client.connect(server.address, name="py-b", robots=[1])
    assert b.welcome.robots == [1]
    # both claimed: the run starts at tick 0
    sa, sb = a.next_sensor(5.0), b.next_sensor(5.0)
    assert isinstance(sa, Sensor) and (sa.robot, sa.tick, sa.time_s, sa.crumbs_due) == (0, 0, 0.0, [])
    assert sb.robot == 1 and len(sb.sonar_m) == 7 and sb.position_m is not None and sb.regions is not None
    assert a.fetch([(0, 0), (3, 4)]) == []  # ids the server does not hold are left out
    for tick in range(30):
        sa, sb = (a.next_sensor(5.0), b.next_sensor(5.0)) if tick else (sa, sb)
        assert (sa.tick, sb.tick) == (tick, tick)
        assert sa.regions is None if tick % 2 else sa.regions is not None  # 5 Hz region detectors
        a.send_demand(0, tick, 1.0, 0.0)
        b.send_demand(1, tick, 0.0, 1.0)
    a.send_report(0, {"x": 1.5, "y": 2})
    s31 = a.next_sensor(5.0)
    assert s31.tick == 30 and s31.speed_mps == pytest.approx(1.0, abs=0.05)
    a.bye()
    b.bye()
    assert a.next_sensor(2.0) is None and a.closed
    server.wait(10)
    m = server.metrics()
    assert m["per_robot"][0]["report"] == {"x": 1.5, "y": 2.0}
    assert m["per_robot"][0]["controller"] == "py-a" and m["broken_robots"] == 2  # both said bye


def test_typed_errors(server):
    with Client.connect(server.address, robots=[0]):
        with pytest.raises(ClientError) as info:
            Client.connect(server.address, robots=[0])
        assert info.value.code is ErrorCode.ROBOT_TAKEN and info.value.robot == 0 and not info.value.fatal
        with pytest.raises(ClientError) as info:
            Client.connect(server.address, robots=[5])
        assert info.value.code is ErrorCode.NO_SUCH_ROBOT
        with pytest.raises(ClientError) as info:
            Client.connect(server.address, count=2)
        assert info.value.code is ErrorCode.ROBOT_TAKEN
        with pytest.raises(ClientError) as info:
            Client.connect(server.address, protocol="2.0")
        assert info.value.code is ErrorCode.VERSION_MISMATCH and info.value.fatal


def test_non_fatal_errors_are_collected(server):
    a = Client.connect(server.address, robots=[0])
    a.send_demand(1, 0, 0.0, 0.0)  # not ours
    a.send_raw('{"type":"demand","robot":0,"tick":0,"speed_mps":"fast","turn_rate_radps":0}\n')
    b = Client.connect(server.address, robots=[1])
    assert a.next_sensor(5.0).tick == 0
    assert [e.code for e in a.errors] == [ErrorCode.NOT_OWNER, ErrorCode.BAD_FIELD]
    assert "demand.speed_mps" in a.errors[1].message
    a.close()
    b.close()


def test_server_full_and_refused_connection(server_bin):
    s = R.start_server("--max-connections", "1", robots=2)
    try:
        with Client.connect(s.address):
            with pytest.raises(ClientError) as info:
                Client.connect(s.address)
            assert info.value.code is ErrorCode.SERVER_FULL and info.value.fatal
    finally:
        s.stop()
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with pytest.raises(ClientError) as info:
        Client("127.0.0.1", port, timeout_s=2)
    assert info.value.code is None  # a transport failure, not a protocol error


def test_crumb_channel_shares_the_port(server):
    a = Client.connect(server.address, robots=[0])
    ch1 = CrumbChannel.for_client(a)
    # a second controller's socket
    ch2 = CrumbChannel(a.hello.crumb_port, a.hello.crumb_address, a.hello.run, a.welcome.crumb_key)
    try:
        crumbs = [Crumb(1.0 + i, 2.0, 0.5, i * 0.5) for i in range(100)]
        sent = ch1.broadcast(0, crumbs)
        assert len(sent) > 1 and [d.seq for d in sent] == list(range(len(sent)))
        key = a.welcome.crumb_key
        foreign = codec.encode_datagram(codec.chunk_crumbs("another-run", 1, 0, crumbs[:2])[0])
        unsigned = codec.encode_datagram(codec.chunk_crumbs(a.hello.run, 1, 0, crumbs[:2])[0]).encode()
        udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        udp.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
        udp.sendto(codec.sign_datagram(foreign, key), (a.hello.crumb_address, a.hello.crumb_port))
        udp.sendto(codec.sign_datagram(b"{not json}", key), (a.hello.crumb_address, a.hello.crumb_port))
        udp.sendto(unsigned, (a.hello.crumb_address, a.hello.crumb_port))
        udp.close()
        for ch in (ch1, ch2):  # every receiver, the sender included, gets every datagram
            got = []
            while len(got) < len(sent) and ch.wait(1.0):
                got += ch.drain()
            ch.wait(0.2)
            got += ch.drain()
            assert got == sent
            assert ch.stats.foreign == 1 and ch.stats.malformed == 1 and ch.stats.unauthenticated == 1
        assert ch1.next_seq(0) == len(sent) and ch1.next_seq(1) == 0  # seqs count per sender
    finally:
        ch1.close()
        ch2.close()
        a.close()


def test_inbox_applies_announced_datagrams_and_fetches_lost_ones(server):
    """Lockstep exactness with the real server: robot 0 attaches datagrams it never broadcast; robot 1's inbox
    must fetch them; robot 0's own inbox (it has them neither) too; both apply them in crumbs_due order."""
    a = Client.connect(server.address, robots=[0])
    b = Client.connect(server.address, robots=[1])
    ch_a, ch_b = CrumbChannel.for_client(a), CrumbChannel.for_client(b)
    inbox_a, inbox_b = CrumbInbox(ch_a, a), CrumbInbox(ch_b, b)
    try:
        s0a, s0b = a.next_sensor(5.0), b.next_sensor(5.0)
        assert inbox_a.collect(s0a) == [] and inbox_b.collect(s0b) == []
        crumbs = [Crumb(3.0, 3.0 + i, 0.1 * i, 0.0) for i in range(60)]
        lost = codec.chunk_crumbs(a.hello.run, 0, 0, crumbs)  # "broadcast", but UDP lost them all
        a.send_demand(0, 0, 0.0, 0.0, lost)
        b.send_demand(1, 0, 0.0, 0.0)
        s1a, s1b = a.next_sensor(5.0), b.next_sensor(5.0)
        assert s1a.crumbs_due == s1b.crumbs_due == [d.id for d in lost]
        assert inbox_b.collect(s1b) == lost and inbox_a.collect(s1a) == lost
        assert ch_b.stats.fetched == len(lost)
        assert inbox_b.collect(s1b) == lost  # the same tick again (another robot of this process): the same list
        a.send_demand(0, 1, 0.0, 0.0)
        b.send_demand(1, 1, 0.0, 0.0)
        s2b = b.next_sensor(5.0)
        assert s2b.crumbs_due == [] and inbox_b.collect(s2b) == []
    finally:
        ch_a.close()
        ch_b.close()
        a.close()
        b.close()


def test_inbox_prefers_the_owners_copy_and_caps_what_it_holds(server):
    """Another key holder broadcasts its own version of robot 0's next datagram first: robot 1's inbox holds both
    copies, cannot tell which is the owner's, and fetches the server's (the owner's attached copy). Datagrams that
    are never announced are held up to the inbox's cap, the smallest ids dropped first (counted)."""
    a = Client.connect(server.address, robots=[0])
    b = Client.connect(server.address, robots=[1])
    ch_a, ch_b, ch_c = CrumbChannel.for_client(a), CrumbChannel.for_client(b), CrumbChannel.for_client(b)
    inbox_b, small = CrumbInbox(ch_b, b), CrumbInbox(ch_c, b, max_held=3)
    udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    udp.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
    to = (a.hello.crumb_address, a.hello.crumb_port)
    try:
        s0a, s0b = a.next_sensor(5.0), b.next_sensor(5.0)
        fake = codec.chunk_crumbs(a.hello.run, 0, 0, [Crumb(9.0, 9.0, 0.0, 0.0)])[0]
        udp.sendto(codec.sign_datagram(codec.encode_datagram(fake), b.welcome.crumb_key), to)
        for seq in range(5):  # robot 5's datagrams: never announced
            never = codec.chunk_crumbs(a.hello.run, 5, seq, [Crumb(1.0, 1.0, 0.0, 0.0)])[0]
            udp.sendto(codec.sign_datagram(codec.encode_datagram(never), b.welcome.crumb_key), to)
        ch_b.wait(1.0)
        ch_c.wait(1.0)
        time.sleep(0.1)
        assert inbox_b.collect(s0b) == [] and small.collect(s0b) == []
        assert ch_c.stats.held_dropped == 3 and len(small._held) == 3
        real = ch_a.broadcast(0, [Crumb(2.0, 3.0, 0.5, 0.0)])
        a.send_demand(0, 0, 0.0, 0.0, real)
        b.send_demand(1, 0, 0.0, 0.0)
        s1b = b.next_sensor(5.0)
        assert s1b.crumbs_due == [real[0].id] == [fake.id]
        assert inbox_b.collect(s1b) == real
        assert ch_b.stats.disputed == 1 and ch_b.stats.fetched == 1
    finally:
        udp.close()
        ch_c.close()
        ch_a.close()
        ch_b.close()
        a.close()
        b.close()


def test_lockstep_determinism_and_cpp_twin(server_bin, cpp_controller_bin, tmp_path):
    """Python Ants: two runs with the same seed give the same state_hash (the second with processes driving
    several robots each, sharing one crumb inbox); a run of C++ Ants gives it too (the Python Ant is a bit-exact
    twin), crumbs included: the first goal is reached and trails are shared."""
    runs = [R.lockstep_run("py", 10, 1, 70, tmp_path / "py1.json"),
            R.lockstep_run("py", 10, 1, 70, tmp_path / "py2.json", counts=[5, 3, 1, 1]),
            R.lockstep_run("cpp", 10, 1, 70, tmp_path / "cpp.json")]
    hashes = [m["state_hash"] for m in runs]
    assert hashes[0] == hashes[1], "Python Ants: the same seed must give the same run"
    assert runs[0]["broken_robots"] == 0 and runs[0]["time_to_first_goal_s"] is not None
    assert any(r["report"]["crumbs_received"] > 0 for r in runs[0]["per_robot"])
    assert hashes[0] == hashes[2], "a Python Ant and a C++ Ant with the same seed should behave identically"
    assert [r["report"] for r in runs[0]["per_robot"]] == [r["report"] for r in runs[2]["per_robot"]]


def test_python_controller_flags_match_arena_controller(cpp_controller_bin):
    """Every option of arena-controller exists in the Python controller, with the same default."""
    import re
    from arena_client.controllers.__main__ import build_parser
    cpp = subprocess.run([str(cpp_controller_bin), "--help"], capture_output=True, text=True).stdout
    py = {a.option_strings[0]: a.default for a in build_parser()._actions if a.option_strings}
    for flag, default in re.findall(r"(--[a-z-]+)(?: [A-Z:]+)?(?:=(\S+))?", cpp):
        if flag == "--help":
            continue
        assert flag in py, flag
        if default and re.match(r"^-?[0-9.]+$", default):
            assert float(py[flag]) == float(default), flag
