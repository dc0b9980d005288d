"""Drive performance metrics, one implementation for NumPy and CasADi.

Every function dispatches on its inputs: if any is a CasADi ``SX``, ``MX``
or ``DM`` the computation uses CasADi operations (``ca.fabs``, ``ca.mmax``,
``ca.fmax``, ``ca.sum1``, ``ca.sqrt``) on column vectors of shape (N, 1), and
NumPy inputs are converted to ``DM``; otherwise NumPy is used along the last
axis, so arrays of shape (..., N) evaluate a whole batch of trajectories at
once (e.g. a grid of designs).  Trajectory samples are combined with
quadrature weights ``w`` of shape (N,) [s] (see :func:`quadrature_weights`).

Seed 001 defines the electrical power (Eq. 11), its positive part (Eq. 12)
and the step energy (Eq. 13) used here.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from exoopt.actuators.geared_motor import GearedMotor
from exoopt.backend import is_symbolic
from exoopt.actuators.parallel_spring import ParallelSpring, motor_torque

__all__ = [
    "quadrature_weights",
    "peak_abs",
    "rms",
    "positive_energy",
    "drive_signals",
    "motor_metrics",
    "drive_metrics",
]

def _column(x):
    """CasADi column vector from a CasADi object or a 1-D array."""
    if is_symbolic(x):
        return x
    return ca.DM(np.asarray(x, dtype=float).reshape(-1, 1))


def _scalar(x):
    """Python float for 0-d NumPy results, array for batches."""
    return float(x) if np.ndim(x) == 0 else x


def quadrature_weights(t, period: float | None = None) -> np.ndarray:
    """Quadrature weights for integrating samples over time.

    Parameters
    ----------
    t : array_like, shape (N,)
        Strictly increasing sample times [s], N >= 2.
    period : float or None
        If given, ``t`` samples one period of a periodic signal *excluding*
        the endpoint (``t[-1] < t[0] + period``) and the trapezoidal rule is
        applied with wrap-around; on a uniform grid every weight is then
        ``dt``.  If ``None``, the ordinary trapezoidal rule on ``[t[0], t[-1]]``.

    Returns
    -------
    numpy.ndarray, shape (N,)
        Weights [s]; they sum to ``period`` or ``t[-1] - t[0]``.
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t must be 1-D with at least 2 samples, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError("t must be finite")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError("t must be strictly increasing")
    if period is None:
        w = np.zeros_like(t)
        w[:-1] += dt / 2
        w[1:] += dt / 2
        return w
    span = t[-1] - t[0]
    if not (np.isfinite(period) and period > span):
        raise ValueError(
            f"period ({period!r} s) must exceed t[-1] - t[0] = {span} s: the grid "
            "must exclude the periodic endpoint"
        )
    gaps = np.append(dt, t[0] + period - t[-1])  # gap after each sample
    return (gaps + np.roll(gaps, 1)) / 2


def peak_abs(x):
    """Largest magnitude, ``max |x|``.

    Parameters
    ----------
    x : array_like, shape (..., N), or CasADi column (N, 1)

    Returns
    -------
    float, numpy.ndarray of shape (...), or CasADi scalar
    """
    if is_symbolic(x):
        return ca.mmax(ca.fabs(x))
    return _scalar(np.max(np.abs(x), axis=-1))


def _weighted_sum(x, w):
    """``sum_j w_j x_j`` along the sample axis."""
    if is_symbolic(x, w):
        return ca.sum1(_column(w) * _column(x))
    return _scalar(np.sum(np.asarray(w) * x, axis=-1))


def rms(x, w):
    """Weighted root mean square, ``sqrt(sum w x**2 / sum w)``.

    Parameters
    ----------
    x : array_like, shape (..., N), or CasADi column (N, 1)
        Samples (any unit U).
    w : array_like, shape (N,), or CasADi column (N, 1)
        Non-negative quadrature weights [s].

    Returns
    -------
    float, numpy.ndarray of shape (...), or CasADi scalar
        RMS value [U].
    """
    total = ca.sum1(_column(w)) if is_symbolic(w) else float(np.sum(w))
    if is_symbolic(x, w):
        return ca.sqrt(_weighted_sum(x**2, w) / total)
    return np.sqrt(_weighted_sum(np.asarray(x) ** 2, w) / total)


def positive_energy(power, w, recuperation: bool = False):
    """Energy drawn from the supply, Eqs. (12)-(13) of seed 001.

    Parameters
    ----------
    power : array_like, shape (..., N), or CasADi column (N, 1)
        Electrical power samples [W].
    w : array_like, shape (N,)
        Quadrature weights [s].
    recuperation : bool, default False
        ``False``: negative power is dissipated (brake chopper), so only
        ``max(P, 0)`` is integrated.  ``True``: regenerated energy is stored
        and ``P`` itself is integrated.

    Returns
    -------
    float, numpy.ndarray of shape (...), or CasADi scalar
        Energy [J]; per cycle if ``w`` spans one period.
    """
    if recuperation:
        return _weighted_sum(power, w)
    if is_symbolic(power):
        return _weighted_sum(ca.fmax(power, 0), w)
    return _weighted_sum(np.maximum(power, 0.0), w)


