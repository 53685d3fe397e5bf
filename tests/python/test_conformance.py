"""scripts/conformance.py: every client implementation passes, the real server passes, and deliberately broken
clients (tests/python/bad_client.py) are caught."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

import arena_run as R

SCRIPT = R.ROOT / "scripts" / "conformance.py"


def conformance(*args: str, timeout: float = 120):
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=timeout,
                          cwd=R.ROOT)


CLIENTS = {
    "python_wander": f"{sys.executable} -m arena_client.examples.wander --server {{server}}",
    "python_ant": f"{sys.executable} -m arena_client.controllers --type ant --server {{server}} --seed 1",
    "cpp_ant": f"{R.CPP_CONTROLLER} --type ant --server {{server}} --seed 1",
    "js": "node clients/js/controller.js --server {server}",
}


@pytest.mark.parametrize("name", list(CLIENTS))
def test_client_passes(name, request):
    if name == "cpp_ant":
        request.getfixturevalue("cpp_controller_bin")
    if name == "js":
        request.getfixturevalue("node_bin")
    done = conformance("--client", CLIENTS[name])
    assert done.returncode == 0, done.stdout + done.stderr
    assert " FAIL " not in done.stdout and "0 failed" in done.stdout
    if name.endswith("ant"):  # the crumb users fetched what UDP lost and counted only announced crumbs
        assert "PASS" in next(line for line in done.stdout.splitlines() if "] fetch:" in line)
        assert "matches the announced crumbs" in done.stdout


def test_server_passes(server_bin):
    done = conformance("--server", str(server_bin))
    assert done.returncode == 0, done.stdout + done.stderr
    assert "0 failed" in done.stdout
    # every malformed client case of cases.json was sent to the server and got its documented error code
    cases = json.loads((R.ROOT / "protocol" / "examples" / "cases.json").read_text())["cases"]
    for c in cases:
        if c["direction"] == "client" and c["expect"] != "ok":
            assert f"PASS [server] case_{c['name']}:" in done.stdout, c["name"]


@pytest.mark.parametrize("mode,case", [("wrong_tick", "lockstep"), ("nan_demand", "lockstep"),
                                       ("applies_unannounced", "reports"), ("never_fetches", "fetch"),
                                       ("ignores_end", "end"), ("old_protocol", "join"),
                                       ("forward_headings", "own_crumbs")])
def test_broken_clients_are_caught(mode, case):
    command = f"{sys.executable} {R.ROOT / 'tests' / 'python' / 'bad_client.py'} {mode} --server {{server}}"
    done = conformance("--only", "lockstep", "--client", command)
    assert done.returncode == 1, done.stdout
    assert any(line.startswith("FAIL") and f"] {case}:" in line for line in done.stdout.splitlines()), done.stdout
