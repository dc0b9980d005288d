"""Fourier-series gait trajectories (Penzlin et al. 2021, seed 001, Eq. 9 and Table 3).

Penzlin, Bergmann, Li, Ji, Leonhardt, Ngo, *Design and First Operation of an Active Lower Limb
Exoskeleton with Parallel Elastic Actuation*, Actuators 10:75, 2021.

Reading of Eq. 9
----------------
Eq. 9 is printed as ``c0 + sum_k c_k cos(omega k (t + cp_k))``, with ``cp_k`` a time offset. But
Table 3 gives ``cp_k`` in rad, and only the phase-angle reading

    q(t) = c0 + sum_k c_k cos(k omega t + cp_k),    omega = 2 pi / T_GC,

keeps the timing of the hip and knee peaks the same across the three walking speeds (hip peak
at 6-9 % of the cycle, knee peak at 0-0.4 %). Read literally, the hip peak moves from about 41 %
to 65 % of the cycle as the speed rises, which a change of walking speed does not do. exoopt
uses the phase-angle reading; ``tests/test_motion.py`` checks the peak timing.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .trajectory import JointMotion, periodic_grid

__all__ = ["PENZLIN_2021_TABLE3", "FourierSeries", "fourier_motion", "seed_gait"]


@dataclass(frozen=True)
class FourierSeries:
    """A periodic joint angle ``q(t) = c0 + sum_k c_k cos(k omega t + cp_k)``.

    Attributes
    ----------
    c0 : float
        Constant term [rad].
    c : tuple of float, length K
        Amplitudes of harmonics k = 1..K [rad].
    cp : tuple of float, length K
        Phase angles of harmonics k = 1..K [rad].
    period : float
        Cycle duration T [s], > 0; ``omega = 2 pi / T``.
    """

    c0: float
    c: tuple[float, ...]
    cp: tuple[float, ...]
    period: float

    def __post_init__(self) -> None:
        c = tuple(float(v) for v in self.c)
        cp = tuple(float(v) for v in self.cp)
        if len(c) != len(cp):
            raise ValueError(
                f"FourierSeries.c and FourierSeries.cp must have equal length, "
                f"got {len(c)} and {len(cp)}"
            )
        if not all(math.isfinite(v) for v in (self.c0, *c, *cp)):
            raise ValueError("FourierSeries.c0, c and cp must be finite")
        period = float(self.period)
        if not math.isfinite(period) or period <= 0.0:
            raise ValueError(f"FourierSeries.period must be finite and > 0 s, got {period}")
        object.__setattr__(self, "c0", float(self.c0))
        object.__setattr__(self, "c", c)
        object.__setattr__(self, "cp", cp)
        object.__setattr__(self, "period", period)

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Angle and its analytic time derivatives.

        Parameters
        ----------
        t : array_like, shape (N,)
            Times [s].

        Returns
        -------
        q, qd, qdd : numpy.ndarray, shape (N,)
            Angle [rad], velocity [rad/s], acceleration [rad/s^2].
        """
        t = np.asarray(t, dtype=float)
        k_omega = np.arange(1, len(self.c) + 1) * (2.0 * np.pi / self.period)  # (K,) [rad/s]
        c = np.asarray(self.c)
        phase = t[..., None] * k_omega + np.asarray(self.cp)  # (N, K) [rad]
        cos, sin = np.cos(phase), np.sin(phase)
        q = self.c0 + cos @ c
        qd = -(sin @ (c * k_omega))
        qdd = -(cos @ (c * k_omega**2))
        return q, qd, qdd

    def shifted(self, dt: float) -> FourierSeries:
        """The same series advanced in time: ``shifted(dt).evaluate(t) == evaluate(t + dt)``.

        Parameters
        ----------
        dt : float
            Time shift [s].
        """
        omega = 2.0 * np.pi / self.period
        cp = tuple(p + k * omega * dt for k, p in enumerate(self.cp, start=1))
        return FourierSeries(self.c0, self.c, cp, self.period)


def _table3(t_gc: float, knee: tuple, hip: tuple) -> Mapping[str, FourierSeries]:
    return MappingProxyType(
        {"knee": FourierSeries(*knee, t_gc), "hip": FourierSeries(*hip, t_gc)}
    )


#: Penzlin et al. (2021) Table 3: gait speed [m/s] -> {"knee", "hip"} -> FourierSeries,
#: rows c0, (c1..c5), (cp1..cp5) [rad] copied from the table; period T_GC [s].
PENZLIN_2021_TABLE3: Mapping[float, Mapping[str, FourierSeries]] = MappingProxyType(
    {
        0.19: _table3(
            2.814,
            knee=(
                0.352,
                (0.221, 0.153, 0.104, 0.063, 0.032),
                (0.091, 0.075, -0.050, -0.151, -0.070),
            ),
            hip=(
                0.150,
                (0.138, 0.055, 0.029, 0.014, 0.009),
                (-1.139, -1.142, -0.564, -0.406, 0.187),
            ),
        ),
        0.31: _table3(
            1.993,
            knee=(
                0.387,
                (0.309, 0.211, 0.115, 0.044, 0.011),
                (0.073, -0.010, -0.161, -0.301, 0.255),
            ),
            hip=(
                0.192,
                (0.176, 0.049, 0.031, 0.015, 0.005),
                (-1.177, -1.070, -0.266, 0.124, 0.671),
            ),
        ),
        0.42: _table3(
            1.740,
            knee=(
                0.407,
                (0.339, 0.226, 0.107, 0.030, 0.008),
                (0.079, -0.038, -0.178, -0.332, 1.334),
            ),
            hip=(
                0.209,
                (0.187, 0.043, 0.032, 0.012, 0.005),
                (-1.225, -1.010, -0.212, 0.197, 1.754),
            ),
        ),
    }
)


