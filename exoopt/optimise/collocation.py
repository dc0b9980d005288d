"""Predictive motion by trapezoidal direct collocation (CasADi + Ipopt).

:func:`predictive_motion` leaves the path itself free between a start and an
end posture: joint angles, rates and accelerations at the mesh nodes are the
variables, the drive torques expressions of the shared recursive
Newton-Euler model (inverse-dynamics form, no forward dynamics), with
:class:`~exoopt.optimise.drives.Drive` conventions. Bounded by range of
motion, drive speed and current limits and the COG kept over the feet, it
minimises the integrated squared drive torque or the peak drive torque.
Unlike :mod:`exoopt.optimise.topp` and :mod:`exoopt.optimise.timing`, which
time a given path, it also chooses the path.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from exoopt.actuators.parallel_spring import motor_torque
from exoopt.dynamics.tree import PlanarTree, PointForce, center_of_mass, inverse_dynamics
from exoopt.metrics import peak_abs
from exoopt.motion.trajectory import JointMotion
from exoopt.optimise import status as st
from exoopt.optimise.drives import Drive, _check_drives, _drive_series, motion_metrics

__all__ = [
    "PredictiveMotion",
    "predictive_motion",
]

_IPOPT = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, "ipopt.tol": 1e-8,
          "ipopt.max_iter": 500}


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
                       _IPOPT)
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
