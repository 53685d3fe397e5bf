import os
import sys

import pytest

TESTS_DIR = os.path.dirname(os.path.abspath(__file__))
SCRIPTS_DIR = os.path.dirname(TESTS_DIR)
REPO_ROOT = os.path.dirname(SCRIPTS_DIR)
sys.path.insert(0, SCRIPTS_DIR)
os.environ.setdefault("MPLBACKEND", "Agg")

FAKE_TRIAL = os.path.join(TESTS_DIR, "fake_trial.py")
REAL_TRIAL = os.path.join(REPO_ROOT, "build", "bin", "arena-trial")
HAVE_REAL = os.access(REAL_TRIAL, os.X_OK)
needs_real = pytest.mark.skipif(not HAVE_REAL, reason=f"{REAL_TRIAL} does not exist: build first")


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
