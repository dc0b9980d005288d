"""Synthetic load cases shared by the spring-optimiser tests (no dependency on the gait models)."""

import numpy as np

from exoopt.metrics import quadrature_weights
from exoopt.optimise.convex import LoadCase


def gait(n=200, period=1.2, inertia=2.0, mgl=25.0, amp=0.35, mean=0.15, a2=0.05, name="gait"):
    """Periodic hip-like motion: two harmonics, inertia plus a gravity-like term."""
    w = 2 * np.pi / period
    t = np.arange(n) * period / n
    phi = mean + amp * np.sin(w * t) + a2 * np.sin(2 * w * t + 0.5)
    qd = amp * w * np.cos(w * t) + 2 * w * a2 * np.cos(2 * w * t + 0.5)
    qdd = -amp * w**2 * np.sin(w * t) - 4 * w**2 * a2 * np.sin(2 * w * t + 0.5)
    tau = inertia * qdd + mgl * np.sin(phi)
    return LoadCase(t, phi, qd, qdd, tau, quadrature_weights(t, period), name)


SLOW = gait(name="slow")
FAST = gait(period=1.0, amp=0.3, mean=0.1, a2=0.03, name="fast")
