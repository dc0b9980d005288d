"""Report: every figure of a small gait study and of the generic fallback, tables, HTML in Chromium."""

import json
import shutil
import warnings
from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
import pytest
import yaml
from matplotlib.image import imread

from exoopt.cli import main
from exoopt.report import build_report
from exoopt.report.figure import DPI, FIGSIZE, STYLE
from exoopt.report.generic_plots import profile_size
from exoopt.report.plots import GENERIC, PLOTS
from exoopt.report.results import load_results
from exoopt.report.screenshot import CHROMIUM, screenshot
from exoopt.report.tables import formatters, markdown_table, pareto_table
from exoopt.report.units import header, unit

TINY = {
    "study": "tiny_gait",
    "subject": {"height": 1.8, "mass": 78.0, "sex": "male"},
    "exoskeleton": [{"segment": "thigh", "mass": 2.6, "position": 0.43}],
    # three convex objectives: pairwise projections without the (slower) Ipopt fronts
    "task": {"kind": "gait", "speed": 0.31, "n_samples": 100,
             "objectives": ["peak_torque", "rms_torque", "step_energy"], "pareto": {"points": 4}},
    "sweep": {"task.spring.mode": ["free", "catalogue"]},
}


def _build_quietly(results_dir: Path) -> tuple[dict, list]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        files = build_report(results_dir)
    return files, caught


@pytest.fixture(scope="module")
def gait(tmp_path_factory):
    root = tmp_path_factory.mktemp("report")
    cfg = root / "tiny.yaml"
    cfg.write_text(yaml.safe_dump(TINY))
    assert main(["run", str(cfg), "--out", str(root), "--quiet", "--no-report"]) == 0
    out = root / "tiny_gait"
    files, caught = _build_quietly(out)
    return out, files, caught


@pytest.fixture(scope="module")
def generic(gait, tmp_path_factory):
    """The gait folder (with its report) relabelled as a kind without figures of its own."""
    out = tmp_path_factory.mktemp("generic") / "tiny_gait"
    shutil.copytree(gait[0], out)
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["config"]["task"]["kind"] = "unregistered_kind"
    del manifest["config"]["task"]["objectives"]  # the fallback reads them from the `objective` column
    (out / "manifest.json").write_text(json.dumps(manifest))
    files, caught = _build_quietly(out)
    return out, files, caught


def _png_size(path: Path) -> tuple[int, int]:
    height, width = imread(path).shape[:2]
    return width, height


def _expected_size(name: str, results) -> tuple[int, int]:
    if name.startswith("profile_"):
        profile = results.profiles[name.removeprefix("profile_")]
        size = profile_size(len(profile.columns) - 1)
    else:
        size = FIGSIZE
    return round(size[0] * DPI), round(size[1] * DPI)


@pytest.mark.parametrize("which", ["gait", "generic"])
def test_figures_are_written_at_review_size_without_warnings(which, gait, generic):
    out, files, caught = {"gait": gait, "generic": generic}[which]
    assert [str(w.message) for w in caught] == []
    results = load_results(out)
    pngs = [k for k in files if k.endswith(".png")]
    assert pngs
    for k in pngs:
        svg = files[k].with_suffix(".svg")
        assert files[k].stat().st_size > 10_000 and svg.stat().st_size > 10_000
        assert svg.read_text().startswith("<?xml")
        # matplotlib truncates inches x dpi to whole pixels: one pixel either way is the same size
        got, want = _png_size(files[k]), _expected_size(Path(k).stem, results)
        assert abs(got[0] - want[0]) <= 1 and abs(got[1] - want[1]) <= 1, (k, got, want)
    # only this report's figures are left (the copy had the gait figures)
    assert sorted(p.name for p in (out / "plots").glob("*.png")) == sorted(Path(k).name for k in pngs)


@pytest.mark.parametrize("kind, functions", [("gait", PLOTS["gait"]), ("generic", GENERIC)])
def test_every_plot_function_draws_and_is_in_the_report(kind, functions, gait, generic):
    out, files, _ = {"gait": gait, "generic": generic}[kind]
    results = load_results(out)
    with warnings.catch_warnings(), matplotlib.rc_context(STYLE):
        warnings.simplefilter("error")
        for f in functions:
            plots = f(results)
            assert plots, f.__name__
            for p in plots:
                assert f"plots/{p.name}.png" in files and p.figure.axes and p.caption
                assert any(ax.get_xlabel() for ax in p.figure.axes) and p.figure.get_suptitle(), p.name


