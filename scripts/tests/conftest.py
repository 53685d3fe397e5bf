import os
import sys

import pytest

TESTS_DIR = os.path.dirname(os.path.abspath(__file__))
SCRIPTS_DIR = os.path.dirname(TESTS_DIR)
REPO_ROOT = os.path.dirname(SCRIPTS_DIR)
sys.path.insert(0, SCRIPTS_DIR)
os.environ.setdefault("MPLBACKEND", "Agg")

FAKE_TRIAL = os.path.join(TESTS_DIR, "fake_trial.py")
sys.path.insert(0, os.path.join(REPO_ROOT, "tests", "python"))
import arena_run  # noqa: E402  ($ARENA_BIN_DIR or build/bin)

REAL_TRIAL = str(arena_run.BIN / "arena-trial")
needs_real = pytest.mark.usefixtures("real_trial")


@pytest.fixture
def real_trial():
    """The build's arena-trial: fails the test if the build is there without it, skips if there is no build."""
    return str(arena_run.built("arena-trial"))


@pytest.fixture
def fake_cmd():
    return f"{sys.executable} {FAKE_TRIAL}"


@pytest.fixture
def cli_env():
    """Environment for running the driver as a subprocess (python -m arena_experiments)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = SCRIPTS_DIR + os.pathsep + env.get("PYTHONPATH", "")
    env["MPLBACKEND"] = "Agg"
    env.pop("ARENA_TRIAL_CMD", None)
    return env
