"""scripts/reproduce: runs the paper's sweeps, then writes figures, Tables 2-5 and report.md."""
from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import signal
import sys
import time

from . import machine as mach
from . import params
from .plan import CONTROLLERS, WORLDS, SweepSpec, build_plan
from .trial import DEFAULT_TRIAL_BIN, REPO_ROOT, TRIAL_CMD_ENV, fingerprint, resolve_trial_cmd


def _floats(s):
    return [float(x) for x in s.split(",") if x.strip()]


def _ints(s):
    return [int(x) for x in s.split(",") if x.strip()]


def _names(allowed):
    def parse(s):
        out = [x.strip() for x in s.split(",") if x.strip()]
        bad = [x for x in out if x not in allowed]
        if bad:
            raise argparse.ArgumentTypeError(f"unknown {bad}; choose from {', '.join(allowed)}")
        return out
    return parse


def parse_args(argv):
    ap = argparse.ArgumentParser(
        prog="scripts/reproduce",
        description="Reproduce the experiments of 'Whistling in the Dark' (sections 5 and 6): "
                    "run the trial sweeps (resumable), then write figures, Tables 2-5 and "
                    "report.md under --out. See docs/experiments.md.")
    ap.add_argument("--quick", action="store_true",
                    help="3 seeds, 5 and 10 robots, noise 0 and 8, 30 s window (tests, CI)")
    ap.add_argument("--jobs", type=int, default=mach.usable_cpus(),
                    help="parallel trials (local backend, Dask LocalCluster); default: nproc")
    ap.add_argument("--out", default=os.path.join(REPO_ROOT, "out", "reproduce"),
                    help="output directory (default out/reproduce)")
    ap.add_argument("--backend", choices=("local", "ray", "dask"), default="local")
    ap.add_argument("--address", default=None,
                    help="Ray HOST:PORT or Dask tcp://HOST:PORT (default: start a local one)")
    ap.add_argument("--slurm", action="store_true",
                    help="write DIR/slurm/sweep.sbatch and a task list instead of running")
    ap.add_argument("--slurm-cpus", type=int, default=2, help="--cpus-per-task of an array task")
    ap.add_argument("--slurm-time", default="00:30:00", help="--time of an array task")
    ap.add_argument("--slurm-partition", default=None)
    ap.add_argument("--slurm-max-parallel", type=int, default=0,
                    help="array throttle (%%N); 0: no limit")
    ap.add_argument("--analyze-only", action="store_true",
                    help="run no trial: figures, tables and report from the results so far")
    ap.add_argument("--trial-cmd", default=None,
                    help=f"trial command instead of build/bin/arena-trial (also ${TRIAL_CMD_ENV})")
    ap.add_argument("--trial-timeout", type=float, default=1800.0,
                    help="wall seconds before a trial is killed and recorded as failed")
    ap.add_argument("--seeds", type=int, default=None, help="seeds 1..N (default 12; quick 3)")
    ap.add_argument("--worlds", type=_names(WORLDS), default=None, help="e.g. easy,hard")
    ap.add_argument("--controllers", type=_names(CONTROLLERS), default=None)
    ap.add_argument("--robots", type=_ints, default=None, help="group sizes, e.g. 5,10,15,20")
    ap.add_argument("--noise", type=_floats, default=None, help="noise variances, e.g. 0,1,2,4,8")
    ap.add_argument("--window", type=float, default=None, help="seconds after the first goal")
    ap.add_argument("--time-limit", type=float, default=None, help="simulated seconds at most")
    ap.add_argument("--experiments", type=_names(("exp1", "exp2")), default=None)
    ap.add_argument("--preset", choices=tuple(params.presets()), default="paper-figures",
                    help="controller settings (scripts/arena_experiments/parameters.yaml): paper-figures "
                         "(the defaults, fitted to Figure 5) or paper-text (the paper's words, Pioneer speed)")
    ap.add_argument("--record", action="store_true",
                    help="keep every trial's recording (DIR/recording.jsonl.gz); by default the sweep "
                         "records none and the report reruns its Figure 3 trials with one")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    ap.add_argument("--no-analysis", action="store_true", help="run the sweep only")
    return ap.parse_args(argv)


