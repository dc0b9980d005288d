"""The balancing ankle of the sit-to-stand (seed 001 Section 3.3, Eqs. 5 and 8).

The ankle (unactuated in the seed's exoskeleton) is not prescribed: it is
solved per sample so that the balance point stays at a chosen horizontal
position over the feet, and its rates follow by implicit differentiation.
The balance point is either the whole-body COG (seed 001 Eq. 5, rearranged
in closed form below, :func:`ankle_for_cog`) or, with a crutch force at the
shoulder (Eq. 8), the feet's static centre of pressure (:func:`ankle_for_cop`:
the seed sets "the zero moment point ... at a specific point in the support
polygon of the feet"; with a crutch the feet carry only ``W - F_c`` and the
COG is no longer where they push). Both conditions are quasi-static: the
inertial terms are neglected, as in the seed's "static center of gravity".

Every function here is plain arithmetic on ``sin``/``cos``: numpy arrays go
through numpy, CasADi symbols through CasADi (:mod:`exoopt.backend`), so the
timing optimiser (:mod:`exoopt.optimise.timing`) differentiates the same code.
"""

from __future__ import annotations

import numpy as np

from ..backend import is_symbolic, namespace
from ..dynamics.sit_to_stand import JOINTS, TriplePendulum
from .trajectory import JointMotion

__all__ = [
    "cog_moments",
    "balance_moments",
    "ankle_for_cog",
    "ankle_for_cop",
    "ankle_rates",
    "BALANCES",
    "balanced_motion",
    "cog_held_motion",
]


def cog_moments(model: TriplePendulum) -> tuple[float, float, float]:
    """First mass moments ``c1, c2, c3`` [kg m] of seed 001 Eq. 5.

    ``M x_cog = c1 sin(phi1) + c2 sin(phi1 - phi2) + c3 sin(phi1 - phi2 + phi3)``
    with ``c1 = m1 d1 + (m2 + m3) l1``, ``c2 = m2 d2 + m3 l2``, ``c3 = m3 d3``
    (the seed's third row of r_x writes ``l3`` for the HAT COM distance ``d3``).
    """
    (m1, m2, m3), (d1, d2, d3) = model.masses, model.com
    return m1 * d1 + (m2 + m3) * model.l1, m2 * d2 + m3 * model.l2, m3 * d3


def balance_moments(model: TriplePendulum, crutch_force=0.0):
    """Moments ``c1', c2', c3'`` [kg m] and mass ``M'`` [kg] of the static balance with a crutch.

    With a vertical (upward) crutch force ``F`` at the shoulder (seed 001
    Eq. 8), ``x_sh = l1 sin(th1) + l2 sin(th2) + l4 sin(th3)``, the feet carry
    ``W - F`` (``W = M g``) and, statically, their centre of pressure is
    ``x_cop = (W x_cog - F x_sh) / (W - F)``. With ``f = F / g`` that is

    ``(M - f) x_cop = sum_k (c_k - f l_k) sin(th_k)``, ``(l_1, l_2, l_3) = (l1, l2, l4)``,

    the form of Eq. 5 with ``c_k' = c_k - f l_k`` and ``M' = M - f`` (the
    crutch acts like a mass ``-f`` at the shoulder). ``F = 0`` gives
    :func:`cog_moments` and ``M``.

    Parameters
    ----------
    model : TriplePendulum
    crutch_force : float, ndarray (N,) or CasADi
        Upward crutch force ``F`` [N].

    Returns
    -------
    c1, c2, c3, mass : same type as ``crutch_force``
        [kg m], [kg].
    """
    c1, c2, c3 = cog_moments(model)
    f = crutch_force / model.gravity
    return (c1 - f * model.l1, c2 - f * model.l2, c3 - f * model.crutch_lever, model.total_mass - f)


def _broadcast_item(value, shape, i) -> float:
    return float(np.ravel(np.broadcast_to(np.asarray(value, dtype=float), shape))[i])


