"""Planar (sagittal) kinematic tree and its recursive Newton-Euler dynamics.

The recursion is written once, on plain arithmetic and ``sin``/``cos``, so the
same code runs on

* numpy arrays of shape (N,) per coordinate: the fast vectorised path, one pass
  over all N samples, no per-sample Python loop;
* CasADi ``SX``/``MX`` symbols: the symbolic path every optimiser
  differentiates (see :mod:`exoopt.dynamics.symbolic`).

Conventions
-----------
World frame: x forward, y up [m]; gravity ``-g`` along y. Angles are
counter-clockwise positive [rad]. Every body has exactly one joint to its
parent (or to the world for ``parent == -1``):

* ``"revolute"``: the body turns by ``axis_sign * q`` relative to its parent,
  so a joint coordinate can follow an anatomical convention (flexion positive)
  whichever way it turns in the plane. The generalised force is
  ``axis_sign`` times the moment the parent applies to the body [N m].
* ``"prismatic_x"`` / ``"prismatic_y"``: the body slides by ``q`` [m] along the
  parent frame's x / y axis; the generalised force is the force along it [N].

Body frames: the joint sits at the body-frame origin; ``com`` is given in the
body frame; ``offset`` is the joint's position in the parent's body frame.
``inertia`` is the moment of inertia about the body's own COM [kg m^2].
Generalised torques ``tau`` are what the joint actuators must apply so that
the prescribed motion happens, with the external forces given.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

JOINT_TYPES = ("revolute", "prismatic_x", "prismatic_y")


@dataclass(frozen=True)
class Body:
    """One rigid body and the joint that connects it to its parent.

    Parameters
    ----------
    name : str
        Unique body name; the joint coordinate carries the same name.
    parent : int
        Index of the parent body in the tree, ``-1`` for the world.
    mass : float
        Mass [kg], >= 0 (massless bodies build floating bases).
    com : tuple of float
        COM in the body frame (x, y) [m].
    inertia : float
        Moment of inertia about the COM, sagittal axis [kg m^2], >= 0.
    offset : tuple of float
        Joint position in the parent body frame (x, y) [m].
    joint : str
        One of ``"revolute"``, ``"prismatic_x"``, ``"prismatic_y"``.
    axis_sign : float
        +1 or -1: direction in which a positive coordinate turns the body
        (revolute only).
    """

    name: str
    parent: int
    mass: float
    com: tuple[float, float] = (0.0, 0.0)
    inertia: float = 0.0
    offset: tuple[float, float] = (0.0, 0.0)
    joint: str = "revolute"
    axis_sign: float = 1.0

    def __post_init__(self) -> None:
        if self.joint not in JOINT_TYPES:
            raise ValueError(f"body {self.name!r}: joint must be one of {JOINT_TYPES}, got {self.joint!r}")
        if self.mass < 0 or self.inertia < 0:
            raise ValueError(f"body {self.name!r}: mass and inertia must be >= 0")
        if self.axis_sign not in (1.0, -1.0):
            raise ValueError(f"body {self.name!r}: axis_sign must be +1 or -1")


@dataclass(frozen=True)
class PlanarTree:
    """A planar kinematic tree: bodies in topological order (parent before child).

    Parameters
    ----------
    bodies : sequence of Body
    gravity : float
        Magnitude of gravitational acceleration [m/s^2], acting along -y.
    """

    bodies: tuple[Body, ...]
    gravity: float = 9.81
    names: tuple[str, ...] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "bodies", tuple(self.bodies))
        for i, b in enumerate(self.bodies):
            if not -1 <= b.parent < i:
                raise ValueError(f"body {b.name!r} (index {i}) has parent {b.parent}: parents must come first")
        names = tuple(b.name for b in self.bodies)
        if len(set(names)) != len(names):
            raise ValueError(f"body names must be unique, got {names}")
        object.__setattr__(self, "names", names)

    @property
    def n_dof(self) -> int:
        """Number of joint coordinates (one per body)."""
        return len(self.bodies)

    def index(self, name: str) -> int:
        """Index of the body/coordinate called ``name``."""
        try:
            return self.names.index(name)
        except ValueError:
            raise ValueError(f"no body {name!r}; bodies are {self.names}") from None


@dataclass(frozen=True)
class PointForce:
    """An external force on a body, world-frame components.

    Parameters
    ----------
    body : int
        Index of the body the force acts on.
    point : tuple of float
        Point of application in the body frame (x, y) [m].
    fx, fy : float or array (N,) or CasADi expression
        Force components in the world frame [N].
    moment : float or array (N,) or CasADi expression
        Additional pure couple on the body [N m] (counter-clockwise positive).
    """

    body: int
    point: tuple[float, float]
    fx: object = 0.0
    fy: object = 0.0
    moment: object = 0.0


def _ops(*values):
    """numpy for numeric input, casadi for symbolic input."""
    for v in values:
        if type(v).__module__.startswith("casadi"):
            import casadi

            return casadi
    return np


def _cross(ax, ay, bx, by):
    """z component of the 2-D cross product a x b."""
    return ax * by - ay * bx


@dataclass
class Kinematics:
    """World-frame kinematics of every body (lists indexed like the bodies).

    Each entry is a scalar, an array (N,) or a CasADi expression.
    ``theta``/``omega``/``alpha``: absolute angle [rad], angular velocity
    [rad/s] and acceleration [rad/s^2]; ``o*``: joint origin position [m];
    ``c*``: COM position [m]; ``v*``/``a*``: their velocities and
    accelerations (accelerations include the fictitious +g upward when
    ``with_gravity`` was set).
    """

    theta: list
    omega: list
    alpha: list
    ox: list
    oy: list
    cx: list
    cy: list
    vcx: list
    vcy: list
    acx: list
    acy: list


def kinematics(tree: PlanarTree, q, qd, qdd, gravity: float = 0.0) -> Kinematics:
    """Outward recursion: positions, velocities and accelerations of all bodies.

    Parameters
    ----------
    tree : PlanarTree
    q, qd, qdd : sequence of length n_dof
        Joint coordinates, rates and accelerations; each item a float, an array
        of shape (N,) or a CasADi expression.
    gravity : float
        Upward acceleration added to the world origin [m/s^2] (the standard
        RNEA trick: it turns into the weight of every body).

    Returns
    -------
    Kinematics
    """
    ops = _ops(*q, *qd, *qdd)
    n = tree.n_dof
    th, om, al = [None] * n, [None] * n, [None] * n
    ox, oy, vx, vy, ax, ay = [None] * n, [None] * n, [None] * n, [None] * n, [None] * n, [None] * n
    cx, cy, vcx, vcy, acx, acy = [None] * n, [None] * n, [None] * n, [None] * n, [None] * n, [None] * n
    for i, b in enumerate(tree.bodies):
        if b.parent < 0:
            pth, pom, pal = 0.0, 0.0, 0.0
            pox, poy, pvx, pvy, pax, pay = 0.0, 0.0, 0.0, 0.0, 0.0, gravity
        else:
            p = b.parent
            pth, pom, pal = th[p], om[p], al[p]
            pox, poy, pvx, pvy, pax, pay = ox[p], oy[p], vx[p], vy[p], ax[p], ay[p]
        c, s = ops.cos(pth), ops.sin(pth)
        # joint origin relative to the parent origin, world frame
        rx = c * b.offset[0] - s * b.offset[1]
        ry = s * b.offset[0] + c * b.offset[1]
        if b.joint == "revolute":
            th[i] = pth + b.axis_sign * q[i]
            om[i] = pom + b.axis_sign * qd[i]
            al[i] = pal + b.axis_sign * qdd[i]
            slide_x = slide_y = 0.0
            vsx = vsy = asx = asy = 0.0
        else:
            th[i], om[i], al[i] = pth, pom, pal
            ux, uy = (c, s) if b.joint == "prismatic_x" else (-s, c)
            slide_x, slide_y = ux * q[i], uy * q[i]
            rx, ry = rx + slide_x, ry + slide_y
            # relative velocity/acceleration of the slider and its Coriolis term
            vsx, vsy = ux * qd[i], uy * qd[i]
            asx = ux * qdd[i] - 2.0 * pom * vsy
            asy = uy * qdd[i] + 2.0 * pom * vsx
        ox[i], oy[i] = pox + rx, poy + ry
        vx[i] = pvx - pom * ry + vsx
        vy[i] = pvy + pom * rx + vsy
        ax[i] = pax - pal * ry - pom * pom * rx + asx
        ay[i] = pay + pal * rx - pom * pom * ry + asy
        cb, sb = ops.cos(th[i]), ops.sin(th[i])
        rhox = cb * b.com[0] - sb * b.com[1]
        rhoy = sb * b.com[0] + cb * b.com[1]
        cx[i], cy[i] = ox[i] + rhox, oy[i] + rhoy
        vcx[i] = vx[i] - om[i] * rhoy
        vcy[i] = vy[i] + om[i] * rhox
        acx[i] = ax[i] - al[i] * rhoy - om[i] * om[i] * rhox
        acy[i] = ay[i] + al[i] * rhox - om[i] * om[i] * rhoy
    return Kinematics(th, om, al, ox, oy, cx, cy, vcx, vcy, acx, acy)


@dataclass
class InverseDynamicsResult:
    """Output of :func:`inverse_dynamics` (lists indexed like the bodies).

    ``tau``: generalised joint forces [N m or N]; ``fx``/``fy``: force the
    parent (or the world) applies to each body at its joint, world frame [N];
    ``moment``: moment the parent applies about the joint [N m].
    """

    tau: list
    fx: list
    fy: list
    moment: list


def inverse_dynamics(
    tree: PlanarTree,
    q,
    qd,
    qdd,
    forces: Sequence[PointForce] = (),
    gravity: float | None = None,
) -> InverseDynamicsResult:
    """Recursive Newton-Euler inverse dynamics (seed 003 Section 3.4, planar).

    Outward pass (:func:`kinematics`) for the COM accelerations, inward pass
    summing each body's inertial wrench, its children's joint wrenches and the
    external forces.

    Parameters
    ----------
    tree : PlanarTree
    q, qd, qdd : sequence of length n_dof
        Each item a float, an array (N,) or a CasADi expression [rad or m and
        their rates].
    forces : sequence of PointForce
        External forces and couples on the bodies.
    gravity : float, optional
        Override ``tree.gravity`` [m/s^2] (0 gives the velocity-only terms).

    Returns
    -------
    InverseDynamicsResult
    """
    g = tree.gravity if gravity is None else gravity
    k = kinematics(tree, q, qd, qdd, gravity=g)
    n = tree.n_dof
    fx = [b.mass * k.acx[i] for i, b in enumerate(tree.bodies)]
    fy = [b.mass * k.acy[i] for i, b in enumerate(tree.bodies)]
    # moment about the body's joint origin
    mo = [
        b.inertia * k.alpha[i]
        + _cross(k.cx[i] - k.ox[i], k.cy[i] - k.oy[i], fx[i], fy[i])
        for i, b in enumerate(tree.bodies)
    ]
    ops = _ops(*q, *qd, *qdd)
    for f in forces:
        i = f.body
        c, s = ops.cos(k.theta[i]), ops.sin(k.theta[i])
        px = c * f.point[0] - s * f.point[1]
        py = s * f.point[0] + c * f.point[1]
        fx[i] = fx[i] - f.fx
        fy[i] = fy[i] - f.fy
        mo[i] = mo[i] - _cross(px, py, f.fx, f.fy) - f.moment
    tau = [None] * n
    for i in range(n - 1, -1, -1):
        b = tree.bodies[i]
        if b.joint == "revolute":
            tau[i] = b.axis_sign * mo[i]
        else:
            pth = k.theta[b.parent] if b.parent >= 0 else 0.0
            c, s = ops.cos(pth), ops.sin(pth)
            ux, uy = (c, s) if b.joint == "prismatic_x" else (-s, c)
            tau[i] = ux * fx[i] + uy * fy[i]
        p = b.parent
        if p >= 0:
            fx[p] = fx[p] + fx[i]
            fy[p] = fy[p] + fy[i]
            mo[p] = mo[p] + mo[i] + _cross(k.ox[i] - k.ox[p], k.oy[i] - k.oy[p], fx[i], fy[i])
    return InverseDynamicsResult(tau, fx, fy, mo)


def energy(tree: PlanarTree, q, qd):
    """Kinetic and potential energy [J].

    Parameters
    ----------
    tree : PlanarTree
    q, qd : sequence of length n_dof (floats, arrays (N,) or CasADi)

    Returns
    -------
    kinetic, potential : same type as the inputs
        Potential energy is zero at y = 0.
    """
    zero = [0.0] * tree.n_dof
    k = kinematics(tree, q, qd, zero)
    kin, pot = 0.0, 0.0
    for i, b in enumerate(tree.bodies):
        kin = kin + 0.5 * b.mass * (k.vcx[i] ** 2 + k.vcy[i] ** 2) + 0.5 * b.inertia * k.omega[i] ** 2
        pot = pot + b.mass * tree.gravity * k.cy[i]
    return kin, pot


def center_of_mass(tree: PlanarTree, q):
    """Whole-body COM (x, y) [m] of the tree (massless bodies ignored).

    Parameters
    ----------
    tree : PlanarTree
    q : sequence of length n_dof (floats, arrays (N,) or CasADi)
    """
    zero = [0.0] * tree.n_dof
    k = kinematics(tree, q, zero, zero)
    total = sum(b.mass for b in tree.bodies)
    if total <= 0:
        raise ValueError("the tree has no mass")
    x = sum(b.mass * k.cx[i] for i, b in enumerate(tree.bodies)) / total
    y = sum(b.mass * k.cy[i] for i, b in enumerate(tree.bodies)) / total
    return x, y


def columns(a) -> list:
    """Split an array (N, n) into n columns (N,), or a vector (n,) into floats."""
    a = np.asarray(a, dtype=float)
    if a.ndim == 1:
        return [float(v) for v in a]
    if a.ndim != 2:
        raise ValueError(f"expected shape (N, n) or (n,), got {a.shape}")
    return [np.ascontiguousarray(a[:, j]) for j in range(a.shape[1])]


def stack(cols: Sequence, n_samples: int | None = None) -> np.ndarray:
    """Stack per-coordinate results into an array (N, n) (scalars broadcast)."""
    arrs = [np.asarray(c, dtype=float) for c in cols]
    n = n_samples or max((a.size for a in arrs), default=1)
    return np.column_stack([np.broadcast_to(a, (n,)) for a in arrs])
