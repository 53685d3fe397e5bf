"""No tracked file names a path of the machine it was written on (home, temporary or checkout)."""
from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# an absolute path starts a word: "build/tmp/x" and "https://host/home/x" do not count
STARTS = r"(?<![\w.~$-])"
# home and temporary directories, and the work tree of the machine the project is built on; system
# paths that are absolute by nature (/usr/bin/env in shebangs, /dev/null, /proc) are outside it
MACHINE_PATH = re.compile(
    STARTS + r"/(?:home|root|tmp|work|Users|var/tmp|var/folders|private/tmp)(?=/|\b)")


def checkout_paths() -> list[str]:
    """The absolute paths of this checkout and, for a git worktree, of its main checkout."""
    paths = {str(ROOT)}
    common = subprocess.run(["git", "rev-parse", "--path-format=absolute", "--git-common-dir"],
                            cwd=ROOT, capture_output=True, text=True)
    if common.returncode == 0 and common.stdout.strip():
        paths.add(str(Path(common.stdout.strip()).parent))
    return sorted(p for p in paths if p != "/")


def machine_paths_in(text: str, checkouts: list[str]) -> list[tuple[int, str]]:
    """(line number, line) of each line that holds a home, temporary or checkout path."""
    checkout = [re.compile(STARTS + re.escape(c) + r"(?![\w.-])") for c in checkouts]
    hits = []
    for number, line in enumerate(text.splitlines(), 1):
        if MACHINE_PATH.search(line) or any(c.search(line) for c in checkout):
            hits.append((number, line.strip()))
    return hits


def test_detector_finds_machine_paths_and_spares_system_ones():
    # the machine paths are assembled here so that this file itself names none
    home, tmp, work, root = ("/" + d for d in ("home", "tmp", "work", "root"))
    checkouts = ["/opt/src/arena", "/src"]
    found = machine_paths_in("\n".join([
        "#!/usr/bin/env bash",
        "exec 2>/dev/null; cat /proc/cpuinfo",
        "see https://example.org/home/page and build/tmp/x",
        f"pip: {work}/main/.venv/bin/pip",
        f"out: {tmp}/x1",
        f"cd ~/src && ls {home}/someone",
        "open('/opt/src/arena/maps/easy.yaml')",
        f"{root}/.cache",
        "server/src/core/draw.cpp and /opt/src/arena-old/x",
        "cd /src && make",
    ]), checkouts)
    assert [n for n, _ in found] == [4, 5, 6, 7, 8, 10]


def test_no_tracked_file_names_a_machine_path():
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: no list of tracked files")
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, check=True,
                           capture_output=True).stdout
    checkouts = checkout_paths()
    problems = []
    for name in files.decode().split("\0"):
        path = ROOT / name
        if not name or not path.is_file():
            continue
        data = path.read_bytes()
        if b"\0" in data:  # binary: pictures, archives
            continue
        for number, line in machine_paths_in(data.decode("utf-8", errors="replace"), checkouts):
            problems.append(f"{name}:{number}: {line[:160]}")
    assert not problems, ("absolute paths of a machine in tracked files (use repo-relative or "
                          "computed paths):\n" + "\n".join(problems))
