"""Design-review report of a results folder: ``exoopt report DIR``.

:func:`build_report` writes, next to the tables of ``exoopt run``::

    report.md              summary, figures (linked), tables
    report.html            the same, self-contained (figures embedded as PNG)
    plots/<name>.png, .svg every figure (6.4 x 4 in at 150 dpi unless it needs more height)
    tables/cases.tex, tables/pareto.tex

The figures depend on the task kind (:data:`exoopt.report.plots.PLOTS`);
kinds without their own get the generic ones.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

from ..study.store import atomic_write_text
from . import document
from .document import Table
from .figure import STYLE, save
from .plots import make_plots
from .results import load_results
from .tables import case_table, latex_table, pareto_table

__all__ = ["build_report"]


def build_report(results_dir: Path) -> dict[str, Path]:
    """Write the report files of a results folder.

    Parameters
    ----------
    results_dir : Path
        ``<out>/<study>/`` written by ``exoopt run``. Figures of an earlier
        report in ``plots/`` are removed first.

    Returns
    -------
    dict of str to Path
        Every file written, by its path relative to ``results_dir``
        (``"report.md"``, ``"report.html"``, ``"plots/reductions.png"``, ...).
    """
    results = load_results(Path(results_dir))
    out, plots_dir = results.path, results.path / "plots"
    for old in [*plots_dir.glob("*.png"), *plots_dir.glob("*.svg")]:
        old.unlink()
    with matplotlib.rc_context(STYLE):
        plots = make_plots(results)
        written = [path for p in plots for path in save(p, plots_dir)]
    cases = Table("cases", "Cases", case_table(results))
    extra = [Table("pareto", "Pareto table (non-dominated designs)", pareto_table(results))]
    for t in (cases, *extra):
        if not t.frame.empty:
            path = out / "tables" / f"{t.name}.tex"
            tex = latex_table(t.frame, f"{results.study}: {t.title}", f"tab:{results.study}-{t.name}")
            atomic_write_text(path, tex)
            written.append(path)
    for name, text in (("report.md", document.to_markdown(results, plots, cases, extra)),
                       ("report.html", document.to_html(results, plots, cases, extra, plots_dir))):
        atomic_write_text(out / name, text)
        written.append(out / name)
    return {path.relative_to(out).as_posix(): path for path in written}
