"""The provenance table (scripts/arena_experiments/parameters.yaml) matches the real defaults: the
C++ arena-controller's --help, the Python controller's argparse defaults, arena-trial's --help,
the world defaults (world_def.h, protocol constants) and the maps; README prints it as generated."""
import json
import os
import re
import subprocess
import sys

import pytest
import yaml

from conftest import REPO_ROOT, needs_real
from arena_experiments import params, plan

sys.path.insert(0, os.path.join(REPO_ROOT, "clients", "python"))
import arena_run  # noqa: E402

KINDS = {"paper", "hardware", "derived", "ours"}


def _help_defaults(binary):
    text = subprocess.run([str(binary), "--help"], capture_output=True, text=True, timeout=30).stdout
    out = {}
    for flag, default in re.findall(r"^\s+(--[a-z-]+)(?: [A-Z]+(?::\{[^}]*\})?)?(?:=(\S+))?", text, re.M):
        out[flag] = default
    return out


def test_every_entry_declares_its_provenance():
    for section in params.SECTIONS:
        for p in params.table()[section]:
            pv = p["provenance"]
            assert pv["kind"] in KINDS, p["name"]
            assert pv.get("source") if pv["kind"] in ("paper", "hardware", "derived") else pv.get("why"), p["name"]
            assert p["unit"], p["name"]
    for p in params.table()["controller"]:
        assert p["affects"] and set(p["affects"]) <= {"random", "directed", "ant"}, p["name"]
        assert p["default"] not in p.get("range", []), f"{p['name']}: the range lists the other values"
    for name, settings in params.presets().items():
        params.normalize(settings)  # known names only


@needs_real
def test_controller_defaults_are_the_cpp_binarys():
    cpp = _help_defaults(arena_run.built("arena-controller"))
    for p in params.table()["controller"]:
        assert p["flag"] in cpp, p["flag"]
        shown = cpp[p["flag"]]
        if isinstance(p["default"], bool):
            assert shown == "" and p["default"] is False, f"{p['flag']}: a flag, off by default"
        elif isinstance(p["default"], str):
            assert shown == p["default"], p["flag"]
        else:
            assert float(shown) == pytest.approx(p["default"]), p["flag"]
    documented = {p["flag"] for p in params.table()["controller"]}
    # the rest say which robots a process drives and how it draws, not how a robot behaves
    tuning = {f for f in cpp if f not in ("--help", "--type", "--server", "--robot", "--count", "--seed",
                                          "--seed-per-robot", "--name", "--report-every", "--version",
                                          "--log-level")}
    assert tuning <= documented, f"flags missing from the table: {sorted(tuning - documented)}"


def test_controller_defaults_are_the_python_controllers():
    from arena_client.controllers.__main__ import build_parser

    py = {a.option_strings[0]: a.default for a in build_parser()._actions if a.option_strings}
    for p in params.table()["controller"]:
        assert p["flag"] in py, p["flag"]
        assert py[p["flag"]] == p["default"], p["flag"]


@needs_real
def test_experiment_defaults_are_arena_trials_and_the_sweeps():
    trial = _help_defaults(arena_run.built("arena-trial"))
    e = {p["name"]: p["default"] for p in params.table()["experiment"]}
    assert float(trial["--window"]) == e["window"] == plan.WINDOW_S
    assert float(trial["--time-limit"]) == e["time_limit"] == plan.TIME_LIMIT_S
    assert len(plan.SEEDS) == e["seeds"]


def test_world_defaults_are_the_simulators_and_the_maps():
    w = {p["name"]: p["default"] for p in params.table()["world"]}
    header = open(os.path.join(REPO_ROOT, "server", "include", "arena", "core", "world_def.h")).read()

    def default(field):
        return float(re.search(rf"\b{field} = ([0-9.]+);", header).group(1))

    assert default("footprint_m") == w["footprint"]
    assert default("max_speed_mps") == w["world_max_speed"]
    assert default("max_turn_rate_radps") == w["max_turn_rate"]
    constants = json.load(open(os.path.join(REPO_ROOT, "protocol", "constants.json")))
    assert constants["tick_s"] == w["tick"]
    for name in ("easy", "hard"):
        world = yaml.safe_load(open(os.path.join(REPO_ROOT, "maps", f"{name}.yaml")))
        assert world["robots"]["max_speed_mps"] == w["maps_max_speed"]
        assert 333 * world["map"]["resolution_m"] == pytest.approx(w["arena_side"], abs=0.01)
        for z in world["zones"]:
            assert z["max_m"][0] - z["min_m"][0] == pytest.approx(w["zone_side"])


def test_readme_prints_the_generated_table():
    text = open(os.path.join(REPO_ROOT, "README.md")).read()
    assert params.readme_block() in text, "run: PYTHONPATH=scripts python3 -m arena_experiments.params --readme"
