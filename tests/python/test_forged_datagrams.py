"""A process that never joined cannot change a lockstep run (PROTOCOL.md, threat model): real arena-server,
real controllers, and a real forger process that broadcasts well-formed datagrams with future ids."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import arena_run as R

FORGER = Path(__file__).resolve().parent / "forger.py"


def run(controller: str, metrics: Path, forge: bool) -> dict:
    server = R.start_server("--seed", "1", "--time-limit", "70", robots=10, metrics=metrics)
    forger = None
    try:
        if forge:
            forger = subprocess.Popen([sys.executable, str(FORGER), server.address, "10"], stdout=subprocess.PIPE,
                                      text=True)
            assert forger.stdout.readline().strip() == "forging"
        make = R.python_ant if controller == "py" else R.cpp_ant
        # a report every tick: the last one counts every datagram the controller sent
        R.run_controllers([make(server.address, 1, "--report-every", "1") for _ in range(10)], timeout_s=600)
        server.wait(60)
    finally:
        if forger is not None:
            forger.terminate()
            forger.wait(5)
            forger.stdout.close()
        server.stop()
    return server.metrics()


@pytest.mark.parametrize("controller", ["cpp", "py"])
def test_forged_datagrams_do_not_change_a_lockstep_run(server_bin, cpp_controller_bin, controller, tmp_path):
    clean = run(controller, tmp_path / "clean.json", forge=False)
    forged = run(controller, tmp_path / "forged.json", forge=True)
    assert clean["deliveries"] > 0 and clean["broken_robots"] == 0
    assert forged["crumb_channel"]["unauthenticated_dropped"] > 0, "the forger's datagrams reached the server"
    # heard counts what UDP delivered (PROTOCOL.md section 8), which a flood may thin: none of it is forged
    sent = sum(int(r["report"]["datagrams_sent"]) for r in clean["per_robot"])
    assert clean["crumb_channel"]["datagrams_heard"] == sent
    assert 0 < forged["crumb_channel"]["datagrams_heard"] <= sent
    assert forged["state_hash"] == clean["state_hash"]
    assert forged["deliveries"] == clean["deliveries"]
    # a flooded socket may lose real datagrams too, which the controller then fetches: only that count may differ
    def reports(m: dict) -> list:
        return [{k: v for k, v in r["report"].items() if k != "datagrams_fetched"} for r in m["per_robot"]]
    assert reports(forged) == reports(clean)
