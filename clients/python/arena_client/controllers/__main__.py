"""python -m arena_client.controllers: one of the paper's controllers (Random, Directed, Ant) driving one robot
(or several) of an arena-server, over TCP, with crumbs on the UDP broadcast channel.

The same flags, defaults and behaviour as the C++ ``arena-controller`` (clients/cpp/controllers/arena_controller.cpp)::

    python -m arena_client.controllers --type ant --server 127.0.0.1:47000 --seed 1
"""
from __future__ import annotations

import argparse
import logging
import signal
import sys
from typing import Dict, List, Optional

from .. import __version__
from ..client import Client, parse_address
from ..crumb_channel import CrumbChannel, CrumbInbox
from ..errors import ArenaError
from .controller import Controller, ControllerParams, parse_kind

_stop = False
_log = logging.getLogger("arena-py-controller")
# arena-controller's --log-level names (spdlog's) as logging levels
LOG_LEVELS = {"trace": 5, "debug": logging.DEBUG, "info": logging.INFO, "warn": logging.WARNING,
              "error": logging.ERROR, "critical": logging.CRITICAL, "off": logging.CRITICAL + 10}


def _on_signal(signum, frame) -> None:
    global _stop
    _stop = True


def build_parser() -> argparse.ArgumentParser:
    """The command line of arena-controller."""
    p = ControllerParams()
    m, f, a = p.motion, p.frustration, p.ant
    ap = argparse.ArgumentParser(prog="python -m arena_client.controllers",
                                 description="A robot controller of the paper: random, directed or ant.")
    ap.add_argument("--type", default="ant", choices=["random", "directed", "ant"], help="random, directed or ant")
    ap.add_argument("--server", required=True, help="HOST:PORT or unix:PATH of arena-server (or its 'listening' line)")
    ap.add_argument("--robot", type=int, nargs="+", action="extend", default=[],
                    help="robot ids to drive (default: the next free one)")
    ap.add_argument("--count", type=int, default=1, help="how many free robots to drive when --robot is not given")
    ap.add_argument("--seed", type=int, default=1, help="seed of the controller's random choices")
    ap.add_argument("--seed-per-robot", action="store_true",
                    help="robot ID's choices are seeded as if it ran alone with --seed SEED+ID (packed trials)")
    ap.add_argument("--name", default="", help="name shown in the server's metrics (default: the type)")
    ap.add_argument("--version", action="version", version=f"arena-py-controller {__version__}",
                    help="print the version and exit")
    ap.add_argument("--log-level", default="info", choices=list(LOG_LEVELS),
                    help="stderr log level: trace, debug, info, warn, error, critical, off")
    ap.add_argument("--report-every", type=int, default=10, help="ticks between statistics reports to the server")

    def opt(flag: str, default: float, text: str) -> None:
        ap.add_argument(flag, type=float, default=default, help=f"{text} (default {default:g})")

    opt("--speed", m.cruise_speed_mps, "cruise speed, m/s (ours)")
    opt("--max-turn", m.max_turn_radps, "fastest turn, rad/s (ours)")
    opt("--heading-tolerance", m.heading_tolerance_rad, "FollowHeading: turn in place above this error, rad")
    opt("--heading-gain", m.heading_gain, "FollowHeading: turn rate per radian of error")
    opt("--obstacle-near", m.obstacle_near_m, "RandomWalk: an obstacle this close in front is nearby, m")
    opt("--avoid-range", m.avoid_range_m, "SteerToAvoid: side obstacles within this steer away, m")
    opt("--side-range", m.side_range_m, "SteerToAvoid: range of the +-90 deg beams, m")
    opt("--stop-range", m.stop_range_m, "SteerToAvoid: stop for an obstacle this close in front, m")
    opt("--avoid-turn", m.avoid_turn_radps, "SteerToAvoid: turn rate away from obstacles, rad/s")
    opt("--avoid-speed", m.avoid_speed_fraction, "SteerToAvoid: steer at this fraction of cruise speed")
    opt("--slow-speed", f.slow_speed_mps, "Frustration: speed counted as very low, m/s (ours)")
    opt("--patience", f.patience_s, "Frustration: how long very low means stuck, s (ours)")
    opt("--frustration-latch", f.latch_s, "Frustration: RandomWalk for this long, s (paper: 3)")
    opt("--crumb-interval", a.crumb_interval_s, "Ant: seconds between dropped crumbs (ours)")
    opt("--crumb-radius", a.radius_m, "Ant: crumbs within this radius count, m (ours)")
    opt("--crumb-lifetime", a.lifetime_s, "Ant: seconds a crumb lives on the global list (paper: 20)")
    ap.add_argument("--crumb-lifetime-from", default="announce", choices=["announce", "drop"],
                    help="Ant: the lifetime counts from the announcement or the drop (default announce)")
    opt("--announce-span", a.announce_span_s, "Ant: an announcement carries the last this many seconds of path; 0: all (ours)")
    ap.add_argument("--steer-stop", action="store_true", help="SteerToAvoid: stop while steering (paper 5.1's words)")
    return ap


