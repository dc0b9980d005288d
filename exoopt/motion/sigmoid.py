"""Sigmoid knee and hip motions of seed 001 (Section 3.3, Eqs. 3-4) and their fit.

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
turns a sit-to-stand into the mirrored stand-to-sit. :func:`fit_sigmoids`
fits both families to a measured knee and hip profile.

:func:`sigmoid`, :func:`knee_angle` and :func:`hip_angle` are plain arithmetic
on ``exp``: numpy arrays go through numpy, CasADi symbols through CasADi
(:mod:`exoopt.backend`), so the timing optimiser (:mod:`exoopt.optimise.timing`)
differentiates the same code.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np
from scipy.optimize import least_squares
from scipy.special import expit

from ..backend import is_symbolic, namespace

__all__ = [
    "SigmoidParams",
    "SEED001_REPRESENTATIVE",
    "SigmoidFit",
    "sigmoid",
    "knee_angle",
    "hip_angle",
    "fit_sigmoids",
]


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
    ops = namespace(t, amplitude, rate, centre)
    if ops is np:
        s = expit(-np.asarray(z, dtype=float))  # overflow-free 1/(1+e^z)
    else:
        s = 1.0 / (1.0 + ops.exp(z))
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
            if not is_symbolic(v):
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
