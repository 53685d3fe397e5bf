"""Robot failures and the radio model with Python controllers: the Python Ant handles a failed robot as
the C++ Ant does (a zero demand, no crumbs, no behaviours), so a mixed trial with failures and a lossy
radio is the very same run as the all-C++ one."""
from __future__ import annotations

import json
import subprocess
import sys

import arena_run as R

PY_ANT = (f"{sys.executable} -m arena_client.controllers --type ant --server {{server}} --robot {{robot}} "
          "--seed {seed} --name py-ant")
DISRUPTED = ["--failures", "{mean_time_to_failure_s: 10, repair_after_s: 4}",
             "--radio", "{loss: 0.4, latency_ticks: 1}"]


def trial(out, *extra):
    done = subprocess.run([str(R.built("arena-trial")), "--world", str(R.EASY), "--controller", "ant", "--robots", "6",
                           "--seed", "3", "--window", "15", "--time-limit", "60", "--out", str(out), "--quiet",
                           *DISRUPTED, *extra], capture_output=True, text=True, timeout=300, cwd=R.ROOT)
    assert done.returncode == 0, done.stderr
    return json.loads((out / "metrics.json").read_text())


def test_python_ants_handle_failures_as_the_cpp_ants_do(tmp_path):
    mixed = trial(tmp_path / "mixed", "--custom", f"3:{PY_ANT}")
    assert mixed["broken_robots"] == 0 and not mixed["problems"]
    assert mixed["disruptions"]["failures"] > 0 and mixed["radio"]["lost"] > 0
    assert sum(r["report"]["crumbs_announced"] for r in mixed["per_robot"] if r["controller"] == "py-ant") > 0
    cpp_only = trial(tmp_path / "cpp")
    assert mixed["state_hash"] == cpp_only["state_hash"]
    assert mixed["disruptions"] == cpp_only["disruptions"] and mixed["radio"] == cpp_only["radio"]
