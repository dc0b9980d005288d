"""Each committed ``studies/<name>/README.md`` has the tables of a fresh run, within stated tolerances."""

import importlib.util
import re
from pathlib import Path

import pytest

from exoopt.report.results import load_results
from exoopt.report.tables import markdown_table

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("studies_build", ROOT / "studies" / "build.py")
build = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build)

READMES = sorted((ROOT / "studies").glob("*/README.md"))


def tables(markdown: str) -> dict[str, list[list[str]]]:
    """Pipe tables under ``### heading`` lines: heading -> rows of cells (header first, rule dropped)."""
    out, heading = {}, None
    for line in markdown.splitlines():
        if line.startswith("### "):
            heading = line[4:].strip()
        elif line.startswith("|") and heading is not None:
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
            if not all(re.fullmatch(r"-*:?-+:?", c) for c in cells):
                out.setdefault(heading, []).append(cells)
        elif heading in out:
            heading = None  # the table ended; text that follows belongs to no table
    return out


def _number(cell: str) -> float | None:
    try:
        return float(cell)
    except ValueError:
        return None


@pytest.fixture(scope="module", params=[p.parent.name for p in READMES])
def study(request, tmp_path_factory):
    name = request.param
    fresh = load_results(build.run_fresh(name, tmp_path_factory.mktemp(name)))
    expected = {h: tables(f"### {h}\n\n{markdown_table(df)}\n")[h] for h, df in build.result_tables(fresh).items()}
    return name, tables((ROOT / "studies" / name / "README.md").read_text()), expected


def test_readme_tables_match_a_fresh_run(study):
    name, committed, expected = study
    assert set(committed) == set(expected), f"{name}: README tables differ from the study's result tables"
    problems = []
    for heading, rows in expected.items():
        got = committed[heading]
        assert got[0] == rows[0], f"{name} / {heading}: header"
        assert len(got) == len(rows), f"{name} / {heading}: row count"
        for r, (got_row, want_row) in enumerate(zip(got[1:], rows[1:]), 1):
            for column, g, w in zip(rows[0], got_row, want_row):
                gv, wv = _number(g), _number(w)
                if gv is None or wv is None:
                    ok = g == w
                else:
                    ok = abs(gv - wv) <= build.tolerance(column, wv) + 1e-9
                if not ok:
                    problems.append(f"{heading}, row {r}, {column}: README {g}, fresh run {w}")
    assert not problems, f"{name}: regenerate with `make studies`:\n" + "\n".join(problems)


def test_tolerances_are_stated_in_the_readme(study):
    name, _, _ = study
    assert build.tolerance_text() in (ROOT / "studies" / name / "README.md").read_text()


def test_markdown_table_parser():
    text = "### T\n\n| a [%] | b |\n|---:|---|\n| 1.0 | x \\| y |\n\nafter\n| not | a table |\n"
    assert tables(text) == {"T": [["a [%]", "b"], ["1.0", "x \\| y"]]}
    assert build.tolerance("a [%]", 50.0) == build.TOLERANCES["%"]
    assert build.tolerance("b", 50.0) == pytest.approx(build.RELATIVE_TOLERANCE * 50.0)
