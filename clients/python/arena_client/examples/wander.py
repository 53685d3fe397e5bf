"""A short example controller: wander using the sonar, answering every tick (lockstep-safe), until the run ends.

    python -m arena_client.examples.wander --server 127.0.0.1:47000
"""
import argparse
import sys

from arena_client import Client, ClientError
from arena_client.messages import SONAR_BEAMS, SONAR_MAX_RANGE_M


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--server", required=True, help="HOST:PORT of arena-server")
    ap.add_argument("--speed", type=float, default=1.0, help="cruise speed, m/s")
    args = ap.parse_args()
    try:
        with Client.connect(args.server, name="wander") as link:
            while not link.closed:
                s = link.next_sensor(timeout_s=1.0)
                if s is None:
                    if link.end is not None:
                        break
                    continue  # a timeout: the run has not started yet
                sonar = s.sonar_m or [SONAR_MAX_RANGE_M] * SONAR_BEAMS
                right, left = min(sonar[0:3]), min(sonar[4:7])  # index 0 is the right-hand beam
                if sonar[3] < 1.0 or min(sonar[1:6]) < 0.7:  # blocked: turn in place toward the open side
                    speed, turn = 0.0, (1.5 if left >= right else -1.5)
                else:  # cruise, drifting away from the nearer side
                    speed, turn = args.speed, 0.3 * (right < 2.0) - 0.3 * (left < 2.0)
                link.send_demand(s.robot, s.tick, speed, turn)
    except ClientError as e:
        print(f"wander: {e}", file=sys.stderr)
        return 1
    return 0 if link.end is not None else 1


if __name__ == "__main__":
    sys.exit(main())
