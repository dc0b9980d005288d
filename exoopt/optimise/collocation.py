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
from exoopt.optimise.reuse import reuse
from exoopt.optimise.timing import _force_parameters, _graph_drive, _symbolic_forces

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


def _collocation_nlp(tree: PlanarTree, drives: tuple, where: tuple, n_intervals: int, objective: str,
                     cog_constrained: bool) -> tuple[ca.Function, tuple]:
    """Build the NLP of :func:`predictive_motion` from its structure (the arguments, its cache key).

    Parameters ``p``: the mesh interval ``h`` [s] and the force components.
    Returns the solver and the ``(kind, drive index or None, size)`` blocks of ``g``.
    """
    n, nodes = tree.n_dof, n_intervals + 1
    h = ca.SX.sym("h")
    forces, force_p = _symbolic_forces(where)
    q1, v1, a1 = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd"))
    per_node = ca.Function("id", [q1, v1, a1, force_p], [ca.vertcat(*inverse_dynamics(
        tree, [q1[i] for i in range(n)], [v1[i] for i in range(n)], [a1[i] for i in range(n)], forces).tau)])
    com_x = ca.Function("com_x", [q1], [center_of_mass(tree, [q1[i] for i in range(n)])[0]])
    Q, V, A = (ca.SX.sym(s, n, nodes) for s in ("Q", "V", "A"))
    tau = per_node.map(nodes)(Q, V, A, ca.repmat(force_p, 1, nodes))
    w = ca.DM.ones(nodes)  # trapezoidal weights / h
    w[[0, -1]] = 0.5
    g = [ca.vec(Q[:, 1:] - Q[:, :-1] - h / 2 * (V[:, 1:] + V[:, :-1])),
         ca.vec(V[:, 1:] - V[:, :-1] - h / 2 * (A[:, 1:] + A[:, :-1]))]
    g_blocks = [("defects", None, 2 * n * n_intervals)]
    cost, z = 0.0, ca.SX.sym("z")
    for j, d in enumerate(drives):
        k = tree.index(d.joint)
        tau_d = d.motor.drive_torque(motor_torque(tau[k, :] / d.count, Q[k, :], d.spring), V[k, :], A[k, :])
        g.append(tau_d.T)
        g_blocks.append(("torque", j, nodes))
        if objective == "torque_squared":
            cost = cost + d.count * ca.dot(h * w, (tau_d**2).T)
        else:
            g += [(z - tau_d).T, (z + tau_d).T]
            g_blocks.append(("nonnegative", None, 2 * nodes))
    if cog_constrained:
        g.append(com_x.map(nodes)(Q).T)
        g_blocks.append(("cog", None, nodes))
    x = [ca.vec(Q), ca.vec(V), ca.vec(A)]
    if objective == "peak_torque":
        cost = z
        x.append(z)
    nlp = {"x": ca.vertcat(*x), "f": cost, "g": ca.vertcat(*g), "p": ca.vertcat(h, force_p)}
    return ca.nlpsol("collocation", "ipopt", nlp, _IPOPT), tuple(g_blocks)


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

    The NLP is built once per worker thread (:func:`~exoopt.optimise.reuse.reuse`)
    for its structure: the tree, the drives without their limits (joints,
    counts, springs, motor constants), where the forces act, ``N``, the
    objective and whether the COG is bounded. The duration and the force
    components are parameters; postures, ranges of motion, limits and the
    COG range are bounds.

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
    _check_drives(tree, drives)
    where, force_values = _force_parameters(forces)
    structure = (tree, tuple(_graph_drive(d) for d in drives), where, int(n_intervals), objective,
                 cog_range is not None)
    solver, g_blocks = reuse("casadi collocation", structure, lambda: _collocation_nlp(*structure))
    lo_q, hi_q = np.full((n, nodes), -np.inf), np.full((n, nodes), np.inf)
    lo_v, hi_v = np.full((n, nodes), -np.inf), np.full((n, nodes), np.inf)
    for name, (lo, hi) in (joint_bounds or {}).items():
        lo_q[tree.index(name)], hi_q[tree.index(name)] = lo, hi
    lo_q[:, 0], hi_q[:, 0], lo_q[:, -1], hi_q[:, -1] = start, start, end, end
    if np.any(lo_q > hi_q):
        raise ValueError("start or end posture lies outside joint_bounds")
    for d in drives:
        k = tree.index(d.joint)
        lo_v[k], hi_v[k] = -d.motor.speed_limit, d.motor.speed_limit
    lo_v[:, [0, -1]] = hi_v[:, [0, -1]] = 0.0
    lbx = [lo_q.ravel(order="F"), lo_v.ravel(order="F"), np.full(n * nodes, -np.inf)]
    ubx = [hi_q.ravel(order="F"), hi_v.ravel(order="F"), np.full(n * nodes, np.inf)]
    if objective == "peak_torque":
        lbx.append([0.0])
        ubx.append([np.inf])
    lbg, ubg = [], []
    for kind, j, size in g_blocks:
        if kind == "torque":
            lo, hi = -drives[j].torque_limit, drives[j].torque_limit
        elif kind == "cog":
            lo, hi = cog_range
        elif kind == "nonnegative":
            lo, hi = 0.0, np.inf
        else:  # "defects"
            lo, hi = 0.0, 0.0
        lbg.append(np.full(size, lo))
        ubg.append(np.full(size, hi))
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
    p = np.concatenate([[duration / n_intervals], force_values])
    sol = solver(x0=x0, lbx=np.concatenate(lbx), ubx=np.concatenate(ubx), lbg=np.concatenate(lbg),
                 ubg=np.concatenate(ubg), p=p)
    seconds = time.perf_counter() - tic
    stats = solver.stats()
    xs = np.asarray(sol["x"]).ravel()
    q, qd, qdd = (xs[i * n * nodes:(i + 1) * n * nodes].reshape(nodes, n) for i in range(3))
    motion = JointMotion(u * duration, q, qd, qdd, tree.names)
    return PredictiveMotion(st.from_ipopt(stats["return_status"]), float(sol["f"]), motion,
                            motion_metrics(tree, motion, drives, forces), seconds, int(stats["iter_count"]))
