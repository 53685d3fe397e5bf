"""The Python behaviours and controllers: unit tests of each decision, and a replay of the same inputs through the
C++ controllers (tests/python/cpp_reference/replay.cpp) that must give bit-identical commands and reports."""
from __future__ import annotations

import json
import math
import random
import subprocess

import pytest

from arena_client import codec
from arena_client.controllers import (Command, Controller, ControllerParams, FollowHeading, Frustration,
                                      FrustrationParams, GlobalCrumbs, Kind, MotionParams, Percept, RandomWalk,
                                      SteerToAvoid, circular_mean, parse_kind, wrap, RANDOM_WALK_STREAM)
from arena_client.messages import Crumb, CrumbDatagram, Sensor
from arena_client.rng import Rng

DEG = math.pi / 180
CLEAR = [5.0] * 7


def percept(sonar=CLEAR, heading=0.0, speed=0.0, t=0.0) -> Percept:
    return Percept(time_s=t, heading_rad=heading, speed_mps=speed, sonar_m=list(sonar))


def test_wrap():
    assert wrap(math.pi) == math.pi
    assert wrap(-math.pi) == math.pi  # (-pi, pi]
    assert wrap(1.5 * math.pi) == pytest.approx(-0.5 * math.pi)
    assert wrap(-7.0) == pytest.approx(-7.0 + 2 * math.pi)


def test_circular_mean_across_plus_minus_180():
    mean = circular_mean([179 * DEG, -179 * DEG])
    assert abs(abs(mean) - math.pi) < 1e-9  # 180 degrees, where the arithmetic mean says 0
    assert circular_mean([170 * DEG, -170 * DEG, 180 * DEG]) == pytest.approx(math.pi, abs=1e-9) or \
        circular_mean([170 * DEG, -170 * DEG, 180 * DEG]) == pytest.approx(-math.pi, abs=1e-9)
    assert circular_mean([10 * DEG, -30 * DEG]) == pytest.approx(-10 * DEG)
    assert circular_mean([0.0, math.pi]) is None  # they cancel out
    assert circular_mean([]) is None


def test_global_crumbs_expire_after_lifetime():
    g = GlobalCrumbs(20.0)
    g.add([Crumb(1.0, 1.0, 0.5, 0.0), Crumb(1.5, 1.0, 0.7, 0.0)], now_s=10.0)
    g.add([Crumb(10.0, 10.0, -1.0, 0.0)], now_s=15.0)
    g.expire(29.9)
    assert g.mean_heading_near(1.0, 1.0, 2.0) == pytest.approx(0.6)
    assert g.mean_heading_near(1.0, 1.0, 0.4) == pytest.approx(0.5)  # only the crumb within the radius
    g.expire(30.0)  # received at 10 s, lifetime 20 s: gone at 30 s exactly
    assert g.mean_heading_near(1.0, 1.0, 2.0) is None
    assert g.mean_heading_near(10.0, 10.0, 2.0) == pytest.approx(-1.0)
    g.expire(35.0)
    assert g.mean_heading_near(10.0, 10.0, 2.0) is None


def test_global_crumbs_radius_is_inclusive_and_compaction_keeps_live_ones():
    g = GlobalCrumbs(5.0)
    g.add([Crumb(3.0, 4.0, 1.0, 0.0)], 0.0)
    assert g.mean_heading_near(0.0, 0.0, 5.0) == pytest.approx(1.0)  # distance exactly 5
    assert g.mean_heading_near(0.0, 0.0, 4.999) is None
    for t in range(3000):
        g.add([Crumb(0.0, 0.0, 0.25, float(t))], float(t))
        g.expire(float(t))
    assert len(g.live()) == 5 and g.mean_heading_near(0.0, 0.0, 1.0) == pytest.approx(0.25)


def _scan_of_the_whole_list(live, x_m, y_m, radius_m):
    """What mean_heading_near means: every live crumb, in order of arrival, tested by distance."""
    sx = sy = 0.0
    n = 0
    for c in live:
        dx, dy = c[0] - x_m, c[1] - y_m
        if dx * dx + dy * dy > radius_m * radius_m:
            continue
        sx += math.cos(c[2])
        sy += math.sin(c[2])
        n += 1
    if n == 0 or math.hypot(sx, sy) < 1e-9 * n:
        return None
    return math.atan2(sy, sx)


