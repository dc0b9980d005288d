"""How fast a motion may run, and which timing is cheapest, for given drives.

Two questions about a motion along a fixed geometric path ``q = p(s)`` in
joint space (a sit-to-stand, a squat):

* **Time-optimal** (:func:`time_optimal`): TOPP-RA (toppra) finds the fastest
  parametrisation ``s(t)`` subject to joint speed, joint acceleration and
  drive torque (motor current) limits. Along the path the dynamics are
  ``tau = a(s) sdd + b(s) sd^2 + c(s)``; the coefficients come from the shared
  recursive Newton-Euler model (:func:`drive_coefficients`: ``c`` = gravity +
  external forces, ``a`` = ``M p'``, ``b`` = ``M p'' + C(p, p') p'``), and each
  drive adds its parallel spring ``k (phi - phi0)`` to ``c`` and its rotor
  inertia ``n^2 J`` to ``a`` and ``b``.
* **Timing as a design variable** (:class:`TimingProblem`): the duration (and
  shape parameters of a motion family, e.g. sigmoid steepness and the hip's
  phase offset) chosen by CasADi/Ipopt to minimise peak drive torque, RMS
  electrical power or supplied energy. Slow motions pay copper losses
  ``R i^2`` for holding the body up; fast ones pay for accelerating it.
  :func:`timing_front` traces the duration / energy / peak-torque trade-off
  with the TOPP-RA solution as its fast end.
* **Predictive motion** (:func:`predictive_motion`): the path itself free
  between a start and an end posture, by trapezoidal direct collocation over
  the same dynamics, bounded by range of motion, speed and current limits and
  the COG kept over the feet, minimising integrated squared drive torque or
  the peak drive torque.

Conventions: joint torques are those of the dynamics model; a :class:`Drive`
may stand for ``count`` identical drives that share a joint torque equally
(``count = 2`` when both legs are lumped into one model, seed 001). The drive
torque is the motor torque referred to the joint, ``tau / count + k (phi -
phi0) + b qd + n^2 J qdd`` (:mod:`exoopt.actuators`); the current limit
bounds it by ``i_max n K eta``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint as tc
from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate
from toppra.interpolator import AbstractGeometricPath
from toppra.parametrizer import ParametrizeConstAccel

from exoopt.actuators.geared_motor import GearedMotor
from exoopt.actuators.parallel_spring import ParallelSpring, motor_torque
from exoopt.dynamics.numeric import inverse_dynamics_samples
from exoopt.dynamics.sit_to_stand import TriplePendulum
from exoopt.dynamics.tree import PlanarTree, PointForce, center_of_mass, inverse_dynamics
from exoopt.metrics import drive_signals, peak_abs, positive_energy, quadrature_weights, rms
from exoopt.motion.sit_to_stand import (JOINTS, SigmoidParams, ankle_for_cog, ankle_rates, cog_moments,
                                        hip_angle, knee_angle, sigmoid)
from exoopt.motion.trajectory import JointMotion
from exoopt.optimise import status as st

__all__ = [
    "Drive",
    "DriveCoefficients",
    "drive_coefficients",
    "FunctionPath",
    "TimeOptimal",
    "time_optimal",
    "limit_utilisation",
    "motion_metrics",
    "MotionFamily",
    "scaled_path",
    "sit_to_stand_family",
    "TimingDesign",
    "TimingProblem",
    "timing_front",
    "flag_pareto",
    "TIMING_OBJECTIVES",
    "PredictiveMotion",
    "predictive_motion",
]

#: Objectives of :class:`TimingProblem`.
TIMING_OBJECTIVES = ("duration", "peak_torque", "rms_power", "energy")


@dataclass(frozen=True)
class Drive:
    """The drive(s) moving one joint of the model.

    Parameters
    ----------
    joint : str
        Coordinate name in the tree.
    motor : GearedMotor
    spring : ParallelSpring or None
        Parallel spring of each drive; None for a rigid drive.
    count : int
        Number of identical drives sharing the joint torque equally (2 when
        both legs are lumped into one model).
    """

    joint: str
    motor: GearedMotor
    spring: ParallelSpring | None = None
    count: int = 1

    def __post_init__(self) -> None:
        if isinstance(self.count, bool) or int(self.count) != self.count or self.count < 1:
            raise ValueError(f"Drive({self.joint!r}).count must be an integer >= 1, got {self.count!r}")

    @property
    def torque_limit(self) -> float:
        """Largest drive torque magnitude, from the current limit [N m]."""
        return self.motor.max_joint_torque


def _check_drives(tree: PlanarTree, drives: Sequence[Drive]) -> list[int]:
    if not drives:
        raise ValueError("at least one Drive is needed")
    idx = [tree.index(d.joint) for d in drives]
    if len(set(idx)) != len(idx):
        raise ValueError(f"one Drive per joint, got joints {[d.joint for d in drives]}")
    return idx


@dataclass(frozen=True)
class DriveCoefficients:
    """Drive torques along a path: ``a sdd + b sd^2 + c + f sd``, each (K, D) [N m / path units].

    ``f`` is the viscous-friction term ``b_visc p'(s)`` (linear in ``sd``).
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    f: np.ndarray


