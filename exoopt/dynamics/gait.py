"""Gait models on the shared Newton-Euler core.

Two task models, both in anatomical coordinates (hip and knee flexion positive
[rad]; torques positive in flexion [N m], i.e. the torque the drive applies to
the distal segment):

* **swing leg** (:func:`swing_leg_tree`): hip pinned, thigh and shank (with the
  foot lumped at the ankle) moved by the drives through the whole cycle. This
  is the treadmill experiment of seed 001, where the wearer carries his own
  weight and the hip drive mostly moves the leg and the exoskeleton.
* **two legs with HAT** (:func:`two_leg_torques`): floating pelvis (prescribed
  x, y and trunk lean), both legs. As in seed 003 (Eqs. 3-4), the total ground
  reaction is the external wrench the whole-body motion requires; it is split
  between the feet by :func:`stance_weights`, applied at the ankles, and each
  leg's torques then come from the inward recursion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..anthropometry import Segment
from .chain import serial_chain
from .numeric import inverse_dynamics_samples
from .tree import Body, PlanarTree, PointForce, columns, kinematics, stack

LEG_SIDES = ("r", "l")


def swing_leg_tree(thigh: Segment, shank: Segment, gravity: float = 9.81) -> PlanarTree:
    """Hanging leg with coordinates ``hip`` and ``knee`` (flexion positive).

    ``shank`` should carry the foot (and any exoskeleton parts) already.
    """
    return serial_chain([thigh, shank], axis_signs=[1.0, -1.0], direction="down", gravity=gravity)


def two_leg_tree(hat: Segment, thigh: Segment, shank: Segment, gravity: float = 9.81) -> PlanarTree:
    """Pelvis (x, y [m], trunk lean [rad, forward positive]) with HAT and two legs.

    Coordinates: ``base_x``, ``base_y``, ``trunk``, ``hip_r``, ``knee_r``,
    ``hip_l``, ``knee_l``. Hip flexion is measured from the trunk.
    """
    bodies = [
        Body("base_x", -1, 0.0, joint="prismatic_x"),
        Body("base_y", 0, 0.0, joint="prismatic_y"),
        Body("trunk", 1, hat.mass, (0.0, hat.com), hat.inertia, axis_sign=-1.0),
    ]
    for side in LEG_SIDES:
        hip = len(bodies)
        bodies.append(Body(f"hip_{side}", 2, thigh.mass, (0.0, -thigh.com), thigh.inertia, axis_sign=1.0))
        bodies.append(Body(f"knee_{side}", hip, shank.mass, (0.0, -shank.com), shank.inertia,
                           offset=(0.0, -thigh.length), axis_sign=-1.0))
    return PlanarTree(tuple(bodies), gravity=gravity)


def stance_weights(t: np.ndarray, ankle_x: np.ndarray, period: float) -> np.ndarray:
    """Share of the ground reaction carried by each foot, shape (N, 2), rows sum to 1.

    Gait events by the foot-position rule of Zeni et al. (2008): heel strike
    where the ankle is furthest in front of the pelvis, toe-off where it is
    furthest behind. A foot is in stance from its heel strike to its toe-off.
    Double-support transfer rule: during double support the share moves
    linearly in time from the trailing foot (1 -> 0) to the leading foot
    (0 -> 1); in single support the stance foot carries everything.

    Parameters
    ----------
    t : ndarray (N,)
        Time over one cycle [s], uniform, endpoint excluded.
    ankle_x : ndarray (N, 2)
        Ankle x relative to the pelvis for the right and left leg [m].
    period : float
        Cycle time [s].
    """
    t = np.asarray(t, dtype=float)
    phase = np.mod(t, period)
    hs = t[np.argmax(ankle_x, axis=0)]
    to = t[np.argmin(ankle_x, axis=0)]
    since_hs = np.mod(phase[:, None] - hs[None, :], period)
    stance_len = np.mod(to - hs, period)
    in_stance = since_hs < stance_len[None, :]
    if not np.all(in_stance.any(axis=1)):
        raise ValueError("the motion has a flight phase (no foot in stance): not a walking gait")
    w = in_stance.astype(float)
    both = in_stance.all(axis=1)
    # the leading foot is the one with the more recent heel strike
    lead = np.argmin(since_hs, axis=1)
    trail = 1 - lead
    rows = np.nonzero(both)[0]
    ds_len = np.mod(to[trail[rows]] - hs[lead[rows]], period)
    share = since_hs[rows, lead[rows]] / ds_len
    w[rows, lead[rows]] = share
    w[rows, trail[rows]] = 1.0 - share
    return w


@dataclass(frozen=True)
class TwoLegResult:
    """Two-leg gait inverse dynamics.

    Attributes
    ----------
    tau : dict of str -> ndarray (N,)
        Hip and knee torques per leg [N m] (keys ``hip_r`` ... ``knee_l``).
    grf : ndarray (N, 2, 2)
        Ground reaction force on each foot (leg, x/y) [N].
    weights : ndarray (N, 2)
        Share of each foot (right, left).
    residual : ndarray (N, 3)
        Base wrench left after applying the ground reactions (should be ~0) [N, N, N m].
    """

    tau: dict
    grf: np.ndarray
    weights: np.ndarray
    residual: np.ndarray


def two_leg_torques(tree: PlanarTree, t: np.ndarray, q: np.ndarray, qd: np.ndarray,
                    qdd: np.ndarray, period: float, shank_length: float) -> TwoLegResult:
    """Stance-aware torques of both legs (seed 003 Sections 3.3-3.4, planar).

    Parameters
    ----------
    tree : PlanarTree
        From :func:`two_leg_tree`.
    t : ndarray (N,)
        Time over one cycle [s].
    q, qd, qdd : ndarray (N, 7)
        Coordinates in the order of :func:`two_leg_tree` [m, rad].
    period : float
        Cycle time [s].
    shank_length : float
        Knee-ankle distance where the ground reaction acts [m].
    """
    n = len(t)
    free = inverse_dynamics_samples(tree, q, qd, qdd)
    force_x, force_y = free[:, 0], free[:, 1]
    moment = -free[:, 2]  # trunk axis sign is -1: the moment about the pelvis point
    kin = kinematics(tree, columns(q), columns(qd), columns(qdd))
    shanks = [tree.index(f"knee_{s}") for s in LEG_SIDES]
    ankle = []
    for i in shanks:
        c, s = np.cos(kin.theta[i]), np.sin(kin.theta[i])
        ankle.append((kin.ox[i] + s * shank_length - kin.ox[2], kin.oy[i] - c * shank_length - kin.oy[2]))
    w = stance_weights(t, np.column_stack([a[0] for a in ankle]), period)
    grf = np.stack([np.column_stack([w[:, k] * force_x, w[:, k] * force_y]) for k in range(2)], axis=1)
    lever = sum(a[0] * grf[:, k, 1] - a[1] * grf[:, k, 0] for k, a in enumerate(ankle))
    couple = moment - lever
    forces = [PointForce(i, (0.0, -shank_length), grf[:, k, 0], grf[:, k, 1], w[:, k] * couple)
              for k, i in enumerate(shanks)]
    loaded = inverse_dynamics_samples(tree, q, qd, qdd, forces)
    tau = {name: loaded[:, tree.index(name)] for name in tree.names[3:]}
    return TwoLegResult(tau=tau, grf=grf, weights=w, residual=stack([loaded[:, j] for j in range(3)], n))