def _solve_ankle(moments, mass, phi2, phi3, x, what: str, crutch_force=0.0):
    """``phi1`` with ``sum_k c_k sin(th_k) = mass x`` (closed form of Eq. 5, see :func:`ankle_for_cog`)."""
    c1, c2, c3 = moments
    ops = namespace(phi2, phi3, x, c1, c2, c3, mass)
    beta = phi2 - phi3
    a = c1 + c2 * ops.cos(phi2) + c3 * ops.cos(beta)
    b = c2 * ops.sin(phi2) + c3 * ops.sin(beta)
    ratio = mass * x / ops.sqrt(a * a + b * b)
    if ops is np:
        ratio = np.asarray(ratio, dtype=float)
        bad = np.flatnonzero(~(np.abs(ratio) <= 1.0))
        if bad.size:
            i, shape = int(bad[0]), ratio.shape
            reach = float(np.ravel(np.hypot(a, b) / np.abs(mass) * np.ones(shape))[i])
            name, point = ("COG", "x_cog") if what == "cog" else ("centre of pressure", "x_cop")
            force = "" if what == "cog" else f", crutch force {_broadcast_item(crutch_force, shape, i):.1f} N"
            raise ValueError(
                f"no ankle angle holds the {name} at {point} = {_broadcast_item(x, shape, i):.4f} m "
                f"at sample {i} (knee {_broadcast_item(phi2, shape, i):.3f} rad, "
                f"hip {_broadcast_item(phi3, shape, i):.3f} rad{force}): the {name} can reach only "
                f"{reach:.4f} m from the ankle in that posture ({bad.size} samples affected)")
    return ops.atan2(b, a) + ops.asin(ratio)


def ankle_for_cog(model: TriplePendulum, phi2, phi3, x_cog):
    """Ankle angle phi1 that puts the whole-body COG at ``x_cog`` (seed 001 Eq. 5), exactly.

    Eq. 5 is ``M x_cog = A sin(phi1) - B cos(phi1) = R sin(phi1 - gamma)`` with
    ``A = c1 + c2 cos(phi2) + c3 cos(phi2 - phi3)``,
    ``B = c2 sin(phi2) + c3 sin(phi2 - phi3)`` (:func:`cog_moments`),
    ``R = hypot(A, B)``, ``gamma = atan2(B, A)``, so
    ``phi1 = gamma + asin(M x_cog / R)``. Of the two solutions this is the one
    with ``dx_cog/dphi1 = R cos(phi1 - gamma) > 0`` (the body upright over the
    feet, leaning the shank forward moves the COG forward).

    Parameters
    ----------
    model : TriplePendulum
    phi2, phi3 : float, ndarray (N,) or CasADi
        Knee and hip flexion [rad].
    x_cog : float or ndarray (N,)
        Desired COG position ahead of the ankle [m].

    Returns
    -------
    phi1 : same type as ``phi2``
        Shank inclination [rad].

    Raises
    ------
    ValueError
        (numeric input) where ``|M x_cog| > R``: with that knee and hip angle
        no ankle angle can hold the COG there (the body's COG cannot reach
        that far from the ankle).
    """
    return _solve_ankle(cog_moments(model), model.total_mass, phi2, phi3, x_cog, "cog")


def ankle_for_cop(model: TriplePendulum, phi2, phi3, x_cop, crutch_force):
    """Ankle angle phi1 that puts the feet's static centre of pressure at ``x_cop``, exactly.

    Seed 001 Section 3.3 chooses the unactuated ankle "so that the zero moment
    point can be set at a specific point in the support polygon of the feet".
    With a vertical crutch force ``F`` at the shoulder the feet carry only
    ``W - F`` and their centre of pressure is

    ``x_cop = (W x_cog - F x_sh) / (W - F)``,

    which, like Eq. 5, is ``A' sin(phi1) - B' cos(phi1)`` over ``M'`` for given
    knee and hip angles (:func:`balance_moments`); it is solved by the same
    closed form as :func:`ankle_for_cog` (same branch,
    ``d x_cop / d phi1 > 0``). ``F = 0`` gives :func:`ankle_for_cog` exactly.

    *Quasi-static*: the balance condition holds the moments of gravity and of
    the crutch only; the inertial terms (COM accelerations) are neglected, as
    in the seed's "static center of gravity" (at the seed's pace they shift
    the true ZMP by millimetres to a few centimetres). The floor supplies the
    ankle torque ``-(W - F) x_cop`` of the feet-fixed model at rest.

    Parameters
    ----------
    model : TriplePendulum
    phi2, phi3 : float, ndarray (N,) or CasADi
        Knee and hip flexion [rad].
    x_cop : float or ndarray (N,)
        Desired centre of pressure ahead of the ankle [m].
    crutch_force : float, ndarray (N,) or CasADi
        Upward crutch force at the shoulder [N], per sample if an array.

    Returns
    -------
    phi1 : same type as ``phi2``
        Shank inclination [rad].

    Raises
    ------
    ValueError
        (numeric input) where ``F >= W`` (the feet would lift: no centre of
        pressure), where no ankle angle puts the centre of pressure at
        ``x_cop`` in that posture, or where the solution is not upright
        (``cos(phi1) <= 0``: only with a crutch force carrying most of the
        weight, about 0.6 W for adult proportions, beyond which leaning the
        shank forward moves the centre of pressure back).

    Notes
    -----
    ``W = M g`` is the weight above the ankles (the model's mass); the feet's
    own weight rests on the floor and is not part of the balance condition.
    """
    c1, c2, c3, mass = balance_moments(model, crutch_force)
    weight = model.total_mass * model.gravity
    if not is_symbolic(crutch_force):
        force = np.asarray(crutch_force, dtype=float)
        lifted = np.flatnonzero(~(np.ravel(force) < weight))
        if lifted.size:
            i = int(lifted[0])
            raise ValueError(
                f"crutch force {float(np.ravel(force)[i]):.1f} N at sample {i} is not below the body weight "
                f"W = {weight:.1f} N: the feet would lift off and have no centre of pressure "
                f"({lifted.size} samples affected)")
    phi1 = _solve_ankle((c1, c2, c3), mass, phi2, phi3, x_cop, "cop", crutch_force)
    if not is_symbolic(phi1):
        down = np.flatnonzero(~(np.cos(np.ravel(phi1)) > 0.0))
        if down.size:
            i = int(down[0])
            raise ValueError(
                f"no upright ankle angle puts the centre of pressure at x_cop = "
                f"{_broadcast_item(x_cop, np.shape(phi1), i):.4f} m at sample {i} (crutch force "
                f"{_broadcast_item(crutch_force, np.shape(phi1), i):.1f} N, "
                f"{_broadcast_item(crutch_force, np.shape(phi1), i) / weight:.2f} W): on the branch "
                f"d x_cop / d phi1 > 0 the shank would point below the ankle (phi1 = "
                f"{float(np.ravel(phi1)[i]):.3f} rad); the crutch carries so much of the weight that "
                f"leaning forward moves the centre of pressure back ({down.size} samples affected)")
    return phi1


