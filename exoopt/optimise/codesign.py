"""Co-design: parallel spring rates and balance points optimised together with the movement duration.

For a fixed geometric path ``q = p(s)`` run uniformly in time (duration
``T``, :func:`exoopt.optimise.timing.scaled_path`) the drive torque of every
drive at every sample is, from :func:`exoopt.optimise.drives.drive_coefficients`
(``sd = L / T``, ``sdd = 0``),

    tau_drive = b L^2 / T^2 + f L / T + c + k phi - s,        s = k phi0,

affine in the spring rate ``k`` and the preload ``s`` of each sprung drive
(:mod:`exoopt.actuators.parallel_spring`: motor torque = tau + k (phi - phi0)).
:class:`CodesignProblem` chooses ``(T, k_j, s_j)`` with CasADi Opti + Ipopt
minimising the supplied energy (epigraph slacks ``e >= max(P, 0)`` unless
``recuperation``), the peak drive torque (epigraph) or the duration, subject to
the current limit ``|tau_drive| <= i_max n K eta``, the speed limit, the spring
deflection ``|phi - phi0| <= d_max`` (``|k phi - s| <= k d_max``, linear) and
rate bounds; deterministically multi-started (``numpy.random.default_rng(seed)``).
The design is re-evaluated with numpy (:func:`~exoopt.optimise.drives.motion_metrics`).
:func:`codesign_front` lays the duration / energy front with springs free beside
the same front with ``k = 0``; :func:`spring_gain` tabulates what the spring buys.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import casadi as ca
import numpy as np
import pandas as pd

from exoopt.actuators.parallel_spring import ParallelSpring
from exoopt.dynamics.tree import PlanarTree, PointForce
from exoopt.metrics import quadrature_weights
from exoopt.optimise import status as st
from exoopt.optimise.drives import Drive, _check_drives, drive_coefficients, motion_metrics
from exoopt.optimise.reuse import reuse
from exoopt.optimise.timing import _graph_drive, flag_pareto, phase_grid_checks, scaled_path
from exoopt.optimise.topp import FunctionPath

__all__ = ["CODESIGN_OBJECTIVES", "CodesignDesign", "CodesignProblem", "codesign_front", "spring_gain"]

#: Objectives of :class:`CodesignProblem`.
CODESIGN_OBJECTIVES = ("duration", "peak_torque", "energy")

_IPOPT = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, "ipopt.tol": 1e-9,
          "ipopt.max_iter": 1000}


@dataclass(frozen=True)
class CodesignDesign:
    """One solved co-design.

    Attributes
    ----------
    objective, status : str
    duration : float
        [s]
    springs : dict joint -> ParallelSpring or None
        The optimised spring of each sprung drive (None where ``k`` ~ 0).
    rates, preloads : dict joint -> float
        ``k`` [N m/rad] and ``s = k phi0`` [N m] per drive.
    metrics : dict
        :func:`motion_metrics` re-evaluated with numpy at the design.
    solve_seconds : float
        Total Ipopt wall time over all starts [s].
    starts : int
        Starts tried; ``successes`` how many converged.
    """

    objective: str
    status: str
    duration: float
    springs: dict
    rates: dict
    preloads: dict
    metrics: dict
    solve_seconds: float
    starts: int
    successes: int


class _CodesignOpti(NamedTuple):
    """A built co-design problem: the Opti stack, its variables and its parameters by name."""

    opti: ca.Opti
    T: ca.MX
    k: dict
    s: dict
    z: ca.MX | None
    slacks: dict
    params: dict


def _codesign_opti(drives: tuple, sprung: tuple, n_samples: int, recuperation: bool, objective: str,
                   free: bool) -> _CodesignOpti:
    """Build the Opti problem of :class:`CodesignProblem` from its structure (the arguments, its cache key).

    ``drives`` are the drives without limits and springs
    (:func:`~exoopt.optimise.timing._graph_drive`). Parameters by name:
    ``t_lo``, ``t_hi`` [s]; with free springs ``d_max`` [rad] and per sprung
    joint ``k_lo:<joint>``, ``k_hi:<joint>`` [N m/rad]; per drive number
    ``jd``, on the samples (N,): ``b:jd`` = ``b L^2``, ``f:jd`` = ``f L``,
    ``c:jd`` [N m] (drive torque ``b L^2 / T^2 + f L / T + c``), ``phi:jd``
    (sprung) [rad], ``qd:jd`` = ``L p'`` (energy) [rad]; scalars
    ``limit:jd`` [N m] and ``speed:jd`` [rad/s], ``qd_max:jd`` [rad] of the
    speed constraint ``T speed >= qd_max``.
    """
    opti = ca.Opti()
    params = {}

    def parameter(name: str, size: int = 1):
        params[name] = opti.parameter(size)
        return params[name]

    n = n_samples
    T = opti.variable()
    opti.subject_to(opti.bounded(parameter("t_lo"), T, parameter("t_hi")))
    # rigid drives: no spring variables at all (k = s = 0 would make the deflection rows degenerate)
    sprung = sprung if free else ()
    k = {j: opti.variable() for j in sprung}
    s = {j: opti.variable() for j in sprung}
    d_max = parameter("d_max") if sprung else None
    z = opti.variable() if objective == "peak_torque" else None
    slacks = {}
    w = ca.DM(quadrature_weights(np.linspace(0.0, 1.0, n)))
    energy = 0.0
    for jd, d in enumerate(drives):
        tau = parameter(f"b:{jd}", n) / T**2 + parameter(f"f:{jd}", n) / T + parameter(f"c:{jd}", n)
        if d.joint in k:
            kj, sj, phi = k[d.joint], s[d.joint], parameter(f"phi:{jd}", n)
            tau = tau + kj * phi - sj
            opti.subject_to(opti.bounded(parameter(f"k_lo:{d.joint}"), kj, parameter(f"k_hi:{d.joint}")))
            opti.subject_to(kj * phi - sj <= kj * d_max)
            opti.subject_to(kj * phi - sj >= -kj * d_max)
        lim = parameter(f"limit:{jd}")
        opti.subject_to(opti.bounded(-lim, tau, lim))
        # |qd| = L |p'| / T <= speed limit  <=>  T * speed limit >= L max|p'|
        opti.subject_to(T * parameter(f"speed:{jd}") >= parameter(f"qd_max:{jd}"))
        if z is not None:
            opti.subject_to(opti.bounded(-z, tau, z))
        if objective == "energy":
            qd = parameter(f"qd:{jd}", n) / T
            current = tau / d.motor.torque_per_current
            power = d.motor.electrical_power(current, qd)
            if recuperation:
                energy = energy + d.count * T * ca.dot(w, power)
            else:
                e = opti.variable(n)
                slacks[d.joint] = e
                opti.subject_to(e >= 0)
                opti.subject_to(e >= power)
                energy = energy + d.count * T * ca.dot(w, e)
    opti.minimize({"duration": T, "peak_torque": z, "energy": energy}[objective])
    opti.solver("ipopt", dict(_IPOPT))
    return _CodesignOpti(opti, T, k, s, z, slacks, params)


class CodesignProblem:
    """Duration and hip/knee parallel springs of a fixed path optimised together (Opti + Ipopt).

    Each Opti problem is built once per worker thread (:func:`~exoopt.optimise.reuse.reuse`)
    for its structure: the drives without their limits and springs (joints,
    counts, motor constants), the sprung joints, ``N``, ``recuperation``, the
    objective and whether the springs are free. Everything else is a
    parameter: the drive torque coefficients and joint samples of the path
    (so the tree, the path, the forces and the springs of the other joints),
    the current and speed limits, ``max_deflection``, the duration and rate
    bounds.

    Parameters
    ----------
    tree : PlanarTree
    path : FunctionPath
        Geometric path, columns in tree order; run uniformly in time.
    drives : sequence of Drive
        Their springs on the ``sprung`` joints are replaced by the design
        variables; springs on other joints stay as given.
    sprung : sequence of str
        Joints whose (per-drive) spring rate and balance point are free.
    forces : sequence of PointForce
    n_samples : int
        Phase samples, >= 3 (trapezoidal rule, as :class:`~exoopt.optimise.timing.TimingProblem`).
    duration_bounds : (float, float)
        [s], 0 < lower <= upper.
    rate_bounds : (float, float) or mapping joint -> (float, float)
        Spring rate bounds per drive [N m/rad], 0 <= lower <= upper.
    max_deflection : float
        ``d_max`` [rad] of every spring (0.7 rad in seed 001).
    recuperation : bool
        Count regenerated power in the energy.
    """

    def __init__(self, tree: PlanarTree, path: FunctionPath, drives: Sequence[Drive],
                 sprung: Sequence[str] = ("knee", "hip"), forces: Sequence[PointForce] = (),
                 n_samples: int = 81, duration_bounds: tuple[float, float] = (0.2, 10.0),
                 rate_bounds: tuple[float, float] | Mapping[str, tuple[float, float]] = (0.0, 200.0),
                 max_deflection: float = 0.7, recuperation: bool = False):
        if tuple(path.names) != tree.names:
            raise ValueError(f"path columns {tuple(path.names)} must be the tree coordinates {tree.names}")
        lo, hi = phase_grid_checks(n_samples, duration_bounds)
        if not (max_deflection > 0 and math.isfinite(max_deflection)):
            raise ValueError(f"max_deflection must be finite and > 0 rad, got {max_deflection!r}")
        self.tree, self.path, self.drives = tree, path, tuple(drives)
        self.idx = _check_drives(tree, self.drives)
        joints = [d.joint for d in self.drives]
        unknown = [j for j in sprung if j not in joints]
        if unknown or len(set(sprung)) != len(sprung):
            raise ValueError(f"sprung joints must be distinct driven joints {joints}, got {list(sprung)}")
        self.sprung = tuple(j for j in joints if j in sprung)  # drive order
        self.rate_bounds = {}
        for j in self.sprung:
            b = rate_bounds[j] if isinstance(rate_bounds, Mapping) else rate_bounds
            klo, khi = float(b[0]), float(b[1])
            if not (0 <= klo <= khi and math.isfinite(khi)):
                raise ValueError(f"rate_bounds of {j!r} must satisfy 0 <= lower <= upper < inf, got {b}")
            self.rate_bounds[j] = (klo, khi)
        self.forces, self.recuperation = tuple(forces), bool(recuperation)
        self.max_deflection = float(max_deflection)
        self.duration_bounds = (lo, hi)
        self.u = np.linspace(0.0, 1.0, int(n_samples))
        self.w_u = quadrature_weights(self.u)
        s0, s1 = path.path_interval
        self.span = float(s1 - s0)
        self.q, qs, qss = path.samples(s0 + self.span * self.u)
        # rigid (on the sprung joints) drive coefficients: the springs enter as k phi - s
        self.base_drives = tuple(dataclasses.replace(d, spring=None) if d.joint in self.sprung else d
                                 for d in self.drives)
        self.coef = drive_coefficients(tree, self.base_drives, self.q, qs, qss, self.forces)
        # values of the _codesign_opti parameters; the duration and rate bounds are set per solve
        self._values = {"d_max": self.max_deflection}
        for jd, (d, col) in enumerate(zip(self.base_drives, self.idx)):
            rate = self.span * qs[:, col]
            qd_max = float(np.max(np.abs(rate)))
            limited = math.isfinite(d.motor.speed_limit) and qd_max > 0
            self._values.update({
                f"b:{jd}": self.coef.b[:, jd] * self.span**2, f"f:{jd}": self.coef.f[:, jd] * self.span,
                f"c:{jd}": self.coef.c[:, jd], f"phi:{jd}": self.q[:, col], f"qd:{jd}": rate,
                f"limit:{jd}": d.torque_limit,
                # without a speed limit: T >= 0, never active (T >= duration_bounds[0] > 0)
                f"speed:{jd}": d.motor.speed_limit if limited else 1.0, f"qd_max:{jd}": qd_max if limited else 0.0})

    # ------------------------------------------------------------------ numpy side
    def springs(self, rates: Mapping[str, float], preloads: Mapping[str, float]) -> dict:
        """ParallelSpring per sprung joint from rates and preloads (None where ``k <= 1e-9``)."""
        out = {}
        for j in self.sprung:
            k = float(rates.get(j, 0.0))
            out[j] = None if k <= 1e-9 else ParallelSpring(k, float(preloads.get(j, 0.0)) / k, self.max_deflection)
        return out

    def drives_with(self, springs: Mapping[str, ParallelSpring | None]) -> list[Drive]:
        """The problem's drives with the given springs on the sprung joints."""
        return [dataclasses.replace(d, spring=springs.get(d.joint)) if d.joint in self.sprung else d
                for d in self.drives]

    def evaluate(self, duration: float, springs: Mapping[str, ParallelSpring | None], n_samples: int | None = None):
        """:func:`motion_metrics` at a duration [s] with the given springs (numpy, ``n_samples`` default N)."""
        u = self.u if n_samples is None else np.linspace(0.0, 1.0, int(n_samples))
        motion = scaled_path(self.path).motion(u, float(duration))
        return motion_metrics(self.tree, motion, self.drives_with(springs), self.forces, self.recuperation)

    # ------------------------------------------------------------------ CasADi side
    def _opti(self, objective: str, free: bool) -> _CodesignOpti:
        """The Opti problem of this problem's structure, built on the worker thread's first use."""
        # springs enter only through the torque coefficients (parameters): keyed and built without them
        drives = tuple(dataclasses.replace(_graph_drive(d), spring=None) for d in self.drives)
        structure = (drives, self.sprung, len(self.u), self.recuperation, objective, free)
        return reuse("casadi codesign", structure, lambda: _codesign_opti(*structure))

    def _starts(self, n_starts: int, seed: int, t_bounds, k_bounds):
        """Deterministic starts: (T, {k}, {s}); the first at the geometric-mean duration, springs off."""
        rng = np.random.default_rng(seed)
        lo, hi = t_bounds
        starts = [(math.sqrt(lo * hi), {j: k_bounds[j][0] for j in self.sprung}, None)]
        for _ in range(max(0, n_starts - 1)):
            T = math.exp(rng.uniform(math.log(lo), math.log(hi))) if hi > lo else lo
            ks, ss = {}, {}
            for j in self.sprung:
                col = self.tree.index(j)
                ks[j] = float(rng.uniform(*k_bounds[j]))
                phi0 = rng.uniform(self.q[:, col].min(), self.q[:, col].max())
                ss[j] = ks[j] * float(phi0)
            starts.append((T, ks, ss))
        return starts

    def solve(self, objective: str = "energy", duration: float | None = None, springs_free: bool = True,
              rate_bounds: Mapping[str, tuple[float, float]] | None = None, n_starts: int = 4,
              seed: int = 0) -> CodesignDesign:
        """Minimise one objective over the duration and the springs.

        Parameters
        ----------
        objective : str
            One of :data:`CODESIGN_OBJECTIVES`.
        duration : float, optional
            Fix the duration [s] (within ``duration_bounds``); default free.
        springs_free : bool
            False fixes ``k = 0`` (hence ``s = 0``): the rigid drives.
        rate_bounds : mapping joint -> (lower, upper), optional
            Override the problem's rate bounds for this solve.
        n_starts : int
            Ipopt starts (the first deterministic, the others from
            ``numpy.random.default_rng(seed)``); the best successful one is returned.
        """
        if objective not in CODESIGN_OBJECTIVES:
            raise ValueError(f"objective must be one of {CODESIGN_OBJECTIVES}, got {objective!r}")
        if duration is not None and not self.duration_bounds[0] <= duration <= self.duration_bounds[1]:
            raise ValueError(f"duration {duration} s outside duration_bounds {self.duration_bounds}")
        if n_starts < 1:
            raise ValueError(f"n_starts must be >= 1, got {n_starts}")
        kb = dict(self.rate_bounds)
        kb.update(rate_bounds or {})
        if not springs_free:
            kb = {j: (0.0, 0.0) for j in self.sprung}
        tb = (float(duration),) * 2 if duration is not None else self.duration_bounds
        opti, T, k, s, z, slacks, params = self._opti(objective, springs_free)
        values = {**self._values, "t_lo": tb[0], "t_hi": tb[1]}
        for j in self.sprung:
            values[f"k_lo:{j}"], values[f"k_hi:{j}"] = kb[j]
        # a reused Opti holds the values of the problem that solved last: set every parameter
        for name, par in params.items():
            opti.set_value(par, values[name])
        best, seconds, successes, tried = None, 0.0, 0, 0
        for T0, k0, s0 in self._starts(n_starts if springs_free else 1, seed, tb, kb):
            tried += 1
            opti.set_initial(T, T0)
            s0 = s0 or {j: k0[j] * float(np.mean(self.q[:, self.tree.index(j)])) for j in self.sprung}
            for j in k:
                opti.set_initial(k[j], k0[j])
                opti.set_initial(s[j], s0[j])
            m0 = self.evaluate(T0, self.springs(k0, s0))
            if z is not None:
                opti.set_initial(z, m0["peak_torque"])
            for j, e in slacks.items():
                opti.set_initial(e, np.full(len(self.u), max(m0["energy"] / max(T0, 1e-9), 0.0) / len(self.drives)))
            tic = time.perf_counter()
            try:
                sol = opti.solve()
                stats, value = sol.stats(), sol.value
            except RuntimeError:
                stats, value = opti.stats(), opti.debug.value
            seconds += time.perf_counter() - tic
            status = st.from_ipopt(stats["return_status"])
            if not st.is_success(status):
                if best is None:
                    best = (math.inf, status, value(T), {j: value(k[j]) for j in k},
                            {j: value(s[j]) for j in k})
                continue
            successes += 1
            f = float(value(opti.f))
            if best is None or f < best[0] - 1e-12 * max(1.0, abs(f)):
                best = (f, status, value(T), {j: float(value(k[j])) for j in k},
                        {j: float(value(s[j])) for j in k})
        _, status, T_opt, ks, ss = best
        T_opt = float(T_opt)
        ks = {j: float(max(ks.get(j, 0.0), 0.0)) for j in self.sprung}
        ss = {j: float(ss.get(j, 0.0)) for j in self.sprung}
        springs = self.springs(ks, ss)
        return CodesignDesign(objective, status, T_opt, springs, ks, ss, self.evaluate(T_opt, springs),
                              seconds, tried, successes)


