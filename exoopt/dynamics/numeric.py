"""Vectorised numeric dynamics over many samples.

Thin wrappers that feed (N, n) arrays through the one recursion of
:mod:`exoopt.dynamics.tree`: every arithmetic step is a numpy operation over a
block of samples at once. Blocks of ``BLOCK`` samples keep the ~130 temporary
arrays of one pass in cache (measured: ~1.6x faster than one pass over
100 000 samples; ``make bench`` shows the figure).
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

import numpy as np

from .tree import PlanarTree, PointForce, inverse_dynamics

BLOCK = 4096


def _block_force(f: PointForce, start: int, stop: int, n: int) -> PointForce:
    """The force restricted to samples [start, stop) where its fields are per-sample arrays."""
    def cut(v):
        return v[start:stop] if isinstance(v, np.ndarray) and v.shape == (n,) else v
    return dataclasses.replace(f, fx=cut(f.fx), fy=cut(f.fy), moment=cut(f.moment))


def _check(tree: PlanarTree, *arrays: np.ndarray) -> int:
    shapes = {np.shape(a) for a in arrays}
    if len(shapes) != 1:
        raise ValueError(f"q, qd, qdd must have the same shape, got {sorted(shapes)}")
    shape = shapes.pop()
    if len(shape) != 2 or shape[1] != tree.n_dof:
        raise ValueError(f"expected arrays of shape (N, {tree.n_dof}), got {shape}")
    return shape[0]


def inverse_dynamics_samples(
    tree: PlanarTree,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    forces: Sequence[PointForce] = (),
    gravity: float | None = None,
) -> np.ndarray:
    """Joint torques over N samples.

    Parameters
    ----------
    q, qd, qdd : ndarray (N, n)
        Joint coordinates [rad or m], rates and accelerations.
    forces : sequence of PointForce
        External forces; their components may be arrays (N,).

    Returns
    -------
    ndarray (N, n)
        Generalised joint forces [N m or N].
    """
    n = _check(tree, q, qd, qdd)
    out = np.empty((n, tree.n_dof))
    for start in range(0, n, BLOCK):
        stop = min(n, start + BLOCK)
        cols = [list(np.ascontiguousarray(np.asarray(a, dtype=float)[start:stop].T)) for a in (q, qd, qdd)]
        blk = [_block_force(f, start, stop, n) for f in forces]
        for j, tau in enumerate(inverse_dynamics(tree, *cols, blk, gravity).tau):
            out[start:stop, j] = tau
    return out


def mass_matrix_samples(tree: PlanarTree, q: np.ndarray) -> np.ndarray:
    """Joint-space mass matrix over N samples, shape (N, n, n)."""
    n = _check(tree, q)
    zero = np.zeros_like(q)
    out = np.empty((n, tree.n_dof, tree.n_dof))
    for j in range(tree.n_dof):
        e = np.zeros_like(q)
        e[:, j] = 1.0
        out[:, :, j] = inverse_dynamics_samples(tree, q, zero, e, gravity=0.0)
    return 0.5 * (out + out.transpose(0, 2, 1))


def forward_dynamics_samples(
    tree: PlanarTree,
    q: np.ndarray,
    qd: np.ndarray,
    tau: np.ndarray,
    forces: Sequence[PointForce] = (),
) -> np.ndarray:
    """Joint accelerations qdd (N, n) from torques: solve M qdd = tau - h."""
    _check(tree, q, qd, tau)
    h = inverse_dynamics_samples(tree, q, qd, np.zeros_like(q), forces)
    m = mass_matrix_samples(tree, q)
    return np.linalg.solve(m, (tau - h)[..., None])[..., 0]
