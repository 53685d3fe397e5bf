"""The report's Figure 3 recordings: a sweep trial run again with a recording, its state hash
checked against the sweep's row (replays.py), with the fake trial standing in for arena-trial."""
import json
import os
import subprocess
import sys

from arena_experiments import replays
from conftest import FAKE_TRIAL


def _sweep_row(tmp_path, seed=1):
    """One trial run as a sweep runs it (--no-record), and its results row."""
    trial_dir = f"trials/easy/ant/r05/v0/w30/s{seed:02d}"
    out = tmp_path / trial_dir
    argv = [sys.executable, FAKE_TRIAL, "--world", "maps/easy.yaml", "--controller", "ant", "--robots", "5",
            "--seed", str(seed), "--out", str(out), "--window", "30", "--no-record"]
    assert subprocess.run(argv).returncode == 0
    assert not (out / "recording.jsonl.gz").exists()
    metrics = json.loads((out / "metrics.json").read_text())
    row = {"world": "easy", "controller": "ant", "robots": 5, "noise_variance": 0.0, "seed": seed,
           "window_s": 30.0, "time_limit_s": 150.0, "status": "ok", "trial_dir": trial_dir, "argv": argv,
           "state_hash": metrics["state_hash"]}
    return trial_dir, row


def test_rerun_records_the_same_run_and_is_reused(tmp_path):
    trial_dir, row = _sweep_row(tmp_path)
    results = tmp_path / "results.jsonl"
    results.write_text(json.dumps(row) + "\n")
    got = replays.record_chosen(str(tmp_path), str(results), {"easy": {"trial_dir": trial_dir}})
    path = os.path.join(str(tmp_path), trial_dir, "replay", "recording.jsonl.gz")
    assert got == {"easy": {"path": path, "same": True, "error": None}}
    # a second analysis reuses the rerun instead of running the trial again
    stamp = os.stat(os.path.join(str(tmp_path), trial_dir, "replay", "metrics.json")).st_mtime_ns
    assert replays.record_chosen(str(tmp_path), str(results), {"easy": {"trial_dir": trial_dir}}) == got
    assert os.stat(os.path.join(str(tmp_path), trial_dir, "replay", "metrics.json")).st_mtime_ns == stamp


def test_a_rerun_that_differs_from_the_sweep_is_flagged(tmp_path):
    trial_dir, row = _sweep_row(tmp_path, seed=2)
    row["state_hash"] = "12345"  # as if the binaries had changed since the sweep
    results = tmp_path / "results.jsonl"
    results.write_text(json.dumps(row) + "\n")
    got = replays.record_chosen(str(tmp_path), str(results), {"easy": {"trial_dir": trial_dir}})["easy"]
    assert not got["same"] and "12345" in got["error"]


def test_a_trial_without_a_row_has_no_recording(tmp_path):
    results = tmp_path / "results.jsonl"
    results.write_text("")
    got = replays.record_chosen(str(tmp_path), str(results), {"easy": {"trial_dir": "trials/x"}})["easy"]
    assert got["path"] is None and got["error"] == "no command on record for the trial"


def test_rerun_argv_drops_no_record_and_moves_the_output():
    argv = ["arena-trial", "--out", "a", "--no-record", "--seed", "3"]
    assert replays.rerun_argv(argv, "b") == ["arena-trial", "--out", "b", "--seed", "3"]
