"""Solver objects built once per worker and reused by every case of the same structure.

Compiling a cvxpy problem or building a CasADi/Ipopt solver costs as much as
several solves. Optimisers therefore put the case's numbers into solver
*parameters* and ask :func:`reuse` for the compiled object of their
*structure* (problem sizes, which constraints exist, ...): the first case a
worker runs builds it, every later case of that structure only sets the
parameters and solves.

The cache is per thread (a Dask worker may run several cases at once, and a
compiled problem holds its parameter values), holds at most
:data:`MAX_ENTRIES` objects (least recently used dropped first), and counts
its builds, so tests and benchmarks can show what was reused.
"""

from __future__ import annotations

import threading
from collections import Counter, OrderedDict
from collections.abc import Callable, Hashable
from typing import TypeVar

__all__ = ["MAX_ENTRIES", "build_counts", "clear", "reuse"]

MAX_ENTRIES = 64
T = TypeVar("T")
_local = threading.local()


def _state() -> tuple[OrderedDict, Counter]:
    if not hasattr(_local, "cache"):
        _local.cache, _local.builds = OrderedDict(), Counter()
    return _local.cache, _local.builds


def reuse(kind: str, key: Hashable, build: Callable[[], T]) -> T:
    """The object of ``(kind, key)`` built by ``build()`` in this thread, built on first use.

    Parameters
    ----------
    kind : str
        What is built (e.g. ``"cvxpy spring"``), the unit of :func:`build_counts`.
    key : hashable
        Everything the built object depends on; values that change between
        cases must be parameters of the object, not part of the key.
    build : callable
        Builds the object; called only on a miss.
    """
    cache, builds = _state()
    full = (kind, key)
    if full in cache:
        cache.move_to_end(full)
        return cache[full]
    value = build()
    builds[kind] += 1
    cache[full] = value
    if len(cache) > MAX_ENTRIES:
        cache.popitem(last=False)
    return value


def build_counts() -> dict[str, int]:
    """Objects built so far in this thread, by kind."""
    return dict(_state()[1])


def clear() -> None:
    """Forget this thread's objects and counts (tests, benchmarks)."""
    cache, builds = _state()
    cache.clear()
    builds.clear()
