"""Curated studies: ``studies/<name>/README.md`` and key plots for each ``configs/<name>.yaml``.

Each README is generated from a fresh run (``make studies``)::

    python studies/build.py [NAME ...]    # every config when no name is given

and ``tests/test_studies.py`` checks that its tables match a fresh run within
:data:`TOLERANCES`, so a committed write-up cannot drift from the code.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from exoopt.optimise import status as st
from exoopt.report import build_report
from exoopt.report.gait_plots import MODE
from exoopt.report.results import Results, groups, load_results
from exoopt.report.screenshot import CHROMIUM, screenshot
from exoopt.report.tables import case_table, markdown_table
from exoopt.report.units import unit
from exoopt.study.config import load_study
from exoopt.study.runner import run_study

ROOT = Path(__file__).resolve().parents[1]
CONFIGS, STUDIES = ROOT / "configs", ROOT / "studies"

#: Absolute tolerance of a result-table cell against a fresh run, by the unit in its column header.
#: The solvers are deterministic, so a fresh run on this machine repeats the numbers to ~1e-9; the
#: tolerances cover (a) the rounding of the committed tables to three significant digits and (b) the
#: solver tolerances (1e-6 to 1e-8) amplified on flat optima, where a front point or a knee can move
#: along a nearly flat trade-off on another CPU or BLAS. A change of the model or of a default that
#: moves a result by more than these fails the test.
TOLERANCES = {"%": 1.0, "N m/rad": 1.0, "rad": 0.01, "N m": 0.1, "W": 0.1, "J": 0.05, "s": 0.01}
#: Relative tolerance of a cell whose header has no unit (or another one).
RELATIVE_TOLERANCE = 0.02


def tolerance(column_header: str, value: float) -> float:
    """Allowed absolute difference of a table cell from a fresh run's value."""
    u = column_header.rsplit("[", 1)[1].rstrip("]") if column_header.endswith("]") else ""
    return TOLERANCES.get(u, RELATIVE_TOLERANCE * abs(value))


def tolerance_text() -> str:
    units = ", ".join(f"{v:g} {u}" for u, v in TOLERANCES.items())
    return (f"Tolerances against a fresh run (`tests/test_studies.py`): {units}; "
            f"{100 * RELATIVE_TOLERANCE:g} % of the value where the header gives no unit.")


# ---------------------------------------------------------------- a fresh run

def config_file(name: str) -> Path:
    return CONFIGS / f"{name}.yaml"


def run_fresh(name: str, out_root: Path) -> Path:
    """Run ``configs/<name>.yaml`` into ``out_root``; return its results folder."""
    study, _ = load_study(config_file(name))
    run_study(config_file(name), out_root, quiet=True)
    return Path(out_root) / study.study


# ---------------------------------------------------------------- result tables

def gait_tables(results: Results) -> dict[str, pd.DataFrame]:
    """Reductions per case, and the optimum springs per sweep point other than the spring mode."""
    objectives = results.config["task"]["objectives"]
    keys = [d.split(".")[-1] for d in results.sweep if d != MODE]
    ok = results.ok_cases().copy()
    ok["mode"] = [results.case_config(c)["task"]["spring"]["mode"] for c in ok["case_id"]]
    reductions = ok[[*keys, "mode", *(f"reduction_{o}_pct" for o in objectives)]]
    spring_columns = [*(f"best_{o}_rate" for o in objectives), "knee_rate", "knee_balance_point"]
    parts = [rows[[*keys, *spring_columns]].rename(columns={c: f"{mode}_{c}" for c in spring_columns})
             .reset_index(drop=True) for mode, rows in ok.groupby("mode", sort=False)]
    springs = parts[0]
    for part in parts[1:]:
        springs = springs.merge(part, on=keys, how="outer") if keys else pd.concat([springs, part], axis=1)
    return {"Reduction against the rigid drive, best design per objective": reductions.reset_index(drop=True),
            "Optimum springs (best per objective, and the knee of the front)": springs}


def generic_tables(results: Results) -> dict[str, pd.DataFrame]:
    """The per-case summary without run times (measurements of this machine, not results)."""
    cases = case_table(results)
    timing = [c for c in cases.columns if c.endswith(("_time", "_time_s", "_seconds")) or c == "wall_time_s"]
    return {"Cases": cases.drop(columns=timing)}


#: Result tables by task kind; other kinds get :func:`generic_tables`.
RESULT_TABLES = {"gait": gait_tables}

# Seed 001 Section 4.2, hip CPEA vs rigid actuator (RA) on the treadmill, one spring per speed
SEED001_SPEEDS = (0.19, 0.31, 0.42)
SEED001_SPRINGS = (10.2, 21.1, 30.8)
SEED001 = {"peak_torque": ((15.1, 21.8, 26.5), (13.8, 16.1, 18.4)),
           "peak_power": ((7.6, 25.7, 33.2), (5.8, 14.7, 16.5)),
           "step_energy": ((5.4, 7.8, 8.3), (4.5, 6.3, 7.4))}


