"""Geared DC motor (brushless, current controlled) referred to the joint.

Sign convention: joint angle ``phi`` [rad], joint speed ``qd`` [rad/s] and all
torques are positive in the same (flexion) direction.  ``tau_motor`` is the
torque the motor-gear unit must deliver to the limb at the joint output
[N m]; the *drive torque* is the electromagnetic motor torque referred to the
joint, i.e. ``tau_motor`` plus the torque lost in viscous friction and spent
on accelerating the rotor.

All methods are plain arithmetic, so they accept floats, NumPy arrays of any
(broadcastable) shape and CasADi ``SX``/``MX``/``DM`` expressions alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["GearedMotor", "SEED001_DRIVE"]


@dataclass(frozen=True)
class GearedMotor:
    """Motor + gearbox drive with its electrical model and operating limits.

    Parameters
    ----------
    gear_ratio : float, default 50.0
        Reduction ``n`` = motor speed / joint speed [-], > 0.
    torque_constant : float, default 0.136
        Motor constant ``K`` [N m/A] = [V s/rad], > 0.
    resistance : float, default 0.29
        Winding resistance ``R`` [ohm], > 0 (the copper losses make the
        electrical power strictly convex in the current).
    efficiency : float, default 1.0
        Gearbox efficiency ``eta`` in (0, 1].  It is applied *symmetrically*,
        ``i = tau_drive / (n K eta)`` in motoring and in braking.  Physically,
        back-driven gears return less than ``eta`` times the power (the current
        would be ``tau_drive eta / (n K)``); the symmetric form is a
        simplification that keeps the current affine in torque, which the
        convex spring problems rely on.
    current_limit : float, default 8.0
        Largest admissible motor current magnitude [A], > 0 (may be ``inf``).
    speed_limit : float, default 4.4
        Largest admissible *joint* speed magnitude [rad/s], > 0 (may be
        ``inf``).
    viscous_friction : float, default 0.0
        Linearised viscous friction ``b`` at the joint [N m s/rad], >= 0.
    rotor_inertia : float, default 0.0
        Rotor (+ motor-side gear) inertia ``J`` at the motor shaft [kg m^2],
        >= 0; it appears at the joint as ``n**2 J``.

    Notes
    -----
    The defaults are the drive of seed 001 (EC90 flat motor, Harmonic Drive
    50:1, ``R = 0.29`` ohm, ``K = 0.136`` V s/rad, 8 A current limit, 4.4 rad/s
    no-load joint speed).  :data:`SEED001_DRIVE` adds the 1.6 N m s/rad
    linearised gearbox friction that the seed states for controller design.
    """

    gear_ratio: float = 50.0
    torque_constant: float = 0.136
    resistance: float = 0.29
    efficiency: float = 1.0
    current_limit: float = 8.0
    speed_limit: float = 4.4
    viscous_friction: float = 0.0
    rotor_inertia: float = 0.0

    def __post_init__(self) -> None:
        positive = {
            "gear_ratio": self.gear_ratio,
            "torque_constant": self.torque_constant,
            "resistance": self.resistance,
            "current_limit": self.current_limit,
            "speed_limit": self.speed_limit,
        }
        for name, value in positive.items():
            if not value > 0:
                raise ValueError(f"GearedMotor.{name} must be > 0, got {value!r}")
        for name in ("gear_ratio", "torque_constant", "resistance"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"GearedMotor.{name} must be finite")
        non_negative = {
            "viscous_friction": self.viscous_friction,
            "rotor_inertia": self.rotor_inertia,
        }
        for name, value in non_negative.items():
            if not (value >= 0 and math.isfinite(value)):
                raise ValueError(
                    f"GearedMotor.{name} must be finite and >= 0, got {value!r}"
                )
        if not 0 < self.efficiency <= 1:
            raise ValueError(
                f"GearedMotor.efficiency must be in (0, 1], got {self.efficiency!r}"
            )

    @property
    def torque_per_current(self) -> float:
        """Joint torque per motor ampere, ``n K eta`` [N m/A]."""
        return self.gear_ratio * self.torque_constant * self.efficiency

    @property
    def max_joint_torque(self) -> float:
        """Drive torque at the current limit, ``i_max n K eta`` [N m]."""
        return self.current_limit * self.torque_per_current

    def drive_torque(self, tau_motor, qd, qdd):
        """Electromagnetic motor torque referred to the joint.

        Parameters
        ----------
        tau_motor : float, array_like or CasADi expression, shape (...)
            Torque the drive must deliver to the limb [N m].
        qd : same type/shape as ``tau_motor``
            Joint speed [rad/s].
        qdd : same type/shape as ``tau_motor``
            Joint acceleration [rad/s^2].

        Returns
        -------
        same type/shape as the inputs
            ``tau_motor + b qd + n**2 J qdd`` [N m].
        """
        return (
            tau_motor
            + self.viscous_friction * qd
            + self.gear_ratio**2 * self.rotor_inertia * qdd
        )

    def current(self, tau_motor, qd, qdd):
        """Motor current needed to deliver ``tau_motor`` to the limb.

        Parameters
        ----------
        tau_motor, qd, qdd : see :meth:`drive_torque`.

        Returns
        -------
        same type/shape as the inputs
            ``drive_torque / (n K eta)`` [A].
        """
        return self.drive_torque(tau_motor, qd, qdd) / self.torque_per_current

    def motor_speed(self, qd):
        """Motor shaft speed ``n qd`` [rad/s] for joint speed ``qd`` [rad/s]."""
        return self.gear_ratio * qd

    def electrical_power(self, i, qd):
        """Electrical input power, Eq. (11) of seed 001.

        Parameters
        ----------
        i : float, array_like or CasADi expression, shape (...)
            Motor current [A].
        qd : same type/shape as ``i``
            Joint speed [rad/s].

        Returns
        -------
        same type/shape as the inputs
            ``i (R i + K n qd)`` [W]: copper losses plus the power converted
            by the back EMF; negative when the drive regenerates.
        """
        return i * (self.resistance * i + self.torque_constant * self.motor_speed(qd))


SEED001_DRIVE = GearedMotor(viscous_friction=1.6)
"""Seed 001 hip/knee drive with its 1.6 N m s/rad linearised gearbox friction."""
