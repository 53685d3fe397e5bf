"""What the sweep ran on: for the report and DIR/timing.json."""
from __future__ import annotations

import os
import platform
import subprocess
import sys

from .trial import REPO_ROOT


def cpu_model(cpuinfo: str = "/proc/cpuinfo") -> str:
    """The first processor's name with its family, model and microcode: a virtual machine's name
    alone ("AMD EPYC") does not tell two generations of host apart."""
    fields: dict[str, str] = {}
    try:
        with open(cpuinfo) as f:
            for line in f:
                if not line.strip():
                    break
                key, _, value = line.partition(":")
                fields[key.strip().lower()] = value.strip()
    except OSError:
        pass
    name = fields.get("model name") or platform.processor() or "unknown"
    ident = ", ".join(f"{key} {fields[key]}" for key in ("cpu family", "model", "microcode") if key in fields)
    return f"{name} ({ident})" if ident else name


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


if __name__ == "__main__":  # bench/run's stamp: .venv/bin/python -m arena_experiments.machine
    print(cpu_model())
