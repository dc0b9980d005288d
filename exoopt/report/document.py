"""The report as ``report.md`` (figures linked) and a self-contained ``report.html``.

Both have the same outline: what was run, the per-case summary, the figures
under their section headings, and the Pareto table. The HTML page embeds the
figures as base64 PNG and has no external resources.
"""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from .figure import Plot
from .results import Results
from .tables import html_table, markdown_table


@dataclass(frozen=True)
class Table:
    """A report table: ``name`` for files and anchors, ``title`` for its heading."""

    name: str
    title: str
    frame: pd.DataFrame


def _facts(results: Results) -> list[tuple[str, str]]:
    m = results.manifest
    counts = ", ".join(f"{n} {s}" for s, n in m.get("status_counts", {}).items())
    return [
        ("study", results.study), ("task kind", results.kind), ("cases", f"{m.get('cases')} ({counts})"),
        ("config", f"{m.get('config_file')}, SHA-256 {m.get('config_hash', '')[:12]}"),
        ("exoopt", f"{m.get('versions', {}).get('exoopt')}, commit {(m.get('git_commit') or 'unknown')[:10]}"),
        ("run", f"{m.get('started')} to {m.get('finished')}"),
    ]


def _failed(results: Results) -> list[str]:
    failed = results.cases[results.cases["status"] != "ok"]
    return [f"{r.case_id}: {r.reason}" for r in failed.itertuples()]


def _sections(plots: list[Plot]) -> dict[str, list[Plot]]:
    out: dict[str, list[Plot]] = {}
    for p in plots:
        out.setdefault(p.section, []).append(p)
    return out


def _anchor(title: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-")


def to_markdown(results: Results, plots: list[Plot], cases: Table, extra: list[Table]) -> str:
    """``report.md``: the ``cases`` table, figures as links to ``plots/<name>.png``, the ``extra`` tables."""
    lines = [f"# exoopt report: {results.study}", ""]
    if results.config.get("description"):
        lines += [results.config["description"], ""]
    lines += [f"- {k}: {v}" for k, v in _facts(results)]
    lines += [f"- failed: {f}" for f in _failed(results)]
    rest = [t for t in extra if not t.frame.empty]
    lines += ["", f"## {cases.title}", "", markdown_table(cases.frame), ""]
    for section, items in _sections(plots).items():
        lines += [f"## {section}", ""]
        for p in items:
            lines += [f"![{p.caption}](plots/{p.name}.png)", "", f"*{p.caption}* ([SVG](plots/{p.name}.svg))", ""]
    for t in rest:
        lines += [f"## {t.title}", "", markdown_table(t.frame), ""]
    lines += ["LaTeX versions of the tables: " + ", ".join(f"`tables/{t.name}.tex`" for t in (cases, *rest)), ""]
    return "\n".join(lines)


_CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1280px; padding: 0 1em; color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 1.6em; }
table.facts td { padding: 1px 12px 1px 0; } table.facts td:first-child { color: #666; }
.scroll { overflow: auto; max-height: 36em; border: 1px solid #ddd; }
table.data { border-collapse: collapse; font-size: 12px; font-variant-numeric: tabular-nums; }
table.data th { position: sticky; top: 0; background: #eef; padding: 3px 6px; text-align: right; }
table.data td { padding: 2px 6px; text-align: right; border-top: 1px solid #eee; white-space: nowrap; }
.figs { display: grid; grid-template-columns: repeat(auto-fill, minmax(600px, 1fr)); gap: 12px; }
figure { margin: 0; } figure img { width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: 13px; color: #555; } .failed { color: #a00; }
"""


def _img(png: Path, alt: str) -> str:
    data = base64.b64encode(png.read_bytes()).decode("ascii")
    return f'<img src="data:image/png;base64,{data}" alt="{html.escape(alt)}">'


def to_html(results: Results, plots: list[Plot], cases: Table, extra: list[Table], plots_dir: Path) -> str:
    """``report.html``: the same outline as :func:`to_markdown`, figures embedded from ``plots_dir``."""
    e = html.escape
    rest = [t for t in extra if not t.frame.empty]
    sections = _sections(plots)
    toc = [cases.title, *sections, *(t.title for t in rest)]
    body = [f"<h1>exoopt report: {e(results.study)}</h1>"]
    if results.config.get("description"):
        body.append(f"<p>{e(results.config['description'])}</p>")
    body.append('<table class="facts">' + "".join(f"<tr><td>{e(k)}</td><td>{e(str(v))}</td></tr>"
                                                   for k, v in _facts(results)) + "</table>")
    body += [f'<p class="failed">failed: {e(f)}</p>' for f in _failed(results)]
    body.append("<nav><ul>" + "".join(f'<li><a href="#{_anchor(t)}">{e(t)}</a></li>' for t in toc) + "</ul></nav>")
    body.append(f'<h2 id="{_anchor(cases.title)}">{e(cases.title)}</h2>'
                f'<div class="scroll">{html_table(cases.frame, cases.name)}</div>')
    for section, items in sections.items():
        figs = "".join(f"<figure>{_img(plots_dir / f'{p.name}.png', p.caption)}<figcaption>{e(p.caption)}"
                       "</figcaption></figure>" for p in items)
        body.append(f'<h2 id="{_anchor(section)}">{e(section)}</h2><div class="figs">{figs}</div>')
    for t in rest:
        body.append(f'<h2 id="{_anchor(t.title)}">{e(t.title)}</h2><details><summary>{len(t.frame)} rows'
                    f'</summary><div class="scroll">{html_table(t.frame, t.name)}</div></details>')
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>exoopt report: {e(results.study)}</title><style>{_CSS}</style></head>\n<body>\n"
            + "\n".join(body) + "\n</body></html>\n")
