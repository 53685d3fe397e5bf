"""The results file: atomic appends, torn lines, resume keys."""
import json
import multiprocessing as mp
import os

from arena_experiments import results as res
from arena_experiments.plan import SweepSpec, Task, build_plan, task_key


def _row(seed, status="ok", **extra):
    r = {"world": "easy", "controller": "ant", "robots": 5, "noise_variance": 0.0, "seed": seed,
         "window_s": 120.0, "time_limit_s": 600.0, "status": status}
    r.update(extra)
    return r


def test_append_and_load_roundtrip(tmp_path):
    p = str(tmp_path / "r.jsonl")
    res.append_row(p, _row(1, deliveries=3, t=float("nan")))
    res.append_row(p, _row(2, deliveries=4))
    rows, bad = res.load_rows(p)
    assert bad == 0 and [r["seed"] for r in rows] == [1, 2]
    assert rows[0]["t"] is None  # NaN is written as null (valid JSON)
    with open(p) as f:
        assert all(line.endswith("\n") for line in f)


def test_torn_last_line_is_skipped_and_repaired(tmp_path):
    p = str(tmp_path / "r.jsonl")
    res.append_row(p, _row(1))
    with open(p, "ab") as f:
        f.write(b'{"world": "easy", "contr')  # a writer killed mid-line
    rows, bad = res.load_rows(p)
    assert len(rows) == 1 and bad == 1
    assert res.repair_tail(p) is True
    assert res.repair_tail(p) is False
    res.append_row(p, _row(2))
    rows, bad = res.load_rows(p)
    assert [r["seed"] for r in rows] == [1, 2] and bad == 1


def test_latest_by_key_prefers_ok(tmp_path):
    rows = [_row(1, "failed", error="x"), _row(1, "ok", deliveries=2), _row(1, "failed", error="y"),
            _row(2, "failed", error="a"), _row(2, "failed", error="b")]
    latest = res.latest_by_key(rows)
    assert latest[task_key(_row(1))]["deliveries"] == 2
    assert latest[task_key(_row(2))]["error"] == "b"
    assert res.done_keys(rows) == {task_key(_row(1))}


def test_key_normalizes_numbers():
    a = _row(1)
    b = dict(a, noise_variance=0, robots="5", window_s=120)
    assert task_key(a) == task_key(b)
    t = Task.from_dict(dict(a, experiments=["exp1"]))
    assert t.key == task_key(a)


def _writer(path, wid, n, pad):
    for i in range(n):
        res.append_row(path, {"world": "easy", "controller": "ant", "robots": wid,
                              "noise_variance": 0.0, "seed": i, "window_s": 1.0,
                              "time_limit_s": 1.0, "status": "ok", "pad": pad})


def test_concurrent_appends_do_not_interleave(tmp_path):
    p = str(tmp_path / "r.jsonl")
    pad = "x" * 20000  # rows much bigger than a pipe buffer, as a 20-robot row can be
    procs = [mp.get_context("spawn").Process(target=_writer, args=(p, w, 40, pad)) for w in range(6)]
    for pr in procs:
        pr.start()
    for pr in procs:
        pr.join()
        assert pr.exitcode == 0
    rows, bad = res.load_rows(p)
    assert bad == 0 and len(rows) == 240
    assert len({(r["robots"], r["seed"]) for r in rows}) == 240


def test_plan_sizes():
    full = build_plan(SweepSpec.make())
    # exp1: 3 x 4 x 2 x 12 = 288; exp2: 4 x 5 x 2 x 12 = 480, of which 96 are exp1's Ant cells
    assert len(full) == 288 + 480 - 96
    assert len({t.key for t in full}) == len(full)
    both = [t for t in full if t.experiments == ("exp1", "exp2")]
    assert len(both) == 96 and all(t.controller == "ant" and t.noise_variance == 0 for t in both)
    quick = build_plan(SweepSpec.make(quick=True))
    # exp1: 3 x 2 x 2 x 3 = 36; exp2: 2 x 2 x 2 x 3 = 24, of which 12 shared
    assert len(quick) == 48
    assert {t.window_s for t in quick} == {30.0}
    assert {t.robots for t in quick} == {5, 10} and {t.noise_variance for t in quick} == {0.0, 8.0}
    # quick rows never stand in for full rows
    assert not ({t.key for t in quick} & {t.key for t in full})


def test_task_json_roundtrip():
    t = build_plan(SweepSpec.make(quick=True))[0]
    assert Task.from_dict(json.loads(t.to_json())) == t
    assert Task.from_dict(json.loads(t.to_json())).experiments == t.experiments