def _spec(a) -> SweepSpec:
    return SweepSpec.make(
        quick=a.quick, worlds=a.worlds, controllers=a.controllers, group_sizes=a.robots,
        noise_levels=a.noise, seeds=list(range(1, a.seeds + 1)) if a.seeds else None,
        window_s=a.window, time_limit_s=a.time_limit, experiments=a.experiments,
        settings=params.preset_settings(a.preset), preset=a.preset, record=a.record or None)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    a = parse_args(argv)
    t_start = time.monotonic()
    out_dir = os.path.abspath(a.out)
    os.makedirs(out_dir, exist_ok=True)
    results_path = os.path.join(out_dir, "results.jsonl")
    spec = _spec(a)
    tasks = build_plan(spec)
    with open(os.path.join(out_dir, "plan.json"), "w") as f:
        json.dump({"spec": spec.describe(), "trials": len(tasks)}, f, indent=1)
    machine = mach.describe()
    sweep = None
    cmd = resolve_trial_cmd(a.trial_cmd)
    if not a.analyze_only:
        if not a.trial_cmd and not os.environ.get(TRIAL_CMD_ENV) and \
                not os.access(DEFAULT_TRIAL_BIN, os.X_OK):
            print(f"reproduce: {DEFAULT_TRIAL_BIN} not found (or not executable).\n"
                  "  This script builds nothing: build the project first, e.g.\n"
                  "    scripts/setup            (installs what is missing, then builds)\n"
                  "    cmake -S . -B build -G Ninja && cmake --build build\n"
                  "  or point --trial-cmd / $ARENA_TRIAL_CMD at a trial command.", file=sys.stderr)
            return 2
        bhash = fingerprint(cmd)
        if a.slurm:
            from .slurm import write_slurm
            from .sweep import pending_tasks

            pending, skipped = pending_tasks(tasks, results_path)
            passthru = [x for x in argv if x != "--slurm"]
            paths = write_slurm(out_dir, pending, results_path, cmd, bhash, REPO_ROOT,
                                a.trial_timeout, passthru, cpus_per_task=a.slurm_cpus,
                                time_limit=a.slurm_time, max_parallel=a.slurm_max_parallel,
                                partition=a.slurm_partition)
            print(f"reproduce: wrote a SLURM array of {paths['count']} trials ({skipped} already "
                  f"done):\n  {paths['sweep.sbatch']}\n  {paths['tasks']}\n"
                  f"submit with: bash {paths['submit.sh']}   (array, then analysis afterany)\n"
                  f"or: sbatch {paths['sweep.sbatch']}; afterwards scripts/reproduce "
                  f"{' '.join(passthru)} --analyze-only")
            return 0
        from .backends import BackendUnavailable
        from .sweep import record_invocation, run_sweep

        print(f"reproduce: {len(tasks)} trials in the plan ({'quick' if spec.quick else 'full'}), "
              f"backend {a.backend}, jobs {a.jobs}, out {out_dir}", file=sys.stderr)
        started = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S")

        def _on_term(signo, frame):  # SIGTERM/SIGHUP: stop like Ctrl-C (workers, trials, record)
            raise KeyboardInterrupt

        for sig in (signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, _on_term)
        if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:  # started in the background by sh
            signal.signal(signal.SIGINT, signal.default_int_handler)
        try:
            sweep = run_sweep(tasks, results_path, out_dir, cmd, backend=a.backend, jobs=a.jobs,
                              address=a.address, binary_hash=bhash,
                              trial_timeout_s=a.trial_timeout, progress=not a.no_progress)
        except BackendUnavailable as e:
            print(f"reproduce: {e}", file=sys.stderr)
            return 2
        bhash_after = fingerprint(cmd)
        if bhash_after != bhash:
            print(f"reproduce: WARNING the trial binaries changed during the sweep (sha256 "
                  f"{bhash} -> {bhash_after}): someone rebuilt them. Rows are labelled with the "
                  "hash at the start; for clean numbers rerun into a fresh --out.",
                  file=sys.stderr)
        record_invocation(out_dir, {"started": started, "binary_hash": bhash,
                                    "binary_hash_after": bhash_after, "argv": argv, "ran": sweep.ran,
                                    "ok": sweep.ok, "failed": sweep.failed,
                                    "skipped": sweep.skipped, "sweep_wall_s": sweep.wall_s,
                                    "trials_per_s": sweep.trials_per_s, "jobs": a.jobs,
                                    "backend": a.backend, "interrupted": sweep.interrupted,
                                    "nproc": machine["nproc"], "cpu_model": machine["cpu_model"]})
        print(f"reproduce: ran {sweep.ran} trials ({sweep.ok} ok, {sweep.failed} failed, "
              f"{sweep.skipped} already done) in {sweep.wall_s:.1f} s = "
              f"{sweep.trials_per_s:.2f} trials/s", file=sys.stderr)
        if sweep.interrupted:
            print("reproduce: interrupted; finished trials are saved, rerun to resume",
                  file=sys.stderr)
            return 130
    if a.no_analysis:
        return 0 if sweep is None or sweep.failed == 0 else 1
    return analyze(out_dir, results_path, spec, tasks, argv, machine, sweep, t_start)


