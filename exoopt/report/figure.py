"""Figures of a report: the record a plot function returns, the house style, saving.

Figures are :class:`matplotlib.figure.Figure` objects made without pyplot, so
no global figure list grows and nothing needs closing; the Agg backend is
selected here so that a report never needs a display.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from matplotlib.figure import Figure  # noqa: E402 - after the backend is chosen

#: Review size: a figure is read at 6.4 x 4 in, 150 dpi (960 x 600 px).
FIGSIZE = (6.4, 4.0)
DPI = 150

#: rcParams of every report figure (used as ``matplotlib.rc_context(STYLE)``).
STYLE = {
    "font.size": 9, "figure.titlesize": 10, "axes.titlesize": 9, "axes.labelsize": 9, "legend.fontsize": 7.5,
    "xtick.labelsize": 8, "ytick.labelsize": 8, "axes.grid": True, "grid.alpha": 0.3,
    "lines.linewidth": 1.4, "legend.framealpha": 0.85, "svg.hashsalt": "exoopt", "svg.fonttype": "path",
}


@dataclass(frozen=True)
class Plot:
    """One report figure.

    Attributes
    ----------
    name : str
        File stem, unique within a report (``plots/<name>.png`` and ``.svg``).
    section : str
        Report heading the figure is shown under.
    caption : str
        What the figure shows (also its alt text).
    figure : Figure
    """

    name: str
    section: str
    caption: str
    figure: Figure


def new_figure(size: tuple[float, float] = FIGSIZE) -> Figure:
    """An empty figure of ``size`` inches at :data:`DPI` with constrained layout."""
    return Figure(figsize=size, dpi=DPI, layout="constrained")


def save(plot: Plot, directory: Path) -> tuple[Path, Path]:
    """Write ``<directory>/<name>.png`` and ``.svg``; return both paths.

    The size is the figure's own (no tight bounding box), so a 6.4 x 4 in
    figure is 960 x 600 px. The SVG has no date, so it is reproducible.
    """
    directory.mkdir(parents=True, exist_ok=True)
    png, svg = directory / f"{plot.name}.png", directory / f"{plot.name}.svg"
    plot.figure.savefig(png, dpi=DPI, metadata={"Software": None})
    plot.figure.savefig(svg, metadata={"Date": None})
    return png, svg