def drive_coefficients(tree: PlanarTree, drives: Sequence[Drive], q: np.ndarray, qs: np.ndarray,
                       qss: np.ndarray, forces: Sequence[PointForce] = ()) -> DriveCoefficients:
    """Second-order form of every drive torque along a path, from the shared dynamics.

    Parameters
    ----------
    tree : PlanarTree
    drives : sequence of Drive
    q, qs, qss : ndarray (K, n)
        Path ``p(s)`` and its first two derivatives with respect to ``s``.
    forces : sequence of PointForce
        External forces with constant components (e.g. the crutch force).

    Returns
    -------
    DriveCoefficients
        ``c = G + external + k (phi - phi0)``, ``a = M p' + n^2 J p'``,
        ``b = M p'' + C(p, p') p' + n^2 J p''`` (joint terms divided by
        ``Drive.count``), ``f = b_visc p'``.
    """
    idx = _check_drives(tree, drives)
    zero = np.zeros_like(q)
    c_all = inverse_dynamics_samples(tree, q, zero, zero, forces)
    a_all = inverse_dynamics_samples(tree, q, zero, qs, gravity=0.0)
    b_all = inverse_dynamics_samples(tree, q, qs, qss, gravity=0.0)
    a, b, c, f = (np.empty((q.shape[0], len(drives))) for _ in range(4))
    for j, (d, k) in enumerate(zip(drives, idx)):
        rotor = d.motor.gear_ratio**2 * d.motor.rotor_inertia
        a[:, j] = a_all[:, k] / d.count + rotor * qs[:, k]
        b[:, j] = b_all[:, k] / d.count + rotor * qss[:, k]
        c[:, j] = motor_torque(c_all[:, k] / d.count, q[:, k], d.spring)
        f[:, j] = d.motor.viscous_friction * qs[:, k]
    return DriveCoefficients(a, b, c, f)


class FunctionPath(AbstractGeometricPath):
    """A toppra geometric path evaluated by a function with exact derivatives.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(s) -> (q, qs, qss)`` for ``s`` of shape (K,), each (K, n):
        the path and its first and second derivative with respect to ``s``.
    interval : tuple of float
        ``(s_start, s_end)``.
    names : tuple of str
        Joint names (column order).
    """

    def __init__(self, evaluate: Callable, interval: tuple[float, float], names: Sequence[str]):
        s0, s1 = (float(v) for v in interval)
        if not s1 > s0:
            raise ValueError(f"path interval must be increasing, got {interval}")
        self._evaluate = evaluate
        self._interval = np.array([s0, s1])
        self.names = tuple(names)

    @property
    def dof(self) -> int:
        return len(self.names)

    @property
    def path_interval(self) -> np.ndarray:
        return self._interval

    def samples(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q, qs, qss)`` at path positions ``s`` (K,), each (K, n)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        return tuple(np.asarray(v, dtype=float).reshape(s.size, self.dof) for v in self._evaluate(s))

    def __call__(self, path_positions, order: int = 0) -> np.ndarray:
        if order not in (0, 1, 2):
            raise ValueError(f"order must be 0, 1 or 2, got {order}")
        scalar = np.ndim(path_positions) == 0
        out = self.samples(path_positions)[order]
        return out[0] if scalar else out


class _DriveTorqueConstraint(tc.LinearConstraint):
    """|drive torque| <= current-limit torque, vectorised over the gridpoints.

    Viscous friction ``f sd`` is not of TOPP-RA's second-order form; it is
    bounded conservatively by ``|f| sd_max(s)``, with ``sd_max`` the largest
    path speed the joint speed limits allow, and taken off the torque limit.
    """

    def __init__(self, tree, drives, forces, speed_bound):
        super().__init__()
        self.tree, self.drives, self.forces = tree, tuple(drives), tuple(forces)
        self.dof = tree.n_dof
        self.speed_bound = speed_bound
        self.limits = np.array([d.torque_limit for d in drives])
        self.set_discretization_type(tc.DiscretizationType.Interpolation)
        self.identical = False
        self._format_string = "    Drive torque limits: " + ", ".join(
            f"{d.joint} {lim:.1f} N m" for d, lim in zip(drives, self.limits)) + "\n"

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        q, qs, qss = path.samples(gridpoints)
        co = drive_coefficients(self.tree, self.drives, q, qs, qss, self.forces)
        n_d = len(self.drives)
        friction = np.abs(co.f) * self.speed_bound(qs)[:, None] if np.any(co.f) else np.zeros_like(co.c)
        margin = self.limits[None, :] - friction
        F = np.broadcast_to(np.vstack([np.eye(n_d), -np.eye(n_d)]), (len(gridpoints), 2 * n_d, n_d)).copy()
        g = np.hstack([margin, margin])
        return canlinear_colloc_to_interpolate(co.a, co.b, co.c, F, g, None, None, gridpoints)


