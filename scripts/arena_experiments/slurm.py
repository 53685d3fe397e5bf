"""--slurm: writes a SLURM job array (one array task per pending trial) instead of running.

DIR/slurm/tasks.jsonl   one line per array task: the trial and where its row goes
DIR/slurm/sweep.sbatch  the array job; task i runs line i through arena_experiments.run_one
DIR/slurm/analyze.sbatch  a one-task job that makes the figures, tables and report
DIR/slurm/submit.sh     submits the array, then the analysis with afterany on the array
"""
from __future__ import annotations

import json
import os
import shlex
import stat
import sys

from .plan import Task

SCRIPTS_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def write_slurm(out_dir: str, tasks: list[Task], results_path: str, cmd: list[str],
                binary_hash: str, repo_root: str, trial_timeout_s: float,
                reproduce_args: list[str], cpus_per_task: int = 2, time_limit: str = "00:30:00",
                max_parallel: int = 0, partition: str | None = None) -> dict:
    sdir = os.path.join(os.path.abspath(out_dir), "slurm")
    os.makedirs(os.path.join(sdir, "logs"), exist_ok=True)
    task_file = os.path.join(sdir, "tasks.jsonl")
    tmp = task_file + ".tmp"
    with open(tmp, "w") as f:
        for t in tasks:
            f.write(json.dumps({"task": json.loads(t.to_json()), "out_root": os.path.abspath(out_dir),
                                "results": os.path.abspath(results_path), "cmd": cmd,
                                "binary_hash": binary_hash, "repo_root": repo_root,
                                "timeout_s": trial_timeout_s}, sort_keys=True) + "\n")
    os.replace(tmp, task_file)
    py = sys.executable
    n = len(tasks)
    array = f"0-{max(n - 1, 0)}" + (f"%{max_parallel}" if max_parallel > 0 else "")
    part = f"#SBATCH --partition={partition}\n" if partition else ""
    sweep = f"""#!/bin/bash
# Arena reproduction: {n} trials, one per array task. Written by scripts/reproduce --slurm.
# Every task appends its row to {results_path} (O_APPEND, one write per row, fsync) and skips a
# trial that is already done there, so resubmitting the array is safe.
#SBATCH --job-name=arena-sweep
#SBATCH --array={array}
#SBATCH --cpus-per-task={cpus_per_task}
#SBATCH --time={time_limit}
#SBATCH --output={sdir}/logs/%A_%a.out
{part}set -euo pipefail
cd {shlex.quote(repo_root)}
export PYTHONPATH={shlex.quote(SCRIPTS_DIR)}${{PYTHONPATH:+:$PYTHONPATH}}
exec {shlex.quote(py)} -m arena_experiments.run_one --task-file {shlex.quote(task_file)} --index "$SLURM_ARRAY_TASK_ID"
"""
    analyze = f"""#!/bin/bash
# Figures, tables and report from the rows the array wrote (runs no trial).
#SBATCH --job-name=arena-analyze
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output={sdir}/logs/analyze_%j.out
{part}set -euo pipefail
cd {shlex.quote(repo_root)}
exec {shlex.quote(os.path.join(repo_root, 'scripts', 'reproduce'))} {' '.join(shlex.quote(a) for a in reproduce_args)} --analyze-only
"""
    submit = f"""#!/bin/bash
# Submits the trial array, then the analysis once the array has ended (whatever its outcome).
set -euo pipefail
jid=$(sbatch --parsable {shlex.quote(os.path.join(sdir, 'sweep.sbatch'))})
echo "array job $jid ({n} trials)"
sbatch --dependency=afterany:"${{jid%%;*}}" {shlex.quote(os.path.join(sdir, 'analyze.sbatch'))}
"""
    paths = {}
    for name, text in (("sweep.sbatch", sweep), ("analyze.sbatch", analyze), ("submit.sh", submit)):
        p = os.path.join(sdir, name)
        with open(p, "w") as f:
            f.write(text)
        os.chmod(p, os.stat(p).st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
        paths[name] = p
    paths["tasks"] = task_file
    paths["count"] = n
    return paths
