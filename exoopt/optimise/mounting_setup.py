"""Seed 000's squat-to-stand set-up: joints, cylinder sites, motion, seed geometry, design boxes.

Model
-----
Seed 000's squat model (origin at the ankle, feet on the floor, shank, thigh
and trunk driven by three cylinders) has the topology of
:class:`exoopt.dynamics.sit_to_stand.TriplePendulum`, which is reused, both
legs lumped. Angle mapping: seed 000 builds the chain with
``M_a(... M_k(... M_h ...))`` (Eq. 2), where ``M_a`` and ``M_h`` turn one
way and ``M_k`` the other (Eq. 1), exactly like the pendulum's axis signs
(-1, +1, -1). So seed ``theta_a`` = ``phi1`` (shank inclination from the
vertical, forward positive), ``theta_k`` = ``phi2`` (knee flexion),
``theta_h`` = ``phi3`` (hip flexion); the trunk inclination is
``phi1 - phi2 + phi3``. The joints are named ``ankle``, ``knee``, ``hip``
(the tree's body names), in that order (:data:`exoopt.dynamics.sit_to_stand.JOINTS`); the cylinders'
pins are given in the segment frames of :data:`SQUAT_SITES`.

Squat (seed 000 Section 3): 1 s, 100 samples, quintic rest to rest, standing
at the end with the trunk inclined 16 deg. The seed prints no start angles
(Fig. 5 is a plot), so they are inferred from what its text says about the
motion: the shank's COM travels 0.072 m along x, the trunk's 0.28 m, and the
hip passes 85 to 45 deg (Fig. 7 discussion). ``phi1 = 17 deg`` reproduces
the shank COM travel; the knee angle is not given and is taken as 90 deg
(assumed); the hip angle 89 deg then reproduces the trunk (HAT COM) travel
for a 1.75 m, 80 kg man (de Leva segments); see
:data:`SEED000_START_DEG` and :func:`seed000_motion`.

Seed geometry and design boxes
------------------------------
:func:`seed000_mounts` is seed 000's own pin geometry (Eq. 2) with its
unprinted dimensions assumed. The design variables of
:class:`~exoopt.optimise.mounting.MountingProblem` are the four pin
coordinates of every cylinder inside a :class:`MountBox`;
:data:`DEFAULT_BOXES` are boxes for a 1.75 m subject.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..actuators.hydraulic_cylinder import CylinderSite, Mount
from ..dynamics.sit_to_stand import JOINTS
from ..motion.quintic import quintic_motion
from ..motion.trajectory import JointMotion

__all__ = [
    "SQUAT_SITES",
    "SEED000_START_DEG",
    "SEED000_END_DEG",
    "DEFAULT_BOXES",
    "seed000_motion",
    "seed000_mounts",
    "MountBox",
]


#: Pin coordinates of the triple pendulum's joints. ``along``: from the joint into
#: the segment; ``across``: anterior (forward when upright) on the shank, thigh and
#: HAT, upward on the foot, whose axis runs forward from the ankle along the sole.
SQUAT_SITES = {
    "ankle": CylinderSite("ankle", 0, lower_axis=(1.0, 0.0), lower_across=(0.0, 1.0)),
    "knee": CylinderSite("knee", 1, lower_axis=(0.0, -1.0), lower_across=(1.0, 0.0)),
    "hip": CylinderSite("hip", 2, lower_axis=(0.0, -1.0), lower_across=(1.0, 0.0)),
}

#: Squat start [deg]: phi1 from the shank COM travel (0.072 m, seed 000 Fig. 2 text),
#: phi2 assumed, phi3 from the trunk COM travel (0.28 m) given phi2.
SEED000_START_DEG = {"ankle": 17.0, "knee": 90.0, "hip": 89.0}
#: Standing, trunk inclined 16 deg (seed 000 Section 3).
SEED000_END_DEG = {"ankle": 0.0, "knee": 0.0, "hip": 16.0}


def seed000_motion(n_samples: int = 100, duration: float = 1.0) -> JointMotion:
    """Seed 000's squat to stand: quintic, rest to rest (:data:`SEED000_START_DEG` to ``_END_DEG``)."""
    start = {k: math.radians(v) for k, v in SEED000_START_DEG.items()}
    end = {k: math.radians(v) for k, v in SEED000_END_DEG.items()}
    return quintic_motion(start, end, duration, n_samples, names=JOINTS)


