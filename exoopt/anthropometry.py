"""Segment inertia parameters from de Leva (1996), scaled to a subject.

de Leva P., *Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters*, J. Biomech.
29(9), 1223-1230, 1996, Table 4, shipped as ``exoopt/data/de_leva_1996.csv``. Limb rows are per
side. Segment masses are fractions of body mass, centre-of-mass (COM) positions and radii of
gyration are fractions of segment length, and lengths are the reference subjects' means (male
1.741 m, female 1.735 m), scaled by stature unless a measured length is given.

The sagittal-plane moment of inertia uses the ``r_sagittal`` radius of gyration, as seed 003
(Firmani & Park 2009, Table 2) does for its I_xx. Sources name the radii's axes differently; the
sagittal and transverse radii differ by a few percent at most.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from types import MappingProxyType

__all__ = ["REFERENCE_HEIGHT", "DeLevaRow", "Segment", "Subject", "de_leva_table"]

#: Stature of de Leva's reference subjects [m].
REFERENCE_HEIGHT: Mapping[str, float] = MappingProxyType({"male": 1.741, "female": 1.735})

_HEIGHT_RANGE = (0.5, 2.5)  # [m], plausible human stature
_ARM_SEGMENTS = ("upper_arm", "forearm", "hand")


def _check_finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def _check_non_negative(name: str, value: float) -> float:
    value = _check_finite(name, value)
    if value < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value}")
    return value


def _check_positive(name: str, value: float) -> float:
    value = _check_finite(name, value)
    if value <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value}")
    return value


def _check_sex(sex: str) -> str:
    if sex not in REFERENCE_HEIGHT:
        raise ValueError(f"sex must be one of {sorted(REFERENCE_HEIGHT)}, got {sex!r}")
    return sex


@dataclass(frozen=True)
class DeLevaRow:
    """One row of de Leva (1996) Table 4 (one side for limb segments).

    Attributes
    ----------
    proximal, distal : str
        End points that define the segment length.
    mass_fraction : float
        Segment mass / body mass [-].
    com_fraction : float
        COM distance from the proximal end point / segment length [-].
    r_sagittal : float
        Radius of gyration about the COM, sagittal axis / segment length [-].
    mean_length : float
        Mean segment length of the reference subjects [m].
    """

    proximal: str
    distal: str
    mass_fraction: float
    com_fraction: float
    r_sagittal: float
    mean_length: float


@cache
def _load_table() -> Mapping[str, Mapping[str, DeLevaRow]]:
    text = resources.files("exoopt").joinpath("data", "de_leva_1996.csv").read_text()
    table: dict[str, dict[str, DeLevaRow]] = {sex: {} for sex in REFERENCE_HEIGHT}
    for row in csv.DictReader(text.splitlines()):
        table[row["sex"]][row["segment"]] = DeLevaRow(
            proximal=row["proximal"],
            distal=row["distal"],
            mass_fraction=float(row["mass_fraction"]),
            com_fraction=float(row["com_fraction_from_proximal"]),
            r_sagittal=float(row["r_sagittal"]),
            mean_length=float(row["mean_length_m"]),
        )
    return MappingProxyType({sex: MappingProxyType(rows) for sex, rows in table.items()})


def de_leva_table(sex: str) -> Mapping[str, DeLevaRow]:
    """Return de Leva's segment table for one sex.

    Parameters
    ----------
    sex : {"male", "female"}

    Returns
    -------
    Mapping[str, DeLevaRow]
        Read-only mapping from segment name (``"head"``, ``"trunk"``, ``"upper_arm"``,
        ``"forearm"``, ``"hand"``, ``"thigh"``, ``"shank"``, ``"foot"``) to its row.
    """
    return _load_table()[_check_sex(sex)]


@dataclass(frozen=True)
class Segment:
    """A rigid body segment in the sagittal plane.

    Attributes
    ----------
    name : str
        Segment name.
    length : float
        Distance from the proximal to the distal joint [m], > 0.
    mass : float
        Mass [kg], >= 0.
    com : float
        COM distance from the proximal joint along the segment axis [m].
    inertia : float
        Moment of inertia about the COM, about the axis normal to the sagittal plane [kg m^2].
    """

    name: str
    length: float
    mass: float
    com: float
    inertia: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "length", _check_positive("Segment.length", self.length))
        object.__setattr__(self, "mass", _check_non_negative("Segment.mass", self.mass))
        object.__setattr__(self, "com", _check_finite("Segment.com", self.com))
        object.__setattr__(self, "inertia", _check_non_negative("Segment.inertia", self.inertia))

    def with_added_mass(self, mass: float, position: float, inertia: float = 0.0) -> Segment:
        """Lump a rigid attachment (exoskeleton link, actuator) into the segment.

        Parameters
        ----------
        mass : float
            Attachment mass [kg], >= 0.
        position : float
            Attachment COM distance from the proximal joint along the segment axis [m].
        inertia : float, optional
            Attachment moment of inertia about its own COM [kg m^2], >= 0.

        Returns
        -------
        Segment
            Same name and length; combined mass, combined COM and, by the parallel-axis theorem,
            combined moment of inertia about the combined COM.
        """
        mass = _check_non_negative("mass", mass)
        position = _check_finite("position", position)
        inertia = _check_non_negative("inertia", inertia)
        total = self.mass + mass
        if total == 0.0:
            return self
        com = (self.mass * self.com + mass * position) / total
        combined_inertia = (
            self.inertia
            + self.mass * (self.com - com) ** 2
            + inertia
            + mass * (position - com) ** 2
        )
        return Segment(self.name, self.length, total, com, combined_inertia)


@dataclass(frozen=True)
class Subject:
    """A person described by stature, body mass and sex, optionally with measured lengths.

    Attributes
    ----------
    height : float
        Stature [m], between 0.5 and 2.5.
    mass : float
        Body mass [kg], > 0.
    sex : {"male", "female"}
        Selects de Leva's male or female parameters.
    lengths : Mapping[str, float] or None
        Measured segment lengths [m] by de Leva segment name; these replace the stature-scaled
        mean lengths. Not part of the hash.
    """

    height: float
    mass: float
    sex: str
    lengths: Mapping[str, float] | None = field(default=None, hash=False)

    def __post_init__(self) -> None:
        height = _check_finite("Subject.height", self.height)
        lo, hi = _HEIGHT_RANGE
        if not lo <= height <= hi:
            raise ValueError(f"Subject.height must be in [{lo}, {hi}] m, got {height}")
        object.__setattr__(self, "height", height)
        object.__setattr__(self, "mass", _check_positive("Subject.mass", self.mass))
        _check_sex(self.sex)
        if self.lengths is not None:
            table = de_leva_table(self.sex)
            unknown = sorted(set(self.lengths) - set(table))
            if unknown:
                raise ValueError(
                    f"Subject.lengths has unknown segments {unknown}; known: {sorted(table)}"
                )
            checked = {
                name: _check_positive(f"Subject.lengths[{name!r}]", value)
                for name, value in self.lengths.items()
            }
            object.__setattr__(self, "lengths", MappingProxyType(checked))

    def segment(self, name: str) -> Segment:
        """Inertial parameters of one de Leva segment (one side for limbs).

        Parameters
        ----------
        name : str
            de Leva segment name, e.g. ``"thigh"``.

        Returns
        -------
        Segment
            length = measured length if given, else the de Leva mean length scaled by
            height / reference height; mass = fraction * body mass; com = fraction * length
            from the de Leva proximal end point (for the head and trunk that is the vertex and
            C7, i.e. the upper end); inertia = mass * (r_sagittal * length)^2.
        """
        row = self._row(name)
        if self.lengths is not None and name in self.lengths:
            length = self.lengths[name]
        else:
            length = row.mean_length * self.height / REFERENCE_HEIGHT[self.sex]
        mass = row.mass_fraction * self.mass
        return Segment(
            name=name,
            length=length,
            mass=mass,
            com=row.com_fraction * length,
            inertia=mass * (row.r_sagittal * length) ** 2,
        )

    @property
    def segments(self) -> dict[str, Segment]:
        """All de Leva segments of this subject, by name."""
        return {name: self.segment(name) for name in de_leva_table(self.sex)}

    def hat(self) -> Segment:
        """Head, arms and trunk as one rigid body, proximal joint at the mid-hip, pointing up.

        Assumptions:

        - length = trunk length (mid-hip to C7); the shoulder joints sit at C7 height;
        - trunk COM at ``(1 - c_trunk) * L_trunk`` above the hip (de Leva's trunk is measured
          from C7 down);
        - head on top of C7, COM at ``L_trunk + (1 - c_head) * L_head`` (de Leva's head is
          measured from the vertex down);
        - both arms hang vertically from the shoulder, upper arm, forearm and hand in line,
          each COM at ``c * L`` below its proximal joint;
        - all parts combined with the parallel-axis theorem.

        Returns
        -------
        Segment
            Named ``"hat"``; com measured up from the hip [m].
        """
        trunk = self.segment("trunk")
        head = self.segment("head")
        hat = Segment("hat", trunk.length, trunk.mass, trunk.length - trunk.com, trunk.inertia)
        hat = hat.with_added_mass(head.mass, trunk.length + head.length - head.com, head.inertia)
        joint = trunk.length  # height of the arm segment's proximal joint above the hip [m]
        for name in _ARM_SEGMENTS:
            arm = self.segment(name)
            hat = hat.with_added_mass(2.0 * arm.mass, joint - arm.com, 2.0 * arm.inertia)
            joint -= arm.length
        return hat

    def _row(self, name: str) -> DeLevaRow:
        table = de_leva_table(self.sex)
        if name not in table:
            raise ValueError(f"unknown segment {name!r}; known: {sorted(table)}")
        return table[name]
