"""Joint trajectories sampled in time: the plain data every motion source produces."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["JointMotion", "periodic_grid"]


def periodic_grid(period: float, n_samples: int) -> np.ndarray:
    """Uniform sample times over one cycle, endpoint excluded.

    Parameters
    ----------
    period : float
        Cycle duration [s], > 0.
    n_samples : int
        Number of samples, >= 2.

    Returns
    -------
    numpy.ndarray, shape (n_samples,)
        ``arange(n_samples) * period / n_samples`` [s].
    """
    period = float(period)
    if not np.isfinite(period) or period <= 0.0:
        raise ValueError(f"period must be finite and > 0 s, got {period}")
    if isinstance(n_samples, bool) or int(n_samples) != n_samples or n_samples < 2:
        raise ValueError(f"n_samples must be an integer >= 2, got {n_samples!r}")
    return np.arange(int(n_samples)) * period / int(n_samples)


def _frozen_array(name: str, value: object, ndim: int) -> np.ndarray:
    array = np.array(value, dtype=float)
    if array.ndim != ndim:
        raise ValueError(f"JointMotion.{name} must be {ndim}-D, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"JointMotion.{name} contains non-finite values")
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class JointMotion:
    """Joint angles, velocities and accelerations sampled at times ``t``.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Sample times [s], strictly increasing.
    q : numpy.ndarray, shape (N, n)
        Joint angles [rad].
    qd : numpy.ndarray, shape (N, n)
        Joint angular velocities [rad/s].
    qdd : numpy.ndarray, shape (N, n)
        Joint angular accelerations [rad/s^2].
    names : tuple of str, length n
        Joint names, unique, in column order.
    period : float or None
        Cycle duration [s] for a periodic motion whose samples cover one cycle and exclude the
        endpoint ``t[0] + period``; None for a motion that is not periodic.

    Notes
    -----
    Arrays are copied and made read-only. Equality is identity (arrays do not compare as
    booleans).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    names: tuple[str, ...]
    period: float | None = None

    def __post_init__(self) -> None:
        t = _frozen_array("t", self.t, 1)
        if t.size == 0:
            raise ValueError("JointMotion.t must hold at least one sample")
        if np.any(np.diff(t) <= 0.0):
            raise ValueError("JointMotion.t must be strictly increasing")
        if isinstance(self.names, str):
            raise ValueError(f"JointMotion.names must be a tuple of names, got {self.names!r}")
        names = tuple(self.names)
        if len(set(names)) != len(names):
            raise ValueError(f"JointMotion.names must be unique, got {names}")
        shape = (t.size, len(names))
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "names", names)
        for field in ("q", "qd", "qdd"):
            array = _frozen_array(field, getattr(self, field), 2)
            if array.shape != shape:
                raise ValueError(
                    f"JointMotion.{field} must have shape (len(t), len(names)) = {shape}, "
                    f"got {array.shape}"
                )
            object.__setattr__(self, field, array)
        if self.period is not None:
            period = float(self.period)
            if not period > t[-1] - t[0]:
                raise ValueError(
                    f"JointMotion.period must exceed t[-1] - t[0] = {t[-1] - t[0]} s "
                    f"(samples exclude the cycle endpoint), got {period}"
                )
            object.__setattr__(self, "period", period)

    def _index(self, name: str) -> int:
        if name not in self.names:
            raise ValueError(f"unknown joint {name!r}; available: {list(self.names)}")
        return self.names.index(name)

    def column(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return one joint's trajectory.

        Parameters
        ----------
        name : str
            Joint name.

        Returns
        -------
        q, qd, qdd : numpy.ndarray, shape (N,)
            Angle [rad], velocity [rad/s] and acceleration [rad/s^2] (read-only views).
        """
        i = self._index(name)
        return self.q[:, i], self.qd[:, i], self.qdd[:, i]

    def select(self, names: Sequence[str]) -> JointMotion:
        """Return a motion with only the named joints, in the order given.

        Parameters
        ----------
        names : sequence of str
            Joint names, each present in ``self.names``.

        Returns
        -------
        JointMotion
            Same times and period; columns ``names``.
        """
        idx = [self._index(name) for name in names]
        return JointMotion(
            self.t, self.q[:, idx], self.qd[:, idx], self.qdd[:, idx], tuple(names), self.period
        )
