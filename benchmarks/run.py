"""Run every benchmark and print each timing beside a baseline measured in the same run.

Usage: ``make bench`` (or ``python benchmarks/run.py [name ...]``). Machines are
shared and noisy: read the ratios, not the absolute times. Each module in
``MODULES`` exposes ``bench() -> list[dict]`` with keys name, seconds,
baseline_seconds, note, and optionally baseline (what the baseline is, when the
note does not say).
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

MODULES = ("dynamics", "convex", "timing", "hydraulic", "scaling")


def main(argv: list[str]) -> int:
    chosen = argv or [m for m in MODULES if (Path(__file__).parent / f"{m}.py").exists()]
    for name in chosen:
        for row in importlib.import_module(name).bench():
            ratio = row["baseline_seconds"] / row["seconds"]
            print(f"{row['name']}\n    {row['seconds'] * 1e3:10.2f} ms   vs {row.get('baseline', 'baseline')}: "
                  f"{row['baseline_seconds'] * 1e3:.2f} ms   (baseline / exoopt = {ratio:.1f}x)\n"
                  f"    {row['note']}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
