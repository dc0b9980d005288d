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


def zoomed_grid_minimum(problem, values, rate=None):
    """Grid search: 201 x 201 over the admissible (k, phi0) box, then two zooms (61 x 61,
    +-3 cells around the current minimiser); the final cells are 0.01 N m/rad by about
    3e-5 rad. ``values(K, PHI0)`` gives the objective on a grid (inf where infeasible);
    ``rate`` fixes k. Returns the minimum and its minimiser (value, k, phi0)."""
    lo, hi = problem.k_bounds
    phi_min, phi_max = problem.phi_range
    p_lo, p_hi = phi_max - problem.max_deflection, phi_min + problem.max_deflection
    ks = np.array([float(rate)]) if rate is not None else np.linspace(lo, hi, 201)
    ps = np.linspace(p_lo, p_hi, 201)
    for level in range(3):
        K, P = np.meshgrid(ks, ps, indexing="ij")
        f = values(K, P)
        i = np.unravel_index(np.argmin(f), f.shape)
        if level == 2:
            return f[i], K[i], P[i]
        dk = ks[1] - ks[0] if ks.size > 1 else 0.0
        dp = ps[1] - ps[0]
        if rate is None:
            ks = np.linspace(max(lo, K[i] - 3 * dk), min(hi, K[i] + 3 * dk), 61)
        ps = np.linspace(max(p_lo, P[i] - 3 * dp), min(p_hi, P[i] + 3 * dp), 61)


def spring_torque_gap(problem, a, b):
    """max over all samples of |spring torque of design a - that of design b| [N m];
    designs are (k, phi0), k = 0 meaning no spring (phi0 NaN)."""
    phi = np.concatenate([c.phi for c in problem.cases])
    torque = [0.0 if k == 0 else -k * (phi - p) for k, p in (a, b)]
    return np.max(np.abs(np.subtract(*torque)))
