"""From a gait study case to the joint load a drive must supply."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ...anthropometry import Segment
from ...dynamics.gait import swing_leg_tree, two_leg_torques, two_leg_tree
from ...dynamics.numeric import inverse_dynamics_samples
from ...motion.files import cycle_from_table, read_angle_table
from ...motion.fourier import gait_at_speed
from ...motion.trajectory import JointMotion

if TYPE_CHECKING:
    from ..config import Study


@dataclass(frozen=True)
class JointLoad:
    """One joint's motion and required torque over a cycle.

    ``t`` (N,) [s]; ``phi``, ``qd``, ``qdd`` (N,) [rad, rad/s, rad/s^2];
    ``tau_joint`` (N,) [N m], the torque the drive applies to the limb,
    flexion positive; ``period`` [s].
    """

    t: np.ndarray
    phi: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau_joint: np.ndarray
    period: float


def leg_segments(study: Study) -> tuple[Segment, Segment, Segment]:
    """Thigh, shank (with foot and foot parts lumped at the ankle) and HAT, with the exoskeleton parts added."""
    subject = study.subject.subject()
    thigh, shank, foot = subject.segment("thigh"), subject.segment("shank"), subject.segment("foot")
    # the foot is not a body of the gait models: lumped at the ankle, the shank's distal end
    shank = shank.with_added_mass(foot.mass, shank.length, foot.inertia)
    parts = {"thigh": thigh, "shank": shank}
    for a in study.exoskeleton:
        segment = "shank" if a.segment == "foot" else a.segment
        position = parts["shank"].length if a.segment == "foot" else a.position
        parts[segment] = parts[segment].with_added_mass(a.mass, position, a.inertia)
    return parts["thigh"], parts["shank"], subject.hat()


def _motion(study: Study) -> JointMotion:
    """Both legs' hip and knee: seed 001 Table 3 at the speed, or the measured cycle of the motion file.

    From a file, the left leg is the right leg half a cycle later (``n_samples // 2`` samples).
    """
    task = study.task
    if task.motion_file is None:
        return gait_at_speed(task.speed, task.n_samples, extrapolate=task.allow_extrapolation)
    f = task.motion_file
    time, angles = read_angle_table(f.path, f.time_column, f.columns, f.angle_unit)
    right = cycle_from_table(time, {"hip_r": angles["hip"], "knee_r": angles["knee"]}, f.cycle_time,
                             f.time_unit, task.n_samples, f.n_harmonics)
    half = task.n_samples // 2
    q, qd, qdd = (np.hstack([a, np.roll(a, -half, axis=0)]) for a in (right.q, right.qd, right.qdd))
    return JointMotion(right.t, q, qd, qdd, ("hip_r", "knee_r", "hip_l", "knee_l"), right.period)


def gait_load(study: Study) -> JointLoad:
    """The studied joint (right leg) over one cycle of the seed 001 gait at the case's speed."""
    task = study.task
    motion = _motion(study)
    thigh, shank, hat = leg_segments(study)
    j = 0 if task.joint == "hip" else 1
    if task.model == "swing_leg":
        leg = motion.select(("hip_r", "knee_r"))
        tau = inverse_dynamics_samples(swing_leg_tree(thigh, shank), leg.q, leg.qd, leg.qdd)[:, j]
    else:
        n = len(motion.t)
        base = np.zeros((n, 3))  # treadmill frame: pelvis fixed, HAT upright
        q, qd, qdd = (np.hstack([base, a]) for a in (motion.q, motion.qd, motion.qdd))
        res = two_leg_torques(two_leg_tree(hat, thigh, shank), motion.t, q, qd, qdd,
                              motion.period, shank.length)
        tau = res.tau[f"{task.joint}_r"]
    name = f"{task.joint}_r"
    phi, qd, qdd = motion.column(name)
    return JointLoad(motion.t, np.asarray(phi), np.asarray(qd), np.asarray(qdd), tau, motion.period)
