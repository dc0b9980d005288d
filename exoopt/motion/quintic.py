"""Quintic point-to-point joint trajectories (seed 000 Section 2.2, squat-to-stand).

Each joint follows the fifth-order polynomial that meets its start and end
angle, velocity and acceleration in the movement time T.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from .trajectory import JointMotion


def quintic_coefficients(q0: float, qf: float, duration: float, v0: float = 0.0, vf: float = 0.0,
                         a0: float = 0.0, af: float = 0.0) -> np.ndarray:
    """Coefficients c (6,) of q(t) = sum c_k t^k meeting the boundary conditions.

    Parameters
    ----------
    q0, qf : float
        Start and end angle [rad].
    duration : float
        Movement time T [s], > 0.
    v0, vf, a0, af : float
        Start/end velocity [rad/s] and acceleration [rad/s^2].
    """
    if not duration > 0:
        raise ValueError(f"duration must be > 0 s, got {duration}")
    t = duration
    a = np.array([
        [1, 0, 0, 0, 0, 0],
        [0, 1, 0, 0, 0, 0],
        [0, 0, 2, 0, 0, 0],
        [1, t, t**2, t**3, t**4, t**5],
        [0, 1, 2 * t, 3 * t**2, 4 * t**3, 5 * t**4],
        [0, 0, 2, 6 * t, 12 * t**2, 20 * t**3],
    ], dtype=float)
    return np.linalg.solve(a, np.array([q0, v0, a0, qf, vf, af], dtype=float))


def quintic_motion(start: Mapping[str, float], end: Mapping[str, float], duration: float = 1.0,
                   n_samples: int = 100, names: Sequence[str] | None = None,
                   velocities: Mapping[str, tuple[float, float]] | None = None,
                   accelerations: Mapping[str, tuple[float, float]] | None = None) -> JointMotion:
    """Point-to-point motion of several joints, sampled at n_samples points over [0, T].

    Parameters
    ----------
    start, end : mapping of joint name -> angle [rad]
    duration : float
        Movement time [s] (seed 000: 1 s).
    n_samples : int
        Samples including both end points (seed 000: 100).
    names : sequence of str, optional
        Column order; default the order of ``start``.
    velocities, accelerations : mapping of joint name -> (start, end), optional
        Boundary rates [rad/s, rad/s^2]; default rest to rest.
    """
    names = tuple(names or start)
    missing = [n for n in names if n not in start or n not in end]
    if missing:
        raise ValueError(f"start and end angles are needed for every joint; missing {missing}")
    if n_samples < 2:
        raise ValueError(f"n_samples must be >= 2, got {n_samples}")
    velocities, accelerations = velocities or {}, accelerations or {}
    t = np.linspace(0.0, duration, n_samples)
    powers = t[:, None] ** np.arange(6)
    cols = []
    for name in names:
        v0, vf = velocities.get(name, (0.0, 0.0))
        a0, af = accelerations.get(name, (0.0, 0.0))
        c = quintic_coefficients(start[name], end[name], duration, v0, vf, a0, af)
        dc = c[1:] * np.arange(1, 6)
        ddc = dc[1:] * np.arange(1, 5)
        cols.append((powers @ c, powers[:, :5] @ dc, powers[:, :4] @ ddc))
    q, qd, qdd = (np.column_stack([col[i] for col in cols]) for i in range(3))
    return JointMotion(t, q, qd, qdd, names)
