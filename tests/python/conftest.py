"""Shared fixtures of the Python test suite: paths, the C++ reference programs, skips for missing binaries."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "clients" / "python"))  # the package, installed or not
sys.path.insert(0, str(HERE))  # arena_run

import arena_run  # noqa: E402


def _need(path: Path) -> None:
    if not path.exists():
        pytest.skip(f"{path.relative_to(ROOT)} is not built (cmake --build build)")


@pytest.fixture(scope="session")
def server_bin() -> Path:
    _need(arena_run.SERVER)
    return arena_run.SERVER


@pytest.fixture(scope="session")
def cpp_controller_bin() -> Path:
    _need(arena_run.CPP_CONTROLLER)
    return arena_run.CPP_CONTROLLER


@pytest.fixture(scope="session")
def node_bin() -> str:
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed")
    return node


def _compile(tmp: Path, name: str, sources: list, libs: list, includes: list) -> Path:
    """Builds one of the tiny C++ reference programs of tests/python/cpp_reference, or skips."""
    cxx = shutil.which("g++") or shutil.which("c++")
    if cxx is None:
        pytest.skip("no C++ compiler for the reference programs")
    for lib in libs:
        _need(lib)
    out = tmp / name
    # arena_protocol parses with simdjson (Debian's shared library)
    cmd = [cxx, "-std=c++20", "-O2", *[f"-I{i}" for i in includes], *map(str, sources), *map(str, libs),
           "-lsimdjson", "-o", str(out)]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot build the C++ reference program {name}: {done.stderr[-500:]}")
    return out


@pytest.fixture(scope="session")
def cpp_reference(tmp_path_factory) -> Path:
    """tests/python/cpp_reference/reference.cpp built against build/protocol (Rng values, doubles, chunks)."""
    return _compile(tmp_path_factory.mktemp("cppref"), "reference", [HERE / "cpp_reference" / "reference.cpp"],
                    [ROOT / "build" / "protocol" / "libarena_protocol.a"],
                    [ROOT / "server" / "include", ROOT / "protocol" / "include", ROOT / "protocol" / "src"])


@pytest.fixture(scope="session")
def cpp_replay(tmp_path_factory) -> Path:
    """tests/python/cpp_reference/replay.cpp built against the C++ controllers (same inputs, same outputs?)."""
    return _compile(tmp_path_factory.mktemp("cppreplay"), "replay", [HERE / "cpp_reference" / "replay.cpp"],
                    [ROOT / "build" / "clients" / "cpp" / "controllers" / "libarena_controllers.a",
                     ROOT / "build" / "protocol" / "libarena_protocol.a"],
                    [ROOT / "server" / "include", ROOT / "protocol" / "include",
                     ROOT / "clients" / "cpp" / "controllers"])