def seed001_gait_table(results: Results) -> pd.DataFrame:
    """Seed 001's measured peaks and step energy beside exoopt's at the same speeds and springs.

    ``exoopt_seed_spring``: the best of the designs with the seed's spring at
    that speed (the balance point optimised per objective); ``exoopt_free``:
    the best free design.
    """
    pareto = results.pareto[results.pareto["status"].map(st.is_success)]
    rows = []
    for quantity, (rigid, spring) in SEED001.items():
        for i, (speed, k) in enumerate(zip(SEED001_SPEEDS, SEED001_SPRINGS)):
            at = pareto[np.isclose(pareto["speed"], speed)]
            ex_rigid = at.loc[at["set"] == "rigid", quantity].min()
            ex_seed = at.loc[at["set"] == f"catalogue {k:g}", quantity].min()
            ex_free = at.loc[(at["mode"] == "free") & (at["set"] != "rigid"), quantity].min()
            rows.append({"quantity": f"{quantity} [{unit(quantity)}]", "speed": speed, "seed_spring_rate": k,
                         "seed_rigid": rigid[i], "exoopt_rigid": ex_rigid,
                         "seed_with_spring": spring[i], "exoopt_seed_spring": ex_seed, "exoopt_free": ex_free,
                         "seed_reduction_pct": 100 * (rigid[i] - spring[i]) / rigid[i],
                         "exoopt_seed_spring_reduction_pct": 100 * (ex_rigid - ex_seed) / ex_rigid})
    return pd.DataFrame(rows)


def _span(values) -> str:
    lo, hi = float(np.nanmin(values)), float(np.nanmax(values))
    return f"{lo:.0f} %" if round(lo) == round(hi) else f"{lo:.0f}-{hi:.0f} %"


def seed001_gait_notes(results: Results, table: pd.DataFrame) -> str:
    """Why exoopt's values differ from seed 001's measurements, with this run's numbers."""
    motor = results.config["task"]["motor"]
    ratio = {q: _span(100 * rows["exoopt_rigid"] / rows["seed_rigid"])
             for q, rows in table.groupby("quantity", sort=False)}
    free = results.ok_cases()[[results.case_config(c)["task"]["spring"]["mode"] == "free"
                               for c in results.ok_cases()["case_id"]]]
    knees = results.pareto[results.pareto["knee"].astype(bool) & results.pareto["case_id"].isin(free["case_id"])]
    binding = [f"{v:g}" for v in knees.loc[knees["deflection_margin"] < 1e-6, "speed"]]
    knee_rates = ", ".join(f"{k:.1f}" for k in free["knee_rate"])
    limit = results.config["task"]["spring"]["max_deflection"]
    deflection = (f"The spring deflection limit ({limit:g} rad) binds at the free knee design at "
                  f"{', '.join(binding)} m/s, so the balance point cannot move further (see the "
                  "constraint-margin plot)." if binding else "The spring deflection limit does not bind.")
    seed_rates = ", ".join(f"{k:g}" for k in SEED001_SPRINGS)
    seed_speeds = ", ".join(f"{v:g}" for v in SEED001_SPEEDS)
    ratios = "; ".join(f"{q.split(' [')[0].replace('_', ' ')} {r}" for q, r in ratio.items())
    return f"""\
Why the numbers differ. Seed 001 measured one hip drive on a treadmill; exoopt computes the model of
`configs/{results.study}.yaml`. exoopt's rigid values are, of the measured ones: {ratios}.

- **What the model leaves out.** The drive model has gear efficiency {motor["efficiency"]:g} and viscous
  friction {motor["viscous_friction"]:g} N m s/rad, and no Coulomb friction; the seed reports a tracking lag of
  up to 0.05 s, which the model does not have; the wearer walked "as passively as he could", the model's leg
  is perfectly passive; the frame masses are assumptions (the seed gives only the 6 kg total).
- **Power and step energy** depend on the current squared (copper loss `R i^2`), so they react most to
  torque the model lacks; measured current ripple also adds to `max(P, 0)` over the whole cycle and
  never cancels.
- **With the seed's springs** exoopt takes the best balance point for each spring and quantity, whereas the
  seed set its balance points from the torque-angle characteristic; and a measured angle-dependent torque
  the model lacks (e.g. the wearer's passive hip stiffness) is offset by a spring in the experiment only.
  {deflection}
- **Spring rates.** The seed used {seed_rates} N m/rad at {seed_speeds} m/s; exoopt's free knee designs
  are {knee_rates} N m/rad.
"""


