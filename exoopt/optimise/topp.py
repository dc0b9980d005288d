"""Fastest motion along a fixed geometric path within the drives' limits (TOPP-RA).

:func:`time_optimal` runs TOPP-RA (toppra) on a path ``q = p(s)`` in joint
space (a sit-to-stand, a squat) given as a :class:`FunctionPath` with exact
derivatives, and finds the fastest rest-to-rest parametrisation ``s(t)``
subject to joint speed, joint acceleration and drive torque (motor current)
limits. Along the path the drive torques are ``a(s) sdd + b(s) sd^2 + c(s)``,
with the coefficients of :func:`~exoopt.optimise.drives.drive_coefficients`
(shared recursive Newton-Euler model, parallel springs in ``c``, rotor
inertia ``n^2 J`` in ``a`` and ``b``). Viscous friction ``f sd`` is not of
this form and is bounded conservatively by the largest path speed the joint
speed limits allow. The result (:class:`TimeOptimal`) records which limit
binds on each stage, and is the fast end of
:func:`exoopt.optimise.timing.timing_front`.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint as tc
from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate
from toppra.interpolator import AbstractGeometricPath
from toppra.parametrizer import ParametrizeConstAccel

from exoopt.dynamics.tree import PlanarTree, PointForce
from exoopt.motion.trajectory import JointMotion
from exoopt.optimise import status as st
from exoopt.optimise.drives import Drive, _check_drives, drive_coefficients, limit_utilisation

__all__ = [
    "FunctionPath",
    "TimeOptimal",
    "time_optimal",
]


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


VERIFY_SAMPLES = 2000  # samples of the resampled motion checked through the dynamics
VERIFY_SLACK = 1e-3  # extra tightening when a limit was exceeded between gridpoints
VERIFY_ROUNDS = 4


def time_optimal(tree: PlanarTree, path: FunctionPath, drives: Sequence[Drive],
                 forces: Sequence[PointForce] = (), n_gridpoints: int = 100,
                 acceleration_limits: Mapping[str, float] | None = None, verify: bool = True) -> TimeOptimal:
    """Fastest rest-to-rest motion along ``path`` within the drives' limits (TOPP-RA).

    Constraints: ``|qd| <= speed_limit`` and ``|drive torque| <= i_max n K
    eta`` for every driven joint, ``|qdd| <= acceleration_limits[joint]`` where
    given; undriven joints are free. Discretisation: toppra's interpolation
    scheme (each constraint holds at both ends of every stage). Between
    gridpoints the motion could exceed a limit by O(stage length^2), so the
    result is verified: resampled at ``VERIFY_SAMPLES`` points and checked
    through the dynamics against the true limits; where it overshoots, the
    limits are tightened by the overshoot (plus ``VERIFY_SLACK``) and TOPP-RA
    is run again, so the returned motion never exceeds a limit on that check.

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
    verify : bool
        Check the resampled result and tighten the limits where it overshoots
        (default); False returns toppra's parametrisation as it is.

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
    scale = 1.0
    for _ in range(VERIFY_ROUNDS if verify else 1):
        result = _parametrise(tree, path, _scaled(drives, scale), forces, grid,
                              {k: v * scale for k, v in acc.items()})
        if result.status != st.OPTIMAL or not verify:
            break
        fine = limit_utilisation(tree, result.motion(VERIFY_SAMPLES), drives, forces, acc)
        worst = max(float(np.max(u)) for u in fine.values())
        if worst <= 1.0:
            if scale < 1.0:
                result = dataclasses.replace(result, reason=f"limits tightened to {scale:.4f} of nominal so that "
                                                            "they hold between gridpoints")
            break
        scale /= worst * (1.0 + VERIFY_SLACK)
    else:
        result = dataclasses.replace(result, status=st.INFEASIBLE,
                                     reason=f"limits still exceeded by {worst - 1:.2%} between gridpoints after "
                                            f"{VERIFY_ROUNDS} tightenings; use more gridpoints")
    return dataclasses.replace(result, solve_seconds=time.perf_counter() - start)


def _scaled(drives: Sequence[Drive], scale: float) -> list[Drive]:
    """The drives with current and speed limits scaled by ``scale`` (<= 1 tightens them)."""
    if scale == 1.0:
        return list(drives)
    return [dataclasses.replace(d, motor=dataclasses.replace(
        d.motor, current_limit=d.motor.current_limit * scale, speed_limit=d.motor.speed_limit * scale))
        for d in drives]


def _parametrise(tree: PlanarTree, path: FunctionPath, drives: Sequence[Drive], forces: Sequence[PointForce],
                 grid: np.ndarray, acc: Mapping[str, float]) -> TimeOptimal:
    """One TOPP-RA solve on ``grid`` with these limits; utilisation reported against them."""
    start = time.perf_counter()
    idx = _check_drives(tree, drives)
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
