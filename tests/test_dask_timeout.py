"""The per-case time limit on Dask: enforced by the client, the runaway computation stopped."""

import os
import time

import dask
import pandas as pd
import pytest
from dask.distributed import Client, LocalCluster

from exoopt.study.execute import execute_case
from exoopt.study.executors import run_dask
from exoopt.study.runner import run_study
from test_executors import CONFIG, TIMING, _case, _job, tables, write_config

# 33 s on this 2-core machine when run alone: it cannot finish within any limit or bound used here
HEAVY = {"n_samples": 3000, "objectives": ["peak_torque", "rms_power"], "pareto": {"points": 100}}


@pytest.fixture(scope="module")
def cluster():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        yield cluster


def worker_pids(cluster):
    with Client(cluster) as client:
        return set(client.run(os.getpid).values())


def assert_same_result(ours, ref):
    """Same summary, Pareto rows and profile, bit for bit, timings aside."""
    for o in (ours, ref):
        assert o.record["summary"]["status"] == "ok", o.record["summary"]["reason"]
    frames = [(pd.DataFrame([o.record["summary"]]).drop(columns=TIMING, errors="ignore"),
               pd.DataFrame(o.record["pareto"]).drop(columns=TIMING, errors="ignore"), o.profile)
              for o in (ours, ref)]
    for a, b in zip(*frames):
        pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_a_case_over_its_limit_is_stopped_and_the_others_finish(tmp_path, cluster):
    quick = _case(tmp_path)
    jobs = [_job(tmp_path, _case(tmp_path, **HEAVY), "slow", timeout=2)]
    jobs += [_job(tmp_path, quick, f"quick-{i}", timeout=2) for i in range(3)]
    before = worker_pids(cluster)
    t0 = time.perf_counter()
    outcomes = {o.case_id: o for o in run_dask(jobs, cluster.scheduler_address, 2)}
    elapsed = time.perf_counter() - t0
    slow = outcomes["slow"].record["summary"]
    assert slow["status"] == "timeout"
    assert slow["reason"] == "case exceeded its time limit of 2 s"  # as on the serial and pool executors
    assert 2 <= slow["wall_time_s"] < elapsed
    for job in jobs[1:]:
        assert_same_result(outcomes[job.case_id], execute_case(job))
    # the run does not wait for the slow case: 2 s, then ~6 s to restart its worker
    assert elapsed < 15
    after = worker_pids(cluster)
    assert len(after) == 2, "the cluster keeps its size"
    [stopped] = before - after  # the slow case's worker process was replaced ...
    with pytest.raises(ProcessLookupError):
        os.kill(stopped, 0)  # ... and is gone, its computation with it


def test_run_study_on_dask_records_the_timeout_like_a_serial_run(tmp_path, cluster):
    task = {**CONFIG["task"], "objectives": ["peak_torque", "rms_power"]}
    # 0.3 s, 7.6 s and 0.5 s run alone on this machine: well within, and well over, the 2 s limit
    cfg = write_config(tmp_path, study="dask_timeout", task=task, sweep={"task.n_samples": [120, 3000, 240]})
    assert run_study(cfg, tmp_path / "serial", quiet=True, workers=1, case_timeout=2) == 1
    assert run_study(cfg, tmp_path / "dask", quiet=True, dask=cluster.scheduler_address, case_timeout=2) == 1
    ours, ref = tables(tmp_path / "dask" / "dask_timeout"), tables(tmp_path / "serial" / "dask_timeout")
    for a, b in zip(ours, ref):
        pd.testing.assert_frame_equal(a, b, check_exact=True)
    cases = ours[0].set_index("n_samples")
    assert list(cases["status"]) == ["ok", "timeout", "ok"]
    assert cases.loc[3000, "reason"] == "case exceeded its time limit of 2 s"


def test_cases_killed_with_the_restarted_worker_are_run_again(tmp_path):
    """Cases queued on the restarted worker are bystanders: rerun, not failed, even when Dask
    would fail a task at its first worker death (allowed-failures 0)."""
    quick = _case(tmp_path)
    jobs = [_job(tmp_path, _case(tmp_path, **HEAVY), "slow", timeout=1)]
    jobs += [_job(tmp_path, quick, f"quick-{i}", timeout=1) for i in range(2)]
    with (dask.config.set({"distributed.scheduler.allowed-failures": 0}),
          LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster):
        # one single-threaded worker: the quick cases wait on it behind the slow one
        outcomes = {o.case_id: o for o in run_dask(jobs, cluster.scheduler_address, 1)}
    assert outcomes["slow"].record["summary"]["status"] == "timeout"
    for job in jobs[1:]:
        assert_same_result(outcomes[job.case_id], execute_case(job))


class Sleeper:
    """Stands in for a case config; reading its task takes 3 s, out of reach of SIGALRM in a thread."""

    @property
    def task(self):
        time.sleep(3)
        raise RuntimeError("the sleeper woke up")


class DiesOnce:
    """Stands in for a case config: the first read of its task kills the worker, the second raises."""

    def __init__(self, marker):
        self.marker = marker

    @property
    def task(self):
        if self.marker.exists():
            raise RuntimeError("second attempt")
        self.marker.touch()
        time.sleep(0.3)  # lets the worker send the start announcement
        os._exit(17)


def test_a_case_whose_worker_died_is_retried_not_timed_out(tmp_path, cluster):
    """The other worker is busy for 3 s and the dead one takes ~2 s to come back, so the retry waits
    past the 1 s limit of the first attempt: the limit counts from the retry's start."""
    jobs = [_job(tmp_path, Sleeper(), "busy"), _job(tmp_path, DiesOnce(tmp_path / "died"), "dies-once", timeout=1)]
    outcomes = {o.case_id: o.record["summary"] for o in run_dask(jobs, cluster.scheduler_address, 2)}
    assert outcomes["dies-once"]["status"] == "failed"
    assert outcomes["dies-once"]["reason"].startswith("RuntimeError: second attempt")


def test_a_worker_without_nanny_is_not_shut_down(tmp_path):
    jobs = [_job(tmp_path, Sleeper(), "sleeper", timeout=0.5), _job(tmp_path, _case(tmp_path), "quick", timeout=0.5)]
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        [worker] = cluster.scheduler.workers
        t0 = time.perf_counter()
        outcomes = {o.case_id: o.record["summary"] for o in run_dask(jobs, cluster.scheduler_address, 1)}
        elapsed = time.perf_counter() - t0
        assert list(cluster.scheduler.workers) == [worker]
    assert outcomes["sleeper"]["status"] == "timeout"
    assert outcomes["sleeper"]["reason"] == (f"case exceeded its time limit of 0.5 s "
                                             f"(not stopped: worker {worker} has no nanny)")
    assert outcomes["quick"]["status"] == "ok"
    assert elapsed < 2.5, "recorded when its limit passed, not when the sleeper woke up"