# Seed 001 Section 3.3 (simulation, torques normalised to body weight) and its 82 kg conclusion
SEED001_CRUTCH = {"knee": (1.25, 0.60), "hip": (1.7, 0.35)}  # [N m/kg] at 0 % and 30 % crutch force
SEED001_SUPPORTED_MASS = 82.0  # [kg] with 49.4 N m nominal torque and 30 % crutch force


def _crutch_case(results: Results, fraction: float) -> pd.Series:
    """The case at this crutch fraction whose user is closest to seed 001's 78 kg volunteer."""
    ok = results.ok_cases()
    at = ok[np.isclose(ok["crutch_fraction"], fraction)]
    return at.loc[(at["mass"] - 78.0).abs().idxmin()]


def seed001_crutch_table(results: Results) -> pd.DataFrame:
    """Seed 001's simulated peak torques with and without crutch beside exoopt's.

    exoopt's ``peak_*_Nm_per_kg`` are per leg (each drive carries half the
    lumped legs); the seed's figures match exoopt's both-leg totals at 0 %
    crutch, so both columns are given.
    """
    rows = []
    for joint, seed in SEED001_CRUTCH.items():
        for fraction, value in zip((0.0, 0.3), seed):
            case = _crutch_case(results, fraction)
            per_leg = case[f"peak_{joint}_Nm_per_kg"]
            rows.append({"quantity": f"peak {joint} torque [N m/kg]", "crutch_fraction": fraction,
                         "mass [kg]": case["mass"], "seed": value, "exoopt_both_legs": 2 * per_leg,
                         "exoopt_per_leg": per_leg})
    return pd.DataFrame(rows)


def seed001_crutch_notes(results: Results, table: pd.DataFrame) -> str:
    """Why exoopt's crutch numbers differ from seed 001's simulation, with this run's numbers."""
    knee = table[table["quantity"].str.startswith("peak knee")].set_index("crutch_fraction")
    hip = table[table["quantity"].str.startswith("peak hip")].set_index("crutch_fraction")
    case = _crutch_case(results, 0.3)
    return f"""\
Why the numbers differ. The seed prints neither its sigmoid parameters nor its balance point, so exoopt
uses representative ones (`exoopt.motion.sigmoid.SEED001_REPRESENTATIVE`, balance over the feet's centre
of pressure, `task.x_balance`); this study also adds the exoskeleton's parts to the {case["mass"]:g} kg user,
which the seed's simulation does not have.

- **Both legs or one.** The seed's torques appear to be those of the lumped two-leg model; exoopt's drives each
  carry half (`exoopt_per_leg`).
- **The knee relief is not reproduced**: {knee.loc[0.0, "exoopt_both_legs"]:.2f} -> {knee.loc[0.3, "exoopt_both_legs"]:.2f} N m/kg
  with 30 % crutch force against the seed's 1.25 -> 0.60. By seed 001 Eq. 8 a vertical force at the shoulder
  relieves the knee only while the shoulder is behind the knee; holding the balance point over the feet
  keeps the trunk leaning forward and the shoulder ahead of the knee for much of this motion. The seed's own
  (unprinted) motion must have kept the shoulder further back.
- **The hip relief is reproduced**: {hip.loc[0.0, "exoopt_both_legs"]:.2f} -> {hip.loc[0.3, "exoopt_both_legs"]:.2f} N m/kg against
  1.7 -> 0.35 (the crutch takes `F l4 sin(trunk)` off the hip).
- **Supported mass.** The seed concludes that 49.4 N m nominal supports users up to about
  {SEED001_SUPPORTED_MASS:g} kg at 30 %, dividing by its both-leg 0.60 N m/kg. Here one drive's 49.4 N m supports
  {case["max_mass_at_nominal_kg"]:.0f} kg (`max_mass_at_nominal_kg`, this study's motion and exoskeleton parts).
"""


#: Seed comparisons by study name: (heading, table function, notes function).
SEED_COMPARISONS = {"hip_pea_gait": ("Seed 001 beside exoopt", seed001_gait_table, seed001_gait_notes),
                    "sit_to_stand_crutch": ("Seed 001 beside exoopt", seed001_crutch_table, seed001_crutch_notes)}


def result_tables(results: Results) -> dict[str, pd.DataFrame]:
    """Every table of a study README that comes from the run, by its heading."""
    tables = RESULT_TABLES.get(results.kind, generic_tables)(results)
    if results.study in SEED_COMPARISONS:
        heading, table, _ = SEED_COMPARISONS[results.study]
        tables[heading] = table(results)
    return tables


# ---------------------------------------------------------------- the README

