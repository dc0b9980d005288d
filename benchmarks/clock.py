"""Timing helper shared by the benchmarks."""

from __future__ import annotations

import time

import numpy as np


def best_time(fn, repeats: int = 5) -> float:
    """Shortest wall time of ``repeats`` calls of ``fn`` [s] (the least disturbed by other load)."""
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best