def test_gait_figures_show_what_a_review_needs(gait):
    out, files, _ = gait
    names = {Path(k).stem for k in files if k.endswith(".png")}
    pairs = ("peak_torque-rms_torque", "peak_torque-step_energy", "rms_torque-step_energy")
    assert {"reductions", "torque_all", "power_all", "torque_angle_all",
            *(f"pareto_all_{p}" for p in pairs)} <= names
    assert {f"margins_{c}" for c in pd.read_csv(out / "cases.csv")["case_id"]} <= names
    results = load_results(out)
    from exoopt.report.gait_plots import pareto_fronts, torque_angle

    with matplotlib.rc_context(STYLE):
        fig = pareto_fronts(results)[0].figure
        labels = [t.get_text() for t in fig.legends[0].get_texts()]
        assert "rigid drive" in labels and "knee (free)" in labels
        assert any(t.startswith("catalogue 10.2") for t in labels) and "free spring, dominated" in labels
        ax = torque_angle(results)[0].figure.axes[0]
        # the spring line is k (phi0 - phi) of the free knee design (README sign convention)
        row = results.cases.set_index("mode").loc["free"]
        line = next(li for li in ax.get_lines() if li.get_label().startswith("free knee spring"))
        phi, tau = line.get_data()
        np.testing.assert_allclose(tau, row["knee_rate"] * (row["knee_balance_point"] - phi))


def test_report_pages_and_tables(gait):
    out, files, _ = gait
    md, page = (out / "report.md").read_text(), (out / "report.html").read_text()
    pngs = [k for k in files if k.endswith(".png")]
    assert all(f"]({k})" in md for k in pngs)
    assert page.count('src="data:image/png;base64,') == len(pngs)
    assert "src=\"plots/" not in page and "http://" not in page and "https://" not in page
    for t in ("cases", "pareto"):
        tex = files[f"tables/{t}.tex"].read_text()
        assert "\\begin{longtable}" in tex and "case\\_id" in tex and "peak\\_torque [N m]" in tex
    assert "| peak_torque [N m] |" in md and "| reduction_step_energy_pct [%] |" in md


def test_pareto_table_keeps_the_front_and_rounds(gait):
    results = load_results(gait[0])
    table = pareto_table(results)
    front = results.pareto[results.pareto["non_dominated"]]
    assert len(table) == len(front) and "solver" not in table and "non_dominated" not in table
    shown = markdown_table(table).splitlines()
    assert shown[0].startswith("| case_id | mode | set | objective | rate [N m/rad] | balance_point [rad] |")
    fmt = formatters(pd.DataFrame({"x": [0.31, 0.19], "y": [25.314, -1e-12], "z_pct": [12.345, np.nan]}))
    assert (fmt["x"](0.31), fmt["y"](25.314), fmt["y"](-1e-12), fmt["z_pct"](12.345), fmt["z_pct"](np.nan)) == \
        ("0.31", "25.3", "0.0", "12.3", "–")


@pytest.mark.parametrize("column, expected", [
    ("best_peak_torque", "N m"), ("best_step_energy_rate", "N m/rad"), ("reduction_rms_power_pct", "%"),
    ("tau_motor_spring", "N m"), ("current_rigid", "A"), ("fastest_duration_s", "s"), ("status", ""),
    ("energy_optimal_J_per_kg", "J/kg"), ("knee_balance_point", "rad"), ("speed_margin", "rad/s")])
def test_units(column, expected):
    assert unit(column) == expected
    assert header(column) == (f"{column} [{expected}]" if expected else column)


@pytest.mark.skipif(not CHROMIUM.exists(), reason="/usr/bin/chromium not installed (apt-get install chromium)")
def test_html_report_renders_in_headless_chromium(gait, tmp_path):
    shot = screenshot(gait[0] / "report.html", tmp_path / "report.png", 1280, 2000)
    pixels = imread(shot)
    assert pixels.shape[:2] == (2000, 1280)
    assert len(np.unique(pixels.reshape(-1, pixels.shape[-1]), axis=0)) > 50  # text and figures, not blank


# ---------------------------------------------------------------- sit-to-stand and hydraulic figures

