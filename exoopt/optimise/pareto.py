"""Pareto fronts of spring designs by the epsilon-constraint method.

For two objectives ``f1`` (primary) and ``f2`` (secondary), the front is
traced by minimising ``f1`` subject to ``f2 <= eps`` for ``eps`` swept from
``min f2`` to ``f2`` at the minimiser of ``f1``.  For two convex objectives
each point is a global optimum, so the front is exact (up to solver
tolerances); if ``rms_power`` is involved the points come from Ipopt
(:mod:`exoopt.optimise.nlp`) and are local optima.  All objective values in
the tables are re-evaluated with :mod:`exoopt.metrics` at each design, not
taken from the solver.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from exoopt.optimise import nlp
from exoopt.optimise import status as st
from exoopt.optimise.convex import OBJECTIVES, SpringDesign, SpringProblem

__all__ = ["epsilon_front", "design_table", "non_dominated", "knee_point"]

_EPS_RELAX = 1e-6
_METRIC_COLUMNS = (
    *OBJECTIVES,
    "peak_current",
    "rms_current",
    "current_margin",
    "speed_margin",
    "deflection_margin",
    "spring_torque_margin",
)


def _solver_for(problem: SpringProblem, primary: str, secondary: str):
    if "rms_power" in (primary, secondary):
        return lambda objective, eps=None, starts=None: nlp.solve(problem, objective, eps, starts=starts)
    return lambda objective, eps=None, starts=None: problem.solve(objective, eps)


def epsilon_front(
    problem: SpringProblem, primary: str, secondary: str, n_points: int = 20
) -> list[SpringDesign]:
    """Trade-off between two objectives by the epsilon-constraint method.

    Parameters
    ----------
    problem : SpringProblem
    primary : str
        Objective minimised at every point (:data:`~exoopt.optimise.convex.OBJECTIVES`).
    secondary : str
        Objective bounded by ``eps``, swept over ``n_points`` equally spaced
        values from its own minimum to its value at the primary's optimum
        (both evaluated with :mod:`exoopt.metrics`).  The minimum is relaxed
        by ``1e-6 * max(1, |min|)`` so that solver tolerances cannot make the
        first point infeasible.
    n_points : int, default 20
        Number of front points, >= 2.

    Returns
    -------
    list of SpringDesign, length n_points
        In order of increasing ``eps`` (decreasing primary objective).  With
        ``rms_power`` involved, each Ipopt solve starts from the previous
        front point and from both single-objective optima.
    """
    if primary not in OBJECTIVES or secondary not in OBJECTIVES or primary == secondary:
        raise ValueError(
            f"primary and secondary must be two different objectives of {OBJECTIVES}, "
            f"got {primary!r} and {secondary!r}"
        )
    if not (isinstance(n_points, (int, np.integer)) and n_points >= 2):
        raise ValueError(f"n_points must be an integer >= 2, got {n_points!r}")
    solve = _solver_for(problem, primary, secondary)
    ends = {}
    for objective in (primary, secondary):
        design = solve(objective)
        if not st.is_success(design.status):
            raise RuntimeError(f"cannot build the front: minimising {objective} gave {design.status}")
        ends[objective] = design
    lo = problem.evaluate(ends[secondary].rate, ends[secondary].balance_point)[secondary]
    hi = problem.evaluate(ends[primary].rate, ends[primary].balance_point)[secondary]
    lo += _EPS_RELAX * max(1.0, abs(lo))
    eps_values = np.linspace(lo, max(hi, lo), n_points)
    front = []
    for eps in eps_values:
        starts = [ends[primary], ends[secondary]]
        if front and st.is_success(front[-1].status):
            starts.insert(0, front[-1])
        front.append(solve(primary, {secondary: float(eps)}, starts))
    return front


def design_table(problem: SpringProblem, designs: Sequence[SpringDesign]) -> pd.DataFrame:
    """Tabulate designs with all metrics evaluated by :mod:`exoopt.metrics`.

    Parameters
    ----------
    problem : SpringProblem
        Defines the load cases, drive, spring limits and case combination.
    designs : sequence of SpringDesign

    Returns
    -------
    pandas.DataFrame, one row per design
        ``objective``; ``rate`` [N m/rad]; ``balance_point`` [rad];
        ``peak_torque``, ``rms_torque`` [N m]; ``peak_power``, ``rms_power``
        [W]; ``step_energy`` [J]; ``peak_current``, ``rms_current`` [A];
        margins ``current_margin`` [A], ``speed_margin`` [rad/s],
        ``deflection_margin`` [rad], ``spring_torque_margin`` [N m] (NaN
        without a spring); ``eps_<objective>`` for each epsilon bound used
        (NaN where not imposed); ``solver_value`` (the solver's objective
        value); ``status``; ``solver``; ``solve_time`` [s].  Metrics are NaN
        for failed designs.
    """
    eps_keys = sorted({key for d in designs for key in d.eps})
    rows = []
    for d in designs:
        if st.is_success(d.status):
            metrics = problem.evaluate(d.rate, d.balance_point)
        else:
            metrics = dict.fromkeys(_METRIC_COLUMNS, np.nan)
        row = {"objective": d.objective, "rate": d.rate, "balance_point": d.balance_point}
        row.update({key: metrics[key] for key in _METRIC_COLUMNS})
        row.update({f"eps_{key}": d.eps.get(key, np.nan) for key in eps_keys})
        row.update(
            {"solver_value": d.value, "status": d.status, "solver": d.solver, "solve_time": d.solve_time}
        )
        rows.append(row)
    return pd.DataFrame(rows)


DOMINANCE_RTOL = 1e-5
"""Objective differences below this fraction of the larger value count as ties in dominance:
solver noise (tolerances 1e-6 to 1e-10, epsilon bounds relaxed by 1e-6), not a better design."""


def non_dominated(df: pd.DataFrame, objective_columns: Sequence[str]) -> np.ndarray:
    """Mask of rows not dominated by any other row (all objectives minimised).

    Row ``a`` dominates row ``b`` if ``a`` is no worse than ``b`` in every
    objective and better in at least one, where differences within
    :data:`DOMINANCE_RTOL` of the larger magnitude count as equal: a design
    that solver noise alone makes better or worse neither dominates nor is
    dominated.  A dominating row also has the smaller sum of objectives
    scaled by their largest magnitudes, which keeps ties from dominating in a
    circle.  Rows with a NaN objective are never on the front and never
    dominate.

    Parameters
    ----------
    df : pandas.DataFrame
    objective_columns : sequence of str
        Columns to minimise.

    Returns
    -------
    numpy.ndarray of bool, shape (len(df),)
    """
    values = _objective_values(df, objective_columns)
    valid = ~np.isnan(values).any(axis=1)
    v = values[valid]
    a, b = v[:, None, :], v[None, :, :]
    tol = DOMINANCE_RTOL * np.maximum(np.abs(a), np.abs(b))
    no_worse = (a <= b + tol).all(axis=2)  # [a, b]: a no worse than b anywhere
    better = (a < b - tol).any(axis=2)
    # ties within the tolerance are not transitive: with three or more objectives, designs could
    # dominate each other in a circle and empty the front; a dominating design must also have the
    # smaller sum of scaled objectives, an order without circles
    scale = np.abs(v).max(axis=0) if len(v) else np.ones(v.shape[1])
    total = (v / np.where(scale > 0, scale, 1.0)).sum(axis=1)
    dominated = (no_worse & better & (total[:, None] < total[None, :])).any(axis=0)
    mask = np.zeros(len(df), dtype=bool)
    mask[np.flatnonzero(valid)[~dominated]] = True
    return mask


KNEE_TOL = 1e-9
"""Smallest normalised distance from the plane of the extremes that makes a knee."""


def knee_point(df: pd.DataFrame, objective_columns: Sequence[str]):
    """Index label of the knee of a Pareto front.

    The non-dominated rows are normalised to ``[0, 1]`` per objective (by
    their min and max).  The extremes (the rows minimising each objective)
    span a line (two objectives) or hyperplane; the knee is the row farthest
    from it on the side of the ideal point (all objectives at their minima),
    i.e. the design whose trade-off deviates most from the linear
    interpolation between the extremes.  If no design lies farther than
    :data:`KNEE_TOL` on that side (e.g. the front is only its extremes), there
    is no knee.

    Parameters
    ----------
    df : pandas.DataFrame
    objective_columns : sequence of str, length >= 2

    Returns
    -------
    index label of ``df``

    Raises
    ------
    ValueError
        On a degenerate front: an objective constant, extremes that do not
        span a hyperplane, or no design beyond it.
    """
    if len(objective_columns) < 2:
        raise ValueError("a knee needs at least two objectives")
    mask = non_dominated(df, objective_columns)
    values = _objective_values(df, objective_columns)[mask]
    lo, hi = values.min(axis=0), values.max(axis=0)
    if np.any(hi <= lo):
        raise ValueError("degenerate front: an objective does not vary over the non-dominated rows")
    z = (values - lo) / (hi - lo)
    extremes = z[np.argmin(z, axis=0)]  # row m minimises objective m
    try:
        normal = np.linalg.solve(extremes, np.ones(len(objective_columns)))  # plane: normal . z = 1
    except np.linalg.LinAlgError:
        raise ValueError("degenerate front: the extreme points do not span a hyperplane") from None
    distance = (1.0 - z @ normal) / np.linalg.norm(normal)
    if distance.max() <= KNEE_TOL:
        # every design on the plane or beyond it: a tie the last bits would settle
        raise ValueError("degenerate front: no design lies beyond the plane of the extremes")
    return df.index[mask][int(np.argmax(distance))]


def _objective_values(df: pd.DataFrame, objective_columns: Sequence[str]) -> np.ndarray:
    missing = [c for c in objective_columns if c not in df.columns]
    if missing:
        raise ValueError(f"columns {missing} not in the table")
    if len(objective_columns) == 0:
        raise ValueError("need at least one objective column")
    return df[list(objective_columns)].to_numpy(dtype=float)
