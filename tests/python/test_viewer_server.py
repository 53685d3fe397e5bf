"""The browser viewer's server without a browser: ports, the page over HTTP, lockstep runs the
same with and without viewers, viewers that stop reading or send bad input (docs/viewer.md)."""
from __future__ import annotations

import http.client
import json
import re
import time
from pathlib import Path

import pytest

import arena_run
import viewer_run
from ws_peer import WsPeer


@pytest.fixture(autouse=True)
def _built():
    arena_run.built("arena-server")


def test_no_viewer_port_unless_asked(tmp_path):
    s = viewer_run.start_server("--time-limit", "0", log=tmp_path / "server.log")
    try:
        assert s.url == ""
        assert viewer_run.listening_ports(s.process.pid) == {s.tcp_port}
    finally:
        s.stop()


def test_viewer_listens_on_loopback_and_serves_only_the_page(tmp_path):
    s = viewer_run.start_server("--viewer", "0", log=tmp_path / "server.log")
    try:
        assert s.host == "127.0.0.1"
        assert viewer_run.listening_ports(s.process.pid) == {s.tcp_port, s.port}
        c = http.client.HTTPConnection(s.host, s.port, timeout=10)
        for path, status, kind in [("/", 200, "text/html"), ("/viewer.js", 200, "text/javascript"),
                                   ("/viewer.css", 200, "text/css"), ("/../CMakeLists.txt", 404, "text/plain"),
                                   ("/nothing.html", 404, "text/plain")]:
            c.request("GET", path)
            r = c.getresponse()
            body = r.read()
            assert (r.status, r.getheader("Content-Type").split(";")[0]) == (status, kind), path
        c.request("POST", "/", body=b"x")
        assert c.getresponse().status == 405
    finally:
        s.stop()


def _lockstep_hash(tmp_path: Path, name: str, *server_args: str, watch: bool) -> int:
    metrics = tmp_path / f"{name}.json"
    s = viewer_run.start_server("--time-limit", "40", "--seed", "3", "--metrics", str(metrics), *server_args,
                                log=tmp_path / f"{name}.log", robots=3)
    peers = []
    if watch:
        # one viewer that reads and selected a robot, one that never reads
        peers = [WsPeer(s.host, s.port), WsPeer(s.host, s.port, recv_buffer=4096)]
        assert peers[0].next_of("map")["robots"] == 3
        peers[0].send({"select": 1})
    controllers = viewer_run.cpp_controllers(f"127.0.0.1:{s.tcp_port}", 3)
    seen = sum(m.get("type") == "frame" for m in peers[0].until_end()) if watch else 0
    assert s.process.wait(60) == 0
    for c in controllers:
        c.wait(30)
    if watch:
        assert seen >= 1
    return json.loads(metrics.read_text())["state_hash"]


def test_lockstep_run_is_the_same_with_viewers_and_a_recording(tmp_path):
    plain = _lockstep_hash(tmp_path, "plain", watch=False)
    watched = _lockstep_hash(tmp_path, "watched", "--viewer", "0", "--record", str(tmp_path / "run.jsonl.gz"),
                             watch=True)
    assert watched == plain
    rec = viewer_run.read_recording(tmp_path / "run.jsonl.gz")
    assert rec["end"]["end"] == "time_limit" and max(rec["ticks"]) == 400


OPEN_FIELD = """\
map:
  resolution_m: 0.5
  ascii: |
{rows}
zones:
  - {{name: home, min_m: [1, 1], max_m: [59, 59]}}
  - {{name: goal, min_m: [58, 58], max_m: [59, 59]}}
"""


def test_a_viewer_that_stops_reading_loses_frames_not_memory(tmp_path):
    # realtime, 10 Hz ticks and so 10 Hz frames of 1000 robots (some 130 kB each); nobody drives them
    world = tmp_path / "open.yaml"
    world.write_text(OPEN_FIELD.format(rows="\n".join("    " + "." * 120 for _ in range(120))))
    s = viewer_run.start_server("--viewer", "0", "--wait-for", "0", "--time-limit", "8", world=world,
                                log=tmp_path / "server.log", robots=1000, mode="realtime")
    try:
        stalled = WsPeer(s.host, s.port, recv_buffer=4096)
        stalled.next_of("map")  # then it reads no more: its socket buffers fill within a second or two
        reader = WsPeer(s.host, s.port)
        assert reader.next_of("map")["robots"] == 1000
        ticks = [m["tick"] for m in reader.until_end() if m["type"] == "frame"]
        assert s.process.wait(30) == 0
    finally:
        s.stop()
    assert ticks == sorted(ticks) and len(ticks) >= 40, "the reading viewer kept getting frames"
    stats = {int(m[0]): tuple(map(int, m[1:])) for m in
             re.findall(r"viewer (\d+): (\d+) frames sent, (\d+) dropped, at most (\d+) waiting", s.log_text())}
    assert len(stats) == 2, s.log_text()
    (sent, dropped, peak), (reader_sent, _, _) = stats[min(stats)], stats[max(stats)]
    # every frame the stalled viewer was given was sent or dropped: at most one waited, besides the one in flight
    assert dropped > 0 and peak <= 2, stats
    assert sent + dropped >= reader_sent - 2, stats
    stalled.close()


@pytest.mark.parametrize("bad", ["not json", '{"select": 99}', '{"dance": 1}', '{"speed": -1}', "[1,2]",
                                 "binary", "oversize"])
def test_bad_input_closes_only_that_viewer(tmp_path, bad):
    s = viewer_run.start_server("--viewer", "0", "--wait-for", "0", "--time-limit", "600",
                                log=tmp_path / "server.log", robots=2, mode="realtime")
    try:
        good, evil = WsPeer(s.host, s.port), WsPeer(s.host, s.port)
        good.next_of("frame")
        evil.next_of("map")
        if bad == "binary":
            evil.send_raw(2, b"\x00\x01")
        elif bad == "oversize":
            evil.send({"select": 0, "pad": "x" * 10000})
        else:
            evil.send(bad)
        assert evil.close_code() in (1008, 1009)
        before = good.next_of("frame")["tick"]
        assert good.next_of("frame")["tick"] > before, "the other viewer still gets frames"
        assert s.process.poll() is None
        # a read-only viewer asking for control gets an error, not a close
        good.send({"pause": True})
        assert "read-only" in good.next_of("error")["message"]
        assert good.next_of("frame")["status"]["paused"] is False
    finally:
        s.stop()


def test_viewer_control_pauses_and_sets_the_speed_of_a_realtime_run(tmp_path):
    s = viewer_run.start_server("--viewer", "0", "--viewer-control", "--wait-for", "0", "--time-limit", "600",
                                log=tmp_path / "server.log", robots=2, mode="realtime")
    try:
        v = WsPeer(s.host, s.port)
        assert v.next_of("map")["control"] is True
        v.send({"pause": True})
        while not (f := v.next_of("frame"))["status"]["paused"]:
            pass
        time.sleep(0.5)
        v.send({"speed": 4})
        again = v.next_of("frame")
        assert again["tick"] == f["tick"] and again["status"]["speed"] == 4, "paused: no tick went by"
        v.send({"pause": False})
        while (g := v.next_of("frame"))["tick"] <= f["tick"] + 8:
            assert not g["status"]["paused"] or g["tick"] == f["tick"]
    finally:
        s.stop()
