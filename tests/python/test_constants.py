"""protocol/constants.json is the one source of the facts the languages share: the C++ header is generated from
it at build time (cmake/GenerateConstants.cmake), and the Python package's copies must equal it (the JavaScript
controller's: tests/python/test_js.py)."""
from __future__ import annotations

import json
from typing import Any, Dict

import arena_run as R
from arena_client import messages

CONSTANTS = R.ROOT / "protocol" / "constants.json"


def shared_constants() -> Dict[str, Any]:
    """Every value of constants.json under the clients' name: the key path upper-cased and joined by "_", without
    the "protocol" section's name (protocol.max_line_bytes is MAX_LINE_BYTES, regions.count is REGION_COUNT)."""
    names = {"REGIONS_COUNT": "REGION_COUNT"}
    flat: Dict[str, Any] = {}

    def walk(prefix: str, node: Any) -> None:
        if isinstance(node, dict):
            for key, value in node.items():
                if not key.startswith("_"):
                    walk(key.upper() if not prefix or prefix == "PROTOCOL" else f"{prefix}_{key.upper()}", value)
        else:
            flat[names.get(prefix, prefix)] = tuple(node) if isinstance(node, list) else node

    walk("", json.loads(CONSTANTS.read_text()))
    flat["VERSION"] = f"{flat['VERSION_MAJOR']}.{flat['VERSION_MINOR']}"
    return flat


def test_every_shared_constant_has_its_python_copy():
    shared = shared_constants()
    assert len(shared) >= 17, sorted(shared)  # the walk found every value
    missing = sorted(name for name in shared if not hasattr(messages, name))
    assert not missing, f"constants.json has values arena_client.messages lacks: {missing}"
    wrong = {name: (getattr(messages, name), value) for name, value in shared.items()
             if getattr(messages, name) != value}
    assert not wrong, f"arena_client.messages differs from constants.json (python, json): {wrong}"


def test_sonar_angles_match_the_beam_count():
    shared = shared_constants()
    assert len(shared["SONAR_ANGLES_DEG"]) == shared["SONAR_BEAMS"]
    last = shared["LASER_FIRST_DEG"] + (shared["LASER_BEAMS"] - 1) * shared["LASER_STEP_DEG"]
    assert last == -shared["LASER_FIRST_DEG"], "the laser scan is symmetric about the heading"