@pytest.mark.parametrize("from_drop", [False, True])
def test_the_crumb_grid_finds_what_a_scan_of_the_whole_list_finds(from_drop):
    g = GlobalCrumbs(30.0, from_drop)
    rng = random.Random(7)
    # robots' positions near cell edges, on them, and coordinates with no cell
    odd = [0.0, -0.0, 2.0, -2.0, 1.9999999999999998, 4.000000000000001, 1e9, -1e12, math.inf, -math.inf, math.nan]
    for t in range(400):
        arrived = [Crumb(odd[t % len(odd)] if k == 0 else rng.uniform(-12, 12), rng.uniform(-12, 12),
                         rng.uniform(-3.2, 3.2), t * 0.5 - (rng.uniform(0, 25) if from_drop else 0.0))
                   for k in range(12)]
        g.add(arrived, t * 0.5)
        g.expire(t * 0.5)
        live = g.live()
        for radius in (0.0, 0.7, 2.0, 3.99, -2.0, 30.0, math.nan):
            for q in range(4):
                x = odd[(t + 3) % len(odd)] if q == 0 else rng.uniform(-12, 12)
                y = rng.uniform(-12, 12)
                assert g.mean_heading_near(x, y, radius) == _scan_of_the_whole_list(live, x, y, radius), (t, x, y, radius)
    assert len(g) < 400 * 12  # the list was compacted on the way


def test_a_crumb_the_distance_test_rounds_into_the_radius_is_found_across_a_cell_edge():
    # 1.9999999999999998 - 4.0 rounds to -2.0: within 2 m of x = 4 for the distance test, though below 4 - 2 = 2.0,
    # a cell edge, in the cell before the one 4 - 2 falls in
    g = GlobalCrumbs(20.0)
    g.add([Crumb(1.9999999999999998, 0.0, 0.5, 0.0)], 0.0)
    assert g.mean_heading_near(4.0, 0.0, 2.0) == pytest.approx(0.5)


def test_a_crumb_heading_that_is_not_finite_makes_the_mean_nan_as_in_cpp():
    g = GlobalCrumbs(20.0)
    g.add([Crumb(0.0, 0.0, math.inf, 0.0), Crumb(9.0, 9.0, 0.5, 0.0)], 0.0)
    assert math.isnan(g.mean_heading_near(0.0, 0.0, 1.0))
    assert g.mean_heading_near(9.0, 9.0, 1.0) == pytest.approx(0.5)


def test_frustration_latch_timing():
    f = Frustration(FrustrationParams())  # slow < 0.15 m/s for 1 s latches RandomWalk for 3 s
    ticks = [k / 10 for k in range(61)]
    latched = [f.update(t, 0.0) for t in ticks]
    first = latched.index(True)
    assert ticks[first] == 1.0  # slow since 0.0, patience 1 s
    assert all(latched[first:first + 30]) and ticks[first + 29] == 3.9  # latched 1.0 <= t < 4.0
    assert latched[40] is False  # 4.0: the latch ran out, watching afresh from 4.0
    assert latched[49] is False and latched[50] is True  # slow again for 1 s: latched at 5.0


def test_frustration_moving_resets_patience():
    f = Frustration(FrustrationParams())
    assert not f.update(0.0, 0.0)
    assert not f.update(0.9, 0.1)
    assert not f.update(0.95, 0.2)  # moving: the slow spell is over
    assert not f.update(1.0, 0.0)
    assert not f.update(1.9, -0.1)  # reversing slowly is slow too
    assert f.update(2.0, 0.0)


