"""Helpers for the viewer and recording tests: arena-server with --viewer, arena-replay, and
the processes' listening sockets. Not a test module."""
from __future__ import annotations

import gzip
import json
import re
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Set
from urllib.parse import urlparse

import arena_run

_VIEWER = re.compile(r" viewer=(\S+)")
_REPLAY = re.compile(r"arena-replay serving (\S+) ticks=(\d+)")


@dataclass
class Served:
    """A started program with a viewer: its process, its log and the viewer's address."""

    process: subprocess.Popen
    log: Path
    url: str
    tcp_port: int = 0

    @property
    def host(self) -> str:
        return urlparse(self.url).hostname

    @property
    def port(self) -> int:
        return urlparse(self.url).port

    def stop(self, timeout_s: float = 30.0) -> int:
        if self.process.poll() is None:
            self.process.terminate()
        return self.process.wait(timeout_s)

    def log_text(self) -> str:
        return self.log.read_text(errors="replace")


def start_server(*args: str, log: Path, robots: int = 2, mode: str = "lockstep",
                 world: Path = arena_run.EASY) -> Served:
    """arena-server on 127.0.0.1 port 0 with the viewer on port 0; its log (stderr) in `log`."""
    cmd = [str(arena_run.SERVER), "--world", str(world), "--robots", str(robots), "--port", "0", "--mode", mode,
           *args]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=log.open("w"), text=True, cwd=arena_run.ROOT)
    line, _ = arena_run.first_line(p, re.compile(r"arena-server listening"), cmd, 20.0)
    m = _VIEWER.search(line)
    tcp = int(re.search(r"tcp=[^ :]+:(\d+)", line).group(1))
    return Served(p, log, m.group(1) if m else "", tcp)


def start_replay(recording: Path, log: Path, *args: str) -> Served:
    cmd = [str(arena_run.built("arena-replay")), str(recording), "--port", "0", *args]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=log.open("w"), text=True, cwd=arena_run.ROOT)
    _, m = arena_run.first_line(p, _REPLAY, cmd, 20.0)
    return Served(p, log, m.group(1))


def cpp_controllers(address: str, robots: int, kind: str = "ant") -> List[subprocess.Popen]:
    return [subprocess.Popen([str(arena_run.CPP_CONTROLLER), "--type", kind, "--server", address, "--robot", str(i),
                              "--seed", str(i + 1), "--name", kind],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=arena_run.ROOT)
            for i in range(robots)]


def listening_ports(pid: int) -> Set[int]:
    """The TCP ports a process listens on (from /proc: its socket inodes in LISTEN state)."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = fd.readlink().as_posix()
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    ports = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for row in Path(table).read_text().splitlines()[1:]:
            cols = row.split()
            if cols[3] == "0A" and cols[9] in inodes:  # 0A: LISTEN
                ports.add(int(cols[1].rsplit(":", 1)[1], 16))
    return ports


def read_recording(path: Path) -> dict:
    """A recording read with Python's gzip: header, ticks by tick number (crumbs rebuilt), end line.
    A file cut short (a killed run) gives the complete lines before the cut."""
    lines = []
    raw = b""
    try:
        with gzip.open(path, "rb") as f:
            for chunk in iter(lambda: f.read(1 << 16), b""):
                raw += chunk
    except EOFError:
        pass  # no gzip trailer: the writer was killed; what was flushed is there
    for text in raw.split(b"\n"):
        try:
            lines.append(json.loads(text))
        except ValueError:
            break  # the cut line
    header, ticks, end, crumbs = lines[0], {}, None, []
    for line in lines[1:]:
        if "end" in line:
            end = line
            break
        gone = set(line["cd"])
        crumbs = [c for i, c in enumerate(crumbs) if i not in gone] + line["ca"]
        line["crumbs"] = crumbs
        ticks[line["k"]] = line
    return {"header": header, "ticks": ticks, "end": end}
