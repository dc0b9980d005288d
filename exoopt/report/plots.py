"""Which figures a report has: task kind -> plot functions.

A plot function takes the :class:`~exoopt.report.results.Results` of a study
and returns a list of :class:`~exoopt.report.figure.Plot` (possibly empty). To
give a task kind its own figures, add ``"<kind>": (function, ...)`` to
:data:`PLOTS`; a kind without an entry gets :data:`GENERIC`.
"""

from __future__ import annotations

from collections.abc import Callable

from . import gait_plots, generic_plots, hydraulic_plots, sit_to_stand_plots
from .figure import Plot
from .results import Results

PlotFunction = Callable[[Results], list[Plot]]

#: Figures of any kind: every numeric profile column over time, fronts of every objective pair.
GENERIC: tuple[PlotFunction, ...] = (generic_plots.profiles_over_time, generic_plots.fronts)

_SIT_TO_STAND = (sit_to_stand_plots.crutch_effect, sit_to_stand_plots.timing_fronts,
                 sit_to_stand_plots.joint_profiles, sit_to_stand_plots.codesign_energy,
                 sit_to_stand_plots.fastest_margins)

#: Figures by task kind (``task.kind`` of the config), in report order.
PLOTS: dict[str, tuple[PlotFunction, ...]] = {
    "gait": (gait_plots.reductions, gait_plots.pareto_fronts, gait_plots.torque_over_cycle,
             gait_plots.power_over_cycle, gait_plots.torque_angle, gait_plots.constraint_margins),
    "sit_to_stand": _SIT_TO_STAND,
    "squat_timing": _SIT_TO_STAND,
    "hydraulic_squat": (hydraulic_plots.stick_figures, hydraulic_plots.cylinder_loads,
                        hydraulic_plots.mounting_front, hydraulic_plots.constraint_margins),
}


def plot_functions(kind: str) -> tuple[PlotFunction, ...]:
    """The plot functions registered for ``kind``, or :data:`GENERIC`."""
    return PLOTS.get(kind, GENERIC)


def make_plots(results: Results) -> list[Plot]:
    """All figures of a study, in report order.

    Raises
    ------
    ValueError
        If two figures share a name (they would overwrite each other's files).
    """
    plots = [p for f in plot_functions(results.kind) for p in f(results)]
    names = [p.name for p in plots]
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate figure names: {sorted({n for n in names if names.count(n) > 1})}")
    return plots