def _is_zero(x) -> bool:
    return not is_symbolic(x) and np.ndim(x) == 0 and float(x) == 0.0


def ankle_rates(model: TriplePendulum, phi1, phi2, phi3, phi2d, phi3d, phi2dd, phi3dd,
                crutch_force=0.0, crutch_force_rates=(0.0, 0.0)):
    """Rates of the balancing ankle angle, by implicit differentiation of the balance condition.

    The balance condition (Eq. 5, or with a crutch :func:`ankle_for_cop`) is
    ``G = sum c_k' sin(th_k) - M' x = 0`` with the segment inclinations
    ``th1 = phi1``, ``th2 = phi1 - phi2``, ``th3 = phi1 - phi2 + phi3``,
    ``c_k' = c_k - f l_k``, ``M' = M - f``, ``f = F / g``
    (:func:`balance_moments`; ``F = 0``: the COG, ``c_k' = c_k``) and ``x``
    constant. With ``k_k = c_k' cos(th_k)``, ``D = dG/dphi1 = sum k_k > 0``
    on the branch of :func:`ankle_for_cog` / :func:`ankle_for_cop`,
    ``s = x_sh - x`` and ``v_sh = sum l_k cos(th_k) th_k'``:

    * ``D phi1' = k2 phi2' + k3 (phi2' - phi3') + f' s``,
    * ``D phi1'' = sum c_k' sin(th_k) th_k'^2 + k2 phi2'' + k3 (phi2'' - phi3'')
      + 2 f' v_sh + f'' s``

    (the ``f'`` terms only for a varying crutch force; ``x`` is recovered from
    the angles as ``sum c_k' sin(th_k) / M'``).

    Parameters
    ----------
    model : TriplePendulum
    phi1, phi2, phi3 : float, ndarray (N,) or CasADi
        Angles [rad] (``phi1`` from :func:`ankle_for_cog` or :func:`ankle_for_cop`).
    phi2d, phi3d, phi2dd, phi3dd : same type
        Knee and hip velocities [rad/s] and accelerations [rad/s^2].
    crutch_force : float, ndarray (N,) or CasADi
        ``F`` [N] of :func:`ankle_for_cop`; 0 (default): the COG-holding ankle.
    crutch_force_rates : (float or array, float or array)
        ``F'`` [N/s] and ``F''`` [N/s^2]; default constant force.

    Returns
    -------
    phi1d, phi1dd : same type
        [rad/s], [rad/s^2].
    """
    c1, c2, c3, mass = balance_moments(model, crutch_force)
    ops = namespace(phi1, phi2, phi3, phi2d, phi3d, phi2dd, phi3dd, crutch_force, *crutch_force_rates)
    th2, th3 = phi1 - phi2, phi1 - phi2 + phi3
    k1, k2, k3 = c1 * ops.cos(phi1), c2 * ops.cos(th2), c3 * ops.cos(th3)
    d = k1 + k2 + k3
    varying = not all(_is_zero(r) for r in crutch_force_rates)
    if varying:
        fd, fdd = (r / model.gravity for r in crutch_force_rates)
        sines = (ops.sin(phi1), ops.sin(th2), ops.sin(th3))
        levers = (model.l1, model.l2, model.crutch_lever)
        s = (sum(lk * sk for lk, sk in zip(levers, sines))
             - (c1 * sines[0] + c2 * sines[1] + c3 * sines[2]) / mass)
    phi1d = k2 * phi2d + k3 * (phi2d - phi3d)
    if varying:
        phi1d = phi1d + fd * s
    phi1d = phi1d / d
    w2, w3 = phi1d - phi2d, phi1d - phi2d + phi3d
    rhs = (c1 * ops.sin(phi1) * phi1d**2 + c2 * ops.sin(th2) * w2**2 + c3 * ops.sin(th3) * w3**2
           + k2 * phi2dd + k3 * (phi2dd - phi3dd))
    if varying:
        v_sh = (model.l1 * ops.cos(phi1) * phi1d + model.l2 * ops.cos(th2) * w2
                + model.crutch_lever * ops.cos(th3) * w3)
        rhs = rhs + 2.0 * fd * v_sh + fdd * s
    return phi1d, rhs / d


