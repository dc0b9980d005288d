"""Where cases run: in this process, on a local process pool, or on a Dask cluster.

Each executor takes a list of :class:`~exoopt.study.execute.Job` and yields an
:class:`~exoopt.study.execute.Outcome` per job as the jobs finish, in any
order. Results do not depend on the executor: every case is computed on its
own from its own config (and seed).
"""

from __future__ import annotations

import multiprocessing
import shutil
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from .execute import Job, Outcome, execute_case, failed_outcome

MAX_ATTEMPTS = 2  # a case running when its worker died is retried once, alone


def run_serial(jobs: list[Job]) -> Iterator[Outcome]:
    """Run the jobs one after the other in this process."""
    for job in jobs:
        yield execute_case(job)


def run_pool(jobs: list[Job], workers: int) -> Iterator[Outcome]:
    """Run the jobs on ``workers`` local processes.

    If a worker process dies (killed, out of memory, a crash in native code),
    the pool breaks and every unfinished case comes back. The cases that were
    *running* then (known by their start markers) are suspects: each is run
    once more alone, in a pool of its own, so a case that kills its worker
    again is recorded as failed without taking an innocent neighbour with it.
    Cases that were only queued go back to the shared pool.
    """
    ctx = multiprocessing.get_context("forkserver")
    # the fork server imports exoopt (casadi, cvxpy, ...) once; workers fork from it ready to run
    ctx.set_forkserver_preload(["exoopt.study.execute"])
    pending = list(jobs)
    while pending:
        unfinished = yield from _pool_round(pending, workers, ctx)
        suspects = [j for j in unfinished if (j.inflight / j.case_id).exists()] or unfinished
        suspect_ids = {j.case_id for j in suspects}
        pending = [j for j in unfinished if j.case_id not in suspect_ids]
        for job in suspects:
            alone = yield from _pool_round([job], 1, ctx)
            if alone:
                yield failed_outcome(job, "failed", f"worker process died while running the case "
                                                    f"({MAX_ATTEMPTS} attempts)")


def _pool_round(jobs: list[Job], workers: int, ctx):
    """Run ``jobs`` on a fresh pool; yield outcomes; return the jobs a broken pool did not finish."""
    shutil.rmtree(jobs[0].inflight, ignore_errors=True)
    unfinished = []
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        futures = {pool.submit(execute_case, job): job for job in jobs}
        remaining = set(futures)
        while remaining:
            done, remaining = wait(remaining, return_when=FIRST_COMPLETED)
            for f in done:
                try:
                    yield f.result()
                except BrokenProcessPool:
                    unfinished.append(futures[f])
    return unfinished


def run_dask(jobs: list[Job], address: str | None, workers: int) -> Iterator[Outcome]:
    """Run the jobs on a Dask distributed cluster.

    ``address``: scheduler address of an existing cluster; ``None`` starts a
    ``LocalCluster`` of ``workers`` single-threaded worker processes. A task
    whose worker dies is retried once by Dask (``allowed-failures``), then
    recorded as failed.
    """
    import dask
    from dask.distributed import Client, LocalCluster, as_completed

    with dask.config.set({"distributed.scheduler.allowed-failures": MAX_ATTEMPTS - 1}):
        cluster = None if address else LocalCluster(n_workers=workers, threads_per_worker=1,
                                                    processes=True, dashboard_address=None)
        try:
            with Client(address or cluster) as client:
                futures = {client.submit(execute_case, job, pure=False, key=f"exoopt-{job.case_id}"): job
                           for job in jobs}
                for f in as_completed(futures):
                    try:
                        yield f.result()
                    except Exception as e:  # noqa: BLE001 - KilledWorker and friends
                        yield failed_outcome(futures[f], "failed", f"dask: {type(e).__name__}: {e}")
        finally:
            if cluster is not None:
                cluster.close()
