"""A process that never joins a run and tries to change it: it reads the run id and the crumb port from the
server's hello, then broadcasts well-formed crumb datagrams of that run under the ids the controllers will use
later, unsigned and signed with keys of its own guessing, until it is stopped.

    python forger.py HOST:PORT ROBOTS
"""
from __future__ import annotations

import json
import secrets
import socket
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "clients" / "python"))

from arena_client import codec  # noqa: E402
from arena_client.messages import Crumb, CrumbDatagram  # noqa: E402


def main() -> None:
    host, port = sys.argv[1].rsplit(":", 1)
    robots = int(sys.argv[2])
    with socket.create_connection((host, int(port)), timeout=5) as tcp:
        hello = json.loads(tcp.makefile("rb").readline())
    run, crumb_port, address = hello["run"], hello["crumb_port"], hello["crumb_address"]
    udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    udp.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
    # crumbs that lead nowhere: a trail pointing into a corner, newer than any real crumb
    bogus = [Crumb(0.5 + 0.1 * i, 0.5, 3.0, 1e6) for i in range(20)]
    forged = [codec.encode_datagram(CrumbDatagram(run=run, sender=r, seq=s, part=0, parts=1, crumbs=bogus))
              for r in range(robots) for s in range(64)]
    print("forging", flush=True)
    while True:
        for text in forged:
            for data in (text.encode(), codec.sign_datagram(text, secrets.token_hex(32))):
                udp.sendto(data, (address, crumb_port))
        time.sleep(0.05)


if __name__ == "__main__":
    main()
