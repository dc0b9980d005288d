"""Timing as a design variable: which duration and shape of a motion is cheapest for given drives.

A :class:`MotionFamily` maps a normalised phase, a duration ``T`` and shape
parameters to joint motions: :func:`scaled_path` (uniform time scaling of a
fixed path, ``T`` only) or :func:`sit_to_stand_family` (seed 001's sigmoid
sit-to-stand with sigmoid steepness and the hip's phase offset free).
:class:`TimingProblem` chooses ``T`` (and the shape) with CasADi/Ipopt to
minimise the duration, peak drive torque, RMS electrical power or supplied
energy (:data:`TIMING_OBJECTIVES`) within the drives' current and speed
limits. Slow motions pay copper losses ``R i^2`` for holding the body up;
fast ones pay for accelerating it. :func:`timing_front` traces the duration
/ energy / peak-torque trade-off, with the TOPP-RA solution
(:func:`exoopt.optimise.topp.time_optimal`) as its fast end, and
:func:`flag_pareto` marks its non-dominated rows. Drives and metrics are
those of :mod:`exoopt.optimise.drives`.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import casadi as ca
import numpy as np
import pandas as pd

from exoopt.actuators.parallel_spring import motor_torque
from exoopt.dynamics.sit_to_stand import JOINTS, TriplePendulum
from exoopt.dynamics.tree import PlanarTree, PointForce, inverse_dynamics
from exoopt.metrics import drive_signals, peak_abs, quadrature_weights
from exoopt.motion.balance import ankle_for_cog, ankle_rates, cog_moments
from exoopt.motion.sigmoid import SigmoidParams, hip_angle, knee_angle, sigmoid
from exoopt.motion.trajectory import JointMotion
from exoopt.optimise import status as st
from exoopt.optimise.drives import Drive, _check_drives, _drive_series, motion_metrics
from exoopt.optimise.pareto import non_dominated
from exoopt.optimise.reuse import reuse
from exoopt.optimise.topp import FunctionPath, TimeOptimal

__all__ = [
    "MotionFamily",
    "scaled_path",
    "sit_to_stand_family",
    "TimingDesign",
    "TimingProblem",
    "timing_front",
    "flag_pareto",
    "TIMING_OBJECTIVES",
]


#: Objectives of :class:`TimingProblem`.
TIMING_OBJECTIVES = ("duration", "peak_torque", "rms_power", "energy")


@dataclass(frozen=True)
class MotionFamily:
    """Joint motions over a normalised phase ``u in [0, 1]``, a duration ``T`` and shape parameters.

    Parameters
    ----------
    names : tuple of str
        Joint names, in tree order.
    evaluate : callable
        ``evaluate(u, T, theta, data) -> (q, qd, qdd, g)``: ``u`` ndarray (N,);
        ``T`` float or CasADi scalar [s]; ``theta`` ndarray or CasADi vector
        (len(theta_names)); ``data`` the family's numbers on the grid,
        :meth:`data` (ndarray (N, m), or a CasADi (N, m) parameter of the
        NLP). Returns lists of ``n`` joint columns (ndarray (N,) for numeric
        input, CasADi (N, 1) otherwise) [rad, rad/s, rad/s^2] and a list ``g``
        of expressions that must be <= 0 (feasibility of the shape).
    theta_names : tuple of str
        Shape parameter names (may be empty).
    theta_start, theta_lower, theta_upper : tuple of float
        Start point and bounds of the shape parameters.
    samples : callable, optional
        ``samples(u) -> ndarray (N, m)``: case numbers that ``evaluate`` reads
        from ``data`` (e.g. a path's samples). The NLP takes them as
        parameters, so families differing only in them share one solver.
    structure : hashable, optional
        Everything else ``evaluate`` builds into its expressions (model
        numbers, reference motion, ...): families with equal ``structure``
        must give the same expressions of ``(u, T, theta, data)``. None: the
        family itself identifies them (its callables by identity).
    """

    names: tuple
    evaluate: Callable
    theta_names: tuple = ()
    theta_start: tuple = ()
    theta_lower: tuple = ()
    theta_upper: tuple = ()
    samples: Callable | None = None
    structure: Hashable | None = None

    def __post_init__(self) -> None:
        # tuples: a family without structure is itself a (hashable) solver cache key
        for name in ("names", "theta_names", "theta_start", "theta_lower", "theta_upper"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        n = len(self.theta_names)
        for name in ("theta_start", "theta_lower", "theta_upper"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"MotionFamily.{name} must have {n} values (one per theta_names)")
        if any(lo > hi for lo, hi in zip(self.theta_lower, self.theta_upper)):
            raise ValueError("MotionFamily: theta_lower must not exceed theta_upper")

    @property
    def graph_key(self) -> Hashable:
        """What identifies the expressions of :attr:`evaluate` in a solver cache key.

        Without ``structure`` it is the family itself: a cache entry keeps it
        alive, so its callables cannot be freed and their identity reused.
        """
        return self if self.structure is None else self.structure

    def data(self, u: np.ndarray) -> np.ndarray:
        """``samples(u)`` on phase grid ``u`` (N,), ndarray (N, m); (N, 0) without ``samples``."""
        if self.samples is None:
            return np.zeros((len(u), 0))
        return np.asarray(self.samples(u), dtype=float)

    def motion(self, u: np.ndarray, duration: float, theta=()) -> JointMotion:
        """Numeric motion on phase grid ``u`` (N,) for a given duration [s] and shape."""
        q, qd, qdd, _ = self.evaluate(u, float(duration), np.asarray(theta, dtype=float), self.data(u))
        return JointMotion(float(duration) * np.asarray(u), np.column_stack(q), np.column_stack(qd),
                           np.column_stack(qdd), self.names)


def _column(values, like):
    """Numeric samples (N,) as a CasADi column when ``like`` is symbolic."""
    if isinstance(like, (ca.SX, ca.MX)):
        return ca.DM(np.asarray(values, dtype=float).reshape(-1, 1))
    return np.asarray(values, dtype=float)


def scaled_path(path: FunctionPath) -> MotionFamily:
    """Uniform time scaling of a geometric path: ``q(t) = p(s0 + (s1 - s0) t / T)``.

    The only design variable is the duration ``T``: ``qd = L p'/T`` and
    ``qdd = L^2 p''/T^2`` with ``L = s1 - s0``. The samples ``(p, L p', L^2 p'')``
    are the family's ``data``, so every path with the same joints shares one solver.
    """
    s0, s1 = path.path_interval
    span = float(s1 - s0)
    n = path.dof

    def samples(u):
        q, qs, qss = path.samples(s0 + span * np.asarray(u, dtype=float))
        return np.hstack([q, span * qs, span**2 * qss])

    def evaluate(u, duration, theta, data):
        cols = [data[:, k] for k in range(3 * n)]
        return cols[:n], [c / duration for c in cols[n:2 * n]], [c / duration**2 for c in cols[2 * n:]], []
    return MotionFamily(path.names, evaluate, samples=samples, structure=("scaled path", n))


@dataclass(frozen=True)
class TimingDesign:
    """One solved timing design.

    Attributes
    ----------
    objective : str
        What was minimised (:data:`TIMING_OBJECTIVES`).
    status : str
        :mod:`exoopt.optimise.status` vocabulary.
    duration : float
        [s]
    theta : dict of str -> float
        Shape parameters.
    metrics : dict
        :func:`motion_metrics` re-evaluated with numpy at the design.
    solve_seconds : float
        Ipopt wall time [s].
    """

    objective: str
    status: str
    duration: float
    theta: dict
    metrics: dict
    solve_seconds: float


_IPOPT = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, "ipopt.tol": 1e-9,
          "ipopt.max_iter": 500}


def _graph_drive(drive: Drive) -> Drive:
    """The drive with infinite current and speed limits: the part of it a solver is built from.

    The limits only bound constraints (numeric ``lbg``/``ubg``), so they stay
    out of solver cache keys; building from this drive, not the case's,
    keeps a builder from reading them.
    """
    return dataclasses.replace(drive, motor=dataclasses.replace(drive.motor, current_limit=math.inf,
                                                                speed_limit=math.inf))


def _force_parameters(forces: Sequence[PointForce]) -> tuple[tuple, np.ndarray]:
    """Where constant external forces act (part of a solver key) and their components (solver parameters).

    Returns
    -------
    where : tuple of (int, (float, float))
        Body index and body-frame point [m] of each force.
    values : ndarray (3 F,)
        ``fx`` [N], ``fy`` [N], ``moment`` [N m] of each force.
    """
    where, values = [], []
    for f in forces:
        components = (f.fx, f.fy, f.moment)
        if any(np.ndim(c) != 0 for c in components):
            raise ValueError(f"external forces must have constant components, got {f}")
        where.append((int(f.body), tuple(float(v) for v in f.point)))
        values += [float(c) for c in components]
    return tuple(where), np.array(values, dtype=float)


def _symbolic_forces(where: tuple) -> tuple[list[PointForce], ca.SX]:
    """Forces at ``where`` (:func:`_force_parameters`) whose components are the parameter vector returned."""
    p = ca.SX.sym("force", 3 * len(where))
    return [PointForce(body, point, p[3 * i], p[3 * i + 1], p[3 * i + 2])
            for i, (body, point) in enumerate(where)], p


class _TimingNLP(NamedTuple):
    """A built timing NLP.

    ``x_blocks`` / ``g_blocks``: ``(kind, drive index or None, size)`` in the
    order of ``x`` and ``g``; each problem turns them into its own bounds
    (:meth:`TimingProblem._bounds`).
    """

    solver: ca.Function
    x_blocks: tuple
    g_blocks: tuple
    n_theta: int
    has_z: bool


def _timing_nlp(tree: PlanarTree, family: MotionFamily, drives: tuple, where: tuple, n_samples: int,
                n_data: int, recuperation: bool, objective: str, eps_keys: tuple, free_shape: bool) -> _TimingNLP:
    """Build the NLP of :class:`TimingProblem` from its structure (the arguments, its cache key).

    Parameters ``p``: the epsilon bounds, the fixed shape (unless
    ``free_shape``), the force components, the family's data (column-major).
    """
    u = np.linspace(0.0, 1.0, n_samples)
    w_u = quadrature_weights(u)
    n_theta = len(family.theta_names)
    T = ca.SX.sym("T")
    theta = ca.SX.sym("theta", n_theta)  # a variable with a free shape, else a parameter
    data = ca.SX.sym("data", n_samples, n_data)
    forces, force_p = _symbolic_forces(where)
    q, qd, qdd, g_family = family.evaluate(u, T, theta, data)
    tau = inverse_dynamics(tree, q, qd, qdd, forces).tau
    w = ca.DM(w_u)
    n = len(u)
    needs = {objective, *eps_keys}
    x_parts, x_blocks = [T], [("duration", None, 1)]
    if free_shape:
        x_parts.append(theta)
        x_blocks.append(("theta", None, n_theta))
    g, g_blocks = [], []
    z = ca.SX.sym("z") if "peak_torque" in needs else None
    if z is not None:
        x_parts.append(z)
        x_blocks.append(("nonnegative", None, 1))
    total_power = 0.0
    energy = 0.0
    for j, d in enumerate(drives):
        k = tree.index(d.joint)
        tau_m = motor_torque(tau[k] / d.count, q[k], d.spring)
        tau_drive, _, power = drive_signals(tau_m, qd[k], qdd[k], d.motor)
        g += [tau_drive, qd[k]]
        g_blocks += [("torque", j, n), ("speed", j, n)]
        if z is not None:
            g += [z - tau_drive, z + tau_drive]
            g_blocks.append(("nonnegative", None, 2 * n))
        total_power = total_power + d.count * power
        if "energy" in needs:
            if recuperation:
                energy = energy + d.count * T * ca.dot(w, power)
            else:
                e = ca.SX.sym(f"e_{d.joint}", n)
                x_parts.append(e)
                x_blocks.append(("nonnegative", None, n))
                g.append(e - power)
                g_blocks.append(("nonnegative", None, n))
                energy = energy + d.count * T * ca.dot(w, e)
    for expr in g_family:
        g.append(expr)
        g_blocks.append(("nonpositive", None, expr.numel()))
    values = {
        "duration": T,
        "peak_torque": z,
        "rms_power": ca.sqrt(ca.dot(w, total_power**2) / float(np.sum(w_u))),
        "energy": energy,
    }
    eps = ca.SX.sym("eps", len(eps_keys))
    for i, name in enumerate(eps_keys):
        g.append(values[name] - eps[i])
        g_blocks.append(("nonpositive", None, 1))
    params = [eps] + ([] if free_shape else [theta]) + [force_p, ca.vec(data)]
    nlp = {"x": ca.vertcat(*x_parts), "f": values[objective], "g": ca.vertcat(*g), "p": ca.vertcat(*params)}
    solver = ca.nlpsol(f"timing_{objective}", "ipopt", nlp, _IPOPT)
    return _TimingNLP(solver, tuple(x_blocks), tuple(g_blocks), n_theta, z is not None)


def phase_grid_checks(n_samples, duration_bounds) -> tuple[float, float]:
    """Check a phase sample count (integer >= 3) and duration bounds [s] (0 < lower <= upper).

    Returns
    -------
    (float, float)
        The duration bounds [s].

    Raises
    ------
    ValueError
        Naming the argument and what was expected.
    """
    if isinstance(n_samples, bool) or int(n_samples) != n_samples or n_samples < 3:
        raise ValueError(f"n_samples must be an integer >= 3, got {n_samples!r}")
    lo, hi = (float(v) for v in duration_bounds)
    if not 0 < lo <= hi:
        raise ValueError(f"duration_bounds must satisfy 0 < lower <= upper, got {duration_bounds}")
    return lo, hi


class TimingProblem:
    """Duration and shape of a motion family optimised against drive objectives (CasADi + Ipopt).

    Along the phase grid ``u_j = j / (N - 1)`` the motion, the shared
    Newton-Euler dynamics, the drive signals (:func:`exoopt.metrics.drive_signals`)
    and the objectives are CasADi expressions of ``x = (T, theta, slacks)``.
    Constraints: ``|drive torque| <= i_max n K eta``, ``|qd| <= speed_limit``
    on every driven joint, the family's own ``g <= 0``, ``T`` within
    ``duration_bounds``. Non-smooth objectives use epigraph form: the peak
    torque a bound ``z >= |tau_drive|``, the supplied energy one slack per
    drive and sample ``e >= max(P, 0)`` (unless ``recuperation``). The
    quadrature is the trapezoidal rule, weights ``T w_u``.

    Each NLP is built once per worker thread (:func:`~exoopt.optimise.reuse.reuse`)
    for its structure: the tree, the family's :attr:`~MotionFamily.graph_key`,
    the drives without their limits (:func:`_graph_drive`: joints, counts,
    springs, motor constants), where the forces act, ``N``, ``recuperation``,
    the objective, the epsilon keys and whether the shape is free. A case's
    other numbers are parameters (force components, the family's data, the
    fixed shape, the epsilon bounds) or bounds (current and speed limits,
    duration and shape bounds).

    Parameters
    ----------
    tree : PlanarTree
    family : MotionFamily
    drives : sequence of Drive
    forces : sequence of PointForce
        External forces with constant components.
    n_samples : int
        Phase samples N, >= 3.
    duration_bounds : (float, float)
        Admissible durations [s], 0 < lower <= upper.
    recuperation : bool
        Count regenerated power in the energy (then it is smooth: no slacks).
    """

    def __init__(self, tree: PlanarTree, family: MotionFamily, drives: Sequence[Drive],
                 forces: Sequence[PointForce] = (), n_samples: int = 101,
                 duration_bounds: tuple[float, float] = (0.2, 10.0), recuperation: bool = False):
        if family.names != tree.names:
            raise ValueError(f"family columns {family.names} must be the tree coordinates {tree.names}")
        lo, hi = phase_grid_checks(n_samples, duration_bounds)
        self.tree, self.family, self.drives = tree, family, tuple(drives)
        _check_drives(tree, self.drives)  # raises on a drive at no joint of the tree
        self.forces, self.recuperation = tuple(forces), bool(recuperation)
        self._where, self._force_values = _force_parameters(self.forces)
        self.u = np.linspace(0.0, 1.0, int(n_samples))
        self._data = family.data(self.u)
        self.duration_bounds = (lo, hi)

    def evaluate(self, duration: float, theta: Mapping[str, float] | Sequence[float] | None = None) -> dict:
        """:func:`motion_metrics` of the family at a duration [s] and shape (numpy)."""
        return motion_metrics(self.tree, self.family.motion(self.u, duration, self._theta(theta)),
                              self.drives, self.forces, self.recuperation)

    def _theta(self, theta) -> np.ndarray:
        names = self.family.theta_names
        if theta is None:
            return np.asarray(self.family.theta_start, dtype=float)
        if isinstance(theta, Mapping):
            unknown = set(theta) - set(names)
            if unknown:
                raise ValueError(f"unknown shape parameters {sorted(unknown)}; known: {list(names)}")
            return np.array([theta.get(n, s) for n, s in zip(names, self.family.theta_start)], dtype=float)
        theta = np.asarray(theta, dtype=float)
        if theta.shape != (len(names),):
            raise ValueError(f"theta must have {len(names)} values {names}, got shape {theta.shape}")
        return theta

    def _nlp(self, objective: str, eps_keys: tuple, free_shape: bool) -> _TimingNLP:
        """The NLP of this problem's structure, built on the worker thread's first use."""
        drives = tuple(_graph_drive(d) for d in self.drives)
        layout = (self._where, len(self.u), self._data.shape[1], self.recuperation, objective, eps_keys, free_shape)
        key = (self.tree, self.family.graph_key, drives, *layout)
        return reuse("casadi timing", key, lambda: _timing_nlp(self.tree, self.family, drives, *layout))

    def _bounds(self, blocks: tuple) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of ``x`` or ``g`` from this problem's numbers, block by block."""
        lower, upper = [], []
        for kind, j, size in blocks:
            if kind == "duration":
                lo, hi = self.duration_bounds
            elif kind == "theta":
                lo, hi = np.asarray(self.family.theta_lower, float), np.asarray(self.family.theta_upper, float)
            elif kind == "torque":
                lo, hi = -self.drives[j].torque_limit, self.drives[j].torque_limit
            elif kind == "speed":
                lo, hi = -self.drives[j].motor.speed_limit, self.drives[j].motor.speed_limit
            elif kind == "nonnegative":
                lo, hi = 0.0, ca.inf
            else:  # "nonpositive"
                lo, hi = -ca.inf, 0.0
            lower.append(np.broadcast_to(lo, (size,)))
            upper.append(np.broadcast_to(hi, (size,)))
        return np.concatenate(lower), np.concatenate(upper)

    def solve(self, objective: str, duration: float | None = None, eps: Mapping[str, float] | None = None,
              free_shape: bool = True, start: TimingDesign | None = None,
              theta: Mapping[str, float] | Sequence[float] | None = None) -> TimingDesign:
        """Minimise one objective, optionally with the duration fixed and others bounded.

        Parameters
        ----------
        objective : str
            One of :data:`TIMING_OBJECTIVES`.
        duration : float, optional
            Fix the duration [s] (within ``duration_bounds``); default free.
        eps : mapping objective -> bound, optional
            Epsilon constraints ``objective <= bound`` (units of
            :func:`motion_metrics`).
        free_shape : bool
            Optimise the family's shape parameters (else hold them at ``theta``).
        start : TimingDesign, optional
            Start point (duration and shape); default the middle of the
            duration bounds (or ``duration``) and the family's start shape.
        theta : mapping or sequence, optional
            Fixed shape when ``free_shape`` is False; default the start shape.

        Returns
        -------
        TimingDesign
            Metrics re-evaluated with numpy at the solution.
        """
        if objective not in TIMING_OBJECTIVES:
            raise ValueError(f"objective must be one of {TIMING_OBJECTIVES}, got {objective!r}")
        eps = dict(eps or {})
        for name in eps:
            if name not in TIMING_OBJECTIVES or name == objective:
                raise ValueError(f"eps keys must be objectives other than {objective!r}, got {name!r}")
        if duration is not None and not self.duration_bounds[0] <= duration <= self.duration_bounds[1]:
            raise ValueError(f"duration {duration} s outside duration_bounds {self.duration_bounds}")
        keys = tuple(sorted(eps))
        nlp = self._nlp(objective, keys, free_shape)
        n_theta = nlp.n_theta
        lbx, ubx = self._bounds(nlp.x_blocks)
        lbg, ubg = self._bounds(nlp.g_blocks)
        if duration is not None:
            lbx[0] = ubx[0] = float(duration)
        th = self._theta(start.theta if start is not None else theta)
        t0 = float(duration) if duration is not None else (
            start.duration if start is not None else 0.5 * sum(self.duration_bounds))
        x0 = np.zeros(len(lbx))
        x0[0] = t0
        if free_shape:
            x0[1:1 + n_theta] = th
        # slacks start feasible: the peak-torque bound and the energy slacks of the start motion
        series = _drive_series(self.tree, self.family.motion(self.u, t0, th), self.drives, self.forces)
        pos = 1 + (n_theta if free_shape else 0)
        if nlp.has_z:
            x0[pos] = max(peak_abs(row[2]) for row in series)
            pos += 1
        if len(x0) > pos:
            x0[pos:] = np.concatenate([np.maximum(row[4], 0.0) for row in series])
        p = np.concatenate([[eps[k] for k in keys], [] if free_shape else th, self._force_values,
                            self._data.ravel(order="F")])
        tic = time.perf_counter()
        sol = nlp.solver(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=p)
        seconds = time.perf_counter() - tic
        status = st.from_ipopt(nlp.solver.stats()["return_status"])
        x = np.asarray(sol["x"]).ravel()
        th_sol = x[1:1 + n_theta] if free_shape else th
        names = self.family.theta_names
        return TimingDesign(objective, status, float(x[0]), dict(zip(names, map(float, th_sol))),
                            self.evaluate(float(x[0]), th_sol), seconds)


def timing_front(problem: TimingProblem, duration_factors: Sequence[float] = (1.3, 1.8, 2.5, 3.5),
                 n_eps: int = 3, fast_end: TimeOptimal | None = None, free_shape: bool = True) -> list[dict]:
    """Duration / energy / peak-torque trade-off of a timing problem.

    First the family's fastest feasible duration ``T_min`` (objective
    ``duration``); then, at each ``factor * T_min`` within the duration bounds,
    the energy optimum and, when shape parameters are free, the peak-torque
    optimum and ``n_eps - 2`` energy optima with the peak torque bounded in
    between (epsilon constraints); then the free-duration energy optimum. With
    no free shape a duration fixes the motion, so each duration is one point.
    Rows that another successful row dominates in (duration, energy, peak
    torque) are flagged ``pareto = False``.

    Parameters
    ----------
    problem : TimingProblem
    duration_factors : sequence of float
        Multiples of ``T_min``, each >= 1.
    n_eps : int
        Points per duration with a free shape, >= 2.
    fast_end : TimeOptimal, optional
        The TOPP-RA solution of the same path, added as a row (metrics from
        :func:`motion_metrics` on its motion resampled with 400 samples). For
        a fixed path it is the fastest of all timings, the front's fast end.
    free_shape : bool
        Passed to :meth:`TimingProblem.solve`.

    Returns
    -------
    list of dict
        ``source`` (``"ipopt"`` / ``"toppra"``), ``objective``, ``status``,
        ``duration`` [s], ``theta_<name>`` shape parameters, the metrics of
        :func:`motion_metrics`, ``pareto`` (bool).
    """
    if n_eps < 2:
        raise ValueError(f"n_eps must be >= 2, got {n_eps}")
    if any(f < 1.0 for f in duration_factors):
        raise ValueError(f"duration_factors must be >= 1, got {list(duration_factors)}")
    shaped = free_shape and bool(problem.family.theta_names)
    rows = []

    def add(design: TimingDesign, label: str):
        rows.append({"source": "ipopt", "objective": label, "status": design.status,
                     **{f"theta_{k}": v for k, v in design.theta.items()}, **design.metrics,
                     "duration": design.duration})
        return design

    if fast_end is not None and fast_end.status == st.OPTIMAL:
        m = motion_metrics(problem.tree, fast_end.motion(400), problem.drives, problem.forces, problem.recuperation)
        rows.append({"source": "toppra", "objective": "duration", "status": fast_end.status, **m})
    fastest = add(problem.solve("duration", free_shape=free_shape), "duration")
    if st.is_success(fastest.status):
        for duration in (f * fastest.duration for f in duration_factors):
            if duration > problem.duration_bounds[1]:
                continue
            e_opt = add(problem.solve("energy", duration=duration, free_shape=free_shape, start=fastest), "energy")
            if not shaped or not st.is_success(e_opt.status):
                continue
            p_opt = add(problem.solve("peak_torque", duration=duration, start=e_opt), "peak_torque")
            if st.is_success(p_opt.status):
                hi, lo = e_opt.metrics["peak_torque"], p_opt.metrics["peak_torque"]
                for eps in np.linspace(lo, hi, n_eps)[1:-1]:
                    add(problem.solve("energy", duration=duration, eps={"peak_torque": float(eps)}, start=e_opt),
                        "energy|peak_torque")
        add(problem.solve("energy", free_shape=free_shape, start=fastest), "energy (free duration)")
    return flag_pareto(rows)


def flag_pareto(rows: list[dict], keys: Sequence[str] = ("duration", "energy", "peak_torque")) -> list[dict]:
    """Set ``row["pareto"]``: successful and not dominated in ``keys`` by another successful row (in place).

    Dominance is that of :func:`exoopt.optimise.pareto.non_dominated` (equal
    rows do not dominate each other; a row with a NaN objective is never on
    the front). Unsuccessful rows count as NaN: never on the front, never
    dominating. Returns ``rows``.
    """
    table = pd.DataFrame([[r[k] if st.is_success(r["status"]) else math.nan for k in keys] for r in rows],
                         columns=list(keys), dtype=float)
    for r, on_front in zip(rows, non_dominated(table, keys)):
        r["pareto"] = bool(on_front)
    return rows


def sit_to_stand_family(model: TriplePendulum, params: SigmoidParams, window: float, x_cog: float,
                        steepness_bounds: tuple[float, float] = (0.7, 2.0),
                        offset_bounds: tuple[float, float] = (-0.1, 0.1),
                        reach_margin: float = 0.98) -> MotionFamily:
    """Sigmoid sit-to-stand (seed 001 Eqs. 3-5) with duration, steepness and hip phase offset free.

    The reference ``params`` on ``[0, window]`` are rescaled to a duration
    ``T``: every rate becomes ``rate * steepness * window / T``; the knee's
    half-step time ``p3 T / window``, the hip's (lean and extension)
    ``(p / window + offset) T``. Each sigmoid term is then stretched affinely
    (still Eqs. 3-4, with adjusted ``p0, p1, p4, p5, p8``) so that it takes
    its asymptotic start and end values exactly at ``t = 0`` and ``t = T``:
    every shape starts and ends in the same postures; the end velocities are
    small but not zero (``~ amplitude * rate * exp(-rate * T / 2)``). The
    ankle holds the COG at ``x_cog``
    (:func:`~exoopt.motion.balance.ankle_for_cog`); the family's
    constraint ``(M x_cog)^2 <= reach_margin R^2`` keeps the ankle angle
    defined with a margin.

    Parameters
    ----------
    model : TriplePendulum
    params : SigmoidParams
        Reference motion; positive rates (sit-to-stand) or negative (stand-to-sit).
    window : float
        Reference duration [s].
    x_cog : float
        COG position ahead of the ankle [m].
    steepness_bounds, offset_bounds : (float, float)
        Bounds of the steepness factor [-] and of the hip's phase offset
        [fraction of T].
    reach_margin : float
        In (0, 1].
    """
    if not window > 0:
        raise ValueError(f"window must be > 0 s, got {window}")
    if not 0 < reach_margin <= 1:
        raise ValueError(f"reach_margin must be in (0, 1], got {reach_margin}")
    p = params
    c1, c2, c3 = cog_moments(model)

    def stretch(amplitude, rate, centre, duration):
        """(amplitude', offset'): amplitude' sigma(t) + offset' runs from amplitude to 0 on [0, T]."""
        if amplitude == 0.0:
            return 0.0, 0.0
        s0 = sigmoid(0.0 * duration, 1.0, rate, centre)[0]
        s1 = sigmoid(duration, 1.0, rate, centre)[0]
        return amplitude / (s0 - s1), -amplitude * s1 / (s0 - s1)

    def evaluate(u, duration, theta, data):
        steep, offset = theta[0], theta[1]
        symbolic = isinstance(duration, (ca.SX, ca.MX))
        t = _column(u, duration) * duration if symbolic else np.asarray(u) * duration
        scale = steep * window / duration
        knee = (p.p1, p.p2 * scale, p.p3 / window * duration)
        lean = (p.p5, p.p6 * scale, (p.p7 / window + offset) * duration)
        ext = (p.p8, p.p9 * scale, (p.p10 / window + offset) * duration)
        (a1, o1), (a5, o5), (a8, o8) = (stretch(*term, duration) for term in (knee, lean, ext))
        shaped = SigmoidParams(p.p0 + o1, a1, knee[1], knee[2], p.p4 - o5 + o8, a5, lean[1], lean[2],
                               a8, ext[1], ext[2])
        q2, qd2, qdd2 = knee_angle(shaped, t)
        q3, qd3, qdd3 = hip_angle(shaped, t)
        q1 = ankle_for_cog(model, q2, q3, x_cog)
        qd1, qdd1 = ankle_rates(model, q1, q2, q3, qd2, qd3, qdd2, qdd3)
        ops = ca if symbolic else np
        a = c1 + c2 * ops.cos(q2) + c3 * ops.cos(q2 - q3)
        b = c2 * ops.sin(q2) + c3 * ops.sin(q2 - q3)
        reach = [(model.total_mass * x_cog) ** 2 - reach_margin * (a * a + b * b)]
        return [q1, q2, q3], [qd1, qd2, qd3], [qdd1, qdd2, qdd3], reach

    # everything evaluate builds in; the bounds only bound the NLP
    structure = ("sit_to_stand_family", model, params, float(window), float(x_cog), float(reach_margin))
    return MotionFamily(JOINTS, evaluate, ("steepness", "hip_offset"), (1.0, 0.0),
                        (steepness_bounds[0], offset_bounds[0]), (steepness_bounds[1], offset_bounds[1]),
                        structure=structure)