def codesign_front(problem: CodesignProblem, duration_factors: Sequence[float] = (1.0, 1.3, 1.8, 2.5, 3.5),
                   objective: str = "energy", n_starts: int = 4, seed: int = 0) -> list[dict]:
    """Duration vs energy (or peak torque) with the springs free, beside the same front without springs.

    ``T_min`` is the rigid drives' fastest duration; at each ``factor * T_min``
    (within the duration bounds) the objective is minimised twice: ``springs =
    "none"`` (``k = 0``, the rigid front, as :func:`~exoopt.optimise.timing.timing_front`
    on the same path) and ``springs = "free"``; then the free-duration optimum of
    both. Each row: ``springs``, ``objective``, ``status``, ``duration``,
    ``k_<joint>`` [N m/rad], ``phi0_<joint>`` [rad] (NaN without spring), the
    metrics of :func:`motion_metrics`, ``pareto`` (within its ``springs`` group,
    in duration / energy / peak torque).
    """
    if any(f < 1.0 for f in duration_factors):
        raise ValueError(f"duration_factors must be >= 1, got {list(duration_factors)}")
    fastest = problem.solve("duration", springs_free=False)
    rows = []

    def add(design: CodesignDesign, springs: str, label: str):
        row = {"springs": springs, "objective": label, "status": design.status, **design.metrics,
               "duration": design.duration}
        for j in problem.sprung:
            spr = design.springs[j]
            row[f"k_{j}"] = 0.0 if spr is None else spr.rate
            row[f"phi0_{j}"] = math.nan if spr is None else spr.balance_point
        rows.append(row)

    if st.is_success(fastest.status):
        for duration in (f * fastest.duration for f in duration_factors):
            if duration > problem.duration_bounds[1]:
                continue
            for free in (False, True):
                add(problem.solve(objective, duration=duration, springs_free=free, n_starts=n_starts, seed=seed),
                    "free" if free else "none", objective)
        for free in (False, True):
            add(problem.solve(objective, springs_free=free, n_starts=n_starts, seed=seed),
                "free" if free else "none", f"{objective} (free duration)")
    for group in ("none", "free"):
        flag_pareto([r for r in rows if r["springs"] == group])
    return rows


def spring_gain(rows: list[dict], value: str = "energy") -> pd.DataFrame:
    """What the spring buys at each fixed duration of :func:`codesign_front`.

    Columns: ``duration``, ``<value>_rigid``, ``<value>_spring``, ``saving``
    (fraction of the rigid value), the rigid and sprung peak torque, and the
    spring parameters. Only durations where both solves succeeded.
    """
    fixed = [r for r in rows if "free duration" not in r["objective"] and st.is_success(r["status"])]
    out = []
    for rigid in (r for r in fixed if r["springs"] == "none"):
        sprung = next((r for r in fixed if r["springs"] == "free" and abs(r["duration"] - rigid["duration"]) < 1e-9),
                      None)
        if sprung is None:
            continue
        rec = {"duration": rigid["duration"], f"{value}_rigid": rigid[value], f"{value}_spring": sprung[value],
               "saving": 1.0 - sprung[value] / rigid[value] if rigid[value] else math.nan,
               "peak_torque_rigid": rigid["peak_torque"], "peak_torque_spring": sprung["peak_torque"]}
        rec.update({k: v for k, v in sprung.items() if k.startswith(("k_", "phi0_"))})
        out.append(rec)
    return pd.DataFrame(out)
