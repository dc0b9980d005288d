"""Margins of a joint motion to range-of-motion and speed limits."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .trajectory import JointMotion

__all__ = ["rom_margin", "speed_margin"]


def rom_margin(motion: JointMotion, rom: Mapping[str, tuple[float, float]]) -> dict[str, float]:
    """Smallest distance of each joint angle to the nearer bound of its range of motion.

    Parameters
    ----------
    motion : JointMotion
        Joint angles q, shape (N, n) [rad].
    rom : Mapping[str, (float, float)]
        Joint name -> (lower, upper) angle bound [rad], lower < upper.

    Returns
    -------
    dict[str, float]
        Joint name -> ``min over t of min(q - lower, upper - q)`` [rad]; negative where the
        motion leaves the range.
    """
    margins = {}
    for name, (lower, upper) in rom.items():
        if not (math.isfinite(lower) and math.isfinite(upper) and lower < upper):
            raise ValueError(
                f"rom[{name!r}] must be finite (lower, upper) with lower < upper, "
                f"got ({lower}, {upper})"
            )
        q = motion.column(name)[0]
        margins[name] = float(min(np.min(q - lower), np.min(upper - q)))
    return margins


def speed_margin(motion: JointMotion, max_speed: Mapping[str, float]) -> dict[str, float]:
    """Smallest distance of each joint speed to its limit.

    Parameters
    ----------
    motion : JointMotion
        Joint velocities qd, shape (N, n) [rad/s].
    max_speed : Mapping[str, float]
        Joint name -> speed limit [rad/s], > 0, the same in both directions.

    Returns
    -------
    dict[str, float]
        Joint name -> ``min over t of (max_speed - |qd|)`` [rad/s]; negative where exceeded.
    """
    margins = {}
    for name, limit in max_speed.items():
        if not (math.isfinite(limit) and limit > 0.0):
            raise ValueError(f"max_speed[{name!r}] must be finite and > 0 rad/s, got {limit}")
        qd = motion.column(name)[1]
        margins[name] = float(limit - np.max(np.abs(qd)))
    return margins
