"""The drives moving a model's joints, and what a sampled motion costs them.

A :class:`Drive` is the geared motor (and optional parallel spring) on one
joint of a :class:`~exoopt.dynamics.tree.PlanarTree`. It may stand for
``count`` identical drives that share the joint torque equally (``count = 2``
when both legs are lumped into one model, seed 001). The drive torque is the
motor torque referred to the joint, ``tau / count + k (phi - phi0) + b qd +
n^2 J qdd`` (:mod:`exoopt.actuators`), where ``tau`` is the joint torque of
the dynamics model; the current limit bounds it by ``i_max n K eta``.

* :func:`drive_coefficients`: every drive torque along a geometric path
  ``q = p(s)`` in the second-order form ``a sdd + b sd^2 + c + f sd``, from
  the shared recursive Newton-Euler model (``c`` = gravity + external forces
  + parallel spring ``k (phi - phi0)``, ``a`` = ``M p' + n^2 J p'``, ``b`` =
  ``M p'' + C(p, p') p' + n^2 J p''``, ``f`` = ``b_visc p'``); the input of
  TOPP-RA (:mod:`exoopt.optimise.topp`).
* :func:`limit_utilisation`: each current, speed and acceleration limit's
  utilisation along a sampled motion.
* :func:`motion_metrics`: duration, peak drive torque, RMS electrical power,
  supplied energy and margins of all drives along a sampled motion, the
  metrics reported by :mod:`~exoopt.optimise.topp`,
  :mod:`~exoopt.optimise.timing` and :mod:`~exoopt.optimise.collocation`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from exoopt.actuators.geared_motor import GearedMotor
from exoopt.actuators.parallel_spring import ParallelSpring, motor_torque
from exoopt.dynamics.numeric import inverse_dynamics_samples
from exoopt.dynamics.tree import PlanarTree, PointForce
from exoopt.metrics import drive_signals, peak_abs, positive_energy, quadrature_weights, rms
from exoopt.motion.trajectory import JointMotion

__all__ = [
    "Drive",
    "DriveCoefficients",
    "drive_coefficients",
    "limit_utilisation",
    "motion_metrics",
]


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
