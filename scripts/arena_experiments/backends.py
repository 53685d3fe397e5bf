"""Where the trials run: a local process pool (default), Ray, or Dask distributed.

Every backend is a generator of results rows in completion order; the sweep (sweep.py) appends
each row to the results file as it arrives, so only the driver writes the file. Ray and Dask
are imported only when chosen.
"""
from __future__ import annotations

import multiprocessing as mp
import os
import signal
import sys
import tempfile
import time
import traceback
import zipfile
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict
from typing import Iterator

from .plan import Task
from .trial import run_trial

PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
SCRIPTS_DIR = os.path.dirname(PACKAGE_DIR)


class BackendUnavailable(RuntimeError):
    pass


def failed_row(task: Task, error: str) -> dict:
    row = asdict(task)
    row["experiments"] = list(task.experiments)
    row.update({"status": "failed", "error": error[-4000:], "finished_at": time.time()})
    return row


def _worker_init(driver: int):
    """Pool workers die with the driver (also on SIGKILL: PR_SET_PDEATHSIG; a worker that starts
    after the driver died ends at once), and their trials die with them. They ignore SIGINT: on
    Ctrl-C the driver stops them itself, so a keyboard interrupt is never mistaken for a broken
    pool."""
    from .trial import set_pdeathsig

    set_pdeathsig(driver)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


POOL_RESTARTS = 3


def local_backend(tasks: list[Task], jobs: int, run_kwargs: dict) -> Iterator[dict]:
    """A process pool of `jobs` workers, each running one trial at a time. If a worker dies
    abruptly (OOM killer, a stray kill), the pool is rebuilt and the trials it lost are
    resubmitted, up to POOL_RESTARTS times; after that they are recorded as failed."""
    ctx = mp.get_context("spawn")
    kwargs = dict(run_kwargs, pdeathsig=True)
    todo = list(tasks)
    restarts = 0
    while todo:
        lost: list[Task] = []
        ex = ProcessPoolExecutor(max_workers=max(1, jobs), mp_context=ctx,
                                 initializer=_worker_init, initargs=(os.getpid(),))
        finished = False
        try:
            futures = {ex.submit(run_trial, t, **kwargs): t for t in todo}
            for fut in as_completed(futures):
                try:
                    row = fut.result()
                except BrokenProcessPool as e:
                    if restarts < POOL_RESTARTS:
                        lost.append(futures[fut])
                        continue
                    row = failed_row(futures[fut], f"local backend: a pool worker died "
                                     f"({POOL_RESTARTS} pool restarts already): {e}")
                except Exception as e:  # noqa: BLE001 (the runner itself raised)
                    row = failed_row(futures[fut], f"local backend: {type(e).__name__}: {e}")
                yield row
            finished = True
        finally:
            if finished:
                ex.shutdown(wait=True)
            else:  # interrupted (Ctrl-C, an error in the driver, the generator closed)
                procs = list((getattr(ex, "_processes", None) or {}).values())
                ex.shutdown(wait=False, cancel_futures=True)
                # the workers get SIGTERM; their trials die with them (pdeathsig)
                for p in procs:
                    if p.is_alive():
                        p.terminate()
        if lost:
            restarts += 1
            print(f"reproduce: a pool worker died; restarting the pool for {len(lost)} "
                  f"trials ({restarts}/{POOL_RESTARTS})", file=sys.stderr)
        todo = lost


def ray_backend(tasks: list[Task], address: str | None, run_kwargs: dict,
                cpus_per_trial: float = 1.0) -> Iterator[dict]:
    try:
        import ray  # noqa: PLC0415
        from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy  # noqa: PLC0415
    except ImportError as e:
        raise BackendUnavailable(
            "--backend ray needs the 'ray' package, which is not installed in this venv: "
            f"{sys.executable} -m pip install 'ray[default]'") from e
    env = {"PYTHONPATH": SCRIPTS_DIR + os.pathsep + os.environ.get("PYTHONPATH", "")}
    ray.init(address=address or None, ignore_reinit_error=True, runtime_env={"env_vars": env},
             log_to_driver=False)
    run_kwargs = self_contained(run_kwargs)
    paths = needed_paths(tasks, run_kwargs)
    # one check per node, pinned there, before any trial is submitted
    probe = ray.remote(num_cpus=0)(missing_paths)
    nodes = [n for n in ray.nodes() if n.get("Alive")]
    checks = {n["NodeManagerAddress"]: probe.options(
        scheduling_strategy=NodeAffinitySchedulingStrategy(n["NodeID"], soft=False)
    ).remote(paths) for n in nodes}
    check_workers({k: ray.get(v) for k, v in checks.items()}, "ray backend")
    remote = ray.remote(num_cpus=cpus_per_trial, max_retries=0)(run_trial)
    refs = {remote.remote(t, **run_kwargs): t for t in tasks}
    pending = list(refs)
    try:
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for ref in ready:
                try:
                    row = ray.get(ref)
                except Exception as e:  # noqa: BLE001 (a lost worker, a node failure)
                    row = failed_row(refs[ref], f"ray backend: {type(e).__name__}: {e}")
                yield row
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)


