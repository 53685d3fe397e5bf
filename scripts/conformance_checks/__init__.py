"""Protocol conformance checkers: client.py (a fake server checks a controller), server.py (checks a
real arena-server), common.py (what both use). scripts/conformance.py is the command line."""
