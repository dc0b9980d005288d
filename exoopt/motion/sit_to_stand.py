"""Sit-to-stand and stand-to-sit motions (seed 001 Section 3.3, Eqs. 3-5).

:func:`sit_to_stand_motion` combines the sigmoid knee and hip of seed 001
Eqs. 3-4 (:mod:`exoopt.motion.sigmoid`; :meth:`~exoopt.motion.sigmoid.SigmoidParams.reversed`
gives the stand-to-sit) with the ankle that holds the balance point, the
whole-body COG (Eq. 5) or, with a crutch force at the shoulder (Eq. 8), the
feet's static centre of pressure (:mod:`exoopt.motion.balance`).
"""

from __future__ import annotations

import numpy as np

from ..dynamics.sit_to_stand import TriplePendulum
from .balance import balanced_motion
from .sigmoid import SigmoidParams, hip_angle, knee_angle
from .trajectory import JointMotion

__all__ = [
    "sit_to_stand_motion",
]

#: Joint (column) names of the motions, the triple pendulum's coordinate names.


def sit_to_stand_motion(model: TriplePendulum, params: SigmoidParams, t, x_balance: float,
                        crutch_force=0.0, balance: str = "cop") -> JointMotion:
    """Sigmoid knee and hip (seed 001 Eqs. 3-4), ankle balancing (Eq. 5 or the crutch COP).

    Parameters
    ----------
    model : TriplePendulum
    params : SigmoidParams
        Positive rates: sit-to-stand; :meth:`~exoopt.motion.sigmoid.SigmoidParams.reversed`: stand-to-sit;
        :attr:`~exoopt.motion.sigmoid.SigmoidParams.simplified`: without the lean.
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
        Columns :data:`~exoopt.dynamics.sit_to_stand.JOINTS`.
    """
    t = np.asarray(t, dtype=float)
    return balanced_motion(model, t, knee_angle(params, t), hip_angle(params, t), x_balance,
                           crutch_force, balance)
