"""arena-server refuses each bad world file with exit status 2 and an error naming the wrong key."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ROOM = 'map: {ascii: "......\\n......\\n......\\n", resolution_m: 1}\n'
ZONES = "zones: [{name: home, min_m: [0, 0], max_m: [3, 3]}, {name: goal, min_m: [3, 0], max_m: [6, 3]}]\n"

# (name, world text, text the error must contain)
BAD_WORLDS = [
    ("no_robots_no_zones", ROOM + "robots: {count: 0}\n", "key 'robots.count'"),
    ("no_robots_other_zone", ROOM + "zones: [{name: dock, min_m: [0, 0], max_m: [2, 2]}]\nrobots: {count: 0}\n",
     "key 'robots.count'"),
    ("empty_ascii_map", 'map: {ascii: ""}\nrobots: {count: 0}\n', "key 'map.ascii': no cells"),
    ("goal_zone_typo", ROOM + ZONES + "goal_zone: gaol\n", "key 'goal_zone': no zone named 'gaol'"),
    ("home_zone_typo", ROOM + ZONES + "home_zone: hmoe\n", "key 'home_zone': no zone named 'hmoe'"),
    ("start_zone_typo", ROOM + ZONES + "robots: {start_zone: hmoe}\n",
     "key 'robots.start_zone': no zone named 'hmoe'"),
    ("nan_origin", f"map: {{image: {ROOT / 'maps' / 'easy.png'}, origin_m: [.nan, 0]}}\n" + ZONES,
     "key 'map.origin_m': expected finite"),
    ("huge_image", "map: {image: huge.pgm}\n", "400000000 cells, at most 268435456"),
    ("fifo_image", "map: {image: pipe.pgm}\n", "map image is not a regular file"),
    ("key_not_a_name", ROOM + "[1, 2]: 3\n", "a key that is not a name"),
]


@pytest.mark.parametrize("name,text,message", BAD_WORLDS, ids=[w[0] for w in BAD_WORLDS])
def test_bad_world_exits_2_with_a_named_error(server_bin: Path, tmp_path: Path, name: str, text: str,
                                              message: str) -> None:
    (tmp_path / "huge.pgm").write_bytes(b"P5\n20000 20000\n255\n")
    os.mkfifo(tmp_path / "pipe.pgm")
    world = tmp_path / f"{name}.yaml"
    world.write_text(text)
    # nothing here may start a run: a hang or a crash fails the test
    done = subprocess.run([str(server_bin), "--world", str(world), "--port", "0", "--crumb-port", "0"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2, (done.returncode, done.stderr[-2000:])
    assert message in done.stderr, done.stderr[-2000:]
    assert "listening" not in done.stdout