def _drive_series(tree: PlanarTree, motion: JointMotion, drives: Sequence[Drive],
                  forces: Sequence[PointForce]) -> list[tuple]:
    """Per drive: (drive, joint index, drive torque, current, electrical power), each (N,)."""
    if tuple(motion.names) != tree.names:
        raise ValueError(f"motion columns {motion.names} must be the tree coordinates {tree.names}")
    idx = _check_drives(tree, drives)
    tau = inverse_dynamics_samples(tree, motion.q, motion.qd, motion.qdd, forces)
    out = []
    for d, k in zip(drives, idx):
        phi, qd, qdd = motion.q[:, k], motion.qd[:, k], motion.qdd[:, k]
        out.append((d, k, *drive_signals(motor_torque(tau[:, k] / d.count, phi, d.spring), qd, qdd, d.motor)))
    return out


def limit_utilisation(tree: PlanarTree, motion: JointMotion, drives: Sequence[Drive],
                      forces: Sequence[PointForce] = (),
                      acceleration_limits: Mapping[str, float] | None = None) -> dict[str, np.ndarray]:
    """Each limit's utilisation along a motion, checked through the dynamics model.

    Parameters
    ----------
    tree : PlanarTree
    motion : JointMotion
        Columns in tree order (``motion.names == tree.names``).
    drives : sequence of Drive
    forces : sequence of PointForce
    acceleration_limits : mapping joint -> limit [rad/s^2], optional

    Returns
    -------
    dict of str -> ndarray (N,)
        ``"current:<joint>"`` = |drive current| / current limit,
        ``"speed:<joint>"`` = |qd| / speed limit, ``"acceleration:<joint>"``
        = |qdd| / limit; 1 means at the limit.
    """
    out = {}
    for d, k, _, current, _ in _drive_series(tree, motion, drives, forces):
        out[f"current:{d.joint}"] = np.abs(current) / d.motor.current_limit
        out[f"speed:{d.joint}"] = np.abs(motion.qd[:, k]) / d.motor.speed_limit
    for name, lim in (acceleration_limits or {}).items():
        out[f"acceleration:{name}"] = np.abs(motion.qdd[:, tree.index(name)]) / lim
    return out


@dataclass(frozen=True)
class TimeOptimal:
    """Result of :func:`time_optimal`.

    Attributes
    ----------
    status : str
        ``"optimal"`` or ``"infeasible"`` (:mod:`exoopt.optimise.status`).
    reason : str
        Why it is infeasible ("" otherwise).
    duration : float
        Fastest feasible duration [s] (``inf`` if infeasible).
    gridpoints : ndarray (K,)
        Path positions of the TOPP-RA stages.
    sd : ndarray (K,)
        Path speed at the gridpoints [1/s] (NaN if infeasible).
    sdd : ndarray (K-1,)
        Constant path acceleration on each stage [1/s^2].
    t : ndarray (K,)
        Time at the gridpoints [s].
    binding : tuple of str, length K-1
        Most utilised limit on each stage (``"current:knee"``, ``"speed:hip"``, ...).
    utilisation : dict of str -> ndarray (K-1,)
        Every limit's utilisation at the start of each stage (1 = at the limit).
    solve_seconds : float
        Wall time of the TOPP-RA solve (constraint set-up included) [s].
    """

    status: str
    reason: str
    duration: float
    gridpoints: np.ndarray
    sd: np.ndarray
    sdd: np.ndarray
    t: np.ndarray
    binding: tuple
    utilisation: dict
    solve_seconds: float
    path: FunctionPath = field(repr=False)

    def motion(self, n_samples: int = 200) -> JointMotion:
        """The time-optimal motion resampled uniformly in time (constant ``sdd`` per stage).

        Parameters
        ----------
        n_samples : int
            Samples over ``[0, duration]``, both ends included, >= 2.
        """
        if self.status != st.OPTIMAL:
            raise ValueError(f"no time-optimal motion: {self.reason}")
        if n_samples < 2:
            raise ValueError(f"n_samples must be >= 2, got {n_samples}")
        traj = ParametrizeConstAccel(self.path, self.gridpoints, self.sd)
        t = np.linspace(0.0, traj.duration, int(n_samples))
        return JointMotion(t, traj(t, 0), traj(t, 1), traj(t, 2), self.path.names)

    def binding_fractions(self) -> dict[str, float]:
        """Share of the path (by path length) on which each limit binds."""
        ds = np.diff(self.gridpoints)
        total = float(ds.sum())
        out: dict[str, float] = {}
        for name, w in zip(self.binding, ds):
            out[name] = out.get(name, 0.0) + float(w) / total
        return out


