"""The fork server that local worker processes start from.

Workers fork from a server process that has imported exoopt (casadi, cvxpy,
...; about 1.5 s) once, so each starts ready to run. The server is one per
process and lives as long as it; :func:`start` starts it early, e.g. by the
command line before its own imports, so that both import at the same time.
This module imports nothing heavy for that reason.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.forkserver

PRELOAD = ["exoopt.study.execute"]


def context():
    """The ``forkserver`` multiprocessing context, preloading exoopt."""
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(PRELOAD)
    return ctx


def start() -> None:
    """Start the fork server now (it imports exoopt in its own process) rather than at the first pool."""
    context()
    multiprocessing.forkserver.ensure_running()