def test_steer_to_avoid_decisions():
    avoid = SteerToAvoid(MotionParams())
    base = Command(4.0, 0.3)
    assert avoid.apply(percept(CLEAR), base) == base  # nothing near: unchanged
    left = avoid.apply(percept([5, 5, 5, 5, 1.2, 5, 5]), base)
    assert left.turn_rate_radps == -2.5 and left.speed_mps == 4.0  # obstacle left: steer right
    right = avoid.apply(percept([5, 1.0, 5, 5, 5, 5, 5]), Command(0.0, 0.0))
    assert right.turn_rate_radps == 2.5 and right.speed_mps == 2.0  # steer left, at least half cruise
    assert avoid.apply(percept([0.6, 5, 5, 5, 5, 5, 5]), base).turn_rate_radps == 2.5  # -90 beam: to the right
    assert avoid.apply(percept([5, 5, 5, 5, 5, 5, 0.6]), base).turn_rate_radps == -2.5  # +90 beam: to the left
    both_left_nearer = avoid.apply(percept([5, 1.4, 5, 5, 0.9, 5, 5]), base)
    assert both_left_nearer.turn_rate_radps == -2.5
    both_right_nearer = avoid.apply(percept([5, 0.9, 5, 5, 1.4, 5, 5]), base)
    assert both_right_nearer.turn_rate_radps == 2.5
    stop = avoid.apply(percept([5, 5, 5, 0.7, 5, 5, 5]), base)
    assert stop.speed_mps == 0.0 and stop.turn_rate_radps == 0.3  # close in front: stop


def test_follow_heading_turns_then_drives():
    follow = FollowHeading(MotionParams())
    assert follow.step(percept(heading=0.0), 1.0) == Command(0.0, 3.0)  # error 1 rad: turn in place
    assert follow.step(percept(heading=0.0), -2.0) == Command(0.0, -5.0)  # clamped to max_turn
    c = follow.step(percept(heading=1.0), 1.1)
    assert c.speed_mps == 4.0 and c.turn_rate_radps == pytest.approx(0.3)
    assert follow.step(percept(heading=3.0), -3.0).turn_rate_radps > 0  # the short way round, across +-pi


def test_random_walk_draws_from_the_cpp_stream():
    walk = RandomWalk(MotionParams(), seed=1000004)
    assert walk.step(percept(CLEAR)) == Command(4.0, 0.0)
    blocked = [5, 5, 5, 0.9, 5, 5, 5]
    target = Rng(1000004, RANDOM_WALK_STREAM).uniform(-math.pi, math.pi)
    c = walk.step(percept(blocked, heading=0.0))
    assert walk.target == target
    assert c == Command(0.0, math.copysign(5.0, wrap(target - 0.0)))
    # once facing the target (within tolerance) it drives on and forgets it
    assert walk.step(percept(CLEAR, heading=target + 0.1)) == Command(4.0, 0.0) and walk.target is None
    walk.step(percept(blocked))
    walk.reset()
    assert walk.target is None


def sensor(t: int, **kw) -> Sensor:
    base = dict(robot=0, tick=t, time_s=t / 10, position_m=[2.0, 2.0], heading_rad=0.5, speed_mps=1.0,
                turn_rate_radps=0.0, sonar_m=list(CLEAR), crumbs_due=[])
    base.update(kw)
    return Sensor(**base)


def test_ant_announces_on_reaching_goal_and_home():
    ant = Controller(Kind.ANT, ControllerParams(), seed=5)
    outs = [ant.step(sensor(t, loaded=t >= 20)) for t in range(21)]
    assert [len(o.announce) for o in outs[:20]] == [0] * 20
    assert len(outs[20].announce) == 5  # a crumb every 0.5 s from 0.0 to 2.0 s
    # crumbs point goal-ward: dropped before the goal they keep the heading (the flip tick belongs to that trip)
    assert {c.heading_rad for c in outs[20].announce} == {0.5}
    outs = [ant.step(sensor(t, loaded=t < 40)) for t in range(21, 41)]
    home = outs[-1].announce
    assert len(home) == 4 and all(c.heading_rad == pytest.approx(wrap(0.5 + math.pi)) for c in home)
    r = ant.report()
    assert r["announcements"] == 2 and r["crumbs_announced"] == 9 and r["ticks"] == 41


def test_ant_follows_crumbs_and_reverses_them_when_loaded():
    ant = Controller(Kind.ANT, ControllerParams(), seed=5)
    d = CrumbDatagram(run="r", sender=3, seq=0, crumbs=[Crumb(2.5, 2.0, 1.0, 0.0), Crumb(1.5, 2.0, 1.2, 0.0)])
    out = ant.step(sensor(0, heading_rad=1.1), [d])
    assert out.command.speed_mps == 4.0 and out.command.turn_rate_radps == pytest.approx(0.0, abs=1e-12)
    out = ant.step(sensor(1, heading_rad=1.1, loaded=True))
    assert out.command.speed_mps == 0.0 and abs(out.command.turn_rate_radps) == 5.0  # mean + pi: turn around
    assert ant.report()["crumbs_received"] == 2 and ant.report()["random_walk_fraction"] == 0.0


