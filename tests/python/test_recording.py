"""Recordings (docs/recording.md) of real runs: what the viewer was shown live is what the
recording holds and what arena-replay serves, exactly; a killed run leaves a readable prefix;
arena-replay renders pictures and videos from a recording."""
from __future__ import annotations

import signal
import struct
import subprocess
import time

import pytest

import arena_run
import viewer_run
from ws_peer import WsPeer


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """A lockstep run of 3 Ant robots, 30 simulated s, recorded and watched; the frames the viewer got."""
    tmp = tmp_path_factory.mktemp("recorded")
    s = viewer_run.start_server("--viewer", "0", "--record", str(tmp / "run.jsonl.gz"), "--time-limit", "30",
                                log=tmp / "server.log", robots=3)
    viewer = WsPeer(s.host, s.port)
    viewer.next_of("map")
    controllers = viewer_run.cpp_controllers(f"127.0.0.1:{s.tcp_port}", 3)
    frames = [m for m in viewer.until_end() if m["type"] == "frame"]
    assert s.process.wait(60) == 0
    for c in controllers:
        c.wait(30)
    return tmp / "run.jsonl.gz", frames, tmp


def test_the_recording_holds_what_the_live_viewer_was_shown(recorded):
    path, frames, _ = recorded
    rec = viewer_run.read_recording(path)
    assert rec["header"]["format"] == "arena-recording" and rec["header"]["version"] == 1
    assert rec["end"] == {"end": "time_limit", "ticks": 301}
    assert sorted(rec["ticks"]) == list(range(301))
    assert frames, "the viewer got frames"
    for f in frames:
        line = rec["ticks"][f["tick"]]
        assert [r[:6] for r in line["r"]] == [r[:6] for r in f["robots"]], f["tick"]
        assert [r[8:10] for r in line["r"]] == [r[6:8] for r in f["robots"]]
        assert line["d"] == f["deliveries"]


def test_replay_serves_every_recorded_pose_exactly(recorded, tmp_path):
    path, _, _ = recorded
    rec = viewer_run.read_recording(path)
    r = viewer_run.start_replay(path, tmp_path / "replay.log")
    try:
        v = WsPeer(r.host, r.port)
        m = v.next_of("map")
        assert m["replay"]["first_tick"] == 0 and m["replay"]["last_tick"] == 300 and m["control"] is True
        v.send({"pause": True})
        for tick in (0, 1, 150, 299, 300):
            v.send({"seek": tick})
            while (f := v.next_of("frame"))["tick"] != tick:
                pass
            line = rec["ticks"][tick]
            assert [x[:6] for x in line["r"]] == [x[:6] for x in f["robots"]], tick
            assert [[round(c, 3) for c in crumb] for crumb in line["crumbs"]] == f["crumbs"]
    finally:
        r.stop()


def test_replay_renders_a_picture_and_a_video(recorded):
    path, _, tmp = recorded
    replay = arena_run.built("arena-replay")
    png, avi = tmp / "t15.png", tmp / "run.avi"
    out = subprocess.run([str(replay), str(path), "--screenshot", "15", str(png)],
                                       capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    head = png.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", head[16:24]) == (667, 667)
    assert "tick 150" in out.stderr
    out = subprocess.run([str(replay), str(path), "--video", str(avi)], capture_output=True,
                                       text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "301 frames" in out.stderr and avi.read_bytes()[:4] == b"RIFF"


def test_a_killed_run_leaves_a_readable_recording(tmp_path):
    path = tmp_path / "killed.jsonl.gz"
    s = viewer_run.start_server("--record", str(path), "--time-limit", "100000", log=tmp_path / "server.log",
                                robots=2)
    controllers = viewer_run.cpp_controllers(f"127.0.0.1:{s.tcp_port}", 2)
    # the writer flushes once a second: wait for two flushes after the start
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and path.stat().st_size < 20000:
        time.sleep(0.1)
    time.sleep(1.2)
    s.process.send_signal(signal.SIGKILL)
    s.process.wait(10)
    for c in controllers:
        c.wait(30)
    rec = viewer_run.read_recording(path)
    assert rec["end"] is None and len(rec["ticks"]) > 10
    assert sorted(rec["ticks"]) == list(range(len(rec["ticks"])))
    out = subprocess.run([str(arena_run.built("arena-replay")), str(path), "--screenshot", "0",
                                        str(tmp_path / "t0.png")], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "did not end" in out.stderr
