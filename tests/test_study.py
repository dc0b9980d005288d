"""End to end: a small gait study from YAML to tables, with a failing case and resume."""

import json

import pandas as pd
import pytest
import yaml

from exoopt.cli import main

SMALL = {
    "study": "small_gait",
    "subject": {"height": 1.8, "mass": 78.0, "sex": "male"},
    "exoskeleton": [{"segment": "thigh", "mass": 2.6, "position": 0.43}],
    "task": {"kind": "gait", "speed": 0.31, "n_samples": 200, "objectives": ["peak_torque", "step_energy"],
             "pareto": {"points": 4}},
    # a 0.5 A current limit cannot move the leg: those cases must fail alone, with their reason
    "sweep": {"task.motor.current_limit": [8.0, 0.5], "task.spring.mode": ["free", "catalogue"]},
}


@pytest.fixture(scope="module")
def study_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("study")
    cfg = root / "small.yaml"
    cfg.write_text(yaml.safe_dump(SMALL))
    code = main(["run", str(cfg), "--out", str(root / "results"), "--quiet", "--no-report"])
    return code, cfg, root / "results" / "small_gait"


def test_tables_and_manifest_are_written(study_run):
    code, _, out = study_run
    assert code == 1  # some cases failed
    cases = pd.read_csv(out / "cases.csv")
    assert list(cases["status"]) == ["ok", "ok", "failed", "failed"]
    assert cases.loc[2, "reason"].startswith("InfeasibleSetup: no design meets the limits: the rigid drive needs")
    assert "0.5 A current limit" in cases.loc[2, "reason"]
    pareto = pd.read_parquet(out / "pareto.parquet")
    pd.testing.assert_frame_equal(pareto, pd.read_csv(out / "pareto.csv"), check_dtype=False)
    free = pareto[pareto["mode"] == "free"]
    assert set(free["set"]) == {"rigid", "optimum", "front peak_torque vs step_energy"}
    assert free["knee"].sum() == 1
    for c in ("rate", "balance_point", "peak_torque", "rms_power", "step_energy", "current_margin",
              "deflection_margin", "status", "solve_time", "non_dominated"):
        assert c in pareto.columns
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status_counts"] == {"ok": 2, "failed": 2}
    assert manifest["versions"]["cvxpy"] and manifest["config_hash"]
    profile = pd.read_csv(out / "profiles" / "000-current_limit=8.0-mode=free.csv")
    assert len(profile) == 200 and {"tau_joint", "tau_motor_spring", "power_rigid"} <= set(profile.columns)


def test_spring_lowers_every_objective_against_the_rigid_drive(study_run):
    _, _, out = study_run
    row = pd.read_csv(out / "cases.csv").iloc[0]
    for o in ("peak_torque", "step_energy"):
        assert row[f"best_{o}"] < row[f"rigid_{o}"]
        assert row[f"reduction_{o}_pct"] == pytest.approx(100 * (1 - row[f"best_{o}"] / row[f"rigid_{o}"]))


def test_resume_keeps_finished_cases(study_run):
    _, cfg, out = study_run
    before = pd.read_csv(out / "cases.csv")
    (out / "cases" / "001-current_limit=8.0-mode=catalogue.json").unlink()  # as if killed before it finished
    main(["run", str(cfg), "--out", str(out.parent), "--quiet", "--resume", "--no-report"])
    after = pd.read_csv(out / "cases.csv")
    # the case that was kept was not recomputed (same wall time); the removed one was redone
    assert after.loc[0, "wall_time_s"] == before.loc[0, "wall_time_s"]
    cols = [c for c in before.columns if c != "wall_time_s"]
    pd.testing.assert_frame_equal(after[cols], before[cols])
    assert json.loads((out / "manifest.json").read_text())["resumed_cases"] == 3


def test_rom_margin_is_the_distance_to_seed_001s_hip_end_stops(study_run):
    from exoopt.motion import gait_at_speed

    _, _, out = study_run
    row = pd.read_csv(out / "cases.csv").iloc[0]
    hip = gait_at_speed(0.31, 200).column("hip_r")[0]
    # seed 001 Section 2.2: hip end stops -0.3 and 1.8 rad; the gait stays near the lower one
    assert row["rom_margin"] == pytest.approx(min(hip.min() + 0.3, 1.8 - hip.max()), abs=1e-12)
