"""One case, as a worker runs it: never raises, always returns an outcome.

Runs in the parent (serial executor), in a local process pool or on a Dask
worker; the parent alone writes results, so workers never race on files.
"""

from __future__ import annotations

import os
import signal
import threading
import time
import traceback
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from .store import write_profile
from .tasks import TASKS

if TYPE_CHECKING:
    from .config import Study


class CaseTimeout(Exception):
    """The case exceeded its time limit."""


@dataclass(frozen=True)
class Job:
    """A case to run: its id, sweep values, validated config and where to leave a start marker.

    ``profiles``: where the worker writes the case's profile itself (workers on this
    machine); None returns it to the parent (Dask workers may not share the disk).
    """

    case_id: str
    values: dict
    case: Study
    config_hash: str
    timeout: float | None
    inflight: Path
    profiles: Path | None = None


@dataclass(frozen=True)
class Outcome:
    """A finished case: the record for ``cases/<id>.json`` and its profile."""

    case_id: str
    record: dict
    profile: pd.DataFrame | None


@contextmanager
def _time_limit(seconds: float | None):
    """Raise CaseTimeout after ``seconds`` [s] of the case, and every 0.1 s after that.

    Enforced by ``SIGALRM``, which only a process's main thread receives: the
    serial and process-pool executors. In any other thread (Dask workers run
    cases in threads) this does nothing; the Dask executor enforces the limit
    from the client instead (:func:`~exoopt.study.executors.run_dask`).

    Yields a one-item list that turns True when the limit fired: a library may
    catch the CaseTimeout and raise its own error or return (hence the
    repeats), and the case is a timeout all the same.
    """
    fired = [False]
    if not seconds or threading.current_thread() is not threading.main_thread():
        yield fired
        return

    def _raise(signum, frame):
        fired[0] = True
        raise CaseTimeout(f"case exceeded its time limit of {seconds:g} s")

    old = signal.signal(signal.SIGALRM, _raise)
    signal.setitimer(signal.ITIMER_REAL, seconds, 0.1)
    try:
        yield fired
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def failed_outcome(job: Job, status: str, reason: str, wall_time: float = 0.0) -> Outcome:
    """The record of a case that produced no result."""
    summary = {"case_id": job.case_id, **_short(job.values), "status": status, "reason": reason,
               "wall_time_s": wall_time}
    return Outcome(job.case_id, {"config_hash": job.config_hash, "summary": summary, "pareto": []}, None)


def _short(values: dict[str, Any]) -> dict[str, Any]:
    return {k.split(".")[-1]: v for k, v in values.items()}


def execute_case(job: Job) -> Outcome:
    """Run one case; exceptions and timeouts become an outcome with their reason.

    A marker file ``<inflight>/<case_id>`` exists while the case runs, so the
    parent can tell which case was running when a worker process died.
    """
    marker = job.inflight / job.case_id
    marker.parent.mkdir(parents=True, exist_ok=True)
    marker.write_text(str(os.getpid()))
    t0 = time.perf_counter()
    timed_out = f"case exceeded its time limit of {job.timeout:g} s" if job.timeout else ""
    try:
        with _time_limit(job.timeout) as fired:
            result = TASKS[job.case.task.kind][1](job.case)
    except Exception as e:  # noqa: BLE001 - a failing case is data, not a crash
        if fired[0]:  # the CaseTimeout itself, or what a library made of it
            return failed_outcome(job, "timeout", timed_out, time.perf_counter() - t0)
        last = traceback.extract_tb(e.__traceback__)[-1]
        reason = f"{type(e).__name__}: {e} (at {Path(last.filename).name}:{last.lineno})"
        return failed_outcome(job, "failed", reason, time.perf_counter() - t0)
    finally:
        marker.unlink(missing_ok=True)
    if fired[0]:  # a library swallowed every CaseTimeout: its result is not to be trusted
        return failed_outcome(job, "timeout", timed_out, time.perf_counter() - t0)
    short = _short(job.values)
    summary = {"case_id": job.case_id, **short, "status": "ok", "reason": "", **result.summary,
               "wall_time_s": time.perf_counter() - t0}
    pareto = [{"case_id": job.case_id, **short, **row} for row in result.pareto]
    profile = result.profile
    if job.profiles is not None and profile is not None:
        write_profile(job.profiles, job.case_id, profile)
        profile = None
    return Outcome(job.case_id, {"config_hash": job.config_hash, "summary": summary, "pareto": pareto}, profile)
