"""The README's first command: scripts/demo runs a trial with real processes and leaves what it says it leaves, a
picture that shows the world, its zones, the robots and their crumb trails, and metrics that match what it prints."""
import gzip
import json
import os
import re
import subprocess

import matplotlib.image as mpimg
import numpy as np

from conftest import REPO_ROOT, needs_real
import arena_run


def _pixels_near(image, rgb, tolerance=12):
    return int((np.abs(image - np.array(rgb)).max(axis=2) <= tolerance).sum())


@needs_real
def test_the_demo_prints_its_metrics_and_draws_the_trails(tmp_path):
    out = tmp_path / "demo"
    env = dict(os.environ, ARENA_BIN_DIR=str(arena_run.BIN), ARENA_VIEWER_PORT="0")
    r = subprocess.run(["bash", os.path.join(REPO_ROOT, "scripts", "demo"), str(out)], env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    printed = re.search(r"deliveries in the (\d+) s window: (\d+) \(total (\d+)\)", r.stdout)
    assert printed, r.stdout
    assert [int(g) for g in printed.groups()] == [round(metrics["window_s"]), metrics["deliveries"],
                                                  metrics["deliveries_total"]]
    assert metrics["deliveries"] >= 1 and metrics["time_to_first_goal_s"] is not None
    assert f"picture: {out}/final.png" in r.stdout and "arena-replay" in r.stdout

    image = mpimg.imread(out / "final.png")[:, :, :3] * 255.0  # PNG as floats in [0, 1]
    pixels = image.shape[0] * image.shape[1]
    # free space black, walls grey (Figure 3's colours), the home zone's green and the goal's red outlines
    assert _pixels_near(image, (0, 0, 0), 2) > 0.3 * pixels
    assert _pixels_near(image, (150, 150, 150), 2) > 0.01 * pixels
    assert _pixels_near(image, (60, 200, 60)) > 50 and _pixels_near(image, (230, 80, 60)) > 50
    # the crumbs' light dashes (the trails) and the 10 robots' bodies, empty or loaded
    assert _pixels_near(image, (210, 210, 210), 6) > 200
    assert _pixels_near(image, (40, 180, 230)) + _pixels_near(image, (250, 210, 40)) > 10 * 10

    with gzip.open(out / "recording.jsonl.gz", "rt") as f:
        assert json.loads(f.readline())["format"] == "arena-recording"