def _speed_bound(drives, idx):
    v = np.array([d.motor.speed_limit for d in drives])

    def bound(qs):
        with np.errstate(divide="ignore"):
            return np.min(v[None, :] / np.abs(qs[:, idx]), axis=1)
    return bound


def time_optimal(tree: PlanarTree, path: FunctionPath, drives: Sequence[Drive],
                 forces: Sequence[PointForce] = (), n_gridpoints: int = 100,
                 acceleration_limits: Mapping[str, float] | None = None) -> TimeOptimal:
    """Fastest rest-to-rest motion along ``path`` within the drives' limits (TOPP-RA).

    Constraints: ``|qd| <= speed_limit`` and ``|drive torque| <= i_max n K
    eta`` for every driven joint, ``|qdd| <= acceleration_limits[joint]`` where
    given; undriven joints are free. Discretisation: toppra's interpolation
    scheme (each constraint holds at both ends of every stage); between
    gridpoints the resampled motion can exceed a limit by O(stage length^2)
    (:func:`limit_utilisation` measures it).

    Parameters
    ----------
    tree : PlanarTree
    path : FunctionPath
        Joint columns in tree order.
    drives : sequence of Drive
        A drive with viscous friction needs a finite speed limit (the
        friction torque is bounded conservatively, see above).
    forces : sequence of PointForce
        External forces with constant components (e.g. a crutch force).
    n_gridpoints : int
        Number of TOPP-RA gridpoints (stages + 1), >= 2.
    acceleration_limits : mapping joint name -> limit [rad/s^2], optional

    Returns
    -------
    TimeOptimal
        ``status = "infeasible"`` with the reason if no parametrisation
        exists, e.g. because a drive cannot even hold a posture of the path.
    """
    if path.names != tree.names:
        raise ValueError(f"path columns {path.names} must be the tree coordinates {tree.names}")
    if isinstance(n_gridpoints, bool) or int(n_gridpoints) != n_gridpoints or n_gridpoints < 2:
        raise ValueError(f"n_gridpoints must be an integer >= 2, got {n_gridpoints!r}")
    idx = _check_drives(tree, drives)
    for d in drives:
        if d.motor.viscous_friction > 0 and not math.isfinite(d.motor.speed_limit):
            raise ValueError(f"drive {d.joint!r}: viscous friction needs a finite speed limit "
                             "(TOPP-RA bounds the friction torque by b * speed_limit)")
    acc = dict(acceleration_limits or {})
    for name, lim in acc.items():
        tree.index(name)
        if not lim > 0:
            raise ValueError(f"acceleration limit of {name!r} must be > 0 rad/s^2, got {lim}")
    start = time.perf_counter()
    grid = np.linspace(*path.path_interval, int(n_gridpoints))
    vlim = np.full((tree.n_dof, 2), [-np.inf, np.inf])
    for d, k in zip(drives, idx):
        vlim[k] = (-d.motor.speed_limit, d.motor.speed_limit)
    constraints = [tc.JointVelocityConstraint(vlim),
                   _DriveTorqueConstraint(tree, drives, forces, _speed_bound(drives, idx))]
    if acc:
        alim = np.full((tree.n_dof, 2), [-np.inf, np.inf])
        for name, lim in acc.items():
            alim[tree.index(name)] = (-lim, lim)
        constraints.append(tc.JointAccelerationConstraint(alim, tc.DiscretizationType.Interpolation))
    solver = toppra.algorithm.TOPPRA(constraints, path, gridpoints=grid, solver_wrapper="seidel")
    sdd, sd, _ = solver.compute_parameterization(0.0, 0.0)
    seconds = time.perf_counter() - start
    stages = len(grid) - 1
    if sd is None or np.any(~np.isfinite(sd)):
        return TimeOptimal(st.INFEASIBLE, _infeasibility_reason(tree, path, drives, forces, grid), math.inf,
                           grid, np.full(len(grid), np.nan), np.full(stages, np.nan), np.full(len(grid), np.nan),
                           (), {}, seconds, path)
    sd = np.maximum(np.asarray(sd, dtype=float), 0.0)
    sdd = np.asarray(sdd, dtype=float)
    dt = 2.0 * np.diff(grid) / (sd[:-1] + sd[1:])
    t = np.concatenate([[0.0], np.cumsum(dt)])
    q, qs, qss = path.samples(grid[:-1])
    at_stage = JointMotion(t[:-1], q, qs * sd[:-1, None], qs * sdd[:, None] + qss * sd[:-1, None] ** 2, path.names)
    util = limit_utilisation(tree, at_stage, drives, forces, acc)
    names = list(util)
    table = np.column_stack([util[n] for n in names])
    binding = tuple(names[i] for i in np.argmax(table, axis=1))
    return TimeOptimal(st.OPTIMAL, "", float(t[-1]), grid, sd, sdd, t, binding, util, seconds, path)


