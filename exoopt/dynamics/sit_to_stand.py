"""Sit-to-stand / squat model: feet fixed, triple inverted pendulum shank-thigh-HAT.

Seed 001 (Penzlin et al. 2021) Fig. 8 and Eqs. 5-8, with both legs moving
synchronously (left and right shank and thigh lumped into one link each).
Coordinates follow the seed:

* ``phi1``: shank inclination from the vertical, forward positive [rad];
* ``phi2``: knee flexion [rad];
* ``phi3``: hip flexion [rad];

so the absolute inclinations from the vertical are ``phi1`` (shank),
``phi1 - phi2`` (thigh) and ``phi1 - phi2 + phi3`` (HAT), as in the seed's COG
vector. Generalised torques are positive in the positive coordinate
direction: ``tau[:, 0]`` is the ankle, ``[:, 1]`` the knee, ``[:, 2]`` the hip
torque of the *whole* model (both legs); :func:`torques_per_leg` halves them.

The seed's printed Lagrange matrices (Appendix A) are not used: the model is
the generic Newton-Euler tree, so its equations are derived, not transcribed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..anthropometry import Segment, Subject
from .numeric import inverse_dynamics_samples
from .tree import Body, PlanarTree, PointForce, center_of_mass, columns

#: Coordinate (and body) names of the triple pendulum: phi1 at the ankle, phi2 knee, phi3 hip.
JOINTS = ("ankle", "knee", "hip")


@dataclass(frozen=True)
class TriplePendulum:
    """Explicit link parameters of the seed 001 triple pendulum (both legs lumped).

    Parameters
    ----------
    masses : tuple of 3 float
        m1 (both shanks), m2 (both thighs), m3 (HAT) [kg].
    l1, l2 : float
        Shank (ankle-knee) and thigh (knee-hip) lengths [m].
    com : tuple of 3 float
        d1, d2, d3: COM distances from the proximal (lower) joint [m].
    inertia : tuple of 3 float
        Moments of inertia about each link's COM [kg m^2]; zero gives the seed's
        point masses.
    crutch_lever : float
        l4: distance from the hip to the shoulder, where the crutch force acts [m].
    gravity : float
        [m/s^2]
    """

    masses: tuple[float, float, float]
    l1: float
    l2: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float] = (0.0, 0.0, 0.0)
    crutch_lever: float = 0.5
    gravity: float = 9.81

    def __post_init__(self) -> None:
        for name in ("masses", "com", "inertia"):
            v = getattr(self, name)
            if len(v) != 3 or min(v) < 0:
                raise ValueError(f"TriplePendulum.{name} must be three values >= 0, got {v}")
        if self.l1 <= 0 or self.l2 <= 0 or self.crutch_lever < 0:
            raise ValueError("TriplePendulum: l1 and l2 must be > 0 and crutch_lever >= 0")

    @property
    def total_mass(self) -> float:
        """Mass above the feet [kg]."""
        return float(sum(self.masses))

    def tree(self) -> PlanarTree:
        """The Newton-Euler tree in the seed's coordinates."""
        m, d, inertia = self.masses, self.com, self.inertia
        return PlanarTree(
            (
                # body axes point along +y; x = +sin(phi1) needs a clockwise turn: axis sign -1
                Body(JOINTS[0], -1, m[0], (0.0, d[0]), inertia[0], joint="revolute", axis_sign=-1.0),
                Body(JOINTS[1], 0, m[1], (0.0, d[1]), inertia[1], offset=(0.0, self.l1), axis_sign=1.0),
                Body(JOINTS[2], 1, m[2], (0.0, d[2]), inertia[2], offset=(0.0, self.l2), axis_sign=-1.0),
            ),
            gravity=self.gravity,
        )


def from_subject(subject: Subject, thigh: Segment | None = None, shank: Segment | None = None,
                 hat: Segment | None = None, shoulder: float | None = None) -> TriplePendulum:
    """Triple pendulum from anthropometry; both legs lumped; feet stay on the floor.

    Parameters
    ----------
    subject : Subject
    thigh, shank, hat : Segment, optional
        Per-leg thigh and shank and the HAT, e.g. with exoskeleton parts
        already added (:meth:`Segment.with_added_mass`); default: the subject's.
    shoulder : float, optional
        Hip-to-shoulder distance for the crutch force [m]; default the HAT length.
    """
    shank = shank or subject.segment("shank")
    thigh = thigh or subject.segment("thigh")
    hat = hat or subject.hat()
    return TriplePendulum(
        masses=(2 * shank.mass, 2 * thigh.mass, hat.mass),
        l1=shank.length,
        l2=thigh.length,
        # shank and thigh: de Leva's COM is measured from the proximal (upper) end,
        # the pendulum measures from the lower joint
        com=(shank.length - shank.com, thigh.length - thigh.com, hat.com),
        inertia=(2 * shank.inertia, 2 * thigh.inertia, hat.inertia),
        crutch_lever=hat.length if shoulder is None else shoulder,
    )


def crutch_force(model: TriplePendulum, force) -> PointForce:
    """Vertical crutch (or rope) force F_c [N], upward, at the shoulder (seed 001 Eq. 8).

    ``force`` is a float or an array (N,) [N].
    """
    return PointForce(body=2, point=(0.0, model.crutch_lever), fx=0.0, fy=force)


def joint_torques(model: TriplePendulum, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
                  crutch: float | np.ndarray = 0.0) -> np.ndarray:
    """Ankle, knee and hip torques of the whole model, shape (N, 3) [N m].

    Parameters
    ----------
    q, qd, qdd : ndarray (N, 3)
        (phi1, phi2, phi3) and their rates [rad, rad/s, rad/s^2].
    crutch : float or ndarray (N,)
        Upward crutch force at the shoulder [N].
    """
    return inverse_dynamics_samples(model.tree(), q, qd, qdd, [crutch_force(model, crutch)])


def torques_per_leg(tau: np.ndarray) -> np.ndarray:
    """Per-leg torques (N, 3) [N m]: both legs move synchronously and share equally."""
    return 0.5 * np.asarray(tau)


def cog_x(model: TriplePendulum, q: np.ndarray) -> np.ndarray:
    """Horizontal position of the whole-body COG relative to the ankle, (N,) [m] (seed 001 Eq. 5)."""
    x, _ = center_of_mass(model.tree(), columns(np.atleast_2d(q)))
    return np.asarray(x)
