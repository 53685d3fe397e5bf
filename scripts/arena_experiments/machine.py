"""What the sweep ran on: for the report and DIR/timing.json."""
from __future__ import annotations

import os
import platform
import subprocess
import sys

from .trial import REPO_ROOT


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def mem_total_gib() -> float | None:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemTotal:"):
                    return round(int(line.split()[1]) / 1024 / 1024, 1)
    except OSError:
        pass
    return None


def usable_cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def git_state(repo_root: str = REPO_ROOT) -> dict:
    def run(*args):
        try:
            return subprocess.run(["git", "-C", repo_root, *args], capture_output=True, text=True,
                                  timeout=10).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""
    return {"commit": run("rev-parse", "HEAD") or "unknown",
            "dirty": bool(run("status", "--porcelain", "--untracked-files=no"))}


def describe() -> dict:
    return {"nproc": usable_cpus(), "cpu_count": os.cpu_count(), "cpu_model": cpu_model(),
            "mem_gib": mem_total_gib(), "os": platform.platform(), "python": sys.version.split()[0],
            "host": platform.node(), "git": git_state()}
