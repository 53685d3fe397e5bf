"""bench/floors: issue 14's floors judged from one bench/run's CSVs."""
import os
import subprocess
import sys

from conftest import REPO_ROOT

FLOORS = os.path.join(REPO_ROOT, "bench", "floors")
STAMP = "# 2026-01-01T00:00Z abc1234 2 cores, a processor\n"


def write_run(results, paper_1000=160.0, lockstep=(3000, 4000, 7000), packed_failed=0, unpacked_s=200.0):
    """The three CSVs of a bench/run, in bench/run's columns, with the figures given."""
    results.mkdir(exist_ok=True)
    (results / "m-core.csv").write_text(
        STAMP + "# build/bin/arena-bench ...\n"
        "scenario,robots,substeps,ticks_per_s,real_time_factor,physics_ms_per_tick,sensors_ms_per_tick,free_fraction,map_robots\n"
        f"paper,1000,1,1,{paper_1000},0,0,0.9,1000\n"
        "paper,10000,1,1,16,0,0,0.9,10000\n"
        "table1,1000,1,1,25,0,0,0.9,1000\n"
        "physics,1000,1,1,700,0,0,1,1000\n")
    tcp, unix, shm = lockstep
    (results / "m-net.csv").write_text(
        STAMP + "# build/bin/arena-net-bench --seconds 300\nscenario,robots,connections,value,unit\n"
        "lockstep_ticks_per_s,5,5,9000,ticks/s\n"
        f"lockstep_ticks_per_s,20,20,{tcp},ticks/s\n"
        f"lockstep_unix_ticks_per_s,20,20,{unix},ticks/s\n"
        f"lockstep_shm_ticks_per_s,20,20,{shm},ticks/s\n"
        "lockstep_unix_ticks_per_s,20,4,9000,ticks/s\n"
        "lockstep_shm_ticks_per_s,20,4,15000,ticks/s\n")
    (results / "m-reproduce.csv").write_text(
        STAMP + "# bench/reproduce-time\ncontrollers,trials,failed,sweep_wall_s,total_wall_s,identical_to_packed\n"
        f"packed,672,{packed_failed},58.0,62.0,{672 - packed_failed}\n"
        f"unpacked,672,0,{unpacked_s},{unpacked_s + 4},672\n"
        "unpacked_shm,672,0,150.0,154.0,672\n")


def floors(results, machine="m"):
    run = subprocess.run([sys.executable, FLOORS, machine, "--results", str(results)],
                         capture_output=True, text=True, timeout=60)
    return run.returncode, run.stdout, run.stderr


def verdict(out, floor, how):
    line = next(line for line in out.splitlines() if line.startswith(floor) and how in line)
    return line.split("  ")[-1].strip()


def test_a_run_meeting_every_floor_passes_and_one_transport_is_enough(tmp_path):
    write_run(tmp_path)
    rc, out, _ = floors(tmp_path)
    assert rc == 0, out
    assert out.splitlines()[-1] == "every floor met"
    assert verdict(out, "lockstep, 20 controller processes", "over TCP") == "not met"
    assert verdict(out, "lockstep, 20 controller processes", "shared memory") == "met"
    assert verdict(out, "full reproduction, packed", "sweep") == "met, goal too"
    assert "abc1234" in out.splitlines()[0]


def test_a_figure_below_its_floor_fails_and_is_named(tmp_path):
    write_run(tmp_path, paper_1000=149.9, lockstep=(3000, 4000, 5999), unpacked_s=240.1)
    rc, out, _ = floors(tmp_path)
    assert rc == 1, out
    assert verdict(out, "1,000 robots, paper sensors", "real-time factor") == "not met"
    assert out.splitlines()[-1] == ("floors not met: 1,000 robots, paper sensors; lockstep, 20 controller processes")
    # the unpacked reproduction's floor is met over shared memory although not over the socket
    assert verdict(out, "full reproduction, unpacked", "Unix socket") == "not met"


def test_a_sweep_with_failed_trials_does_not_count_however_fast(tmp_path):
    write_run(tmp_path, packed_failed=3)
    rc, out, _ = floors(tmp_path)
    assert rc == 1, out
    assert verdict(out, "full reproduction, packed", "sweep") == "not met (3 trials failed, 3 unlike packed)"


def test_a_missing_csv_or_row_is_a_clear_error(tmp_path):
    rc, _, err = floors(tmp_path)
    assert rc == 2 and "m-core.csv is not there" in err
    write_run(tmp_path)
    core = tmp_path / "m-core.csv"
    core.write_text("\n".join(line for line in core.read_text().splitlines() if not line.startswith("table1")))
    rc, _, err = floors(tmp_path)
    assert rc == 2 and "0 rows with {'scenario': 'table1', 'robots': 1000}" in err


def test_the_committed_runs_are_read():
    for machine in ("polyglot", "polyglot-slow-hour"):
        rc, out, err = floors(os.path.join(REPO_ROOT, "bench", "results"), machine)
        assert rc in (0, 1), err
        judged = [line for line in out.splitlines() if "≥" in line or "≤" in line]
        assert len(judged) == 9 and all(line.split("  ")[-1].strip().startswith(("met", "not met")) for line in judged), out
