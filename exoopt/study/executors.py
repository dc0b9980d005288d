"""Where cases run: in this process, on a local process pool, or on a Dask cluster.

Each executor takes a list of :class:`~exoopt.study.execute.Job` and yields an
:class:`~exoopt.study.execute.Outcome` per job as the jobs finish, in any
order. Results do not depend on the executor: every case is computed on its
own from its own config (and seed).
"""

from __future__ import annotations

import itertools
import queue
import shutil
import time
import uuid
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool

from . import fork
from .execute import Job, Outcome, execute_case, failed_outcome

MAX_ATTEMPTS = 2  # a case running when its worker died is retried once, alone
POLL_S = 0.5  # how often the Dask executor checks running cases against their time limit [s]
# Dask event topic on which cases announce their start; one for all runs (keys tell them apart),
# as the scheduler keeps a bounded log per topic for as long as it lives
START_TOPIC = "exoopt-case-start"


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
    ctx = fork.context()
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
        for f in as_completed(futures):
            try:
                yield f.result()
            except BrokenProcessPool:
                unfinished.append(futures[f])
    return unfinished


def run_dask(jobs: list[Job], address: str | None, workers: int) -> Iterator[Outcome]:
    """Run the jobs on a Dask distributed cluster.

    ``address``: scheduler address of an existing cluster; ``None`` starts a
    ``LocalCluster`` of ``workers`` single-threaded worker processes. A task
    whose worker dies is retried once by Dask (``allowed-failures``, set for the
    ``LocalCluster`` started here; an existing cluster keeps its own setting),
    then recorded as failed.

    The per-case time limit (``Job.timeout`` [s]) is enforced here, by the
    client: Dask runs cases in worker threads, which ``SIGALRM`` cannot reach.
    Each case announces its start; one still running ``timeout`` s later
    (checked every ``POLL_S`` s) is cancelled and recorded as ``"timeout"``,
    and its worker is restarted by its nanny to stop the computation. Cases
    that the restart killed as bystanders (queued or running on that worker)
    are run again, not failed; the limit counts from a case's latest start, so
    a case retried after its worker died is timed from the retry. A worker without a nanny cannot be restarted
    (Dask would shut it down for good): the case is recorded as timed out all
    the same, the reason says so, and its computation runs on, unused.
    """
    import dask
    from dask.distributed import Client, LocalCluster

    # lost-worker-timeout: 15 s after a worker leaves, a LocalCluster in this process closes its nanny
    # for good unless a worker of that name is back; a worker restarted again within those 15 s can be
    # caught mid-restart, so back-to-back timeouts would shrink the cluster. A day outlasts a study.
    with dask.config.set({"distributed.scheduler.allowed-failures": MAX_ATTEMPTS - 1,
                          "distributed.deploy.lost-worker-timeout": "24h"}):
        cluster = None if address else LocalCluster(n_workers=workers, threads_per_worker=1,
                                                    processes=True, dashboard_address=None)
        try:
            with Client(address or cluster) as client:
                yield from _DaskRun(client).run(jobs)
        finally:
            if cluster is not None:
                cluster.close()


def _announce_and_execute(job: Job) -> Outcome:
    """Run one case on a Dask worker, first telling the client that it started, and where."""
    from distributed import get_worker

    worker = get_worker()
    worker.log_event(START_TOPIC, {"key": worker.get_current_task(), "address": worker.address,
                                   "worker_id": worker.id})
    return execute_case(job)


