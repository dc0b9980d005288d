"""A results folder read back: tables, profiles, manifest, and each case's resolved config."""

from __future__ import annotations

import copy
import json
import re
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from .units import unit


#: Boolean Pareto-table columns that mark the non-dominated designs (gait: ``non_dominated``;
#: the timing front of sit-to-stand and squat: ``pareto``).
FRONT_FLAGS = ("non_dominated", "pareto")


def front_flag(designs: pd.DataFrame) -> str | None:
    """The first :data:`FRONT_FLAGS` column ``designs`` has, or None."""
    return next((c for c in FRONT_FLAGS if c in designs), None)


@dataclass(frozen=True)
class Results:
    """What ``exoopt run`` wrote to ``<out>/<study>/``.

    Attributes
    ----------
    path : Path
        The results folder.
    manifest : dict
        ``manifest.json`` (resolved config under ``"config"``).
    cases : DataFrame
        ``cases.csv``, one row per case.
    pareto : DataFrame
        ``pareto.parquet``, one row per design (empty if no case produced designs).
    profiles : dict of str to DataFrame
        ``profiles/<case_id>.csv`` by case id, for the cases that have one.
    """

    path: Path
    manifest: dict
    cases: pd.DataFrame
    pareto: pd.DataFrame
    profiles: dict

    @property
    def study(self) -> str:
        return self.manifest["study"]

    @property
    def config(self) -> dict:
        return self.manifest["config"]

    @property
    def kind(self) -> str:
        return self.config["task"]["kind"]

    @property
    def sweep(self) -> dict:
        """Dotted config field -> values swept (``{}`` for a single case)."""
        return self.config.get("sweep") or {}

    def ok_cases(self) -> pd.DataFrame:
        """Rows of ``cases.csv`` that finished with ``status == "ok"``."""
        return self.cases[self.cases["status"] == "ok"]

    def case(self, case_id: str) -> pd.Series:
        """The ``cases.csv`` row of one case."""
        return self.cases.set_index("case_id").loc[case_id]

    def designs(self, case_id: str) -> pd.DataFrame:
        """Rows of the Pareto table of one case."""
        if self.pareto.empty:
            return self.pareto
        return self.pareto[self.pareto["case_id"] == case_id]

    def case_config(self, case_id: str) -> dict:
        """The resolved config of one case: the study config with the case's sweep values set."""
        row = self.case(case_id)
        config = copy.deepcopy(self.config)
        for dotted in self.sweep:
            *parents, leaf = dotted.split(".")
            node = config
            for key in parents:
                node = node[key]
            value = row[leaf]
            node[leaf] = value.item() if hasattr(value, "item") else value
        return config


def load_results(path: Path) -> Results:
    """Read a results folder.

    Parameters
    ----------
    path : Path
        ``<out>/<study>/`` as written by ``exoopt run``.

    Returns
    -------
    Results

    Raises
    ------
    FileNotFoundError
        If ``manifest.json`` or ``cases.csv`` is missing (the run did not finish).
    """
    path = Path(path)
    manifest = json.loads((path / "manifest.json").read_text())
    cases = pd.read_csv(path / "cases.csv", dtype={"reason": str, "case_id": str})
    cases["reason"] = cases["reason"].fillna("")
    pareto_file = path / "pareto.parquet"
    pareto = pd.read_parquet(pareto_file) if pareto_file.exists() else pd.DataFrame()
    profiles = {cid: pd.read_csv(path / "profiles" / f"{cid}.csv") for cid in cases["case_id"]
                if (path / "profiles" / f"{cid}.csv").exists()}
    return Results(path=path, manifest=manifest, cases=cases, pareto=pareto, profiles=profiles)


def sweep_label(results: Results, case_id: str, exclude: tuple[str, ...] = ()) -> str:
    """The case's sweep values in words, e.g. ``"speed = 0.31 m/s, mode = free"``.

    Parameters
    ----------
    results : Results
    case_id : str
    exclude : tuple of str
        Dotted sweep fields left out (e.g. those that vary within one figure).

    Returns
    -------
    str
        The case id if nothing is swept.
    """
    row = results.case(case_id)
    parts = []
    for dotted in results.sweep:
        if dotted in exclude:
            continue
        leaf = dotted.split(".")[-1]
        u = unit(leaf)
        parts.append(f"{leaf} = {row[leaf]:g}{' ' + u if u else ''}" if isinstance(row[leaf], float)
                     else f"{leaf} = {row[leaf]}")
    return ", ".join(parts) if parts else case_id


def title(results: Results, label: str, what: str) -> str:
    """Figure title naming the study and the case or group: ``"hip_pea_gait, speed = 0.31 m/s: what"``."""
    return f"{results.study}, {label}: {what}" if label else f"{results.study}: {what}"


def groups(results: Results, exclude: tuple[str, ...]) -> list[tuple[str, str, list[str]]]:
    """Ok cases grouped by their sweep values other than ``exclude``.

    Parameters
    ----------
    results : Results
    exclude : tuple of str
        Dotted sweep fields that vary within a group (e.g. ``("task.spring.mode",)``).

    Returns
    -------
    list of (label, slug, case_ids)
        In case order. ``label`` in words (:func:`sweep_label`), ``slug`` file-safe
        (``"speed=0.31"``); ``""`` and ``"all"`` if nothing else is swept.
    """
    keys = [d.split(".")[-1] for d in results.sweep if d not in exclude]
    out: dict[tuple, tuple[str, str, list[str]]] = {}
    for _, row in results.ok_cases().iterrows():
        key = tuple(row[k] for k in keys)
        if key not in out:
            slug = "-".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in zip(keys, key))
            slug = re.sub(r"[^A-Za-z0-9_.=+-]", "_", slug)
            out[key] = (sweep_label(results, row["case_id"], exclude) if keys else "", slug or "all", [])
        out[key][2].append(row["case_id"])
    return list(out.values())
