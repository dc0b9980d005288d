"""Linear (clutched) parallel spring acting across the joint.

Sign convention: ``phi`` [rad] and torques [N m] are positive in flexion;
``tau_joint`` is the torque the whole actuator must apply to the limb.  A
spring of rate ``k`` and balance point ``phi0`` applies the restoring torque
``-k (phi - phi0)`` to the limb, so the motor has to supply the rest::

    tau_motor + (-k (phi - phi0)) = tau_joint
    tau_motor = tau_joint + k (phi - phi0)

A spring therefore helps wherever the limb needs a *restoring* torque (e.g.
an inertia oscillating about ``phi0``) and hurts where it needs the opposite.
The functions are plain arithmetic and accept floats, NumPy arrays and CasADi
expressions for ``phi`` and ``tau_joint``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "ParallelSpring",
    "SpringElement",
    "SPRING_CATALOGUE",
    "motor_torque",
]


def _check_spring_data(rate: float, max_deflection: float, max_torque) -> None:
    if not (rate >= 0 and math.isfinite(rate)):
        raise ValueError(f"spring rate must be finite and >= 0 N m/rad, got {rate!r}")
    if not (max_deflection > 0 and math.isfinite(max_deflection)):
        raise ValueError(
            f"max_deflection must be finite and > 0 rad, got {max_deflection!r}"
        )
    if max_torque is not None and not (max_torque > 0 and math.isfinite(max_torque)):
        raise ValueError(f"max_torque must be None or finite and > 0 N m, got {max_torque!r}")


@dataclass(frozen=True)
class ParallelSpring:
    """Linear torsion spring in parallel with the drive.

    Parameters
    ----------
    rate : float
        Spring rate ``k`` at the joint [N m/rad], >= 0 (0 = clutch open).
    balance_point : float
        Joint angle ``phi0`` at which the spring is relaxed [rad].
    max_deflection : float, default 0.7
        Largest admissible ``|phi - phi0|`` [rad] (0.7 rad in seed 001).
    max_torque : float or None, default None
        Largest admissible spring torque magnitude [N m]; ``None`` means the
        torque is limited only through the deflection, ``rate * max_deflection``.
    """

    rate: float
    balance_point: float
    max_deflection: float = 0.7
    max_torque: float | None = None

    def __post_init__(self) -> None:
        _check_spring_data(self.rate, self.max_deflection, self.max_torque)
        if not math.isfinite(self.balance_point):
            raise ValueError(
                f"balance_point must be a finite angle in rad, got {self.balance_point!r}"
            )

    @property
    def torque_limit(self) -> float:
        """Largest admissible spring torque magnitude [N m]."""
        if self.max_torque is None:
            return self.rate * self.max_deflection
        return self.max_torque

    def deflection(self, phi):
        """Spring deflection ``phi - phi0`` [rad], same type/shape as ``phi``."""
        return phi - self.balance_point

    def torque_on_limb(self, phi):
        """Torque the spring applies to the limb, ``-k (phi - phi0)`` [N m].

        Parameters
        ----------
        phi : float, array_like or CasADi expression, shape (...)
            Joint angle [rad].

        Returns
        -------
        same type/shape as ``phi``
        """
        return -self.rate * self.deflection(phi)


def motor_torque(tau_joint, phi, spring: ParallelSpring | None):
    """Torque the drive must deliver so that drive + spring give ``tau_joint``.

    Parameters
    ----------
    tau_joint : float, array_like or CasADi expression, shape (...)
        Torque the actuator must apply to the limb [N m] (inverse dynamics).
    phi : same type/shape as ``tau_joint``
        Joint angle [rad].
    spring : ParallelSpring or None
        The parallel spring; ``None`` for a rigid actuator (no spring).

    Returns
    -------
    same type/shape as the inputs
        ``tau_joint + k (phi - phi0)`` [N m] (``tau_joint`` if no spring).
    """
    if spring is None:
        return tau_joint
    return tau_joint - spring.torque_on_limb(phi)


@dataclass(frozen=True)
class SpringElement:
    """A purchasable spring whose balance point is set at assembly (preload).

    Parameters
    ----------
    rate : float
        Spring rate at the joint [N m/rad], >= 0.
    max_deflection : float, default 0.7
        Largest admissible deflection [rad].
    max_torque : float or None, default None
        Torque limit [N m]; ``None`` = ``rate * max_deflection``.
    label : str, default ""
        Free text identifying the part.
    """

    rate: float
    max_deflection: float = 0.7
    max_torque: float | None = None
    label: str = ""

    def __post_init__(self) -> None:
        _check_spring_data(self.rate, self.max_deflection, self.max_torque)

    def at(self, balance_point: float) -> ParallelSpring:
        """The element mounted with balance point ``balance_point`` [rad]."""
        return ParallelSpring(
            rate=self.rate,
            balance_point=balance_point,
            max_deflection=self.max_deflection,
            max_torque=self.max_torque,
        )


SPRING_CATALOGUE: tuple[SpringElement, ...] = (
    SpringElement(10.2, label="Gutekunst coil spring 1.82 N/mm"),
    SpringElement(21.1, label="Gutekunst coil spring 3.76 N/mm"),
    SpringElement(30.8, label="Gutekunst coil spring 5.49 N/mm"),
    SpringElement(67.0, label="Gutekunst coil spring 11.96 N/mm"),
)
"""The four parallel-spring options of seed 001 (Sec. 2.2), 0.7 rad deflection
each way; e.g. 30.8 N m/rad x 0.7 rad = 21.6 N m ("about 21 N m" in the seed)."""
