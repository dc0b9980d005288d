"""Run a validated study: every case in turn, each recorded as it finishes.

A case that raises is recorded as a row with ``status = "failed"`` and the
reason, and the other cases go on. ``resume=True`` keeps cases already
finished for the same configuration hash and computes only the rest.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import re
import subprocess
import sys
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path

from .config import Study, load_study
from .execute import Job
from .executors import run_dask, run_pool, run_serial
from .progress import Progress
from .store import assemble, atomic_write_text, finished_cases, write_case



_VERSIONED = ("casadi", "cvxpy", "osqp", "clarabel", "highspy", "toppra", "numpy", "pandas", "scipy",
              "pydantic", "dask", "distributed")


def case_id(index: int, values: dict) -> str:
    """File-safe case name, e.g. ``002-speed=0.42-mode=free``."""
    parts = [f"{k.split('.')[-1]}={v}" for k, v in values.items()]
    return re.sub(r"[^A-Za-z0-9_.=+-]", "_", "-".join([f"{index:03d}", *parts]))


def config_hash(study: Study) -> str:
    """SHA-256 of the resolved configuration (defaults filled in), without the ``run``
    section: how a study is executed does not change its results."""
    return hashlib.sha256(study.model_dump_json(exclude={"run"}).encode()).hexdigest()


def _git_commit() -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5,
                             cwd=Path(__file__).resolve().parent)
        return out.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


def _versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for name in ("exoopt", *_VERSIONED):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    # casadi's wheel bundles its own Ipopt build; its version is casadi's to report
    out["ipopt"] = f"bundled with casadi {out['casadi']}"
    return out


def run_study(path: str | Path, out_root: str | Path = "results", resume: bool = False,
              quiet: bool = False, workers: int | None = None, dask: str | None = None,
              case_timeout: float | None = None, report: bool = False) -> int:
    """Validate and run a study file; return the number of cases that did not succeed.

    Parameters
    ----------
    path : str or Path
        Study YAML.
    out_root : str or Path
        Results root; the study writes ``<out_root>/<study>/``.
    resume : bool
        Keep cases already finished for the same configuration hash.
    quiet : bool
        No progress lines (for CI).
    workers : int, optional
        Local worker processes; default: the config's ``run.workers``, else all cores.
        1 runs in this process.
    dask : str, optional
        Scheduler address of a Dask cluster (overrides the config's executor).
    case_timeout : float, optional
        Per-case time limit [s] (overrides ``run.case_timeout``).
    report : bool
        Also write the report (``report.md``/``.html``, ``plots/``, ``tables/``).

    Raises
    ------
    ConfigError
        Before any work, if the file or any expanded case is invalid.
    """
    study, cases = load_study(path)
    out = Path(out_root) / study.study
    digest = config_hash(study)
    done = finished_cases(out, digest) if resume else {}
    started = datetime.now(timezone.utc).isoformat()
    timeout = case_timeout if case_timeout is not None else study.run.case_timeout
    ids = [case_id(i, values) for i, (values, _) in enumerate(cases)]
    n_workers = workers or study.run.workers or os.cpu_count() or 1
    on_dask = bool(dask) or study.run.executor == "dask"
    jobs = [Job(cid, values, case, digest, timeout, out / ".inflight", None if on_dask else out / "profiles")
            for cid, (values, case) in zip(ids, cases) if cid not in done]
    if on_dask:
        outcomes = run_dask(jobs, dask or study.run.dask_address, n_workers)
    elif study.run.executor == "serial" or n_workers == 1:
        outcomes = run_serial(jobs)
    else:
        outcomes = run_pool(jobs, n_workers)
    records = dict(done)
    progress = Progress(len(jobs), quiet)
    for outcome in outcomes:
        write_case(out, outcome.case_id, outcome.record, outcome.profile)
        records[outcome.case_id] = outcome.record
        progress.update(outcome.case_id, outcome.record["summary"])
    table, front = assemble(out, [records[cid] for cid in ids])
    counts = {k: int(v) for k, v in table["status"].value_counts().items()}
    manifest = {
        "study": study.study,
        "config_file": str(path),
        "config": json.loads(study.model_dump_json()),
        "config_hash": digest,
        "git_commit": _git_commit(),
        "versions": _versions(),
        "platform": platform.platform(),
        "python": sys.version.split()[0],
        "started": started,
        "finished": datetime.now(timezone.utc).isoformat(),
        "cases": len(cases),
        "status_counts": counts,
        "resumed_cases": len(done),
    }
    atomic_write_text(out / "manifest.json", json.dumps(manifest, indent=1))
    if report:
        from ..report import build_report

        build_report(out)
    if not quiet:
        print(progress.summary(table, out, len(front)))
    return len(cases) - counts.get("ok", 0)