def drive_signals(tau_motor, qd, qdd, motor: GearedMotor):
    """Drive torque, current and electrical power along a trajectory.

    Parameters
    ----------
    tau_motor : array_like, shape (..., N), or CasADi column (N, 1)
        Torque the drive must deliver to the limb [N m].
    qd, qdd : array_like, shape (N,) (or broadcastable), or CasADi columns
        Joint speed [rad/s] and acceleration [rad/s^2].
    motor : GearedMotor

    Returns
    -------
    tau_drive : same shape as ``tau_motor``
        Motor torque referred to the joint (friction and rotor inertia
        included) [N m].
    current : same shape
        Motor current [A].
    power : same shape
        Electrical power, Eq. (11) [W].
    """
    if is_symbolic(tau_motor, qd, qdd):
        tau_motor, qd, qdd = _column(tau_motor), _column(qd), _column(qdd)
    tau_drive = motor.drive_torque(tau_motor, qd, qdd)
    current = tau_drive / motor.torque_per_current
    power = motor.electrical_power(current, qd)
    return tau_drive, current, power


def motor_metrics(tau_motor, qd, qdd, w, motor: GearedMotor, recuperation: bool = False):
    """Torque, current and power metrics of a drive following a trajectory.

    Parameters
    ----------
    tau_motor : array_like, shape (..., N), or CasADi column (N, 1)
        Torque the drive must deliver to the limb [N m].
    qd, qdd : array_like, shape (N,), or CasADi columns (N, 1)
        Joint speed [rad/s] and acceleration [rad/s^2].
    w : array_like, shape (N,)
        Quadrature weights [s].
    motor : GearedMotor
    recuperation : bool, default False
        Passed to :func:`positive_energy` for ``step_energy``.

    Returns
    -------
    dict
        ``peak_torque``, ``rms_torque`` [N m] of the drive torque (motor
        torque referred to the joint, friction and rotor inertia included,
        proportional to the current); ``peak_current``, ``rms_current`` [A];
        ``peak_power`` = max of ``max(P, 0)`` [W] (peak supply power);
        ``rms_power`` [W]; ``step_energy`` [J] (Eq. 13); ``current_margin`` =
        current limit - peak current [A]; ``speed_margin`` = joint speed
        limit - max ``|qd|`` [rad/s].  Values are floats, arrays of shape
        (...), or CasADi scalars.
    """
    tau_drive, current, power = drive_signals(tau_motor, qd, qdd, motor)
    if is_symbolic(power):
        peak_power = ca.fmax(ca.mmax(power), 0)
    else:
        peak_power = _scalar(np.maximum(np.max(power, axis=-1), 0.0))
    peak_current = peak_abs(current)
    return {
        "peak_torque": peak_abs(tau_drive),
        "rms_torque": rms(tau_drive, w),
        "peak_current": peak_current,
        "rms_current": rms(current, w),
        "peak_power": peak_power,
        "rms_power": rms(power, w),
        "step_energy": positive_energy(power, w, recuperation=recuperation),
        "current_margin": motor.current_limit - peak_current,
        "speed_margin": motor.speed_limit - peak_abs(qd),
    }


def drive_metrics(
    tau_joint,
    phi,
    qd,
    qdd,
    w,
    motor: GearedMotor,
    spring: ParallelSpring | None = None,
    recuperation: bool = False,
) -> dict:
    """All metrics and margins of a drive (+ optional parallel spring).

    Parameters
    ----------
    tau_joint : array_like, shape (N,), or CasADi column (N, 1)
        Torque the actuator must apply to the limb [N m] (inverse dynamics).
    phi : array_like, shape (N,), or CasADi column (N, 1)
        Joint angle [rad].
    qd, qdd : array_like, shape (N,), or CasADi columns (N, 1)
        Joint speed [rad/s] and acceleration [rad/s^2].
    w : array_like, shape (N,)
        Quadrature weights [s].
    motor : GearedMotor
    spring : ParallelSpring or None, default None
        ``None`` for a rigid actuator.
    recuperation : bool, default False
        See :func:`positive_energy`.

    Returns
    -------
    dict
        The keys of :func:`motor_metrics` (motor torque
        ``tau_joint + k (phi - phi0)``) plus ``deflection_margin`` =
        ``max_deflection - max |phi - phi0|`` [rad] and
        ``spring_torque_margin`` = spring torque limit - ``k max |phi - phi0|``
        [N m]; both are NaN without a spring.
    """
    if is_symbolic(tau_joint, phi, qd, qdd):
        tau_joint, phi, qd, qdd = (_column(x) for x in (tau_joint, phi, qd, qdd))
    out = motor_metrics(
        motor_torque(tau_joint, phi, spring), qd, qdd, w, motor, recuperation=recuperation
    )
    if spring is None:
        out["deflection_margin"] = float("nan")
        out["spring_torque_margin"] = float("nan")
    else:
        max_deflection = peak_abs(spring.deflection(phi))
        out["deflection_margin"] = spring.max_deflection - max_deflection
        out["spring_torque_margin"] = spring.torque_limit - spring.rate * max_deflection
    return out
