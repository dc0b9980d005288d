"""Results folder: per-case files written atomically, tables assembled at the end.

Layout of ``results/<study>/``::

    cases/<case_id>.json      one finished case (summary row + Pareto rows), atomic
    profiles/<case_id>.csv    time series of the case
    cases.csv                 one row per case (assembled)
    pareto.csv, .parquet      all Pareto points of all cases (assembled)
    manifest.json             resolved config, hashes, versions, times, counts
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import pandas as pd


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so that readers see the old file or the whole new one.

    Atomic against the process being killed at any moment (write to a temporary file in
    the same folder, then rename). It does not fsync: surviving a power cut is not promised,
    and fsync per case made the writer the bottleneck of parallel studies.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_profile(profiles: Path, case_id: str, profile: pd.DataFrame) -> None:
    """Store a case's time series, ``profiles/<case_id>.csv``."""
    atomic_write_text(profiles / f"{case_id}.csv", profile.to_csv(index=False))


def write_case(out: Path, case_id: str, record: dict, profile: pd.DataFrame | None) -> None:
    """Store one finished case: the profile first (unless its worker wrote it), then the
    JSON record that marks the case done."""
    if profile is not None:
        write_profile(out / "profiles", case_id, profile)
    # no indent: json's C encoder serves only compact output, and the parent writes every case
    atomic_write_text(out / "cases" / f"{case_id}.json", json.dumps(record, default=float))


def finished_cases(out: Path, config_hash: str) -> dict[str, dict]:
    """Records of cases already finished for this exact configuration (for --resume)."""
    done = {}
    for p in sorted((out / "cases").glob("*.json")):
        rec = json.loads(p.read_text())
        if rec.get("config_hash") == config_hash:
            done[p.stem] = rec
    return done


def assemble(out: Path, records: list[dict]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Write ``cases.csv`` and ``pareto.csv``/``.parquet`` from the case records."""
    cases = pd.DataFrame([r["summary"] for r in records])
    rows = [row for r in records for row in r.get("pareto", [])]
    # with every case failed there are no designs: still a table, with its key column
    pareto = pd.DataFrame(rows) if rows else pd.DataFrame({"case_id": pd.Series(dtype=str)})
    atomic_write_text(out / "cases.csv", cases.to_csv(index=False))
    atomic_write_text(out / "pareto.csv", pareto.to_csv(index=False))
    pareto.to_parquet(out / "pareto.parquet", index=False)
    return cases, pareto