def _question(name: str) -> str:
    """The comment block at the top of the config file, as a paragraph per blank comment line."""
    lines = []
    for line in config_file(name).read_text().splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("#").strip())
    return "\n".join(lines).strip()


def _flat(node, prefix: str = "") -> dict:
    if isinstance(node, dict):
        return {k: v for key, value in node.items() for k, v in _flat(value, f"{prefix}{key}.").items()}
    return {prefix.rstrip("."): node}


def _setup(results: Results) -> list[str]:
    cfg = results.config
    s = cfg["subject"]
    lines = [f"- Subject: {s['height']:g} m, {s['mass']:g} kg, {s['sex']}."]
    if cfg.get("exoskeleton"):
        lines += ["- Exoskeleton parts, per leg:", "", markdown_table(pd.DataFrame(cfg["exoskeleton"])), ""]
    task = {k: v for k, v in _flat(cfg["task"]).items() if v is not None}
    lines += ["- Task (resolved config, defaults filled in):", "",
              markdown_table(pd.DataFrame({"field": list(task), "value": [str(v) for v in task.values()]})), ""]
    sweep = " x ".join(f"`{k}` in {v}" for k, v in results.sweep.items())
    lines += [f"- Sweep: {sweep or 'none'}: {len(results.cases)} cases, "
              f"{', '.join(f'{n} {s}' for s, n in results.manifest['status_counts'].items())}."]
    return lines


def key_plots(results: Results, files: dict[str, Path]) -> list[str]:
    """Report figures a study README shows: for gait the reductions and the middle sweep point."""
    pngs = [k for k in files if k.endswith(".png")]
    if results.kind != "gait":
        return pngs[:8]
    grouped = groups(results, (MODE,))
    _, slug, cids = grouped[len(grouped) // 2]
    free = [c for c in cids if results.case_config(c)["task"]["spring"]["mode"] == "free"]
    wanted = ["plots/reductions.png", *(k for k in pngs if k.startswith(f"plots/pareto_{slug}_")),
              f"plots/torque_{slug}.png", f"plots/power_{slug}.png", f"plots/torque_angle_{slug}.png",
              *(f"plots/margins_{c}.png" for c in free[:1])]
    return [k for k in wanted if k in files]


def build(config_name: str) -> str:
    """Run ``configs/<config_name>.yaml`` fresh, copy its key plots to ``studies/<config_name>/``.

    Returns
    -------
    str
        The README markdown (not written; :func:`main` writes it).
    """
    target = STUDIES / config_name
    target.mkdir(parents=True, exist_ok=True)
    for old in target.glob("*.png"):
        old.unlink()
    with tempfile.TemporaryDirectory() as tmp:
        results_dir = run_fresh(config_name, Path(tmp))
        files = build_report(results_dir)
        results = load_results(results_dir)
        plots = key_plots(results, files)
        for k in plots:
            shutil.copy(files[k], target / Path(k).name)
        if CHROMIUM.exists():  # how the HTML report looks, for readers of the repository
            screenshot(results_dir / "report.html", target / "report_screenshot.png", height=2400)
    m = results.manifest
    out = [f"# {results.study}", "",
           f"<!-- Generated by studies/build.py from configs/{config_name}.yaml; do not edit, run `make studies`. -->",
           "", "## Question", "", _question(config_name) or results.config.get("description", ""), "",
           "## Set-up", "", *_setup(results), "",
           f"Reproduce: `exoopt run configs/{config_name}.yaml` (then `exoopt report results/{results.study}` "
           "for the full report). This write-up: exoopt "
           f"{m['versions'].get('exoopt')}, config SHA-256 `{m['config_hash'][:12]}`.", ""]
    tables = result_tables(results)
    seed = SEED_COMPARISONS.get(results.study)
    out += ["## Result", ""]
    for heading, df in tables.items():
        if seed and heading == seed[0]:
            continue
        out += [f"### {heading}", "", markdown_table(df), ""]
    out += [tolerance_text(), "", "## Key plots", ""]
    out += [f"![{Path(k).stem}]({Path(k).name})\n" for k in plots]
    if (target / "report_screenshot.png").exists():
        out += ["The full HTML report (`exoopt report`), as headless Chromium renders it: "
                "[report_screenshot.png](report_screenshot.png)", ""]
    if seed:
        heading, _, notes = seed
        out += [f"## {heading}", "", f"### {heading}", "", markdown_table(tables[heading]), "",
                notes(results, tables[heading])]
    return "\n".join(out).rstrip() + "\n"


def main(names: list[str]) -> None:
    for name in names or sorted(p.stem for p in CONFIGS.glob("*.yaml")):
        text = build(name)
        (STUDIES / name / "README.md").write_text(text)
        print(f"studies/{name}/README.md")


if __name__ == "__main__":
    main(sys.argv[1:])
