"""Studies on the mounting NLP: an epsilon-constraint front and a catalogue choice.

Both repeatedly solve a :class:`~exoopt.optimise.mounting.MountingProblem`.
:func:`pareto_front` traces one objective against another (minimise
``primary`` subject to ``secondary <= eps``); :func:`catalogue_choice` puts
each catalogue cylinder at every site, optimises its mounting and reports
at which sites it meets all limits (:class:`CatalogueFit`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..actuators.hydraulic_cylinder import HydraulicCylinder
from . import status as st
from .mounting import OBJECTIVES, MountingDesign, MountingProblem

__all__ = [
    "CatalogueFit",
    "pareto_front",
    "catalogue_choice",
]


@dataclass(frozen=True)
class CatalogueFit:
    """One catalogue cylinder used at every site: its best mounting and where it fits.

    ``fits``: site name -> no limit of that cylinder violated at the design
    (at the least-violation iterate if the whole set-up is infeasible).
    """

    cylinder: HydraulicCylinder
    design: MountingDesign
    fits: dict


def pareto_front(problem: MountingProblem, primary: str = "peak_force", secondary: str = "energy",
                 n_points: int = 8, n_starts: int = 8, seed: int = 0,
                 ends: Mapping[str, MountingDesign] | None = None) -> list[MountingDesign]:
    """Epsilon-constraint front: minimise ``primary`` s.t. ``secondary <= eps``.

    ``eps`` runs over ``n_points`` equal steps from the minimum of
    ``secondary`` (relaxed by 1e-6 relative, so solver tolerance cannot make
    the first point infeasible) to its value at the minimiser of
    ``primary``. Every point starts from the previous one and both ends.
    The ends are solved with ``n_starts`` random starts unless given in
    ``ends`` (objective -> design, e.g. from earlier :meth:`~exoopt.optimise.mounting.MountingProblem.solve`
    calls; other keys are ignored).

    Raises
    ------
    RuntimeError
        If either single-objective problem has no feasible solution.
    """
    if primary not in OBJECTIVES or secondary not in OBJECTIVES or primary == secondary:
        raise ValueError(f"primary and secondary must be two different objectives of {OBJECTIVES}")
    if not (isinstance(n_points, int) and n_points >= 2):
        raise ValueError(f"n_points must be an integer >= 2, got {n_points!r}")
    given = dict(ends or {})
    ends = {k: given[k] if k in given else problem.solve(k, n_starts=n_starts, seed=seed)
            for k in (primary, secondary)}
    for k, d in ends.items():
        if not d.optimal:
            raise RuntimeError(f"cannot build the front: minimising {k} gave {d.status}, violated {d.violated}")
    lo = ends[secondary].value * (1 + 1e-6)
    hi = problem.evaluate(ends[primary].mounts).objective(secondary)
    front = []
    for e in np.linspace(lo, max(hi, lo), n_points):
        starts = [ends[primary].mounts, ends[secondary].mounts]
        if front and st.is_success(front[-1].status):
            starts.insert(0, front[-1].mounts)
        front.append(problem.solve(primary, {secondary: float(e)}, starts=starts))
    return front


def catalogue_choice(problem: MountingProblem, catalogue: Sequence[HydraulicCylinder],
                     objective: str = "peak_pressure", n_starts: int = 8, seed: int = 0) -> list[CatalogueFit]:
    """For each catalogue cylinder (at every site): the best mounting and at which sites it fits."""
    out = []
    for cyl in catalogue:
        p = dataclasses.replace(problem, cylinders=(cyl,) * len(problem.sites))
        d = p.solve(objective, n_starts=n_starts, seed=seed)
        bad = {v.split(":")[0] for v in d.violated}
        fits = {n: n not in bad for n in p.names}
        out.append(CatalogueFit(cyl, d, fits))
    return out
