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

from ..backend import namespace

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
        # plain floats: the recursion skips products with exact model zeros and ones
        for name in ("mass", "inertia", "axis_sign"):
            object.__setattr__(self, name, float(getattr(self, name)))
        for name in ("com", "offset"):
            v = tuple(float(x) for x in getattr(self, name))
            if len(v) != 2:
                raise ValueError(f"body {self.name!r}: {name} must be (x, y), got {v}")
            object.__setattr__(self, name, v)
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


@dataclass
class Kinematics:
    """World-frame kinematics of every body (lists indexed like the bodies).

    Each entry is a scalar, an array (N,) or a CasADi expression.
    ``theta``/``omega``/``alpha``: absolute angle [rad], angular velocity
    [rad/s] and acceleration [rad/s^2]; ``o*``: joint origin position [m];
    ``c*``: COM position [m]; ``vc*``/``ac*``: COM velocities and
    accelerations (accelerations include the fictitious +g upward when
    ``gravity`` was given); ``cos``/``sin``: of ``theta``.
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
    cos: list
    sin: list


def _mul(a, b):
    """a * b, skipping the work where a model constant makes it trivial."""
    if isinstance(a, float):
        if a == 0.0:
            return 0.0
        if a == 1.0:
            return b
        if a == -1.0:
            return -b
    if isinstance(b, float):
        if b == 0.0:
            return 0.0
        if b == 1.0:
            return a
    return a * b


def _add(a, b):
    if isinstance(a, float) and a == 0.0:
        return b
    if isinstance(b, float) and b == 0.0:
        return a
    return a + b


def _sub(a, b):
    if isinstance(b, float) and b == 0.0:
        return a
    if isinstance(a, float) and a == 0.0:
        return -b
    return a - b


def _rot(c, s, x: float, y: float):
    """World-frame components of the body-frame vector (x, y): R(theta) (x, y)."""
    return _sub(_mul(c, x), _mul(s, y)), _add(_mul(s, x), _mul(c, y))


def kinematics(tree: PlanarTree, q, qd, qdd, gravity: float = 0.0, velocities: bool = True) -> Kinematics:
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
    velocities : bool
        Also compute the COM velocities (``vcx``, ``vcy``; None otherwise).
        Inverse dynamics does not need them.

    Returns
    -------
    Kinematics
    """
    ops = namespace(*q, *qd, *qdd)
    n = tree.n_dof
    th, om, al, cos_, sin_ = [None] * n, [None] * n, [None] * n, [None] * n, [None] * n
    ox, oy, vx, vy, ax, ay = [None] * n, [None] * n, [None] * n, [None] * n, [None] * n, [None] * n
    cx, cy, vcx, vcy, acx, acy = [None] * n, [None] * n, [None] * n, [None] * n, [None] * n, [None] * n
    for i, b in enumerate(tree.bodies):
        if b.parent < 0:
            pth, pom, pal, c, s = 0.0, 0.0, 0.0, 1.0, 0.0
            pox, poy, pvx, pvy, pax, pay = 0.0, 0.0, 0.0, 0.0, 0.0, float(gravity)
        else:
            p = b.parent
            pth, pom, pal, c, s = th[p], om[p], al[p], cos_[p], sin_[p]
            pox, poy, pvx, pvy, pax, pay = ox[p], oy[p], vx[p], vy[p], ax[p], ay[p]
        # joint origin relative to the parent origin, world frame
        rx, ry = _rot(c, s, *b.offset)
        vsx = vsy = asx = asy = 0.0
        if b.joint == "revolute":
            th[i] = _add(pth, _mul(b.axis_sign, q[i]))
            om[i] = _add(pom, _mul(b.axis_sign, qd[i]))
            al[i] = _add(pal, _mul(b.axis_sign, qdd[i]))
            cos_[i], sin_[i] = ops.cos(th[i]), ops.sin(th[i])
        else:
            th[i], om[i], al[i], cos_[i], sin_[i] = pth, pom, pal, c, s
            ux, uy = (c, s) if b.joint == "prismatic_x" else (_mul(-1.0, s), c)
            rx, ry = _add(rx, _mul(ux, q[i])), _add(ry, _mul(uy, q[i]))
            # relative velocity/acceleration of the slider and its Coriolis term
            vsx, vsy = _mul(ux, qd[i]), _mul(uy, qd[i])
            asx = _sub(_mul(ux, qdd[i]), _mul(_mul(2.0, pom), vsy))
            asy = _add(_mul(uy, qdd[i]), _mul(_mul(2.0, pom), vsx))
        ox[i], oy[i] = _add(pox, rx), _add(poy, ry)
        pom2 = _mul(pom, pom)
        ax[i] = _add(_sub(_sub(pax, _mul(pal, ry)), _mul(pom2, rx)), asx)
        ay[i] = _add(_sub(_add(pay, _mul(pal, rx)), _mul(pom2, ry)), asy)
        rhox, rhoy = _rot(cos_[i], sin_[i], *b.com)
        cx[i], cy[i] = _add(ox[i], rhox), _add(oy[i], rhoy)
        om2 = _mul(om[i], om[i])
        acx[i] = _sub(_sub(ax[i], _mul(al[i], rhoy)), _mul(om2, rhox))
        acy[i] = _sub(_add(ay[i], _mul(al[i], rhox)), _mul(om2, rhoy))
        if velocities:
            vx[i] = _add(_sub(pvx, _mul(pom, ry)), vsx)
            vy[i] = _add(_add(pvy, _mul(pom, rx)), vsy)
            vcx[i] = _sub(vx[i], _mul(om[i], rhoy))
            vcy[i] = _add(vy[i], _mul(om[i], rhox))
    return Kinematics(th, om, al, ox, oy, cx, cy, vcx, vcy, acx, acy, cos_, sin_)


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
    k = kinematics(tree, q, qd, qdd, gravity=g, velocities=False)
    n = tree.n_dof
    fx = [_mul(b.mass, k.acx[i]) for i, b in enumerate(tree.bodies)]
    fy = [_mul(b.mass, k.acy[i]) for i, b in enumerate(tree.bodies)]
    # moment about the body's joint origin
    mo = []
    for i, b in enumerate(tree.bodies):
        rhox, rhoy = _rot(k.cos[i], k.sin[i], *b.com)
        mo.append(_add(_mul(b.inertia, k.alpha[i]), _sub(_mul(rhox, fy[i]), _mul(rhoy, fx[i]))))
    for f in forces:
        i = f.body
        px, py = _rot(k.cos[i], k.sin[i], *f.point)
        fx[i] = _sub(fx[i], f.fx)
        fy[i] = _sub(fy[i], f.fy)
        mo[i] = _sub(_sub(mo[i], _sub(_mul(px, f.fy), _mul(py, f.fx))), f.moment)
    tau = [None] * n
    for i in range(n - 1, -1, -1):
        b = tree.bodies[i]
        if b.joint == "revolute":
            tau[i] = _mul(b.axis_sign, mo[i])
        else:
            c, s = (k.cos[b.parent], k.sin[b.parent]) if b.parent >= 0 else (1.0, 0.0)
            ux, uy = (c, s) if b.joint == "prismatic_x" else (_mul(-1.0, s), c)
            tau[i] = _add(_mul(ux, fx[i]), _mul(uy, fy[i]))
        p = b.parent
        if p >= 0:
            rx, ry = _sub(k.ox[i], k.ox[p]), _sub(k.oy[i], k.oy[p])
            fx[p] = _add(fx[p], fx[i])
            fy[p] = _add(fy[p], fy[i])
            mo[p] = _add(_add(mo[p], mo[i]), _sub(_mul(rx, fy[i]), _mul(ry, fx[i])))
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
    k = kinematics(tree, q, zero, zero, velocities=False)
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
