"""Shared fixtures of the Python test suite: the built programs and C++ reference programs, node."""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "clients" / "python"))  # the package, installed or not
sys.path.insert(0, str(HERE))  # arena_run

import arena_run  # noqa: E402


@pytest.fixture(scope="session")
def server_bin() -> Path:
    return arena_run.built("arena-server")


@pytest.fixture(scope="session")
def cpp_controller_bin() -> Path:
    return arena_run.built("arena-controller")


@pytest.fixture(scope="session")
def node_bin() -> str:
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed")
    return node


@pytest.fixture(scope="session")
def cpp_reference() -> Path:
    """tests/python/cpp_reference/reference.cpp, built by CMake against arena::protocol (Rng values, doubles, chunks)."""
    return arena_run.built("arena-test-reference")


@pytest.fixture(scope="session")
def cpp_replay() -> Path:
    """tests/python/cpp_reference/replay.cpp, built by CMake against the C++ controllers (same inputs, same outputs?)."""
    return arena_run.built("arena-test-replay")