TINY_STS = {
    "study": "tiny_sts",
    "subject": {"height": 1.8, "mass": 70.0, "sex": "male"},
    "task": {"kind": "sit_to_stand", "crutch_fraction": 0.0, "n_samples": 61, "topp_gridpoints": 40,
             "timing": {"duration_factors": [1.5, 3.0], "n_eps": 2, "n_samples": 21}},
    "sweep": {"task.crutch_fraction": [0.0, 0.3], "subject.mass": [60.0, 70.0]},
}
TINY_CODESIGN = {
    "study": "tiny_codesign",
    "subject": {"height": 1.8, "mass": 60.0, "sex": "male"},
    "task": {"kind": "sit_to_stand", "crutch_fraction": 0.15, "n_samples": 61, "topp_gridpoints": 40,
             "timing": {"duration_factors": [1.5], "n_eps": 2, "n_samples": 21},
             "codesign": {"enabled": True, "duration_factors": [1.0, 2.0], "n_starts": 2}},
    "sweep": {"task.codesign.max_deflection": [0.7, 0.9]},
}
TINY_HYDRAULIC = {
    "study": "tiny_hydraulic",
    "subject": {"height": 1.75, "mass": 80.0, "sex": "male"},
    "task": {"kind": "hydraulic_squat", "motion": {"n_samples": 20, "check_factor": 2}, "multistart": 1,
             "objectives": ["peak_force", "energy"], "pareto": {"points": 2}, "catalogue": False},
}


def _run_and_report(spec: dict, root: Path):
    cfg = root / f"{spec['study']}.yaml"
    cfg.write_text(yaml.safe_dump(spec))
    assert main(["run", str(cfg), "--out", str(root), "--quiet", "--no-report"]) == 0
    out = root / spec["study"]
    files, caught = _build_quietly(out)
    return out, files, caught


@pytest.fixture(scope="module")
def sts(tmp_path_factory):
    return _run_and_report(TINY_STS, tmp_path_factory.mktemp("sts"))


@pytest.fixture(scope="module")
def codesign(tmp_path_factory):
    return _run_and_report(TINY_CODESIGN, tmp_path_factory.mktemp("codesign"))


@pytest.fixture(scope="module")
def hydraulic(tmp_path_factory):
    return _run_and_report(TINY_HYDRAULIC, tmp_path_factory.mktemp("hydraulic"))


@pytest.mark.parametrize("which, prefixes", [
    ("sts", ("crutch_effect", "timing_", "joints_", "fastest_margins_")),
    ("codesign", ("codesign_energy", "timing_", "joints_")),
    ("hydraulic", ("mounting_0", "cylinders_", "mounting_front_", "cylinder_margins_"))])
def test_task_figures_are_written_without_warnings(which, prefixes, request):
    out, files, caught = request.getfixturevalue(which)
    assert [str(w.message) for w in caught] == []
    results = load_results(out)
    pngs = [k for k in files if k.endswith(".png")]
    stems = [Path(k).stem for k in pngs]
    for prefix in prefixes:
        assert any(s.startswith(prefix) for s in stems), (prefix, stems)
    for k in pngs:
        assert files[k].stat().st_size > 10_000 and files[k].with_suffix(".svg").stat().st_size > 10_000
        got = _png_size(files[k])
        assert abs(got[0] - FIGSIZE[0] * DPI) <= 1 and abs(got[1] - FIGSIZE[1] * DPI) <= 1, (k, got)
    # every registered function draws, with axis labels and a title naming the study
    with warnings.catch_warnings(), matplotlib.rc_context(STYLE):
        warnings.simplefilter("error")
        for f in PLOTS[results.kind]:
            plots = f(results)
            # the co-design figure needs task.codesign.enabled (tiny_codesign), the crutch lines a crutch sweep
            optional = {"sts": ("codesign_energy",), "codesign": ("crutch_effect",)}.get(which, ())
            assert plots or f.__name__ in optional, f.__name__
            for p in plots:
                assert f"plots/{p.name}.png" in files and p.caption
                assert any(ax.get_xlabel() for ax in p.figure.axes)
                assert any(ax.get_ylabel() for ax in p.figure.axes)
                assert p.figure.get_suptitle().startswith(results.study)


def test_fastest_motion_margins_come_from_a_verified_motion(sts):
    """The profile's TOPP-RA utilisations never exceed a limit (time_optimal verifies them) and one binds."""
    results = load_results(sts[0])
    used = [p[[c for c in p.columns if c.startswith("fastest_") and c.endswith("_pct")]].to_numpy()
            for p in results.profiles.values() if "fastest_t_s" in p]
    assert used
    for u in used:
        # 1e-3 %: the profile resamples at other points than the 2000-point verification grid, and the
        # maximum of a smooth signal moves by O((T/2000)^2) between grids, ~1e-5 % here
        assert u.max() <= 100.0 + 1e-3
        assert u.max() >= 99.0  # time-optimal: some limit is reached


