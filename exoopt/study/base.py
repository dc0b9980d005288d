"""Shared pieces of the study schema: strict models and the case result record."""

from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd
from pydantic import BaseModel, ConfigDict


class Strict(BaseModel):
    """A config section: unknown keys are errors, numbers are finite, values are immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


@dataclass(frozen=True)
class CaseResult:
    """What one case of a study produces.

    Attributes
    ----------
    summary : dict
        One row of ``cases.csv`` (plain scalars, units in the column names or docs).
    pareto : list of dict
        Rows of ``pareto.csv`` (design variables, objectives, margins, status).
    profile : DataFrame or None
        Time series written to ``profiles/<case_id>.csv``.
    """

    summary: dict
    pareto: list = field(default_factory=list)
    profile: pd.DataFrame | None = None
