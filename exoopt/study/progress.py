"""Progress lines on the terminal and the final summary table."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pandas as pd


class Progress:
    """Counts finished cases and prints done / failed / remaining, rate and ETA.

    Parameters
    ----------
    total : int
        Cases to run in this invocation.
    quiet : bool
        Print nothing.
    """

    def __init__(self, total: int, quiet: bool) -> None:
        self.total, self.quiet = total, quiet
        self.done = self.failed = 0
        self.t0 = time.perf_counter()

    def update(self, case_id: str, summary: dict) -> None:
        """Record one finished case and print its line."""
        self.done += 1
        self.failed += summary["status"] != "ok"
        if self.quiet:
            return
        elapsed = time.perf_counter() - self.t0
        rate = self.done / elapsed if elapsed > 0 else float("inf")
        eta = (self.total - self.done) / rate if rate > 0 else float("nan")
        reason = f" - {summary['reason']}" if summary["status"] != "ok" else ""
        print(f"[{self.done}/{self.total}] done, {self.failed} failed, {self.total - self.done} remaining, "
              f"{rate:.2f} cases/s, ETA {eta:.0f} s | {case_id}: {summary['status']}{reason}",
              file=sys.stderr, flush=True)

    def summary(self, table: pd.DataFrame, out: Path, n_pareto: int) -> str:
        """Final table: cases by status, wall time, where the results are."""
        counts = table.groupby("status").agg(cases=("case_id", "size"), wall_time_s=("wall_time_s", "sum"))
        return (f"{out}: {len(table)} cases, {n_pareto} Pareto rows, "
                f"{time.perf_counter() - self.t0:.1f} s\n{counts.to_string()}")
