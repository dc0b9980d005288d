"""CasADi functions of a :class:`~exoopt.dynamics.tree.PlanarTree`.

Everything here is generated from the one recursion in
:mod:`exoopt.dynamics.tree` evaluated on ``SX`` symbols, so optimisers get exact
derivatives of exactly the model the numeric path evaluates.

Equation of motion: ``tau = M(q) qdd + C(q, qd) qd + G(q)`` (``M`` symmetric
positive definite, ``G = dV/dq``), all in the joint coordinates of the tree.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from .tree import PlanarTree, center_of_mass, energy, inverse_dynamics


def _sx_list(v: ca.SX) -> list:
    return [v[i] for i in range(v.shape[0])]


@dataclass(frozen=True)
class SymbolicDynamics:
    """Compiled-once CasADi functions of a tree (n = n_dof).

    Attributes
    ----------
    inverse : casadi.Function
        ``(q, qd, qdd) -> tau``, each (n, 1).
    mass_matrix : casadi.Function
        ``q -> M`` (n, n) [kg m^2 / kg m / kg].
    bias : casadi.Function
        ``(q, qd) -> C(q, qd) qd + G(q)`` (n, 1).
    gravity : casadi.Function
        ``q -> G`` (n, 1).
    coriolis : casadi.Function
        ``(q, qd) -> C`` (n, n), Christoffel symbols of the first kind, so that
        ``Mdot - 2 C`` is skew-symmetric.
    forward : casadi.Function
        ``(q, qd, tau) -> qdd`` (n, 1).
    energy : casadi.Function
        ``(q, qd) -> (T, V)`` [J].
    com : casadi.Function
        ``q -> (x, y)`` whole-body COM [m].
    """

    tree: PlanarTree
    inverse: ca.Function
    mass_matrix: ca.Function
    bias: ca.Function
    gravity: ca.Function
    coriolis: ca.Function
    forward: ca.Function
    energy: ca.Function
    com: ca.Function


def symbolic_dynamics(tree: PlanarTree) -> SymbolicDynamics:
    """Build the CasADi functions of ``tree`` (a few ms for a 10-body tree)."""
    n = tree.n_dof
    q, qd, qdd, tau = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd", "tau"))
    ql, qdl, qddl = _sx_list(q), _sx_list(qd), _sx_list(qdd)
    zero = [0.0] * n
    tau_id = ca.vertcat(*inverse_dynamics(tree, ql, qdl, qddl).tau)
    g_vec = ca.vertcat(*inverse_dynamics(tree, ql, zero, zero).tau)
    h_vec = ca.vertcat(*inverse_dynamics(tree, ql, qdl, zero).tau)
    # column j of M: inverse dynamics with unit acceleration j, no velocity, no gravity
    cols = []
    for j in range(n):
        e = [1.0 if i == j else 0.0 for i in range(n)]
        cols.append(ca.vertcat(*inverse_dynamics(tree, ql, zero, e, gravity=0.0).tau))
    m_mat = ca.horzcat(*cols)
    m_mat = 0.5 * (m_mat + m_mat.T)  # exact up to round-off; removes it
    # C_ij = sum_k 0.5 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k
    dm = [ca.jacobian(m_mat[:, j], q) for j in range(n)]  # dm[j][i, k] = dM_ij/dq_k
    c_mat = ca.SX.zeros(n, n)
    for i in range(n):
        for j in range(n):
            c_mat[i, j] = 0.5 * sum(
                (dm[j][i, k] + dm[k][i, j] - dm[j][k, i]) * qd[k] for k in range(n)
            )
    kin, pot = energy(tree, ql, qdl)
    cx, cy = center_of_mass(tree, ql) if sum(b.mass for b in tree.bodies) > 0 else (0.0, 0.0)
    qdd_fd = ca.solve(m_mat, tau - h_vec)
    return SymbolicDynamics(
        tree=tree,
        inverse=ca.Function("inverse_dynamics", [q, qd, qdd], [tau_id], ["q", "qd", "qdd"], ["tau"]),
        mass_matrix=ca.Function("mass_matrix", [q], [m_mat], ["q"], ["M"]),
        bias=ca.Function("bias", [q, qd], [h_vec], ["q", "qd"], ["h"]),
        gravity=ca.Function("gravity", [q], [g_vec], ["q"], ["G"]),
        coriolis=ca.Function("coriolis", [q, qd], [c_mat], ["q", "qd"], ["C"]),
        forward=ca.Function("forward_dynamics", [q, qd, tau], [qdd_fd], ["q", "qd", "tau"], ["qdd"]),
        energy=ca.Function("energy", [q, qd], [kin, pot], ["q", "qd"], ["T", "V"]),
        com=ca.Function("com", [q], [cx, cy], ["q"], ["x", "y"]),
    )