#: Balance conditions of the ankle: ``cop`` the feet's static centre of pressure
#: with the crutch force (:func:`ankle_for_cop`), ``cog`` the whole-body COG (Eq. 5).
BALANCES = ("cop", "cog")


def balanced_motion(model: TriplePendulum, t, knee, hip, x_balance: float, crutch_force=0.0,
                    balance: str = "cop", crutch_force_rates=None) -> JointMotion:
    """Ankle, knee and hip motion with the ankle solved for the balance condition.

    Parameters
    ----------
    model : TriplePendulum
    t : array_like (N,)
        Sample times [s].
    knee, hip : tuple of three array_like (N,)
        ``(q, qd, qdd)`` of the knee (phi2) and hip (phi3) [rad, rad/s, rad/s^2].
    x_balance : float
        Position ahead of the ankle [m] of the centre of pressure (``cop``) or
        the COG (``cog``), constant.
    crutch_force : float or array_like (N,)
        Upward crutch force at the shoulder [N]; only ``cop`` uses it.
    balance : {"cop", "cog"}
        See :data:`BALANCES`; with no crutch force both are the same.
    crutch_force_rates : (array_like (N,), array_like (N,)), optional
        ``F'`` [N/s] and ``F''`` [N/s^2]; required when ``crutch_force`` varies.

    Returns
    -------
    JointMotion
        Columns :data:`~exoopt.dynamics.sit_to_stand.JOINTS` (``ankle`` = phi1).
    """

    if balance not in BALANCES:
        raise ValueError(f"balance must be one of {BALANCES}, got {balance!r}")
    q2, qd2, qdd2 = (np.asarray(a, dtype=float) for a in knee)
    q3, qd3, qdd3 = (np.asarray(a, dtype=float) for a in hip)
    if balance == "cog":
        q1 = ankle_for_cog(model, q2, q3, float(x_balance))
        qd1, qdd1 = ankle_rates(model, q1, q2, q3, qd2, qd3, qdd2, qdd3)
    else:
        force = np.asarray(crutch_force, dtype=float)
        if crutch_force_rates is None:
            if force.ndim and np.ptp(force) > 0:
                raise ValueError("a varying crutch_force needs its crutch_force_rates (F', F'')")
            crutch_force_rates = (0.0, 0.0)
        rates = tuple(np.asarray(r, dtype=float) for r in crutch_force_rates)
        q1 = ankle_for_cop(model, q2, q3, float(x_balance), force)
        qd1, qdd1 = ankle_rates(model, q1, q2, q3, qd2, qd3, qdd2, qdd3, force,
                                tuple(float(r) if r.ndim == 0 else r for r in rates))
    return JointMotion(t, np.column_stack([q1, q2, q3]), np.column_stack([qd1, qd2, qd3]),
                       np.column_stack([qdd1, qdd2, qdd3]), JOINTS)


def cog_held_motion(model: TriplePendulum, t, knee, hip, x_cog: float) -> JointMotion:
    """:func:`balanced_motion` with the ankle holding the whole-body COG at ``x_cog`` [m]."""
    return balanced_motion(model, t, knee, hip, x_cog, balance="cog")
