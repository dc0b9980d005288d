"""Figures for any task kind: every numeric profile column over time, and 2-D fronts.

Used for task kinds that register no figures of their own. The time column
of a profile is ``t`` (``t_s`` accepted). The objectives are the config's
``task.objectives`` if it has them, else the names in the Pareto table's
``objective`` column (``"energy|peak_torque"`` names two); the front flag is
``non_dominated`` (``pareto`` accepted), dominated designs are grey.
"""

from __future__ import annotations

import itertools

import pandas as pd
from pandas.api.types import is_bool_dtype, is_numeric_dtype

from ..optimise import status as st
from .figure import FIGSIZE, Plot, new_figure
from .results import Results, front_flag, sweep_label, title
from .units import axis_label, words

TIME_COLUMNS = ("t", "t_s")
_PANEL_HEIGHT = 1.25  # in, per profile column


def _numeric(df: pd.DataFrame) -> list[str]:
    return [c for c in df.columns if is_numeric_dtype(df[c]) and not is_bool_dtype(df[c])]


def profile_size(n_columns: int) -> tuple[float, float]:
    """Figure size of a profile figure with ``n_columns`` panels [in]."""
    return FIGSIZE[0], max(FIGSIZE[1], 0.7 + _PANEL_HEIGHT * n_columns)


def profiles_over_time(results: Results) -> list[Plot]:
    """One figure per case: a panel for every numeric profile column, over time."""
    plots = []
    for cid, p in results.profiles.items():
        time = next((c for c in TIME_COLUMNS if c in p), None)
        columns = [c for c in _numeric(p) if c != time]
        if time is None or not columns:
            continue
        fig = new_figure(profile_size(len(columns)))
        axes = fig.subplots(len(columns), 1, sharex=True, squeeze=False)[:, 0]
        for ax, c in zip(axes, columns):
            ax.plot(p[time], p[c], c="C0")
            ax.set_ylabel(axis_label(c), rotation=0, ha="right", va="center")
        axes[-1].set_xlabel(axis_label(time))
        fig.suptitle(title(results, sweep_label(results, cid), "profile"))
        plots.append(Plot(f"profile_{cid}", "Profiles", f"Every numeric profile column of case {cid} over time",
                          fig))
    return plots


def objective_columns(results: Results) -> list[str]:
    """Numeric Pareto-table columns that are objectives of the study (see module doc)."""
    if results.pareto.empty:
        return []
    numeric = _numeric(results.pareto)
    named = results.config["task"].get("objectives")
    if named is None and "objective" in results.pareto:
        named = dict.fromkeys(n for o in results.pareto["objective"].dropna().astype(str) for n in o.split("|"))
    return [o for o in named or () if o in numeric]


def fronts(results: Results) -> list[Plot]:
    """One figure per case and pair of objectives: dominated designs grey, the front coloured."""
    objectives = objective_columns(results)
    flag = front_flag(results.pareto)
    plots = []
    for cid in results.ok_cases()["case_id"]:
        d = results.designs(cid)
        if "status" in d:
            d = d[d["status"].map(st.is_success)]
        if d.empty:
            continue
        for a, b in itertools.combinations(objectives, 2):
            fig = new_figure()
            ax = fig.add_subplot()
            front = d[d[flag].astype(bool)] if flag else d
            rest = d.drop(front.index)
            if not rest.empty:
                ax.scatter(rest[a], rest[b], s=16, c="0.75", label="dominated")
            ax.scatter(front[a], front[b], s=20, c="C0", label="non-dominated" if flag else "design")
            if "knee" in d and d["knee"].astype(bool).any():
                knee = d[d["knee"].astype(bool)]
                ax.scatter(knee[a], knee[b], marker="*", s=190, c="C3", edgecolors="k", linewidths=0.5,
                           label="knee")
            ax.set(xlabel=axis_label(a), ylabel=axis_label(b))
            fig.suptitle(title(results, sweep_label(results, cid), f"{words(a)} vs {words(b)}"))
            ax.legend(loc="best")
            plots.append(Plot(f"front_{cid}_{a}-{b}", "Fronts", f"Designs of case {cid} in the {a} / {b} plane",
                              fig))
    return plots