def analyze(out_dir, results_path, spec, tasks, argv, machine, sweep, t_start) -> int:
    from . import analysis, claims as cl, figures
    from .replays import record_chosen
    from .report import load_runs, timing_breakdown, write_report

    t0 = time.monotonic()
    df, info = analysis.load_frame(results_path, tasks)
    worlds = [w for w in spec.worlds]
    tables = analysis.write_tables(out_dir, df, worlds, spec.group_sizes)
    figs = figures.make_all(df, worlds, out_dir) if len(df) else {}
    replays = record_chosen(out_dir, results_path, figs.get("fig3", {}).get("chosen", {}))
    claims = cl.evaluate(tables["summary1"], tables["summary2"], tables["tests"], worlds,
                         spec.group_sizes, spec.noise_levels)
    timing = timing_breakdown(df)
    runs = load_runs(out_dir)
    report = write_report(out_dir, spec=spec, argv=argv, machine=machine, sweep=sweep, runs=runs,
                          df=df, info=info, tables=tables, figures=figs, claims=claims,
                          timing=timing, replays=replays)
    analysis_s = time.monotonic() - t0
    total_s = time.monotonic() - t_start
    timing_out = {"total_wall_s": total_s, "analysis_wall_s": analysis_s,
                  "sweep": sweep.as_dict() if sweep else None, "machine": machine,
                  "trials_ok": info["ok"], "trials_planned": info["planned"], **timing}
    with open(os.path.join(out_dir, "timing.json"), "w") as f:
        json.dump(timing_out, f, indent=1, default=str)
    with open(os.path.join(out_dir, "claims.json"), "w") as f:
        json.dump([c.__dict__ for c in claims], f, indent=1)
    # the console summary
    print("")
    print(f"== {info['ok']}/{info['planned']} trials with results; {len(info['failed'])} failed; "
          f"{len(info['missing'])} not run")
    if sweep is not None and sweep.ran:
        print(f"== sweep wall {sweep.wall_s:.1f} s, {sweep.trials_per_s:.2f} trials/s, "
              f"jobs {sweep.jobs}; total (with analysis) {total_s:.1f} s")
    else:
        print(f"== total wall {total_s:.1f} s (analysis {analysis_s:.1f} s)")
    print(f"== machine: {machine['nproc']} CPUs, {machine['cpu_model']}")
    by = timing["by_controller_size"]
    if by:
        print("== mean trial wall s: " + ", ".join(f"{k} {v['mean_s']:.2f}" for k, v in by.items()))
    w = max(len(c.id) for c in claims)
    print("== claims:")
    for c in claims:
        print(f"   {c.id:<{w}} {c.verdict:<13} {c.text}")
    print(f"== report: {report}")
    failed = len(info["failed"])
    return 1 if failed else 0