class _DaskRun:
    """The jobs of one study on a Dask client, watched against their time limits."""

    def __init__(self, client):
        self.client = client
        self.run_id = uuid.uuid4().hex[:8]
        self.submissions = itertools.count()
        self.futures: dict = {}  # unfinished future -> its job
        self.finished: queue.SimpleQueue = queue.SimpleQueue()  # futures as they finish, err or are cancelled
        # task key -> (client time.monotonic() when its start was heard [s], worker address, worker id)
        self.started: dict[str, tuple[float, str, str]] = {}
        self.restarted: set[str] = set()  # ids of the worker processes restarted to stop a case
        self.lapsed: set[tuple[float, str, str]] = set()  # starts on workers that died during the case

    def run(self, jobs: list[Job]) -> Iterator[Outcome]:
        """Submit the jobs; yield an outcome per job as it finishes or times out."""
        self.client.subscribe_topic(START_TOPIC, self._heard_start)
        try:
            for job in jobs:
                self._submit(job)
            poll = POLL_S if any(job.timeout for job in jobs) else None
            next_check = time.monotonic()
            while self.futures:
                try:
                    future = self.finished.get(timeout=poll)
                except queue.Empty:
                    future = None
                if future in self.futures:
                    yield from self._collect(future)
                if poll is not None and time.monotonic() >= next_check:  # every POLL_S, not every case
                    yield from self._time_out(self._overdue())
                    next_check = time.monotonic() + POLL_S
        finally:
            self.client.unsubscribe_topic(START_TOPIC)

    def _submit(self, job: Job) -> None:
        # keys unique to this run and submission: Dask gives a key's existing result to whoever asks
        key = f"exoopt-{job.case_id}-{self.run_id}-{next(self.submissions)}"
        # only a case with a time limit announces its start: two more messages per task otherwise for nothing
        task = _announce_and_execute if job.timeout else execute_case
        future = self.client.submit(task, job, key=key, pure=False)
        future.add_done_callback(self.finished.put)
        self.futures[future] = job

    def _heard_start(self, event: tuple[float, dict]) -> None:
        # the latest start wins: Dask runs a task again, under the same key, when its worker died
        _, msg = event
        self.started[msg["key"]] = (time.monotonic(), msg["address"], msg["worker_id"])

    def _collect(self, future) -> Iterator[Outcome]:
        """Yield the outcome of a finished future, or submit its job again if our restart killed it."""
        from distributed import KilledWorker

        job = self.futures.pop(future)
        try:
            yield future.result()
        except KilledWorker as e:
            if e.last_worker.server_id not in self.restarted:
                yield failed_outcome(job, "failed", f"dask: {type(e).__name__}: {e}")
            else:  # a bystander of a timed-out case: the restart, not this case, killed its worker
                self._submit(job)
        except Exception as e:  # noqa: BLE001 - a task Dask could not run is a failed case, not a crash
            yield failed_outcome(job, "failed", f"dask: {type(e).__name__}: {e}")

    def _overdue(self) -> dict:
        """The unfinished futures whose case has run longer than its time limit -> that start."""
        now = time.monotonic()
        starts = {f: self.started.get(f.key) for f, job in self.futures.items() if job.timeout and not f.done()}
        return {f: start for f, start in starts.items()
                if start and start not in self.lapsed and now - start[0] > self.futures[f].timeout}

    def _time_out(self, overdue: dict) -> Iterator[Outcome]:
        """Cancel the overdue futures, stop their computations, yield their timeout outcomes."""
        if not overdue:
            return
        now = time.monotonic()
        # every worker: scheduler_info() lists only five on some Dask versions
        info = self.client.run_on_scheduler(
            lambda dask_scheduler: {a: {"id": ws.server_id, "nanny": ws.nanny}
                                    for a, ws in dask_scheduler.workers.items()})
        # a case whose worker has died (or been restarted on the same address) since it started is not
        # running: Dask runs it again, timed anew
        self.lapsed.update(start for start in overdue.values()
                           if start[1] not in info or info[start[1]]["id"] != start[2])
        # ... and one that finished meanwhile is not overdue
        overdue = {f: start for f, start in overdue.items() if start not in self.lapsed and not f.done()}
        if not overdue:
            return
        # collect finished results first: a restart loses those still held by the worker
        for f in [f for f in self.futures if f.done() and f not in overdue]:
            yield from self._collect(f)
        self.client.cancel(list(overdue))
        notes = self._restart({address: worker_id for _, address, worker_id in overdue.values()}, info)
        for f, (t0, address, _) in overdue.items():
            job = self.futures.pop(f)
            reason = f"case exceeded its time limit of {job.timeout:g} s{notes.get(address, '')}"
            yield failed_outcome(job, "timeout", reason, now - t0)

    def _restart(self, workers: dict[str, str], info: dict) -> dict[str, str]:
        """Restart the workers through their nannies.

        Blocks until they are back: about 6 s on a 2-core machine, as a nanny gives
        a busy worker 4 s to close before it kills the process.

        Parameters
        ----------
        workers : dict
            Address -> worker id of the workers running the cases to stop.
        info : dict
            Address -> ``{"id": worker id, "nanny": nanny address or None}`` of every worker.

        Returns
        -------
        dict
            Worker address -> what the timeout reason adds about it (nothing if restarted).
        """
        notes = {a: f" (not stopped: worker {a} has no nanny)" for a in workers if not info[a].get("nanny")}
        nannied = sorted(workers.keys() - notes.keys())
        if nannied:
            self.restarted.update(workers[a] for a in nannied)
            try:
                status = self.client.restart_workers(nannied, raise_for_error=False)
            except Exception as e:  # noqa: BLE001 - e.g. a worker left meanwhile; the study goes on
                status = dict.fromkeys(nannied, f"{type(e).__name__}: {e}")
            notes |= {a: f" (worker restart: {s})" for a, s in status.items() if s != "OK"}
        return notes
