#!/usr/bin/env python3
"""Protocol conformance checks for Arena clients and servers (protocol/PROTOCOL.md is the contract).

Client mode drives any controller through the protocol: this script plays a fake arena-server on 127.0.0.1 port
0 (TCP, plus a UDP crumb channel), launches the client command with ``{server}`` replaced by HOST:PORT, and checks
what the client sends: ``join`` first with protocol "1.0", one demand per sensor message answering the right tick
with finite numbers, survival of non-fatal errors, exit on fatal ones and on ``end``, lockstep crumb exactness
(only announced datagrams applied, ``fetch`` for the ones UDP lost, broadcast datagrams attached to the demand)::

    scripts/conformance.py --client "build/bin/arena-controller --type ant --server {server}"
    scripts/conformance.py --client "node clients/js/controller.js --server {server}" --client "..."

Server mode starts a real arena-server and checks its answers: every malformed client line of
protocol/examples/cases.json must get an ``error`` with the documented code (and the field named), plus the
session rules of sections 3, 4, 8, 10 and 12 (not_joined, already_joined, robot_taken, no_such_robot, not_owner,
stale_tick, future ticks, broken robots, fetch, bye, end, server_full, rate_limited)::

    scripts/conformance.py --server build/bin/arena-server

Prints one PASS / FAIL / WARN / SKIP line per case; exits 1 if any case failed.  WARN marks advisory checks
(robustness the spec implies but does not spell out as a MUST); they never fail the run.

The checkers live in conformance_checks/: client.py (the fake server), server.py (the real-server checks) and
common.py (what both use).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Optional, Sequence

sys.path.insert(0, str(Path(__file__).resolve().parent))

from conformance_checks.client import SCENARIOS, check_client  # noqa: E402
from conformance_checks.common import ROOT, Results  # noqa: E402
from conformance_checks.server import check_server  # noqa: E402


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--client", action="append", default=[], metavar="CMD",
                    help="client command line with {server} for HOST:PORT (repeatable)")
    ap.add_argument("--server", nargs="?", const=str(ROOT / "build" / "bin" / "arena-server"), metavar="BIN",
                    help="check a real arena-server binary (default build/bin/arena-server)")
    ap.add_argument("--crumbs", choices=["auto", "yes", "no"], default="auto",
                    help="whether the client must apply crumbs (fetch what UDP lost): auto = if it binds the "
                         "crumb port")
    ap.add_argument("--slow", action="store_true", help="also run the slow checks (the 10 s join timeout)")
    ap.add_argument("--only", action="append", choices=sorted(SCENARIOS), metavar="SCENARIO",
                    help=f"client mode: run only these scenarios (repeatable): {', '.join(SCENARIOS)}")
    args = ap.parse_args(argv)
    if not args.client and not args.server:
        ap.error("give --client CMD and/or --server [BIN]")
    res = Results()
    for command in args.client:
        check_client(command, res, args.crumbs, args.only)
    if args.server:
        check_server(args.server, res, args.slow)
    c = res.counts
    print(f"conformance: {c['PASS']} passed, {c['FAIL']} failed, {c['WARN']} warnings, {c['SKIP']} skipped",
          flush=True)
    return 1 if c["FAIL"] else 0


if __name__ == "__main__":
    sys.exit(main())
