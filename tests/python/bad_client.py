"""Deliberately broken controllers, to show that scripts/conformance.py catches each kind of mistake.

    python tests/python/bad_client.py MODE --server HOST:PORT

Modes:
  wrong_tick           answers tick k-1 from tick 5 on
  nan_demand           sends a NaN speed at tick 3 (not JSON)
  applies_unannounced  applies every crumb datagram on arrival, even in lockstep
  never_fetches        applies announced datagrams it has, never fetches the lost ones
  ignores_end          keeps running after end
  old_protocol         joins with protocol "0.9"
  forward_headings     announces crumbs dropped on the way home with the robot's heading, not reversed
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "clients" / "python"))

from arena_client import VERSION, Client, CrumbChannel, CrumbInbox  # noqa: E402
from arena_client.controllers import Controller, ControllerParams, Kind  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("mode")
    ap.add_argument("--server", required=True)
    args = ap.parse_args()
    mode = args.mode
    link = Client.connect(args.server, name=f"bad-{mode}", protocol="0.9" if mode == "old_protocol" else VERSION)
    channel = CrumbChannel.for_client(link)
    inbox = CrumbInbox(channel, link)
    brain = Controller(Kind.ANT, ControllerParams(), 1)
    while True:
        s = link.next_sensor(1.0)
        if s is None:
            if link.end is not None and mode == "ignores_end":
                time.sleep(30)
            if link.end is not None or link.closed:
                break
            continue
        if mode == "applies_unannounced":
            received = channel.drain()
        elif mode == "never_fetches":
            inbox._absorb()
            received = [inbox._held.pop(tuple(i)) for i in (s.crumbs_due or []) if tuple(i) in inbox._held]
        else:
            received = inbox.collect(s)
        out = brain.step(s, received)
        if mode == "forward_headings" and out.announce and not s.loaded:  # the trip home just ended
            out.announce = [c._replace(heading_rad=math.remainder(c.heading_rad + math.pi, 2 * math.pi))
                            for c in out.announce]
        sent = channel.broadcast(s.robot, out.announce) if out.announce else []
        tick = s.tick - 1 if mode == "wrong_tick" and s.tick >= 5 else s.tick
        if mode == "nan_demand" and s.tick == 3:
            link.send_raw('{"type":"demand","robot":%d,"tick":3,"speed_mps":NaN,"turn_rate_radps":0}\n' % s.robot)
        else:
            link.send_demand(s.robot, tick, out.command.speed_mps, out.command.turn_rate_radps, sent)
        if s.tick % 10 == 0:
            link.send_report(s.robot, brain.report())
    link.bye()
    return 0


if __name__ == "__main__":
    sys.exit(main())
