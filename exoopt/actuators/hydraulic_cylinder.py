"""Double-acting hydraulic cylinder pinned across a revolute joint (seed 000).

Seed 000 (Glowinski et al. 2021) drives the hip, knee and ankle with
cylinders, each pinned between a point on one segment and a point on the next
(Eq. 2, Fig. 1). This module computes, from the joint angle, what such a
cylinder does; the geometry is derived here from the pin coordinates, not
transcribed from the seed's Eqs. 4-7 (which carry typesetting errors, see
``../shared/seeds/README.md``).

Geometry
--------
A :class:`CylinderSite` names the joint (the tree body whose joint the
cylinder spans: its *upper* segment; the tree parent is the *lower* segment,
or the fixed foot for a root joint) and the directions, in each segment's
frame, of the mounting coordinates. A :class:`Mount` gives each pin as
``along`` (distance from the joint along the segment, into the segment [m])
and ``across`` (perpendicular offset [m]). With the pins relative to the
joint, ``a`` in the lower segment's frame and ``b0`` in the upper one's, and
the upper segment turned by ``phi = s q`` (``s`` the joint's ``axis_sign``)::

    b = R(phi) b0,    L = |b - a|,    r = dL/dq = s (a x b) / L

(``x`` the planar cross product), which is the law of cosines of seed 000
Eq. 7 read correctly, ``L^2 = |a|^2 + |b|^2 - 2 |a| |b| cos(alpha)``, and its
Eq. 12 moment arm ``|a| |b| sin(alpha) / L``, with a sign. The moment arm is
the distance from the joint to the line of action, so ``|r| <= min(|a|, |b|)``.

Transmission angle: ``alpha`` in [0, pi], the angle at the joint between the
two levers (joint to pin), seed 000's alpha of Eq. 7. At 0 and 180 deg the
pins and the joint line up, ``r = 0``, and the joint cannot be driven (seed
000 Section 2.2); the limit keeps ``alpha`` within ``[mu_min, pi - mu_min]``,
i.e. ``sin(alpha) = r L s / (|a| |b|) >= sin(mu_min)`` (smooth). For a short
lever ``|a| << |b|`` it is the angle between the line of action and the short
lever (the crank), ``r ~ |a| sin(alpha)``.

Forces and hydraulics
---------------------
Sign convention: ``F > 0`` is **push** (extension): the cap (full bore)
chamber is pressurised, ``p = F / A_cap``. ``F < 0`` is pull: the rod
(annulus) chamber is pressurised, ``p = -F / A_rod``. By virtual work the
cylinder applies the generalised force ``F r`` to its joint, so ``F = tau / r``
for the joint torque ``tau`` it must supply. The piston velocity is
``v = dL/dt = r qd`` [m/s]; the flow into the pressurised chamber
``Q = A v`` (push) or ``-A_rod v`` (pull) [m^3/s], so the hydraulic power
``p Q = F v`` [W].

All functions are plain arithmetic on their inputs and take floats, numpy
arrays (any broadcastable shape) or CasADi ``SX``/``MX`` expressions
(dispatch as in :mod:`exoopt.dynamics.tree`), so the same code serves tables
and optimisers.

Cylinder mass
-------------
A cylinder's mass is lumped as two equal point masses, one at each pin, each
rigidly on its segment: total mass and COM (midway between the pins, the
cylinder's COM at mid-stroke) are right; the cylinder's rotational inertia
about its COM is approximated (``m L^2 / 4`` instead of about
``m L^2 / 12``; a few 1e-3 kg m^2, against 0.09-2.7 kg m^2 of the body
segments). :func:`cylinder_mass_torques` feeds them through the shared
Newton-Euler recursion as point forces ``-m (a + g)``, so the joint torques
change with the mounting points and stay differentiable in them.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Sequence

import numpy as np

from ..backend import is_symbolic, namespace
from ..dynamics.tree import PlanarTree, PointForce, inverse_dynamics, kinematics
from ..metrics import positive_energy

__all__ = [
    "HydraulicCylinder",
    "CylinderSite",
    "Mount",
    "CylinderGeometry",
    "load_catalogue",
    "catalogue_cylinder",
    "pin_vectors",
    "pin_body_points",
    "geometry",
    "line_of_action",
    "piston_velocity",
    "cylinder_force",
    "supply_flow",
    "movement_energy",
    "supply_energy",
    "margins",
    "cylinder_mass_forces",
    "cylinder_mass_torques",
]


def _where(cond, a, b):
    if is_symbolic(cond, a, b):
        import casadi

        return casadi.if_else(cond, a, b)
    return np.where(cond, a, b)


def _atan2(y, x):
    return namespace(y, x).atan2(y, x) if is_symbolic(y, x) else np.arctan2(y, x)


@dataclass(frozen=True)
class HydraulicCylinder:
    """A double-acting single-rod cylinder (catalogue data, SI units).

    Parameters
    ----------
    name : str
    bore : float
        Piston diameter D [m], > rod.
    rod : float
        Rod diameter d [m], > 0.
    stroke : float
        Stroke [m], > 0.
    dead_length : float
        Pin-to-pin length at full retraction minus the stroke [m], > 0 (the
        catalogue's "installation length = dead length + stroke").
    mass : float
        Mass [kg], >= 0.
    max_pressure : float
        Maximum working pressure [Pa], > 0.
    max_speed : float
        Maximum piston speed [m/s], > 0 (seal limit).
    """

    name: str
    bore: float
    rod: float
    stroke: float
    dead_length: float
    mass: float
    max_pressure: float
    max_speed: float

    def __post_init__(self) -> None:
        for field in ("bore", "rod", "stroke", "dead_length", "mass", "max_pressure", "max_speed"):
            value = float(getattr(self, field))
            if not math.isfinite(value) or value < 0 or (value == 0 and field != "mass"):
                raise ValueError(f"cylinder {self.name!r}: {field} must be finite and > 0 (mass >= 0), got {value}")
            object.__setattr__(self, field, value)
        if not self.rod < self.bore:
            raise ValueError(f"cylinder {self.name!r}: rod ({self.rod} m) must be thinner "
                             f"than the bore ({self.bore} m)")

    @property
    def cap_area(self) -> float:
        """Full-bore piston area pi D^2 / 4 [m^2] (push side)."""
        return math.pi * self.bore**2 / 4

    @property
    def rod_area(self) -> float:
        """Annulus area pi (D^2 - d^2) / 4 [m^2] (pull side)."""
        return math.pi * (self.bore**2 - self.rod**2) / 4

    @property
    def min_length(self) -> float:
        """Pin-to-pin length fully retracted, dead length + stroke [m]."""
        return self.dead_length + self.stroke

    @property
    def max_length(self) -> float:
        """Pin-to-pin length fully extended, min_length + stroke [m]."""
        return self.min_length + self.stroke

    def pressure(self, force):
        """Pressure in the loaded chamber [Pa], >= 0.

        Parameters
        ----------
        force : float, array or CasADi
            Cylinder force [N]; > 0 push (cap side), < 0 pull (rod side).
        """
        return _where(force >= 0, force / self.cap_area, -force / self.rod_area)

    def flow(self, force, velocity):
        """Flow into the pressurised chamber [m^3/s] (negative: oil pushed out of it).

        ``A_cap v`` when pushing, ``-A_rod v`` when pulling, so that
        ``pressure(F) * flow(F, v) == F v``.
        """
        return _where(force >= 0, self.cap_area * velocity, -self.rod_area * velocity)

    def hydraulic_power(self, force, velocity):
        """Hydraulic power p Q delivered to the piston [W] (equals F v)."""
        return self.pressure(force) * self.flow(force, velocity)


@cache
def _catalogue_rows(text: str) -> tuple[HydraulicCylinder, ...]:
    lines = [line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")]
    rows = []
    for row in csv.DictReader(lines):
        try:
            rows.append(HydraulicCylinder(
                name=row["name"],
                bore=float(row["bore_mm"]) / 1000,
                rod=float(row["rod_mm"]) / 1000,
                stroke=float(row["stroke_mm"]) / 1000,
                dead_length=float(row["dead_length_mm"]) / 1000,
                mass=float(row["mass_kg"]),
                max_pressure=float(row["max_pressure_mpa"]) * 1e6,
                max_speed=float(row["max_speed_m_s"]),
            ))
        except (KeyError, TypeError, ValueError) as e:
            raise ValueError(f"cylinder catalogue: bad row {row}: {e}") from None
    names = [c.name for c in rows]
    if not rows or len(set(names)) != len(names):
        raise ValueError(f"cylinder catalogue must have rows with unique names, got {names}")
    return tuple(rows)


def load_catalogue(path: str | Path | None = None) -> tuple[HydraulicCylinder, ...]:
    """Cylinders of a catalogue CSV (default: the shipped ``exoopt/data/cylinders.csv``).

    Columns: ``name, bore_mm, rod_mm, stroke_mm, dead_length_mm, mass_kg,
    max_pressure_mpa, max_speed_m_s``; lines starting with ``#`` are comments.
    """
    if path is None:
        text = resources.files("exoopt").joinpath("data", "cylinders.csv").read_text()
    else:
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"cylinder catalogue {path}: no such file")
        text = path.read_text()
    return _catalogue_rows(text)


def catalogue_cylinder(name: str, path: str | Path | None = None) -> HydraulicCylinder:
    """One cylinder of the catalogue by name."""
    rows = {c.name: c for c in load_catalogue(path)}
    if name not in rows:
        raise ValueError(f"no cylinder {name!r} in the catalogue; available: {sorted(rows)}")
    return rows[name]


def _unit(name: str, v) -> tuple[float, float]:
    v = tuple(float(x) for x in v)
    if len(v) != 2 or abs(math.hypot(*v) - 1.0) > 1e-12:
        raise ValueError(f"{name} must be a unit vector (x, y), got {v}")
    return v


@dataclass(frozen=True)
class CylinderSite:
    """Where a cylinder spans a revolute joint of a :class:`PlanarTree`.

    Parameters
    ----------
    name : str
        E.g. ``"knee"``.
    body : int
        Tree index of the upper segment; the cylinder spans its joint, whose
        parent (``-1``: the fixed world, e.g. the foot on the floor) is the
        lower segment.
    lower_axis, lower_across : (float, float)
        Unit vectors in the lower segment's frame: direction of ``along``
        (from the joint into the lower segment) and of positive ``across``.
    upper_axis, upper_across : (float, float)
        The same in the upper segment's frame.
    """

    name: str
    body: int
    lower_axis: tuple[float, float]
    lower_across: tuple[float, float]
    upper_axis: tuple[float, float] = (0.0, 1.0)
    upper_across: tuple[float, float] = (1.0, 0.0)

    def __post_init__(self) -> None:
        for field in ("lower_axis", "lower_across", "upper_axis", "upper_across"):
            object.__setattr__(self, field, _unit(f"site {self.name!r}: {field}", getattr(self, field)))
        for side in ("lower", "upper"):
            e, n = getattr(self, f"{side}_axis"), getattr(self, f"{side}_across")
            if abs(e[0] * n[0] + e[1] * n[1]) > 1e-12:
                raise ValueError(f"site {self.name!r}: {side}_axis and {side}_across must be perpendicular")

    def check(self, tree: PlanarTree) -> None:
        """Raise ValueError unless the site's joint is a revolute joint of ``tree``."""
        if not 0 <= self.body < tree.n_dof:
            raise ValueError(f"site {self.name!r}: body {self.body} is not in the tree (n_dof {tree.n_dof})")
        if tree.bodies[self.body].joint != "revolute":
            raise ValueError(f"site {self.name!r}: a cylinder can only span a revolute joint")


@dataclass(frozen=True)
class Mount:
    """Pin positions of one cylinder, relative to the joint it spans [m].

    Each field is a float, an array or a CasADi expression (a design variable).
    ``*_along``: distance from the joint along the segment (see
    :class:`CylinderSite`); ``*_across``: perpendicular offset.
    """

    lower_along: object
    lower_across: object
    upper_along: object
    upper_across: object

    def as_tuple(self) -> tuple:
        """``(lower_along, lower_across, upper_along, upper_across)``."""
        return (self.lower_along, self.lower_across, self.upper_along, self.upper_across)


def pin_vectors(site: CylinderSite, mount: Mount):
    """Pins relative to the joint: ``a`` (lower frame) and ``b0`` (upper frame), each (x, y) [m]."""
    (ex, ey), (nx, ny) = site.lower_axis, site.lower_across
    a = (mount.lower_along * ex + mount.lower_across * nx, mount.lower_along * ey + mount.lower_across * ny)
    (ex, ey), (nx, ny) = site.upper_axis, site.upper_across
    b0 = (mount.upper_along * ex + mount.upper_across * nx, mount.upper_along * ey + mount.upper_across * ny)
    return a, b0


def pin_body_points(tree: PlanarTree, site: CylinderSite, mount: Mount):
    """Pins in their bodies' frames (origin at each body's own joint), for point forces.

    Returns
    -------
    (lower_body, lower_point), (upper_body, upper_point)
        Body indices (``-1``: the world) and (x, y) [m].
    """
    site.check(tree)
    a, b0 = pin_vectors(site, mount)
    body = tree.bodies[site.body]
    ox, oy = body.offset  # the joint in the lower body's frame
    return (body.parent, (a[0] + ox, a[1] + oy)), (site.body, b0)


@dataclass(frozen=True)
class CylinderGeometry:
    """Cylinder state at the joint angle(s) it was computed for.

    Attributes (float, array or CasADi, like the inputs)
    ----------------------------------------------------
    length : L, pin to pin [m].
    moment_arm : r = dL/dq [m per rad]; signed, so that the cylinder applies
        the generalised force F r to the joint coordinate.
    transmission_angle : alpha in [0, pi], angle at the joint between the
        levers [rad]; ``sin(alpha) = |r| L / (|a| |b|)``.
    lever_lower, lever_upper : |a|, |b| [m], joint-to-pin distances.
    direction : (ux, uy), unit vector from the lower to the upper pin, in the
        lower segment's frame.
    """

    length: object
    moment_arm: object
    transmission_angle: object
    lever_lower: object
    lever_upper: object
    direction: tuple


def geometry(tree: PlanarTree, site: CylinderSite, mount: Mount, q) -> CylinderGeometry:
    """Length, moment arm and transmission angle from the joint angle.

    Parameters
    ----------
    tree : PlanarTree
    site : CylinderSite
    mount : Mount
    q : float, array (N,) or CasADi
        Coordinate of the spanned joint [rad].
    """
    site.check(tree)
    s = tree.bodies[site.body].axis_sign
    a, b0 = pin_vectors(site, mount)
    ops = namespace(q, *a, *b0)
    phi = s * q
    c, sn = ops.cos(phi), ops.sin(phi)
    bx, by = c * b0[0] - sn * b0[1], sn * b0[0] + c * b0[1]
    dx, dy = bx - a[0], by - a[1]
    length = ops.sqrt(dx * dx + dy * dy)
    arm = s * (a[0] * by - a[1] * bx) / length
    lever_a = ops.sqrt(a[0] * a[0] + a[1] * a[1])
    lever_b = ops.sqrt(b0[0] * b0[0] + b0[1] * b0[1])
    alpha = _atan2(ops.fabs(a[0] * by - a[1] * bx), a[0] * bx + a[1] * by)
    return CylinderGeometry(length, arm, alpha, lever_a, lever_b, (dx / length, dy / length))


def line_of_action(tree: PlanarTree, site: CylinderSite, mount: Mount, q):
    """World-frame angle of the line of action, lower to upper pin [rad] (seed 000 Eq. 8's zeta).

    Parameters
    ----------
    q : sequence of length n_dof
        All joint coordinates (floats, arrays (N,) or CasADi) [rad].
    """
    geo = geometry(tree, site, mount, q[site.body])
    parent = tree.bodies[site.body].parent
    zero = [0.0] * tree.n_dof
    lower = 0.0 if parent < 0 else kinematics(tree, q, zero, zero, velocities=False).theta[parent]
    return lower + _atan2(geo.direction[1], geo.direction[0])


def piston_velocity(moment_arm, qd):
    """Piston (extension) velocity v = dL/dt = r qd [m/s]."""
    return moment_arm * qd


def cylinder_force(tau, moment_arm):
    """Cylinder force F = tau / r [N] (> 0 push) for the joint torque tau [N m] it must supply."""
    return tau / moment_arm


def supply_flow(cylinder: HydraulicCylinder, velocity):
    """Flow drawn from a constant-pressure supply through a 4-way valve [m^3/s].

    The valve fills whichever chamber grows, whatever the load:
    ``A_cap max(v, 0) + A_rod max(-v, 0)``.
    """
    ops = namespace(velocity)
    return cylinder.cap_area * ops.fmax(velocity, 0) + cylinder.rod_area * ops.fmax(-velocity, 0)


def movement_energy(cylinder: HydraulicCylinder, force, velocity, weights) -> float:
    """Positive hydraulic work over a motion, sum w max(p Q, 0) [J] (numeric samples (N,)).

    ``p Q = F v = tau qd``: the mounting changes it only through the cylinder
    masses. Work the load returns to the oil (p Q < 0) is not recovered.
    """
    return float(positive_energy(np.asarray(cylinder.hydraulic_power(force, velocity)), weights))


def supply_energy(cylinder: HydraulicCylinder, velocity, weights, supply_pressure: float) -> float:
    """Energy drawn from a supply at constant pressure p_s, p_s sum w Q_supply [J] (numeric (N,)).

    A valve-controlled cylinder takes ``p_s Q`` from the supply and throttles
    the difference to the load pressure, so this energy grows with the
    displaced volume, i.e. with the moment arm: the trade-off against force.
    """
    return float(supply_pressure * np.sum(np.asarray(weights) * supply_flow(cylinder, np.asarray(velocity))))


def margins(cylinder: HydraulicCylinder, geo: CylinderGeometry, force, velocity,
            min_transmission_angle: float, pressure_limit: float | None = None) -> dict:
    """Normalised limit margins per sample, >= 0 where the limit holds (numeric arrays (N,)).

    Returns
    -------
    dict of str to ndarray (N,)
        ``stroke_min`` (L - L_min) / stroke, ``stroke_max`` (L_max - L) / stroke,
        ``pressure`` 1 - p / p_lim, ``speed`` 1 - |v| / v_max,
        ``transmission`` (min(alpha, pi - alpha) - mu_min) / mu_min;
        ``p_lim`` = ``pressure_limit``
        [Pa] if given (e.g. a lower supply pressure), else the cylinder's
        ``max_pressure``.
    """
    if not 0 < min_transmission_angle < math.pi / 2:
        raise ValueError(f"min_transmission_angle must be in (0, pi/2) rad, got {min_transmission_angle}")
    p_lim = cylinder.max_pressure if pressure_limit is None else float(pressure_limit)
    length, alpha = np.asarray(geo.length), np.asarray(geo.transmission_angle)
    return {
        "stroke_min": (length - cylinder.min_length) / cylinder.stroke,
        "stroke_max": (cylinder.max_length - length) / cylinder.stroke,
        "pressure": 1.0 - np.asarray(cylinder.pressure(force)) / p_lim,
        "speed": 1.0 - np.abs(velocity) / cylinder.max_speed,
        "transmission": np.minimum(alpha, np.pi - alpha) / min_transmission_angle - 1.0,
    }


def cylinder_mass_forces(tree: PlanarTree, sites: Sequence[CylinderSite], mounts: Sequence[Mount],
                         masses: Sequence[float], q, qd, qdd) -> list[PointForce]:
    """Point forces -m (a + g) of the cylinders' pin masses (half a cylinder at each pin).

    Parameters
    ----------
    sites, mounts, masses : sequences of equal length
        One cylinder each; masses [kg].
    q, qd, qdd : sequences of length n_dof (floats, arrays (N,) or CasADi)

    Returns
    -------
    list of PointForce
        Pins on the world (fixed foot) load no joint and are left out.
    """
    if not len(sites) == len(mounts) == len(masses):
        raise ValueError(f"sites, mounts and masses must have equal lengths, "
                         f"got {len(sites)}, {len(mounts)}, {len(masses)}")
    k = kinematics(tree, q, qd, qdd, gravity=tree.gravity, velocities=False)
    forces = []
    for site, mount, mass in zip(sites, mounts, masses):
        if mass < 0:
            raise ValueError(f"cylinder mass must be >= 0 kg, got {mass}")
        for body, (px, py) in pin_body_points(tree, site, mount):
            if body < 0 or mass == 0:
                continue
            b = tree.bodies[body]
            c, s = k.cos[body], k.sin[body]
            rx, ry = px - b.com[0], py - b.com[1]
            dx, dy = c * rx - s * ry, s * rx + c * ry  # COM -> pin, world frame
            w2 = k.omega[body] * k.omega[body]
            ax = k.acx[body] - k.alpha[body] * dy - w2 * dx  # includes the fictitious +g
            ay = k.acy[body] + k.alpha[body] * dx - w2 * dy
            m = 0.5 * float(mass)
            forces.append(PointForce(body, (px, py), -m * ax, -m * ay))
    return forces


def cylinder_mass_torques(tree: PlanarTree, sites: Sequence[CylinderSite], mounts: Sequence[Mount],
                          masses: Sequence[float], q, qd, qdd) -> list:
    """Extra joint torques [N m] that carrying the cylinders' masses costs.

    Inverse dynamics of a massless copy of ``tree`` loaded only by
    :func:`cylinder_mass_forces`; since the recursion is linear in the
    loads, add the result to the body's own torques.

    Returns
    -------
    list of length n_dof (floats, arrays (N,) or CasADi)
    """
    massless = PlanarTree(tuple(dataclasses.replace(b, mass=0.0, inertia=0.0) for b in tree.bodies), tree.gravity)
    forces = cylinder_mass_forces(tree, sites, mounts, masses, q, qd, qdd)
    return inverse_dynamics(massless, q, qd, qdd, forces).tau
