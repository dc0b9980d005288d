"""A 1 000-case spring study: serial, 2 local workers, 2-worker Dask LocalCluster.

Each case is a catalogue-spring gait case (200 samples, peak-torque
objective; ~50 ms). The ratio is serial time / parallel time: the speed-up
(goal >= 1.8x with 2 workers on a 2-core machine).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import yaml

from exoopt.study.runner import run_study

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


def bench() -> list[dict]:
    from dask.distributed import LocalCluster

    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "scaling.yaml"
        cfg.write_text(yaml.safe_dump(STUDY))
        n = 1000
        serial = _timed(cfg, Path(tmp) / "serial", workers=1)
        pool = _timed(cfg, Path(tmp) / "pool", workers=2)
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
            dask = _timed(cfg, Path(tmp) / "dask", dask=cl.scheduler_address)
    rate = f"serial {n / serial:.1f} cases/s"
    return [
        {"name": f"{n}-case spring study, 2 local worker processes", "seconds": pool,
         "baseline": "serial, this process", "baseline_seconds": serial,
         "note": f"{rate}; pool {n / pool:.1f} cases/s (goal: speed-up >= 1.8x)"},
        {"name": f"{n}-case spring study, 2-worker Dask LocalCluster", "seconds": dask,
         "baseline": "serial, this process", "baseline_seconds": serial,
         "note": f"{rate}; dask {n / dask:.1f} cases/s"},
    ]