def _infeasibility_reason(tree, path, drives, forces, grid) -> str:
    q, qs, qss = path.samples(grid)
    co = drive_coefficients(tree, drives, q, qs, qss, forces)
    for j, d in enumerate(drives):
        i = int(np.argmax(np.abs(co.c[:, j])))
        if abs(co.c[i, j]) > d.torque_limit:
            return (f"drive {d.joint!r} cannot hold the posture at s = {grid[i]:.3f}: static drive torque "
                    f"{abs(co.c[i, j]):.1f} N m > {d.torque_limit:.1f} N m (current limit "
                    f"{d.motor.current_limit:g} A), at any speed")
    return "TOPP-RA found no controllable path parametrisation"


def motion_metrics(tree: PlanarTree, motion: JointMotion, drives: Sequence[Drive],
                   forces: Sequence[PointForce] = (), recuperation: bool = False) -> dict[str, float]:
    """Duration, torque, power and energy of all drives along a sampled motion.

    Parameters
    ----------
    tree : PlanarTree
    motion : JointMotion
        Columns in tree order; trapezoidal quadrature over its samples.
    drives : sequence of Drive
    forces : sequence of PointForce
    recuperation : bool
        Count regenerated (negative) power as returned energy.

    Returns
    -------
    dict
        ``duration`` [s]; ``peak_torque`` = max over drives of the peak drive
        torque [N m]; ``rms_power`` = RMS of the total electrical power of all
        ``count`` drives [W]; ``energy`` = energy drawn by all drives (each
        drive's positive power integrated, seed 001 Eqs. 12-13) [J];
        ``peak_current`` [A]; ``current_margin`` [A] and ``speed_margin``
        [rad/s] = smallest over drives; ``peak_torque_<joint>`` [N m].
    """
    w = quadrature_weights(motion.t)
    total_power = np.zeros(len(motion.t))
    out = {"duration": float(motion.t[-1] - motion.t[0]), "energy": 0.0}
    peaks, currents, c_margin, s_margin = [], [], [], []
    for d, k, tau_drive, current, power in _drive_series(tree, motion, drives, forces):
        qd = motion.qd[:, k]
        total_power += d.count * power
        out["energy"] += d.count * positive_energy(power, w, recuperation)
        peaks.append(peak_abs(tau_drive))
        currents.append(peak_abs(current))
        c_margin.append(d.motor.current_limit - peak_abs(current))
        s_margin.append(d.motor.speed_limit - peak_abs(qd))
        out[f"peak_torque_{d.joint}"] = float(peak_abs(tau_drive))
    out.update(peak_torque=float(max(peaks)), rms_power=float(rms(total_power, w)),
               peak_current=float(max(currents)), current_margin=float(min(c_margin)),
               speed_margin=float(min(s_margin)))
    return out