def self_contained(run_kwargs: dict) -> dict:
    """run_kwargs that mean the same on any worker: the trial command, the repository (against which
    run_trial resolves the world files and runs the trial) and the output root as absolute paths of
    the driver's machine, so that no worker resolves them against its own working directory. The
    workers must see them at the same paths (a shared file system); check_workers says when not."""
    from .trial import REPO_ROOT

    kw = dict(run_kwargs)
    cmd = list(kw["cmd"])
    cmd = [os.path.abspath(c) if os.path.isfile(c) else c for c in cmd]
    kw["cmd"] = cmd
    kw["repo_root"] = os.path.abspath(kw.get("repo_root") or REPO_ROOT)
    kw["out_root"] = os.path.abspath(kw["out_root"])
    return kw


def needed_paths(tasks: list[Task], run_kwargs: dict) -> list[str]:
    """What a worker must see to run the tasks: the trial command's files and every world file."""
    from .trial import world_path

    paths = [c for c in run_kwargs["cmd"] if os.path.isabs(c)]
    worlds = {world_path(t.world, run_kwargs["repo_root"]) for t in tasks}
    paths += sorted(w if os.path.isabs(w) else os.path.join(run_kwargs["repo_root"], w) for w in worlds)
    return paths


def missing_paths(paths: list[str]) -> list[str]:
    """The paths this machine cannot see (run on each worker)."""
    return [p for p in paths if not os.path.exists(p)]


def check_workers(results: dict, what: str) -> None:
    """Raises BackendUnavailable naming every worker that cannot see a needed path."""
    problems = [f"{worker}: {', '.join(missing[:5])}{' ...' if len(missing) > 5 else ''}"
                for worker, missing in sorted(results.items()) if missing]
    if problems:
        raise BackendUnavailable(
            f"{what}: these workers cannot see the trial's files at the driver's paths (the workers "
            "need the repository, its build and the output folder on a shared file system, at the "
            "same absolute paths):\n  " + "\n  ".join(problems))


def _package_zip() -> str:
    """The arena_experiments package as a zip, for Client.upload_file on remote workers."""
    fd, path = tempfile.mkstemp(prefix="arena_experiments_", suffix=".zip")
    os.close(fd)
    with zipfile.ZipFile(path, "w") as z:
        for name in sorted(os.listdir(PACKAGE_DIR)):
            if name.endswith((".py", ".yaml")):  # the code and its data (parameters.yaml)
                z.write(os.path.join(PACKAGE_DIR, name), f"arena_experiments/{name}")
    return path


def dask_backend(tasks: list[Task], address: str | None, jobs: int,
                 run_kwargs: dict) -> Iterator[dict]:
    try:
        from dask.distributed import Client, LocalCluster, as_completed as dask_completed  # noqa
    except ImportError as e:
        raise BackendUnavailable(
            "--backend dask needs dask.distributed, which is not installed in this venv: "
            f"{sys.executable} -m pip install 'dask[distributed]'") from e
    cluster = None
    if address:
        client = Client(address)
        zpath = _package_zip()
        try:
            client.upload_file(zpath)  # workers without the repo on their path can import us
        except Exception:  # noqa: BLE001 (workers that already have it are fine)
            traceback.print_exc()
        finally:
            os.remove(zpath)
    else:
        cluster = LocalCluster(n_workers=max(1, jobs), threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    run_kwargs = self_contained(run_kwargs)
    futures = []
    try:
        # every worker that is there now checks that it sees the trial's files (run_trial checks
        # again for a worker that joins later)
        check_workers(client.run(missing_paths, needed_paths(tasks, run_kwargs)), "dask backend")
        futures = [client.submit(run_trial, t, pure=False, key=f"trial-{i}-{t.label()}",
                                 retries=0, **run_kwargs) for i, t in enumerate(tasks)]
        by_key = {f.key: t for f, t in zip(futures, tasks)}
        for fut in dask_completed(futures):
            try:
                row = fut.result()
            except Exception as e:  # noqa: BLE001
                row = failed_row(by_key[fut.key], f"dask backend: {type(e).__name__}: {e}")
            yield row
    finally:
        for f in futures:
            if not f.done():
                f.cancel()
        client.close()
        if cluster is not None:
            cluster.close()


def make_backend(name: str, tasks: list[Task], jobs: int, address: str | None,
                 run_kwargs: dict) -> Iterator[dict]:
    if name == "local":
        return local_backend(tasks, jobs, run_kwargs)
    if name == "ray":
        return ray_backend(tasks, address, run_kwargs)
    if name == "dask":
        return dask_backend(tasks, address, jobs, run_kwargs)
    raise ValueError(f"unknown backend {name!r}")
