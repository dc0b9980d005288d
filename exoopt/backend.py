"""numpy or CasADi: the one place that decides which math a formula runs on.

exoopt writes each physical formula once, on plain arithmetic and a few
functions (``sin``, ``cos``, ``sqrt``, ...) that numpy and casadi both provide,
so the numeric path and the symbolic path cannot drift apart.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

CASADI_TYPES = (ca.SX, ca.MX, ca.DM)


def is_symbolic(*values) -> bool:
    """True if any value is a CasADi object (SX, MX or DM)."""
    return any(isinstance(v, CASADI_TYPES) for v in values)


def namespace(*values):
    """The module whose math functions fit the values: ``casadi`` or ``numpy``."""
    return ca if is_symbolic(*values) else np
