"""Sit-to-stand and stand-to-sit motions (seed 001 Section 3.3, Eqs. 3-5).

Knee and hip follow the sigmoid families of seed 001 Eqs. 3-4 (time ``t`` [s]):

.. math::

    \\varphi_2(t) = p_0 + \\frac{p_1}{1 + e^{p_2 (t - p_3)}}, \\qquad
    \\varphi_3(t) = p_4 - \\frac{p_5}{1 + e^{p_6 (t - p_7)}}
                    + \\frac{p_8}{1 + e^{p_9 (t - p_{10})}}.

With positive rates ``p2, p6, p9`` the knee extends from ``p0 + p1`` to ``p0``;
the hip first flexes by ``p5`` (the trunk leans forward before seat-off) and
then extends by ``p8``, from ``p4 - p5 + p8`` to ``p4``. The seed's
*simplified* motion drops the second hip term (the lean), i.e. ``p5 = 0``.
Negative rates run the same shapes backwards: :meth:`SigmoidParams.reversed`
turns a sit-to-stand into the mirrored stand-to-sit.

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

Every function here is plain arithmetic on ``sin``/``cos``/``exp``: numpy
arrays go through numpy, CasADi symbols through CasADi, so the timing
optimiser (:mod:`exoopt.optimise.timing`) differentiates the same code.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np
from scipy.optimize import least_squares
from scipy.special import expit

from ..dynamics.sit_to_stand import TriplePendulum
from .trajectory import JointMotion

__all__ = [
    "JOINTS",
    "SigmoidParams",
    "SEED001_REPRESENTATIVE",
    "SigmoidFit",
    "sigmoid",
    "knee_angle",
    "hip_angle",
    "fit_sigmoids",
    "cog_moments",
    "balance_moments",
    "ankle_for_cog",
    "ankle_for_cop",
    "ankle_rates",
    "BALANCES",
    "balanced_motion",
    "cog_held_motion",
    "sit_to_stand_motion",
]

#: Joint (column) names of the motions, the triple pendulum's coordinate names.
JOINTS = ("ankle", "knee", "hip")


def _is_casadi(x) -> bool:
    return type(x).__module__.startswith("casadi")


def _ops(*values):
    if any(_is_casadi(v) for v in values):
        import casadi

        return casadi
    return np


def sigmoid(t, amplitude, rate, centre):
    """``amplitude / (1 + exp(rate (t - centre)))`` and its first two time derivatives.

    Parameters
    ----------
    t : float, ndarray (N,) or CasADi expression
        Time [s].
    amplitude : float or CasADi
        Step height [rad]: the value for ``rate (t - centre) -> -inf``.
    rate : float or CasADi
        Steepness [1/s]; positive: falls from ``amplitude`` to 0.
    centre : float or CasADi
        Time of the half step [s].

    Returns
    -------
    value, first, second : same type as ``t``
        [rad], [rad/s], [rad/s^2]. With ``s = sigmoid / amplitude``:
        ``ds/dt = -rate s (1 - s)``, ``d2s/dt2 = rate^2 s (1 - s)(1 - 2 s)``.
    """
    z = rate * (t - centre)
    if _ops(t, amplitude, rate, centre) is np:
        s = expit(-np.asarray(z, dtype=float))  # overflow-free 1/(1+e^z)
    else:
        import casadi

        s = 1.0 / (1.0 + casadi.exp(z))
    slope = s * (1.0 - s)
    return amplitude * s, -amplitude * rate * slope, amplitude * rate**2 * slope * (1.0 - 2.0 * s)


@dataclass(frozen=True)
class SigmoidParams:
    """The eleven parameters ``p0..p10`` of seed 001 Eqs. 3-4.

    Parameters
    ----------
    p0, p1 : float
        Knee end angle and knee step [rad].
    p2, p3 : float
        Knee steepness [1/s] and half-step time [s].
    p4, p5 : float
        Hip end angle and the amplitude of the forward lean (second term) [rad].
    p6, p7 : float
        Lean steepness [1/s] and half-lean time [s].
    p8 : float
        Hip extension step [rad].
    p9, p10 : float
        Hip steepness [1/s] and half-step time [s].
    """

    p0: float
    p1: float
    p2: float
    p3: float
    p4: float
    p5: float
    p6: float
    p7: float
    p8: float
    p9: float
    p10: float

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not _is_casadi(v):
                if not math.isfinite(float(v)):
                    raise ValueError(f"SigmoidParams.{f.name} must be finite, got {v!r}")
                object.__setattr__(self, f.name, float(v))

    @classmethod
    def from_vector(cls, p) -> SigmoidParams:
        """From a sequence of eleven values ``(p0, ..., p10)``."""
        p = list(p)
        if len(p) != 11:
            raise ValueError(f"expected 11 sigmoid parameters p0..p10, got {len(p)}")
        return cls(*p)

    def vector(self) -> tuple:
        """``(p0, ..., p10)``."""
        return tuple(getattr(self, f.name) for f in fields(self))

    @property
    def simplified(self) -> SigmoidParams:
        """The seed's simplified motion: the second hip term (the lean) removed, ``p5 = 0``."""
        return replace(self, p5=0.0)

    def reversed(self, duration: float) -> SigmoidParams:
        """The time-reversed motion on ``[0, duration]``: ``q_new(t) = q(duration - t)``.

        A sit-to-stand becomes the mirrored stand-to-sit (and back): rates change
        sign, half-step times ``c`` become ``duration - c``; still Eqs. 3-4.
        """
        return replace(self, p2=-self.p2, p3=duration - self.p3, p6=-self.p6,
                       p7=duration - self.p7, p9=-self.p9, p10=duration - self.p10)

    def start_end(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Asymptotic (knee, hip) angles [rad] for ``t -> -inf`` and ``t -> +inf``.

        Returns
        -------
        (knee_start, hip_start), (knee_end, hip_end)
        """
        def lim(rate, sign):  # value of 1/(1+exp(rate t)) for t -> sign * inf
            return 0.0 if rate * sign > 0 else 1.0 if rate != 0 else 0.5
        ends = []
        for sign in (-1.0, 1.0):
            knee = self.p0 + self.p1 * lim(self.p2, sign)
            hip = self.p4 - self.p5 * lim(self.p6, sign) + self.p8 * lim(self.p9, sign)
            ends.append((knee, hip))
        return ends[0], ends[1]


SEED001_REPRESENTATIVE = SigmoidParams(
    p0=0.05, p1=1.45, p2=4.5, p3=1.5,
    p4=0.05, p5=0.30, p6=7.0, p7=0.7,
    p8=1.70, p9=4.5, p10=1.6,
)
"""Representative sit-to-stand parameters (chosen here; seed 001 does not print its fit).

Chosen to match the shape of seed 001 Fig. 7 (left) and its stated ranges of
motion (knee 0-1.5 rad, hip 0-1.8 rad) on a 3.2 s window: knee 1.50 -> 0.05
rad with a 10-90 % rise time ``2 ln 9 / p2 = 0.98 s`` centred at 1.5 s; hip
1.45 -> 0.05 rad, a 0.30 rad forward lean centred at 0.7 s (peak hip flexion
about 1.55 rad) and the extension (rise time 0.98 s) centred at 1.6 s, just
after the knee; every term is within 5e-3 rad of its asymptote at 0 and 3.2 s.
The simplified motion (``p5 = 0``) starts from hip flexion 1.75 rad. The pace
is the unhurried standing the seed measured (comparable to the norm values of
its ref. [21]).
"""


def knee_angle(params: SigmoidParams, t):
    """Knee flexion phi2 (seed 001 Eq. 3) and its rates.

    Parameters
    ----------
    params : SigmoidParams
    t : float, ndarray (N,) or CasADi
        Time [s].

    Returns
    -------
    q, qd, qdd : same type as ``t``
        [rad], [rad/s], [rad/s^2].
    """
    v, d, dd = sigmoid(t, params.p1, params.p2, params.p3)
    return params.p0 + v, d, dd


def hip_angle(params: SigmoidParams, t):
    """Hip flexion phi3 (seed 001 Eq. 4) and its rates.

    Parameters
    ----------
    params : SigmoidParams
        ``p5 = 0`` gives the simplified motion (no lean).
    t : float, ndarray (N,) or CasADi
        Time [s].

    Returns
    -------
    q, qd, qdd : same type as ``t``
        [rad], [rad/s], [rad/s^2].
    """
    lean, lean_d, lean_dd = sigmoid(t, params.p5, params.p6, params.p7)
    ext, ext_d, ext_dd = sigmoid(t, params.p8, params.p9, params.p10)
    return params.p4 - lean + ext, ext_d - lean_d, ext_dd - lean_dd


@dataclass(frozen=True)
class SigmoidFit:
    """Result of :func:`fit_sigmoids`.

    Attributes
    ----------
    params : SigmoidParams
        Fitted ``p0..p10`` (``p5 = p6 = p7 = 0`` for a simplified fit).
    rmse_knee, rmse_hip : float
        Root mean square error of the fitted knee and hip angles [rad]
        (seed 001 reports 0.013 and 0.004 rad for its fit).
    success : bool
        Both least-squares problems converged.
    """

    params: SigmoidParams
    rmse_knee: float
    rmse_hip: float
    success: bool


def _step_guess(t: np.ndarray, q: np.ndarray) -> tuple[float, float, float, float]:
    """(end, step, rate, centre) of a single falling/rising sigmoid through samples."""
    end, start = float(q[-1]), float(q[0])
    step = start - end
    half = end + 0.5 * step
    i = int(np.argmin(np.abs(q - half)))
    span = float(t[-1] - t[0])
    # a 10-90 % rise over a third of the window: rate = 2 ln 9 / (span / 3)
    return end, step, 6.0 * math.log(9.0) / span, float(t[i])


def _sig_jac(t, amplitude, rate, centre):
    """Columns d/d(amplitude, rate, centre) of :func:`sigmoid`'s value, (N, 3)."""
    s = expit(-rate * (t - centre))
    ds_dz = -s * (1.0 - s)
    return np.column_stack([s, amplitude * ds_dz * (t - centre), -amplitude * ds_dz * rate])


def fit_sigmoids(t, knee, hip, simplified: bool = False,
                 initial: SigmoidParams | None = None) -> SigmoidFit:
    """Least-squares fit of seed 001 Eqs. 3-4 to a measured knee and hip profile.

    Knee (``p0..p3``) and hip (``p4..p10``, or ``p4, p8, p9, p10`` when
    ``simplified``) are fitted separately by ``scipy.optimize.least_squares``
    (trust-region reflective) with the analytic Jacobian.

    Parameters
    ----------
    t : array_like (N,)
        Sample times [s], strictly increasing, N >= 11.
    knee, hip : array_like (N,)
        Measured knee (phi2) and hip (phi3) flexion [rad].
    simplified : bool
        Fit the hip without the second (lean) term.
    initial : SigmoidParams, optional
        Start point; default: each step's end value, height, half-crossing
        time and a rise over a third of the window; the lean's height is the
        hip's overshoot above its start value, its centre a twelfth of the
        window before the hip's peak.

    Returns
    -------
    SigmoidFit
    """
    t = np.asarray(t, dtype=float)
    knee, hip = np.asarray(knee, dtype=float), np.asarray(hip, dtype=float)
    if t.ndim != 1 or t.size < 11 or knee.shape != t.shape or hip.shape != t.shape:
        raise ValueError(f"t, knee and hip must be 1-D of equal length >= 11, got "
                         f"{t.shape}, {knee.shape}, {hip.shape}")
    if np.any(np.diff(t) <= 0) or not np.all(np.isfinite(np.concatenate([t, knee, hip]))):
        raise ValueError("t must be strictly increasing and all samples finite")
    if initial is None:
        k0, k1, k2, k3 = _step_guess(t, knee)
        h4, h8, h9, h10 = _step_guess(t, hip)
        j = int(np.argmax(hip))
        lean = max(float(hip[j] - hip[0]), 0.05 * abs(h8))
        initial = SigmoidParams(k0, k1, k2, k3, h4, lean, 2.0 * k2, float(t[j]) - 0.25 * (t[-1] - t[0]) / 3,
                                h8 + lean, h9, h10)
    p = initial.vector()

    def knee_res(x):
        return knee_angle(SigmoidParams(*x, *p[4:]), t)[0] - knee

    def knee_jac(x):
        return np.column_stack([np.ones_like(t), _sig_jac(t, *x[1:])])

    kfit = least_squares(knee_res, p[:4], jac=knee_jac, method="trf", x_scale="jac")
    if simplified:
        def hip_params(x):
            return SigmoidParams(*kfit.x, x[0], 0.0, 0.0, 0.0, *x[1:])

        def hip_jac(x):
            return np.column_stack([np.ones_like(t), _sig_jac(t, *x[1:])])
        x0 = [p[4], p[8], p[9], p[10]]
    else:
        def hip_params(x):
            return SigmoidParams(*kfit.x, *x)

        def hip_jac(x):
            return np.column_stack([np.ones_like(t), -_sig_jac(t, *x[1:4]), _sig_jac(t, *x[4:])])
        x0 = list(p[4:])

    hfit = least_squares(lambda x: hip_angle(hip_params(x), t)[0] - hip, x0, jac=hip_jac,
                         method="trf", x_scale="jac")
    params = hip_params(hfit.x)
    return SigmoidFit(
        params=params,
        rmse_knee=float(np.sqrt(np.mean(kfit.fun**2))),
        rmse_hip=float(np.sqrt(np.mean(hfit.fun**2))),
        success=bool(kfit.success and hfit.success),
    )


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
    ops = _ops(phi2, phi3, x, c1, c2, c3, mass)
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
    if not _is_casadi(crutch_force):
        force = np.asarray(crutch_force, dtype=float)
        lifted = np.flatnonzero(~(np.ravel(force) < weight))
        if lifted.size:
            i = int(lifted[0])
            raise ValueError(
                f"crutch force {float(np.ravel(force)[i]):.1f} N at sample {i} is not below the body weight "
                f"W = {weight:.1f} N: the feet would lift off and have no centre of pressure "
                f"({lifted.size} samples affected)")
    phi1 = _solve_ankle((c1, c2, c3), mass, phi2, phi3, x_cop, "cop", crutch_force)
    if not _is_casadi(phi1):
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
    return not _is_casadi(x) and np.ndim(x) == 0 and float(x) == 0.0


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
    ops = _ops(phi1, phi2, phi3, phi2d, phi3d, phi2dd, phi3dd, crutch_force, *crutch_force_rates)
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
        Columns :data:`JOINTS` (``ankle`` = phi1).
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


def sit_to_stand_motion(model: TriplePendulum, params: SigmoidParams, t, x_balance: float,
                        crutch_force=0.0, balance: str = "cop") -> JointMotion:
    """Sigmoid knee and hip (seed 001 Eqs. 3-4), ankle balancing (Eq. 5 or the crutch COP).

    Parameters
    ----------
    model : TriplePendulum
    params : SigmoidParams
        Positive rates: sit-to-stand; :meth:`SigmoidParams.reversed`: stand-to-sit;
        :attr:`SigmoidParams.simplified`: without the lean.
    t : array_like (N,)
        Sample times [s], strictly increasing.
    x_balance : float
        Centre of pressure (``cop``) or COG (``cog``) ahead of the ankle [m].
    crutch_force : float
        Constant upward crutch force at the shoulder [N] (``cop``); 0: the
        centre of pressure is the COG.
    balance : {"cop", "cog"}

    Returns
    -------
    JointMotion
        Columns :data:`JOINTS`.
    """
    t = np.asarray(t, dtype=float)
    return balanced_motion(model, t, knee_angle(params, t), hip_angle(params, t), x_balance,
                           crutch_force, balance)