@dataclass(frozen=True)
class MotionFamily:
    """Joint motions over a normalised phase ``u in [0, 1]``, a duration ``T`` and shape parameters.

    Parameters
    ----------
    names : tuple of str
        Joint names, in tree order.
    evaluate : callable
        ``evaluate(u, T, theta) -> (q, qd, qdd, g)``: ``u`` ndarray (N,);
        ``T`` float or CasADi scalar [s]; ``theta`` ndarray or CasADi vector
        (len(theta_names)). Returns lists of ``n`` joint columns (ndarray (N,)
        for numeric input, CasADi (N, 1) otherwise) [rad, rad/s, rad/s^2] and
        a list ``g`` of expressions that must be <= 0 (feasibility of the shape).
    theta_names : tuple of str
        Shape parameter names (may be empty).
    theta_start, theta_lower, theta_upper : tuple of float
        Start point and bounds of the shape parameters.
    """

    names: tuple
    evaluate: Callable
    theta_names: tuple = ()
    theta_start: tuple = ()
    theta_lower: tuple = ()
    theta_upper: tuple = ()

    def __post_init__(self) -> None:
        n = len(self.theta_names)
        for name in ("theta_start", "theta_lower", "theta_upper"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"MotionFamily.{name} must have {n} values (one per theta_names)")
        if any(lo > hi for lo, hi in zip(self.theta_lower, self.theta_upper)):
            raise ValueError("MotionFamily: theta_lower must not exceed theta_upper")

    def motion(self, u: np.ndarray, duration: float, theta=()) -> JointMotion:
        """Numeric motion on phase grid ``u`` (N,) for a given duration [s] and shape."""
        q, qd, qdd, _ = self.evaluate(u, float(duration), np.asarray(theta, dtype=float))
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
    ``qdd = L^2 p''/T^2`` with ``L = s1 - s0``.
    """
    s0, s1 = path.path_interval
    span = float(s1 - s0)

    def evaluate(u, duration, theta):
        q, qs, qss = path.samples(s0 + span * np.asarray(u, dtype=float))
        cols = []
        for k in range(path.dof):
            cols.append((_column(q[:, k], duration), _column(span * qs[:, k], duration) / duration,
                         _column(span**2 * qss[:, k], duration) / duration**2))
        return [c[0] for c in cols], [c[1] for c in cols], [c[2] for c in cols], []
    return MotionFamily(path.names, evaluate)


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
        if isinstance(n_samples, bool) or int(n_samples) != n_samples or n_samples < 3:
            raise ValueError(f"n_samples must be an integer >= 3, got {n_samples!r}")
        lo, hi = (float(v) for v in duration_bounds)
        if not 0 < lo <= hi:
            raise ValueError(f"duration_bounds must satisfy 0 < lower <= upper, got {duration_bounds}")
        self.tree, self.family, self.drives = tree, family, tuple(drives)
        self.idx = _check_drives(tree, self.drives)
        self.forces, self.recuperation = tuple(forces), bool(recuperation)
        self.u = np.linspace(0.0, 1.0, int(n_samples))
        self.w_u = quadrature_weights(self.u)
        self.duration_bounds = (lo, hi)
        self._cache: dict = {}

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

    def _build(self, objective: str, eps_keys: tuple, free_shape: bool):
        key = (objective, eps_keys, free_shape)
        if key in self._cache:
            return self._cache[key]
        n_theta = len(self.family.theta_names)
        T = ca.SX.sym("T")
        theta = ca.SX.sym("theta", n_theta) if free_shape else ca.SX.sym("theta_fixed", n_theta)
        q, qd, qdd, g_family = self.family.evaluate(self.u, T, theta)
        tau = inverse_dynamics(self.tree, q, qd, qdd, self.forces).tau
        w = ca.DM(self.w_u)
        n = len(self.u)
        needs = {objective, *eps_keys}
        x_parts, lbx, ubx = [T], [self.duration_bounds[0]], [self.duration_bounds[1]]
        if free_shape:
            x_parts.append(theta)
            lbx += list(self.family.theta_lower)
            ubx += list(self.family.theta_upper)
        g, lbg, ubg = [], [], []
        z = ca.SX.sym("z") if "peak_torque" in needs else None
        if z is not None:
            x_parts.append(z)
            lbx.append(0.0)
            ubx.append(ca.inf)
        total_power = 0.0
        energy = 0.0
        for d, k in zip(self.drives, self.idx):
            tau_m = motor_torque(tau[k] / d.count, q[k], d.spring)
            tau_drive, _, power = drive_signals(tau_m, qd[k], qdd[k], d.motor)
            g.append(tau_drive)
            lbg += [-d.torque_limit] * n
            ubg += [d.torque_limit] * n
            g.append(qd[k])
            lbg += [-d.motor.speed_limit] * n
            ubg += [d.motor.speed_limit] * n
            if z is not None:
                g += [z - tau_drive, z + tau_drive]
                lbg += [0.0] * 2 * n
                ubg += [ca.inf] * 2 * n
            total_power = total_power + d.count * power
            if "energy" in needs:
                if self.recuperation:
                    energy = energy + d.count * T * ca.dot(w, power)
                else:
                    e = ca.SX.sym(f"e_{d.joint}", n)
                    x_parts.append(e)
                    lbx += [0.0] * n
                    ubx += [ca.inf] * n
                    g.append(e - power)
                    lbg += [0.0] * n
                    ubg += [ca.inf] * n
                    energy = energy + d.count * T * ca.dot(w, e)
        for expr in g_family:
            g.append(expr)
            lbg += [-ca.inf] * expr.numel()
            ubg += [0.0] * expr.numel()
        values = {
            "duration": T,
            "peak_torque": z,
            "rms_power": ca.sqrt(ca.dot(w, total_power**2) / float(np.sum(self.w_u))),
            "energy": energy,
        }
        p = ca.SX.sym("p", len(eps_keys))
        for i, name in enumerate(eps_keys):
            g.append(values[name] - p[i])
            lbg.append(-ca.inf)
            ubg.append(0.0)
        params = ca.vertcat(p, theta) if not free_shape else p
        nlp = {"x": ca.vertcat(*x_parts), "f": values[objective], "g": ca.vertcat(*g), "p": params}
        solver = ca.nlpsol(f"timing_{objective}", "ipopt", nlp, _IPOPT)
        built = (solver, np.array(lbx, dtype=float), np.array(ubx, dtype=float), np.array(lbg, dtype=float),
                 np.array(ubg, dtype=float), n_theta, z is not None)
        self._cache[key] = built
        return built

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
        solver, lbx, ubx, lbg, ubg, n_theta, has_z = self._build(objective, keys, free_shape)
        lbx, ubx = lbx.copy(), ubx.copy()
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
        if has_z:
            x0[pos] = max(peak_abs(row[2]) for row in series)
            pos += 1
        if len(x0) > pos:
            x0[pos:] = np.concatenate([np.maximum(row[4], 0.0) for row in series])
        p = np.array([eps[k] for k in keys], dtype=float)
        if not free_shape:
            p = np.concatenate([p, th])
        tic = time.perf_counter()
        sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=p)
        seconds = time.perf_counter() - tic
        status = st.from_ipopt(solver.stats()["return_status"])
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
    """Set ``row["pareto"]``: successful and not dominated in ``keys`` by another successful row (in place)."""
    ok = [r for r in rows if st.is_success(r["status"])]
    for r in rows:
        r["pareto"] = st.is_success(r["status"]) and not any(
            all(o[k] <= r[k] for k in keys) and any(o[k] < r[k] for k in keys) for o in ok if o is not r)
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
    (:func:`~exoopt.motion.sit_to_stand.ankle_for_cog`); the family's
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

    def evaluate(u, duration, theta):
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

    return MotionFamily(JOINTS, evaluate, ("steepness", "hip_offset"), (1.0, 0.0),
                        (steepness_bounds[0], offset_bounds[0]), (steepness_bounds[1], offset_bounds[1]))


@dataclass(frozen=True)
class PredictiveMotion:
    """Result of :func:`predictive_motion`.

    Attributes
    ----------
    status : str
        :mod:`exoopt.optimise.status` vocabulary.
    objective : float
        Optimal objective: ``torque_squared`` [N^2 m^2 s] or ``peak_torque`` [N m].
    motion : JointMotion
        The optimal motion at the mesh nodes (``n_intervals + 1`` samples).
    metrics : dict
        :func:`motion_metrics` of ``motion`` (trapezoidal quadrature over the nodes).
    solve_seconds : float
        Ipopt wall time [s].
    iterations : int
        Ipopt iterations.
    """

    status: str
    objective: float
    motion: JointMotion
    metrics: dict
    solve_seconds: float
    iterations: int


def predictive_motion(tree: PlanarTree, drives: Sequence[Drive], start: Sequence[float], end: Sequence[float],
                      duration: float, n_intervals: int = 50, forces: Sequence[PointForce] = (),
                      objective: str = "torque_squared",
                      joint_bounds: Mapping[str, tuple[float, float]] | None = None,
                      cog_range: tuple[float, float] | None = None) -> PredictiveMotion:
    """Predictive rest-to-rest motion by trapezoidal direct collocation (CasADi + Ipopt).

    Variables at the ``N + 1`` mesh nodes: joint angles ``q``, rates ``qd`` and
    accelerations ``qdd`` (the inverse-dynamics form: torques are expressions
    of the shared Newton-Euler model, no forward dynamics). Trapezoidal
    defects ``q_{k+1} - q_k = h (qd_k + qd_{k+1}) / 2`` and likewise for
    ``qd``; boundary conditions ``q = start`` / ``end`` and ``qd = 0`` at both
    ends; path constraints: ``joint_bounds`` (range of motion), drive speed and
    current limits at every node, the whole-body COG's horizontal position in
    ``cog_range`` (kept over the feet). The start guess is the quintic
    rest-to-rest motion (seed 000).

    Parameters
    ----------
    tree : PlanarTree
    drives : sequence of Drive
        Joints without a drive are free (e.g. a feet-fixed ankle, whose torque
        the floor provides).
    start, end : sequence of float
        Postures in tree order [rad].
    duration : float
        Movement time [s], > 0.
    n_intervals : int
        Mesh intervals N, >= 2.
    forces : sequence of PointForce
        External forces with constant components.
    objective : {"torque_squared", "peak_torque"}
        ``sum_d count_d int tau_drive_d^2 dt`` [N^2 m^2 s] (copper losses are
        ``R / (n K)^2`` times it) or the largest drive torque (epigraph).
    joint_bounds : mapping joint -> (lower, upper) [rad], optional
    cog_range : (float, float), optional
        Admissible horizontal COG position [m] in the tree's frame.

    Returns
    -------
    PredictiveMotion
    """
    if objective not in ("torque_squared", "peak_torque"):
        raise ValueError(f"objective must be 'torque_squared' or 'peak_torque', got {objective!r}")
    if isinstance(n_intervals, bool) or int(n_intervals) != n_intervals or n_intervals < 2:
        raise ValueError(f"n_intervals must be an integer >= 2, got {n_intervals!r}")
    if not duration > 0:
        raise ValueError(f"duration must be > 0 s, got {duration}")
    n, nodes = tree.n_dof, int(n_intervals) + 1
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    if start.shape != (n,) or end.shape != (n,):
        raise ValueError(f"start and end must have {n} angles {tree.names}")
    idx = _check_drives(tree, drives)
    h = duration / n_intervals
    q1, v1, a1 = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd"))
    per_node = ca.Function("id", [q1, v1, a1], [ca.vertcat(*inverse_dynamics(
        tree, [q1[i] for i in range(n)], [v1[i] for i in range(n)], [a1[i] for i in range(n)], forces).tau)])
    com_x = ca.Function("com_x", [q1], [center_of_mass(tree, [q1[i] for i in range(n)])[0]])
    Q, V, A = (ca.SX.sym(s, n, nodes) for s in ("Q", "V", "A"))
    tau = per_node.map(nodes)(Q, V, A)
    w = np.full(nodes, h)
    w[[0, -1]] = h / 2
    g = [ca.vec(Q[:, 1:] - Q[:, :-1] - h / 2 * (V[:, 1:] + V[:, :-1])),
         ca.vec(V[:, 1:] - V[:, :-1] - h / 2 * (A[:, 1:] + A[:, :-1]))]
    lbg, ubg = [0.0] * 2 * n * n_intervals, [0.0] * 2 * n * n_intervals
    lo_q, hi_q = np.full((n, nodes), -np.inf), np.full((n, nodes), np.inf)
    lo_v, hi_v = np.full((n, nodes), -np.inf), np.full((n, nodes), np.inf)
    for name, (lo, hi) in (joint_bounds or {}).items():
        lo_q[tree.index(name)], hi_q[tree.index(name)] = lo, hi
    lo_q[:, 0], hi_q[:, 0], lo_q[:, -1], hi_q[:, -1] = start, start, end, end
    if np.any(lo_q > hi_q):
        raise ValueError("start or end posture lies outside joint_bounds")
    cost, z = 0.0, ca.SX.sym("z")
    for d, k in zip(drives, idx):
        tau_d = d.motor.drive_torque(motor_torque(tau[k, :] / d.count, Q[k, :], d.spring), V[k, :], A[k, :])
        lo_v[k], hi_v[k] = -d.motor.speed_limit, d.motor.speed_limit
        g.append(tau_d.T)
        lbg += [-d.torque_limit] * nodes
        ubg += [d.torque_limit] * nodes
        if objective == "torque_squared":
            cost = cost + d.count * ca.dot(ca.DM(w), (tau_d**2).T)
        else:
            g += [(z - tau_d).T, (z + tau_d).T]
            lbg += [0.0] * 2 * nodes
            ubg += [ca.inf] * 2 * nodes
    lo_v[:, [0, -1]] = hi_v[:, [0, -1]] = 0.0
    if cog_range is not None:
        g.append(com_x.map(nodes)(Q).T)
        lbg += [cog_range[0]] * nodes
        ubg += [cog_range[1]] * nodes
    x = [ca.vec(Q), ca.vec(V), ca.vec(A)]
    lbx = [lo_q.ravel(order="F"), lo_v.ravel(order="F"), np.full(n * nodes, -np.inf)]
    ubx = [hi_q.ravel(order="F"), hi_v.ravel(order="F"), np.full(n * nodes, np.inf)]
    if objective == "peak_torque":
        cost = z
        x.append(z)
        lbx.append([0.0])
        ubx.append([np.inf])
    solver = ca.nlpsol("collocation", "ipopt", {"x": ca.vertcat(*x), "f": cost, "g": ca.vertcat(*g)},
                       {**_IPOPT, "ipopt.tol": 1e-8})
    # start guess: seed 000's quintic rest-to-rest motion
    u = np.linspace(0.0, 1.0, nodes)
    blend = np.array([10 * u**3 - 15 * u**4 + 6 * u**5, (30 * u**2 - 60 * u**3 + 30 * u**4) / duration,
                      (60 * u - 180 * u**2 + 120 * u**3) / duration**2])
    delta = (end - start)[:, None]
    guess = [start[:, None] + delta * blend[0], delta * blend[1], delta * blend[2]]
    x0 = [gv.ravel(order="F") for gv in guess]
    if objective == "peak_torque":  # the guess's peak drive torque starts the epigraph feasible
        guess_motion = JointMotion(u * duration, *(gv.T for gv in guess), tree.names)
        x0.append([max(peak_abs(row[2]) for row in _drive_series(tree, guess_motion, drives, forces))])
    x0 = np.concatenate(x0)
    tic = time.perf_counter()
    sol = solver(x0=x0, lbx=np.concatenate(lbx), ubx=np.concatenate(ubx), lbg=np.array(lbg), ubg=np.array(ubg))
    seconds = time.perf_counter() - tic
    stats = solver.stats()
    xs = np.asarray(sol["x"]).ravel()
    q, qd, qdd = (xs[i * n * nodes:(i + 1) * n * nodes].reshape(nodes, n) for i in range(3))
    motion = JointMotion(u * duration, q, qd, qdd, tree.names)
    return PredictiveMotion(st.from_ipopt(stats["return_status"]), float(sol["f"]), motion,
                            motion_metrics(tree, motion, drives, forces), seconds, int(stats["iter_count"]))
