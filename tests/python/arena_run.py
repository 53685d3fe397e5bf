"""Helpers for the Python tests and scripts: start a real arena-server on port 0 and controller processes.

Not a test module (no ``test_`` prefix); imported by the tests of tests/python and scripts/tests.
The programs are those of $ARENA_BIN_DIR (ctest sets it to the build's bin directory), or of build/bin.
"""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("ARENA_BIN_DIR") or ROOT / "build" / "bin")
SERVER = BIN / "arena-server"
CPP_CONTROLLER = BIN / "arena-controller"
PYTHON = sys.executable
EASY = ROOT / "maps" / "easy.yaml"
# the Python controllers the tests start run this checkout's package, not an installed one
os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT / "clients" / "python"), os.environ.get("PYTHONPATH"))
                                           if p)
_LISTENING = re.compile(r"arena-server listening tcp=([^ :]+):(\d+) udp=(\d+) run=(\S+)")


def built(name: str) -> Path:
    """The program `name` of the build; fails the test if the build is there without it, skips if there is no build."""
    import pytest

    path = BIN / name
    if path.exists():
        return path
    if "ARENA_BIN_DIR" in os.environ or BIN.is_dir():
        pytest.fail(f"{name} is missing from the build in {BIN} (cmake --build build)")
    pytest.skip(f"there is no build in {BIN} (cmake --build build)")


@dataclass
class RunningServer:
    """A started arena-server: its process and the ports from its first stdout line."""

    process: subprocess.Popen
    host: str
    port: int
    udp_port: int
    run: str
    metrics_path: Optional[Path]

    @property
    def address(self) -> str:
        return f"{self.host}:{self.port}"

    def wait(self, timeout_s: float = 60.0) -> int:
        """Waits for the server to exit; returns its status."""
        return self.process.wait(timeout_s)

    def metrics(self) -> dict:
        """The metrics file, once the server has exited."""
        assert self.metrics_path is not None
        return json.loads(self.metrics_path.read_text())

    def stop(self) -> None:
        """Stops the server if it still runs (its own process only)."""
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self.process.stdout:
            self.process.stdout.close()


def start_server(*args: str, world: Path = EASY, robots: int = 2, mode: str = "lockstep",
                 metrics: Optional[Path] = None, extra_env: Optional[Dict[str, str]] = None,
                 timeout_s: float = 10.0) -> RunningServer:
    """Starts arena-server on 127.0.0.1 port 0 and reads its 'listening' line."""
    cmd = [str(SERVER), "--world", str(world), "--robots", str(robots), "--port", "0", "--mode", mode,
           "--log-level", "warn"]
    if metrics is not None:
        cmd += ["--metrics", str(metrics)]
    cmd += list(args)
    env = dict(os.environ, **(extra_env or {}))
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=env, cwd=ROOT)
    _, m = first_line(p, _LISTENING, cmd, timeout_s)
    return RunningServer(p, m.group(1), int(m.group(2)), int(m.group(3)), m.group(4), metrics)


def first_line(p: subprocess.Popen, pattern: re.Pattern, cmd: List[str], timeout_s: float):
    """The first stdout line of p that matches pattern, and the match; kills p when none comes in time."""
    deadline = time.monotonic() + timeout_s
    line = ""
    while time.monotonic() < deadline:
        line = p.stdout.readline()
        if not line:
            break
        m = pattern.search(line)
        if m:
            return line, m
    p.kill()
    p.wait()
    raise RuntimeError(f"{cmd[0]} did not print its first line (got {line!r}); command: {cmd}")


def python_ant(address: str, seed: int = 1, *extra: str) -> List[str]:
    """The command line of the Python Ant controller."""
    return [PYTHON, "-m", "arena_client.controllers", "--type", "ant", "--server", address, "--seed", str(seed),
            *extra]


def cpp_ant(address: str, seed: int = 1, *extra: str) -> List[str]:
    """The command line of the C++ Ant controller."""
    return [str(CPP_CONTROLLER), "--type", "ant", "--server", address, "--seed", str(seed), *extra]


def run_controllers(commands: Sequence[Sequence[str]], timeout_s: float = 120.0) -> List[int]:
    """Starts the controller processes, one after the other, and waits for all; returns their statuses."""
    procs = [subprocess.Popen(list(c), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, cwd=ROOT)
             for c in commands]
    codes = []
    deadline = time.monotonic() + timeout_s
    for p in procs:
        try:
            p.wait(max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
        codes.append(p.returncode)
        if p.stderr:
            p.stderr.close()
    return codes


def lockstep_run(controller: str, robots: int, seed: int, time_limit_s: float, metrics: Path,
                 world: Path = EASY, controller_seed: int = 1, extra_server: Sequence[str] = (),
                 counts: Optional[Sequence[int]] = None) -> dict:
    """One lockstep run with `robots` robots driven by controllers of one language ('py' or 'cpp'), one process
    per robot or, with `counts`, processes driving that many robots each; returns the metrics."""
    server = start_server("--seed", str(seed), "--time-limit", str(time_limit_s), *extra_server, world=world,
                          robots=robots, metrics=metrics)
    try:
        make = python_ant if controller == "py" else cpp_ant
        counts = list(counts) if counts else [1] * robots
        assert sum(counts) == robots
        run_controllers([make(server.address, controller_seed, "--count", str(n)) for n in counts], timeout_s=600)
        server.wait(60)
    finally:
        server.stop()
    return server.metrics()