def fourier_motion(series: Mapping[str, FourierSeries], n_samples: int = 500) -> JointMotion:
    """Sample Fourier-series joint angles over one cycle.

    Parameters
    ----------
    series : Mapping[str, FourierSeries]
        Joint name -> series; all series must share one period T [s].
    n_samples : int, optional
        Number of samples N, >= 2.

    Returns
    -------
    JointMotion
        ``t = arange(N) * T / N`` (endpoint excluded), ``period = T``, columns in the order of
        ``series``, analytic derivatives.
    """
    if not series:
        raise ValueError("series must name at least one joint")
    periods = {name: s.period for name, s in series.items()}
    period = next(iter(periods.values()))
    if any(not math.isclose(p, period, rel_tol=1e-12) for p in periods.values()):
        raise ValueError(f"all series must share one period; got periods {periods} s")
    t = periodic_grid(period, n_samples)
    columns = [s.evaluate(t) for s in series.values()]
    q, qd, qdd = (np.column_stack([col[i] for col in columns]) for i in range(3))
    return JointMotion(t, q, qd, qdd, tuple(series), period)


def seed_gait(speed: float, n_samples: int = 500) -> JointMotion:
    """Hip and knee gait of Penzlin et al. (2021) Table 3, both legs.

    Parameters
    ----------
    speed : float
        Gait speed [m/s], one of the keys of ``PENZLIN_2021_TABLE3`` (0.19, 0.31, 0.42).
    n_samples : int, optional
        Number of samples N per cycle, >= 2.

    Returns
    -------
    JointMotion
        Columns ``("hip_r", "knee_r", "hip_l", "knee_l")`` [rad], flexion positive; the left
        leg runs half a cycle ahead of the right (``q_l(t) = q_r(t + T/2)``), as in the paper.
    """
    if speed not in PENZLIN_2021_TABLE3:
        raise ValueError(
            f"no Table 3 gait for speed {speed!r} m/s; available: {sorted(PENZLIN_2021_TABLE3)}"
        )
    joints = PENZLIN_2021_TABLE3[speed]
    half = joints["hip"].period / 2.0
    return fourier_motion(
        {
            "hip_r": joints["hip"],
            "knee_r": joints["knee"],
            "hip_l": joints["hip"].shifted(half),
            "knee_l": joints["knee"].shifted(half),
        },
        n_samples,
    )


def gait_at_speed(speed: float, n_samples: int = 500, extrapolate: bool = False) -> JointMotion:
    """Seed 001 gait at any speed, blended between the two nearest Table 3 speeds.

    At a Table 3 speed this is :func:`seed_gait`. Between two table speeds
    ``v_a < v < v_b`` each joint angle is the linear blend, at equal *phase*
    of the cycle, of the two table gaits, ``q = (1 - l) q_a + l q_b`` with
    ``l = (v - v_a) / (v_b - v_a)``, and the cycle time is blended alike
    (a Fourier series keeps its coefficients when its period is rescaled, so
    both stay analytic). Outside 0.19-0.42 m/s the same formula extrapolates
    from the two nearest speeds, only with ``extrapolate=True``.

    Parameters
    ----------
    speed : float
        Gait speed [m/s].
    n_samples : int
        Samples per cycle.
    extrapolate : bool
        Allow speeds outside the table's range.
    """
    speeds = sorted(PENZLIN_2021_TABLE3)
    if speed in PENZLIN_2021_TABLE3:
        return seed_gait(speed, n_samples)
    if not speeds[0] <= speed <= speeds[-1] and not extrapolate:
        raise ValueError(f"gait speed {speed} m/s is outside seed 001's Table 3 ({speeds[0]}-{speeds[-1]} m/s); "
                         "extrapolation must be asked for explicitly")
    hi = min(max(1, int(np.searchsorted(speeds, speed))), len(speeds) - 1)
    va, vb = speeds[hi - 1], speeds[hi]
    lam = (speed - va) / (vb - va)
    ga, gb = PENZLIN_2021_TABLE3[va], PENZLIN_2021_TABLE3[vb]
    period = (1 - lam) * ga["hip"].period + lam * gb["hip"].period
    if not period > 0:
        raise ValueError(f"extrapolated cycle time at {speed} m/s is not positive ({period:.3f} s)")
    t = periodic_grid(period, n_samples)
    cols = []
    for shift in (0.0, period / 2):
        for joint in ("hip", "knee"):
            a, b = (FourierSeries(g[joint].c0, g[joint].c, g[joint].cp, period).shifted(shift) for g in (ga, gb))
            cols.append([(1 - lam) * x + lam * y for x, y in zip(a.evaluate(t), b.evaluate(t))])
    q, qd, qdd = (np.column_stack([c[i] for c in cols]) for i in range(3))
    return JointMotion(t, q, qd, qdd, ("hip_r", "knee_r", "hip_l", "knee_l"), period)
