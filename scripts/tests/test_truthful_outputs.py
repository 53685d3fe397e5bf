"""The pictures and metrics tell the truth: crumbs.json (what final.png, the video and Figures 3 and
8 draw) holds exactly the crumbs on a controller's global list, and metrics.json says whether the
window after the first goal completed. Real server, real sockets, real controllers."""
import json
import os
import subprocess
import sys

import pytest

from conftest import REPO_ROOT, needs_real

sys.path.insert(0, os.path.join(REPO_ROOT, "clients", "python"))
import arena_run  # noqa: E402

# a 12 m room with home and goal 4 m apart: Ant robots random-walk into the goal within seconds,
# so a 90 s run announces many trails and sees many of them evaporate
ROOM = "\\n".join(["#" * 24] + ["#" + "." * 22 + "#"] * 22 + ["#" * 24])  # YAML "\n" escapes
WORLD = f"""map: {{ascii: "{ROOM}", resolution_m: 0.5}}
zones: [{{name: home, min_m: [0.6, 0.6], max_m: [4, 4]}}, {{name: goal, min_m: [7, 7], max_m: [11.4, 11.4]}}]
robots: {{count: 6, start_zone: home, max_speed_mps: 4.0}}
"""


def _drive(server, lifetime_from):
    """All robots from this process with the Python Ant; returns one controller after its last step."""
    from arena_client.client import Client
    from arena_client.controllers.controller import Controller, ControllerParams, Kind
    from arena_client.crumb_channel import CrumbChannel, CrumbInbox

    params = ControllerParams()
    params.ant.lifetime_from_drop = lifetime_from == "drop"
    link = Client(server.host, server.port, name="ant", robots=[], count=6)
    channel = CrumbChannel.for_client(link)
    inbox = CrumbInbox(channel, link)
    brains = {i: Controller(Kind.ANT, params, 1000 + i) for i in link.welcome.robots}
    announced = 0
    while True:
        sensor = link.next_sensor(10.0)
        if sensor is None:
            assert link.end is not None or link.closed, "no sensor for 10 s"
            break
        out = brains[sensor.robot].step(sensor, inbox.collect(sensor))
        sent = channel.broadcast(sensor.robot, out.announce) if out.announce else []
        announced += len(out.announce)
        link.send_demand(sensor.robot, sensor.tick, out.command.speed_mps, out.command.turn_rate_radps, sent)
    link.bye()
    return brains, announced


@needs_real
@pytest.mark.parametrize("lifetime_from", ["announce", "drop"])
def test_crumbs_drawn_are_the_crumbs_the_controllers_hold(tmp_path, lifetime_from):
    world = tmp_path / "room.yaml"
    world.write_text(WORLD)
    crumbs_path = tmp_path / "crumbs.json"
    extra = ["--crumb-lifetime-from-drop"] if lifetime_from == "drop" else []
    server = arena_run.start_server("--seed", "4", "--time-limit", "90", "--crumbs", str(crumbs_path), *extra,
                                    world=world, robots=6, metrics=tmp_path / "m.json")
    try:
        brains, announced = _drive(server, lifetime_from)
        assert server.wait(60) == 0
    finally:
        server.stop()
    drawn = sorted(tuple(c) for c in json.loads(crumbs_path.read_text()))
    lists = [sorted((c.x_m, c.y_m, c.heading_rad) for c in b.global_crumbs.live()) for b in brains.values()]
    assert all(x == lists[0] for x in lists), "every robot holds the same global list in lockstep"
    received = brains[0].stats.crumbs_received
    # a meaningful check: trails were announced, some evaporated, some are alive
    assert announced > 200 and 0 < len(drawn) < received, (announced, len(drawn), received)
    assert drawn == lists[0]


def _trial(tmp_path, name, *args):
    out = tmp_path / name
    r = subprocess.run([str(arena_run.built("arena-trial")), "--world", os.path.join(REPO_ROOT, "maps", "easy.yaml"),
                        "--controller", "directed", "--robots", "3", "--seed", "1", "--out", str(out), "--quiet",
                        *args], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads((out / "metrics.json").read_text())


@needs_real
def test_window_complete_says_whether_the_time_limit_cut_the_window(tmp_path):
    cut = _trial(tmp_path, "cut", "--window", "120", "--time-limit", "40")
    assert cut["time_to_first_goal_s"] is not None and cut["end_reason"] == "time_limit"
    assert cut["window_complete"] is False
    full = _trial(tmp_path, "full", "--window", "20")
    assert full["end_reason"] == "goal_window" and full["window_complete"] is True
    assert full["time_limit_s"] == 720.0, "the default time limit leaves room for a first goal by 600 s + the window"