def params_from_args(args: argparse.Namespace) -> ControllerParams:
    """The controller parameters the flags ask for."""
    p = ControllerParams()
    m, f, a = p.motion, p.frustration, p.ant
    m.cruise_speed_mps = args.speed
    m.max_turn_radps = args.max_turn
    m.heading_tolerance_rad = args.heading_tolerance
    m.heading_gain = args.heading_gain
    m.obstacle_near_m = args.obstacle_near
    m.avoid_range_m = args.avoid_range
    m.side_range_m = args.side_range
    m.stop_range_m = args.stop_range
    m.avoid_turn_radps = args.avoid_turn
    m.avoid_speed_fraction = args.avoid_speed
    f.slow_speed_mps = args.slow_speed
    f.patience_s = args.patience
    f.latch_s = args.frustration_latch
    a.crumb_interval_s = args.crumb_interval
    a.radius_m = args.crumb_radius
    a.lifetime_s = args.crumb_lifetime
    a.lifetime_from_drop = args.crumb_lifetime_from == "drop"
    a.announce_span_s = args.announce_span
    m.steer_stop = args.steer_stop
    return p


def main(argv: Optional[List[str]] = None) -> int:
    """Runs the controller until the run ends; returns the process exit status."""
    args = build_parser().parse_args(argv)
    logging.basicConfig(format="%(name)s: %(message)s", stream=sys.stderr)
    _log.setLevel(LOG_LEVELS[args.log_level])
    signal.signal(signal.SIGTERM, _on_signal)
    signal.signal(signal.SIGINT, _on_signal)
    params = params_from_args(args)
    try:
        address = parse_address(args.server)
        link = Client(address.host, address.port, name=args.name or args.type, robots=args.robot, count=args.count,
                      unix_path=address.unix_path)
        channel = CrumbChannel.for_client(link)
        inbox = CrumbInbox(channel, link)
        kind = parse_kind(args.type)
        seed = args.seed & ((1 << 64) - 1)
        brains: Dict[int, Controller] = {
            i: Controller(kind, params, ((seed + (i if args.seed_per_robot else 0)) * 1000003 + i) & ((1 << 64) - 1))
            for i in link.welcome.robots}
        while not _stop:
            sensor = link.next_sensor(1.0)
            if sensor is None:
                if link.end is not None or link.closed:
                    break
                continue  # timeout: check for a signal, wait again
            brain = brains.get(sensor.robot)
            if brain is None:
                continue
            if sensor.failed:
                # a failed robot (PROTOCOL.md section 5): its radio is off and its demand is refused, but
                # the demand still answers the tick, so the controller stays in step for a repair
                link.send_demand(sensor.robot, sensor.tick, 0.0, 0.0, [])
                continue
            received = inbox.collect(sensor)
            out = brain.step(sensor, received)
            sent = channel.broadcast(sensor.robot, out.announce) if out.announce else []
            # the report goes before the demand: a lockstep run may end as soon as the last demand is in
            if args.report_every > 0 and sensor.tick % args.report_every == 0:
                values = brain.report()
                values["datagrams_sent"] = float(channel.stats.datagrams_sent)
                values["datagrams_fetched"] = float(channel.stats.fetched)
                link.send_report(sensor.robot, values)
            link.send_demand(sensor.robot, sensor.tick, out.command.speed_mps, out.command.turn_rate_radps, sent)
        link.bye()
        if link.end is None and link.closed:
            _log.error("the server closed the connection")
            return 1
    except (ArenaError, OSError, ValueError) as e:
        _log.error("%s", e)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
