"""A mixed-language trial with arena-trial: 5 Python Ants and 5 C++ Ants on 'easy' share one crumb trail.

Crumbs announced by robots of each language reach robots of both; the run delivers; and since the Python Ant is a
bit-exact twin of the C++ one, the mixed trial is the very same run as the all-C++ trial with the same seed.
"""
from __future__ import annotations

import json
import subprocess
import sys

import pytest


import arena_run as R

PY_ANT = (f"{sys.executable} -m arena_client.controllers --type ant --server {{server}} --robot {{robot}} "
          "--seed {seed} --name py-ant")


def trial(out, *extra):
    done = subprocess.run([str(R.built("arena-trial")), "--world", str(R.EASY), "--controller", "ant", "--robots", "10", "--seed",
                           "1", "--mode", "lockstep", "--out", str(out), "--quiet", *extra],
                          capture_output=True, text=True, timeout=300, cwd=R.ROOT)
    assert done.returncode == 0, done.stderr
    return json.loads((out / "metrics.json").read_text())


@pytest.fixture(scope="module")
def cpp_only(tmp_path_factory):
    """The all-C++ trial of the same seed, one process per robot."""
    return trial(tmp_path_factory.mktemp("cpp"))


def test_mixed_language_trial_shares_one_trail(tmp_path, cpp_only):
    mixed = trial(tmp_path / "mixed", "--custom", f"5:{PY_ANT}")
    assert (tmp_path / "mixed" / "final.png").exists()
    assert mixed["controller_failures"] == 0 and mixed["broken_robots"] == 0 and not mixed["problems"]
    robots = mixed["per_robot"]
    python = [r for r in robots if r["controller"] == "py-ant"]
    cpp = [r for r in robots if r["controller"] == "ant"]
    assert len(python) == 5 and len(cpp) == 5
    # both languages announced trails, and every robot of both received crumbs
    assert sum(r["report"]["crumbs_announced"] for r in python) > 0
    assert sum(r["report"]["crumbs_announced"] for r in cpp) > 0
    assert all(r["report"]["crumbs_received"] > 0 for r in python + cpp)
    # lockstep: every robot applies the same announced datagrams, whichever language sent or receives them
    assert len({r["report"]["crumbs_received"] for r in robots}) == 1
    announced = sum(r["report"]["crumbs_announced"] for r in robots)
    assert 0 < robots[0]["report"]["crumbs_received"] <= announced <= mixed["crumb_channel"]["crumbs"]
    # the delivered count is plausible: the goal was found and trails were followed home
    assert mixed["time_to_first_goal_s"] is not None
    assert 1 <= mixed["deliveries"] <= 200
    # and the Python robots are twins of the C++ ones: the same run, bit for bit
    assert mixed["state_hash"] == cpp_only["state_hash"]
    assert mixed["deliveries"] == cpp_only["deliveries"]


def test_packed_python_ants_are_the_same_run(tmp_path, cpp_only):
    """10 Python Ants packed 5 to a process over the Unix-domain socket: the run of one C++ process per robot."""
    packed_ant = (f"{sys.executable} -m arena_client.controllers --type ant --server {{address}} --robot {{robots}} "
                  "--seed {seed_base} --seed-per-robot --name py-ant")
    packed = trial(tmp_path / "packed", "--robots-per-process", "5", "--custom", f"10:{packed_ant}")
    assert len(packed["commands"]) == 2
    assert "unix:" in " ".join(packed["commands"][0])
    assert packed["controller_failures"] == 0 and not packed["problems"]
    assert packed["crumbs_received"] > 0
    for key in ("state_hash", "deliveries", "time_to_first_goal_s", "crumbs_received"):
        assert packed[key] == cpp_only[key], key