def test_parse_kind():
    assert parse_kind("directed") is Kind.DIRECTED
    with pytest.raises(ValueError):
        parse_kind("teleport")


# --- a replay through the C++ controllers -------------------------------------------------

def synthetic_trace(seed: int, robots=(0, 1, 5), ticks=900):
    """Sensor messages and received datagrams exercising every branch: obstacles, stalls, flips, crumbs."""
    rng = random.Random(seed)
    rows = []
    state = {r: [rng.uniform(1, 30), rng.uniform(1, 30), rng.uniform(-3, 3)] for r in robots}
    seqs = {r: 0 for r in robots}
    loaded = {r: False for r in robots}
    for t in range(ticks):
        for r in robots:
            x, y, h = state[r]
            if rng.random() < 0.01:
                loaded[r] = not loaded[r]
            near = rng.random()
            sonar = [rng.choice([5.0, 5.0, rng.uniform(0.5, 5.0)]) for _ in range(7)]
            if near < 0.2:
                sonar[3] = rng.uniform(0.5, 1.0)
            speed = 0.0 if rng.random() < 0.15 else rng.uniform(-0.2, 4.0)
            received = []
            if rng.random() < 0.05:
                crumbs = [Crumb(x + rng.uniform(-3, 3), y + rng.uniform(-3, 3), rng.uniform(-math.pi, math.pi),
                                t / 10) for _ in range(rng.randint(1, 30))]
                for d in codec.chunk_crumbs("trace", 9, seqs[r], crumbs):
                    received.append(codec.encode_datagram(d))
                    seqs[r] += 1
            s = Sensor(robot=r, tick=t, time_s=t * 0.1, position_m=[x, y], heading_rad=h, speed_mps=speed,
                       turn_rate_radps=rng.uniform(-1, 1), sonar_m=sonar,
                       home_bearing_rad=wrap(math.atan2(2.5 - y, 2.5 - x) - h),
                       goal_bearing_rad=wrap(math.atan2(30.8 - y, 30.8 - x) - h), loaded=loaded[r],
                       stalled=speed == 0.0, deliveries=0, crumbs_due=[])
            rows.append({"robot": r, "sensor": codec.encode(s).rstrip("\n"), "received": received})
            state[r] = [min(33, max(0, x + 0.1 * speed * math.cos(h))), min(33, max(0, y + 0.1 * speed * math.sin(h))),
                        wrap(h + rng.uniform(-0.3, 0.3))]
    return rows


@pytest.mark.parametrize("kind", ["ant", "directed", "random"])
def test_replay_matches_cpp_controllers(cpp_replay, kind):
    rows = synthetic_trace(3 if kind == "ant" else 4)
    text = "".join(json.dumps(r) + "\n" for r in rows)
    cpp = subprocess.run([str(cpp_replay), kind, "7"], input=text, capture_output=True, text=True,
                         check=True).stdout.splitlines()
    brains = {}
    py = []
    for row in rows:
        r = row["robot"]
        brain = brains.setdefault(r, Controller(parse_kind(kind), ControllerParams(), 7 * 1000003 + r))
        out = brain.step(codec.decode_server(row["sensor"]), [codec.decode_datagram(d) for d in row["received"]])
        py.append((out.command.speed_mps, out.command.turn_rate_radps, len(out.announce)))
    commands = [line for line in cpp if not line.startswith("report")]
    assert len(commands) == len(py)
    for i, (line, mine) in enumerate(zip(commands, py)):
        speed, turn, n = line.split()
        assert (float.fromhex(speed), float.fromhex(turn), int(n)) == mine, f"step {i}: {rows[i]['sensor']}"
    reports = {int(line.split()[1]): dict(kv.split("=") for kv in line.split()[2:])
               for line in cpp if line.startswith("report")}
    for r, brain in brains.items():
        mine = brain.report()
        assert set(mine) == set(reports[r])  # the same report keys
        assert all(mine[k] == float.fromhex(v) for k, v in reports[r].items())
    if kind == "ant":
        assert any(n > 0 for _, _, n in py)  # the trace did exercise announcements
