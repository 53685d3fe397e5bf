#!/usr/bin/env python3
"""A stand-in for build/bin/arena-trial in the tests: same options, plausible deterministic
metrics.json, a tiny final.png and crumbs.json, in a fraction of the time. Standard library only.

Environment knobs:
  FAKE_TRIAL_SLEEP=S        sleep S seconds before writing (default 0.02)
  FAKE_TRIAL_FAIL_SEEDS=a,b exit 3 with a message on stderr for these seeds
  FAKE_TRIAL_FAIL_ONCE=DIR  the first attempt of each trial fails (a marker in DIR), later ones pass
"""
import argparse
import gzip
import json
import math
import os
import random
import struct
import sys
import time
import zlib


def png(path, w=32, h=32):
    rows = []
    for y in range(h):
        row = bytearray(b"\x00")
        for x in range(w):
            row += bytes([(x * 8) % 256, (y * 8) % 256, 96])
        rows.append(bytes(row))
    raw = b"".join(rows)

    def chunk(t, d):
        c = struct.pack(">I", len(d)) + t + d
        return c + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) + \
        chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(data)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--world", required=True)
    ap.add_argument("--controller", required=True)
    ap.add_argument("--robots", type=int, required=True)
    ap.add_argument("--robots-per-process", type=int, default=1)
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--mode", default="lockstep")
    ap.add_argument("--noise-variance", type=float, default=0.0)
    ap.add_argument("--out", required=True)
    ap.add_argument("--window", type=float, default=120.0)
    ap.add_argument("--time-limit", type=float, default=720.0)
    ap.add_argument("--controller-arg", action="append", default=[])
    ap.add_argument("--quiet", action="store_true")
    ap.add_argument("--no-record", action="store_true")
    a = ap.parse_args()
    time.sleep(float(os.environ.get("FAKE_TRIAL_SLEEP", "0.02")))
    fail = {int(s) for s in os.environ.get("FAKE_TRIAL_FAIL_SEEDS", "").split(",") if s.strip()}
    if a.seed in fail:
        print(f"fake_trial: seed {a.seed} is set to fail", file=sys.stderr)
        return 3
    once = os.environ.get("FAKE_TRIAL_FAIL_ONCE")
    if once:
        os.makedirs(once, exist_ok=True)
        marker = os.path.join(once, f"{os.path.basename(a.world)}-{a.controller}-{a.robots}-"
                                    f"{a.noise_variance:g}-{a.seed}")
        if not os.path.exists(marker):
            open(marker, "w").close()
            print("fake_trial: first attempt fails", file=sys.stderr)
            return 4
    hard = "hard" in os.path.basename(a.world)
    rng = random.Random(f"{a.world}|{a.controller}|{a.robots}|{a.noise_variance}|{a.seed}")
    base = {"random": 2.0, "directed": 40.0, "ant": 34.0}[a.controller]
    if hard:
        base *= {"random": 0.8, "directed": 0.5, "ant": 0.8}[a.controller]
    scale = a.window / 120.0 * math.sqrt(a.robots / 5.0) * (1 - 0.025 * a.noise_variance)
    deliveries = max(0, int(round(base * scale * (1 + rng.gauss(0, 0.05)))))
    first = (10.0 + rng.uniform(-1, 1)) if a.controller == "directed" else \
        (60.0 / math.sqrt(a.robots) + rng.uniform(0, 30.0 / a.robots))
    if a.controller == "random" and rng.random() < 0.3:
        first = None
        deliveries = 0
    rw = min(1.0, 0.2 + 0.01 * a.robots + 0.02 * a.noise_variance + (0.05 if hard else 0.0)) \
        if a.controller != "random" else 1.0
    per = []
    for i in range(a.robots):
        per.append({"id": i, "deliveries": deliveries // a.robots + (i < deliveries % a.robots),
                    "broken": False,
                    "report": {"random_walk_fraction": rw,
                               "random_walk_frustration_fraction": rw * 0.3,
                               "random_walk_no_crumbs_fraction": rw * 0.7 if a.controller == "ant" else 0.0,
                               "crumbs_received": 100, "crumbs_dropped": 50, "announcements": 2}})
    os.makedirs(a.out, exist_ok=True)
    metrics = {"world": a.world, "controller": a.controller, "robots": a.robots, "seed": a.seed,
               "mode": a.mode, "noise_variance": a.noise_variance, "window_s": a.window,
               "time_to_first_goal_s": first, "deliveries": deliveries,
               "deliveries_total": deliveries + 1, "per_robot": per, "random_walk_fraction": rw,
               "random_walk_frustration_fraction": rw * 0.3,
               "random_walk_no_crumbs_fraction": rw * 0.7 if a.controller == "ant" else 0.0,
               "crumbs_sent": 100, "crumbs_received": 1000, "broken_robots": 0,
               "simulated_s": (first or a.time_limit) + a.window, "wall_s": 0.01,
               "end_reason": "goal_window" if first else "time_limit",
               "window_complete": first is not None and first + a.window <= a.time_limit,
               "state_hash": str(rng.getrandbits(60))}
    png(os.path.join(a.out, "final.png"))
    crumbs = [[5 + 0.8 * k, 5 + 0.8 * k + rng.uniform(-1, 1), math.pi / 4 + rng.uniform(-0.3, 0.3)]
              for k in range(30)]
    with open(os.path.join(a.out, "crumbs.json"), "w") as f:
        json.dump(crumbs, f)
    if not a.no_record:  # as arena-trial: a recording unless --no-record (a stand-in: one line)
        with gzip.open(os.path.join(a.out, "recording.jsonl.gz"), "wt") as f:
            f.write(json.dumps({"type": "fake"}) + "\n")
    tmp = os.path.join(a.out, "metrics.json.tmp")
    with open(tmp, "w") as f:
        json.dump(metrics, f)
    os.replace(tmp, os.path.join(a.out, "metrics.json"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