def test_sit_to_stand_figures_show_the_crutch_lines_and_the_topp_end(sts):
    results = load_results(sts[0])
    from exoopt.report.sit_to_stand_plots import crutch_effect, timing_fronts

    assert PLOTS["squat_timing"] == PLOTS["sit_to_stand"]
    with matplotlib.rc_context(STYLE):
        fig = crutch_effect(results)[0].figure
        knee = fig.axes[0]
        lines = [li for li in knee.get_lines() if not li.get_label().startswith("_")]
        assert sorted(li.get_label() for li in lines) == ["mass = 60 kg", "mass = 70 kg"]
        ok = results.ok_cases()
        for li in lines:
            rows = ok[ok["mass"] == float(li.get_label().split()[2])].sort_values("crutch_fraction")
            np.testing.assert_allclose(li.get_ydata(), rows["peak_knee_Nm_per_kg"])
        labels = [t.get_text() for p in timing_fronts(results) for t in p.figure.axes[0].get_legend().get_texts()]
        assert any(t.startswith("TOPP-RA fastest") for t in labels)


def test_codesign_figure_shows_the_energy_with_and_without_springs(codesign):
    from exoopt.report.sit_to_stand_plots import codesign_energy, timing_fronts

    results = load_results(codesign[0])
    assert "plots/codesign_energy.png" in codesign[1] and codesign[1]["plots/codesign_energy.png"].is_file()
    assert [str(w.message) for w in codesign[2]] == []
    with matplotlib.rc_context(STYLE):
        ax = codesign_energy(results)[0].figure.axes[0]
        lines = {li.get_label(): li for li in ax.get_lines() if not li.get_label().startswith("_")}
        # the timing front leaves the co-design rows out
        fronts = timing_fronts(results)
    # one rigid front (it does not depend on the deflection limit), a sprung one per case
    assert sorted(lines) == ["max_deflection = 0.7, with springs", "max_deflection = 0.9, with springs",
                             "no springs (every case)"]
    ok = results.ok_cases().set_index("max_deflection")
    rigid, sprung = (lines[w] for w in ("no springs (every case)", "max_deflection = 0.9, with springs"))
    assert len(rigid.get_xdata()) == 2 and np.all(sprung.get_ydata() < rigid.get_ydata())
    assert ok.loc[0.7, "codesign_saving_pct"] == pytest.approx(0.0, abs=1e-3)  # 0.7 rad cannot span the knee
    assert ok.loc[0.9, "codesign_saving_pct"] > 20
    # the summary's best is the free-duration optimum, no worse than any fixed duration
    assert ok.loc[0.9, "codesign_energy_spring_J"] <= sprung.get_ydata().min() * (1 + 1e-6)
    for p in fronts:
        durations = np.concatenate([li.get_xdata() for li in p.figure.axes[0].get_lines()])
        timing = results.pareto[~results.pareto["source"].str.startswith("codesign")]
        assert set(np.round(durations, 9)) <= set(np.round(timing["duration"], 9))


def test_hydraulic_stick_figure_draws_the_three_cylinders(hydraulic):
    results = load_results(hydraulic[0])
    from exoopt.report.hydraulic_plots import N_POSES, stick_figures

    with matplotlib.rc_context(STYLE):
        fig = stick_figures(results)[0].figure
    assert len(fig.axes) == N_POSES
    labels = {li.get_label() for li in fig.axes[0].get_lines()}
    assert {"ankle cylinder", "knee cylinder", "hip cylinder"} <= labels
    assert all(len(ax.texts) == 3 for ax in fig.axes)  # one force arrow per cylinder and pose


def test_hydraulic_margins_highlight_the_smallest_per_cylinder(hydraulic):
    results = load_results(hydraulic[0])
    from exoopt.report.hydraulic_plots import constraint_margins

    with warnings.catch_warnings(), matplotlib.rc_context(STYLE):
        warnings.simplefilter("error")
        fig = constraint_margins(results)[0].figure
    assert len(fig.axes) == 3
    for ax in fig.axes:
        widths = [li.get_linewidth() for li in ax.get_lines()[:4]]
        assert sorted(widths) == [1.2, 1.2, 1.2, 2.8]
        assert any(w in ax.get_title() for w in ("binding", "violated", "smallest"))
