"""Run a validated study: every case in turn, each recorded as it finishes.

A case that raises is recorded as a row with ``status = "failed"`` and the
reason, and the other cases go on. ``resume=True`` keeps cases already
finished for the same configuration hash and computes only the rest.
"""

from __future__ import annotations

import hashlib
import json
import platform
import re
import subprocess
import sys
import time
import traceback
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path

from .config import Study, load_study
from .tasks import TASKS
from .store import assemble, atomic_write_text, finished_cases, write_case



_VERSIONED = ("casadi", "cvxpy", "osqp", "clarabel", "highspy", "numpy", "pandas", "scipy", "pydantic")


def case_id(index: int, values: dict) -> str:
    """File-safe case name, e.g. ``002-speed=0.42-mode=free``."""
    parts = [f"{k.split('.')[-1]}={v}" for k, v in values.items()]
    return re.sub(r"[^A-Za-z0-9_.=+-]", "_", "-".join([f"{index:03d}", *parts]))


def config_hash(study: Study) -> str:
    """SHA-256 of the resolved configuration (defaults filled in)."""
    return hashlib.sha256(study.model_dump_json().encode()).hexdigest()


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
              quiet: bool = False) -> int:
    """Validate and run a study file; return the number of failed cases.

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
    records = []
    for i, (values, case) in enumerate(cases):
        cid = case_id(i, values)
        if cid in done:
            records.append(done[cid])
            continue
        t0 = time.perf_counter()
        summary = {"case_id": cid, **{k.split(".")[-1]: v for k, v in values.items()}}
        try:
            result = TASKS[case.task.kind][1](case)
            summary.update(status="ok", reason="", **result.summary)
            pareto = [{"case_id": cid, **{k.split(".")[-1]: v for k, v in values.items()}, **row}
                      for row in result.pareto]
            profile = result.profile
        except Exception as e:  # noqa: BLE001 - a failing case is data, not a crash
            summary.update(status="failed", reason=f"{type(e).__name__}: {e}")
            pareto, profile = [], None
            if not quiet:
                traceback.print_exc(file=sys.stderr)
        summary["wall_time_s"] = time.perf_counter() - t0
        record = {"config_hash": digest, "summary": summary, "pareto": pareto}
        write_case(out, cid, record, profile)
        records.append(record)
        if not quiet:
            print(f"[{i + 1}/{len(cases)}] {cid}: {summary['status']} ({summary['wall_time_s']:.2f} s)")
    table, front = assemble(out, records)
    counts = table["status"].value_counts().to_dict()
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
    if not quiet:
        print(f"{out}: {len(cases)} cases ({counts}), {len(front)} Pareto rows")
    return int(counts.get("failed", 0))
