"""A 1 000-case spring study: serial, 2 local workers, 2-worker Dask LocalCluster.

Each case is a catalogue-spring gait case (200 samples, peak-torque
objective; ~20 ms). The ratio is serial time / parallel time: the speed-up
(goal >= 1.8x with 2 workers on a 2-core machine). In this process the
workers start imported (the pool's fork server and the Dask workers import
exoopt, ~1.5 s, before the clock starts, as in a session that runs several
studies); the command-line rows time whole ``exoopt run`` processes, imports
included (the command line starts the fork server beside its own imports).
The first rows show what
building solver problems once per worker (:mod:`exoopt.optimise.reuse`) saves
against building them for every case, in this process: 200 such cases, and 3
free-spring cases (500 samples, peak torque and RMS power with Ipopt, a front).
"""

from __future__ import annotations

import importlib
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from exoopt.optimise import reuse
from exoopt.study import fork
from exoopt.study.config import load_study
from exoopt.study.runner import run_study
from exoopt.study.tasks import TASKS

STUDY = {
    "study": "scaling",
    "subject": {"height": 1.8, "mass": 78.0, "sex": "male"},
    "task": {"kind": "gait", "speed": 0.31, "n_samples": 200, "objectives": ["peak_torque"],
             "spring": {"mode": "catalogue"}},
    "sweep": {
        "subject.mass": [55 + 5 * i for i in range(10)],
        "subject.height": [1.55 + 0.04 * i for i in range(10)],
        "task.speed": [0.19 + 0.025 * i for i in range(10)],
    },
}


def _timed(cfg: Path, out: Path, **kw) -> float:
    t0 = time.perf_counter()
    failed = run_study(cfg, out, quiet=True, **kw)
    if failed:
        raise RuntimeError(f"{failed} cases failed in the scaling benchmark")
    return time.perf_counter() - t0


def _cli(cfg: Path, out: Path, workers: int) -> float:
    """Wall time of ``exoopt run CONFIG --workers N`` in a fresh process [s]."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "exoopt.cli", "run", str(cfg), "--out", str(out), "--quiet", "--no-report",
                    "--workers", str(workers)], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _reuse_row(cfg: Path, n: int, what: str) -> dict:
    """The first n cases of a study in this process, solver problems reused vs rebuilt for every case."""
    _, cases = load_study(cfg)
    studies = [case for _, case in cases[:n]]

    def run_all(rebuild: bool) -> float:
        reuse.clear()
        t0 = time.perf_counter()
        for study in studies:
            if rebuild:
                reuse.clear()
            TASKS[study.task.kind][1](study)
        return time.perf_counter() - t0

    # the rebuilt runs before and after: neither side has the warmer caches
    first, reused = run_all(True), run_all(False)
    builds = reuse.build_counts()
    rebuilt = min(first, run_all(True))
    return {"name": f"{n} {what} in one process, solver problems built once per worker",
            "seconds": reused, "baseline": "problems built for every case", "baseline_seconds": rebuilt,
            "note": f"builds {builds} for {n} cases"}


def bench() -> list[dict]:
    from dask.distributed import LocalCluster

    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "scaling.yaml"
        cfg.write_text(yaml.safe_dump(STUDY))
        free = Path(tmp) / "free.yaml"  # RMS power with Ipopt, fronts: ~3 s per case
        free.write_text(yaml.safe_dump({**STUDY, "task": {**STUDY["task"], "n_samples": 500, "spring": {"mode": "free"},
                                                          "objectives": ["peak_torque", "rms_power"]}}))
        fork.start()  # imports while the first rows run
        rows = [_reuse_row(cfg, 200, "catalogue-spring cases"), _reuse_row(free, 3, "free-spring cases")]
        n = 1000
        serial = _timed(cfg, Path(tmp) / "serial", workers=1)
        pool = _timed(cfg, Path(tmp) / "pool", workers=2)
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
            with cl.get_client() as client:
                client.run(importlib.import_module, "exoopt.study.execute")
            dask = _timed(cfg, Path(tmp) / "dask", dask=cl.scheduler_address)
        cli_serial, cli_pool = _cli(cfg, Path(tmp) / "cli1", 1), _cli(cfg, Path(tmp) / "cli2", 2)
    rate = f"serial {n / serial:.1f} cases/s"
    return rows + [
        {"name": f"{n}-case spring study, 2 local worker processes", "seconds": pool,
         "baseline": "serial, this process", "baseline_seconds": serial,
         "note": f"{rate}; pool {n / pool:.1f} cases/s (goal: speed-up >= 1.8x)"},
        {"name": f"{n}-case spring study, 2-worker Dask LocalCluster", "seconds": dask,
         "baseline": "serial, this process", "baseline_seconds": serial,
         "note": f"{rate}; dask {n / dask:.1f} cases/s"},
        {"name": f"{n}-case spring study, `exoopt run --workers 2`, whole process", "seconds": cli_pool,
         "baseline": "`exoopt run --workers 1`", "baseline_seconds": cli_serial,
         "note": f"{n / cli_serial:.1f} vs {n / cli_pool:.1f} cases/s, imports included"},
    ]
