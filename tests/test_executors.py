"""Same results whichever executor; kill -9 and resume; timeouts and dying workers."""

import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
import yaml

from exoopt.study.execute import Job, execute_case
from exoopt.study.executors import run_pool
from exoopt.study.runner import run_study

TIMING = ["wall_time_s", "solve_time"]  # measurements, not results

CONFIG = {
    "study": "exec_gait",
    "subject": {"height": 1.75, "mass": 70.0, "sex": "female"},
    "task": {"kind": "gait", "speed": 0.31, "n_samples": 120, "objectives": ["peak_torque", "rms_torque"],
             "pareto": {"points": 3}},
    "sweep": {"task.speed": [0.19, 0.31, 0.42], "task.spring.mode": ["free", "catalogue"]},
}


def write_config(tmp_path, **changes):
    cfg = {**CONFIG, **changes}
    path = tmp_path / f"{cfg['study']}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def tables(out):
    cases = pd.read_csv(out / "cases.csv").drop(columns=TIMING, errors="ignore")
    pareto = pd.read_parquet(out / "pareto.parquet").drop(columns=TIMING, errors="ignore")
    return cases, pareto


@pytest.fixture(scope="module")
def serial_tables(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("serial")
    run_study(write_config(tmp), tmp / "r", quiet=True, workers=1)
    return tables(tmp / "r" / "exec_gait")


def test_pool_gives_bit_identical_tables(tmp_path, serial_tables):
    run_study(write_config(tmp_path), tmp_path / "r", quiet=True, workers=2)
    for ours, ref in zip(tables(tmp_path / "r" / "exec_gait"), serial_tables):
        pd.testing.assert_frame_equal(ours, ref, check_exact=True)


def test_dask_local_cluster_gives_bit_identical_tables(tmp_path, serial_tables):
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        run_study(write_config(tmp_path), tmp_path / "r", quiet=True, dask=cluster.scheduler_address)
    for ours, ref in zip(tables(tmp_path / "r" / "exec_gait"), serial_tables):
        pd.testing.assert_frame_equal(ours, ref, check_exact=True)


def test_sigkill_then_resume_equals_an_uninterrupted_run(tmp_path):
    # cases of ~1 s each, so a kill after the second one lands mid-study on any machine
    task = {**CONFIG["task"], "n_samples": 1500, "pareto": {"points": 8}}
    cfg = write_config(tmp_path, study="kill", task=task)
    run_study(cfg, tmp_path / "reference", quiet=True, workers=1)
    out = tmp_path / "r" / "kill"
    proc = subprocess.Popen([sys.executable, "-m", "exoopt.cli", "run", str(cfg), "--out", str(tmp_path / "r"),
                             "--quiet", "--no-report", "--workers", "1"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while time.time() < deadline and len(list((out / "cases").glob("*.json"))) < 2:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    finished = {p.name for p in (out / "cases").glob("*.json")}
    assert 2 <= len(finished) < 6, "the kill should land mid-study"
    assert not (out / "cases.csv").exists()
    mtimes = {p.name: p.stat().st_mtime_ns for p in (out / "cases").glob("*.json")}
    run_study(cfg, tmp_path / "r", quiet=True, resume=True, workers=1)
    # finished cases were not recomputed, and nothing is duplicated
    assert all((out / "cases" / n).stat().st_mtime_ns == m for n, m in mtimes.items())
    cases, pareto = tables(out)
    assert cases["case_id"].is_unique
    for ours, ref in zip((cases, pareto), tables(tmp_path / "reference" / "kill")):
        pd.testing.assert_frame_equal(ours, ref, check_exact=True)
    assert not list(out.glob("**/*.tmp"))


def _job(tmp_path, case, cid="c", timeout=None):
    return Job(cid, {}, case, "hash", timeout, tmp_path / ".inflight")


def _case(tmp_path, **task):
    from exoopt.study.config import load_study

    _, cases = load_study(write_config(tmp_path, task={**CONFIG["task"], **task}, sweep={}))
    return cases[0][1]


def test_timeout_is_recorded_with_its_reason(tmp_path):
    case = _case(tmp_path, n_samples=3000, objectives=["peak_torque", "rms_power"], pareto={"points": 50})
    out = execute_case(_job(tmp_path, case, timeout=0.2))
    assert out.record["summary"]["status"] == "timeout"
    assert "time limit of 0.2 s" in out.record["summary"]["reason"]


class Rewrapper:
    """Stands in for a case config; like a solver library it turns the CaseTimeout into its own error."""

    @property
    def task(self):
        try:
            time.sleep(5)
        except Exception as e:  # noqa: BLE001
            raise RuntimeError("solver interrupted") from e


def test_a_timeout_a_library_turned_into_its_own_error_is_still_a_timeout(tmp_path):
    out = execute_case(_job(tmp_path, Rewrapper(), timeout=0.2))
    assert out.record["summary"]["status"] == "timeout"
    assert out.record["summary"]["reason"] == "case exceeded its time limit of 0.2 s"


class WorkerKiller:
    """Stands in for a case config; reading its task kills the worker process (like a segfault)."""

    @property
    def task(self):
        os._exit(17)


def test_a_worker_that_dies_is_retried_once_then_recorded(tmp_path):
    """A case that kills its worker process is failed after two attempts; the others finish."""
    good = _case(tmp_path)
    jobs = [_job(tmp_path, good, "good-1"), _job(tmp_path, WorkerKiller(), "killer"), _job(tmp_path, good, "good-2")]
    outcomes = {o.case_id: o.record["summary"] for o in run_pool(jobs, workers=2)}
    assert outcomes["good-1"]["status"] == outcomes["good-2"]["status"] == "ok"
    assert outcomes["killer"]["status"] == "failed"
    assert "worker process died" in outcomes["killer"]["reason"]
    assert "2 attempts" in outcomes["killer"]["reason"]


def test_a_worker_builds_each_solver_problem_once_not_once_per_case(tmp_path):
    """Serial run (this process is the worker): the six cases share their compiled problems."""
    from exoopt.optimise import reuse
    from exoopt.study.config import load_study
    from exoopt.study.tasks import TASKS

    _, cases = load_study(write_config(tmp_path))
    per_case = 0
    for _, case in cases:  # each case alone, as if every case were built afresh
        reuse.clear()
        TASKS[case.task.kind][1](case)
        per_case += sum(reuse.build_counts().values())
    reuse.clear()
    run_study(write_config(tmp_path), tmp_path / "r", quiet=True, workers=1)
    shared = sum(reuse.build_counts().values())
    # the 0.19 / 0.31 / 0.42 m/s motions differ only in numbers: two of every three cases build nothing
    assert shared * 3 <= per_case, (shared, per_case)