def seed000_mounts(thigh_length: float, shank_length: float) -> dict[str, Mount]:
    """Seed 000's mounting geometry (Eq. 2) with its dimensions assumed.

    The seed gives the pin points symbolically only (its dimensions are
    functions of stature from its ref. [37], not printed). Assumed [m]:
    hip cylinder B-P with a* = 0.10 (B above the hip on the trunk), c* = 0.06
    (anterior offset of B and P), a_t = 0.15 (P above the knee on the thigh);
    knee cylinder E-I with b_t* = 0.08 (E below the hip), b_t = 0.05
    (posterior offset of E and I), a_1 = 0.08 (I below the knee); ankle
    cylinder J-M with a_2 = 0.12 (J at l_1 - a_1 - a_2 from the ankle),
    b_l* = 0.06 (anterior offset of J), b_f* = 0.10 (M ahead of the ankle at
    ankle height). The sides (anterior hip, posterior knee, anterior ankle)
    follow the signs of c*, -b_t and b_t* in Eq. 2.
    """
    a_star, c_star, a_t = 0.10, 0.06, 0.15
    bt_star, b_t, a_1 = 0.08, 0.05, 0.08
    a_2, bl_star, bf_star = 0.12, 0.06, 0.10
    return {
        "ankle": Mount(bf_star, 0.0, shank_length - a_1 - a_2, bl_star),
        "knee": Mount(a_1, -b_t, thigh_length - bt_star, -b_t),
        "hip": Mount(thigh_length - a_t, c_star, a_star, c_star),
    }


def _interval(name: str, v) -> tuple[float, float]:
    v = tuple(float(x) for x in v)
    if len(v) != 2 or not all(math.isfinite(x) for x in v) or v[0] > v[1]:
        raise ValueError(f"{name} must be a finite (min, max) with min <= max [m], got {v}")
    return v


@dataclass(frozen=True)
class MountBox:
    """Admissible pin positions of one cylinder: an interval per Mount coordinate [m].

    A pin's box must exclude the joint centre (a pin on the axis has no lever).
    """

    lower_along: tuple[float, float]
    lower_across: tuple[float, float]
    upper_along: tuple[float, float]
    upper_across: tuple[float, float]

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, _interval(f"MountBox.{f.name}", getattr(self, f.name)))
        for side in ("lower", "upper"):
            along, across = getattr(self, f"{side}_along"), getattr(self, f"{side}_across")
            if along[0] <= 0 <= along[1] and across[0] <= 0 <= across[1]:
                raise ValueError(f"MountBox: the {side} pin's box {along} x {across} contains the joint centre")

    @property
    def lo(self) -> np.ndarray:
        """Lower bounds (4,) in :meth:`Mount.as_tuple` order [m]."""
        return np.array([getattr(self, f.name)[0] for f in dataclasses.fields(self)])

    @property
    def hi(self) -> np.ndarray:
        """Upper bounds (4,) [m]."""
        return np.array([getattr(self, f.name)[1] for f in dataclasses.fields(self)])

    def sample(self, rng: np.random.Generator) -> Mount:
        """A uniformly random mount inside the box."""
        return Mount(*(float(v) for v in rng.uniform(self.lo, self.hi)))


#: Default boxes for a 1.75 m subject [m]: pins within the segments' extent,
#: at most 8-12 cm off the segment axis, foot pin ahead of the ankle.
DEFAULT_BOXES = {
    "ankle": MountBox((0.04, 0.16), (-0.06, 0.04), (0.12, 0.36), (-0.10, 0.10)),
    "knee": MountBox((0.04, 0.20), (-0.08, 0.08), (0.10, 0.36), (-0.08, 0.08)),
    "hip": MountBox((0.08, 0.30), (-0.08, 0.08), (0.04, 0.20), (-0.12, 0.12)),
}
