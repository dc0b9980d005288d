"""Report tables: the per-case summary and the Pareto table, for Markdown, HTML and LaTeX.

Numbers are shown to three significant digits of the column's largest value
(percentages to 0.1), missing values as "–", flags as "yes"/"" and every
header carries its unit (:func:`~exoopt.report.units.header`). HTML and LaTeX
go through :class:`pandas.io.formats.style.Styler`; Markdown uses the same
formatters.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pandas as pd
from pandas.api.types import is_bool_dtype, is_float_dtype
from pandas.io.formats.style import Styler

from .results import FRONT_FLAGS, Results, front_flag
from .units import header, unit

MISSING = "–"
#: Pareto-table columns left out: solver diagnostics (in pareto.csv) and the all-true front flag.
_SOLVER_COLUMNS = ("solver_value", "solver", "solve_time", "status", *FRONT_FLAGS)


def _decimals(column: str, values: pd.Series) -> int:
    """Three significant digits of the largest value (0.1 for %), fewer if they show every value exactly."""
    if unit(column) == "%":
        return 1
    finite = values[np.isfinite(values)]
    if finite.empty or np.abs(finite).max() == 0:
        return 0
    most = int(np.clip(2 - math.floor(math.log10(np.abs(finite).max())), 0, 4))
    return next(d for d in range(most + 1) if d == most or np.allclose(finite.round(d), finite, rtol=0, atol=1e-9))


def _number(decimals: int) -> Callable:
    # + 0.0 turns a rounded -0.0 into 0.0
    return lambda v: MISSING if pd.isna(v) else f"{round(float(v), decimals) + 0.0:.{decimals}f}"


def _text(v) -> str:
    return MISSING if v is None or (isinstance(v, float) and math.isnan(v)) else str(v)


def formatters(df: pd.DataFrame) -> dict[str, Callable]:
    """Column -> function giving the display string of a value (see module doc)."""
    out = {}
    for c in df.columns:
        if is_bool_dtype(df[c]):
            out[c] = lambda v: "yes" if v else ""
        elif is_float_dtype(df[c]):
            out[c] = _number(_decimals(c, df[c]))
        else:
            out[c] = _text
    return out


def case_table(results: Results) -> pd.DataFrame:
    """``cases.csv`` without the columns empty in every case (e.g. ``reason`` when all are ok)."""
    cases = results.cases.replace("", np.nan)
    return results.cases[[c for c in cases.columns if cases[c].notna().any()]]


def pareto_table(results: Results) -> pd.DataFrame:
    """The non-dominated designs of every case, without solver diagnostics and epsilon bounds.

    Rows flagged by ``non_dominated`` (or ``pareto``); all rows if there is no flag.
    """
    pareto = results.pareto
    if pareto.empty:
        return pareto
    flag = front_flag(pareto)
    rows = pareto[pareto[flag].astype(bool)] if flag else pareto
    keep = [c for c in rows.columns if c not in _SOLVER_COLUMNS and not c.startswith("eps_")]
    return rows[keep].dropna(axis=1, how="all").reset_index(drop=True)


def styled(df: pd.DataFrame, escape: str) -> Styler:
    """A Styler with unit headers, the report's number formats and no index.

    Parameters
    ----------
    df : DataFrame
        Raw values, plain column names.
    escape : {"html", "latex"}
    """
    shown = df.rename(columns=header)
    fmt = {header(c): f for c, f in formatters(df).items()}
    return (shown.style.format(fmt, escape=escape).format_index(escape=escape, axis=1).hide(axis="index"))


def html_table(df: pd.DataFrame, uuid: str) -> str:
    """``<table class="data">`` of ``df`` (no inline styles; the page styles it)."""
    return styled(df, "html").set_uuid(uuid).to_html(table_attributes='class="data"')


def latex_table(df: pd.DataFrame, caption: str, label: str) -> str:
    """A booktabs ``longtable`` of ``df`` (needs ``\\usepackage{booktabs, longtable}``).

    ``caption`` is plain text (underscores are escaped); ``label`` is used as given.
    """
    caption = caption.replace("_", r"\_")  # the Styler escapes cells and headers, not the caption
    return styled(df, "latex").to_latex(caption=caption, label=label, hrules=True, environment="longtable")


def markdown_table(df: pd.DataFrame) -> str:
    """A pipe table of ``df``: unit headers, numbers right-aligned."""
    fmt = formatters(df)
    heads = [header(c) for c in df.columns]
    align = ["---:" if is_float_dtype(df[c]) else "---" for c in df.columns]
    lines = ["| " + " | ".join(heads) + " |", "|" + "|".join(align) + "|"]
    for _, row in df.iterrows():
        cells = (fmt[c](row[c]).replace("|", "\\|") for c in df.columns)
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
