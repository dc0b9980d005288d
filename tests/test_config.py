"""Study configs: strict validation with file, field and expectation in the message."""

from pathlib import Path

import pytest
import yaml

from exoopt.cli import main
from exoopt.study.config import ConfigError, load_study

ROOT = Path(__file__).resolve().parents[1]
GAIT = ROOT / "configs" / "hip_pea_gait.yaml"


def write(tmp_path, data) -> Path:
    p = tmp_path / "study.yaml"
    p.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return p


def base() -> dict:
    return yaml.safe_load(GAIT.read_text())


def test_every_shipped_config_validates():
    for path in sorted((ROOT / "configs").glob("*.yaml")):
        study, cases = load_study(path)
        assert cases, path


def test_sweep_expands_to_the_cartesian_product():
    _, cases = load_study(GAIT)
    assert len(cases) == 6
    assert {(v["task.speed"], v["task.spring.mode"]) for v, _ in cases} == {
        (s, m) for s in (0.19, 0.31, 0.42) for m in ("free", "catalogue")}
    assert all(c.task.speed == v["task.speed"] for v, c in cases)


@pytest.mark.parametrize(
    "mutate, expected",
    [
        (lambda d: d["task"]["motor"].update(gear_raito=50), r"task.motor.gear_raito: unknown key \(did you mean 'gear_ratio'\?\)"),
        (lambda d: d["subject"].update(mass=-3), r"subject.mass: Input should be greater than 0"),
        (lambda d: d["subject"].update(height=3.1), r"subject.height: Input should be less than 2.5"),
        (lambda d: d["subject"].pop("sex"), r"subject.sex: Field required"),
        (lambda d: d["task"]["spring"].update(rate_bounds=[50, 10]), r"task.spring.rate_bounds: .*0 <= min <= max"),
        (lambda d: d["task"]["spring"].update(rate_bounds=[-5, 10]), r"task.spring.rate_bounds: .*0 <= min <= max"),
        (lambda d: d["task"].update(n_samples="many"), r"task.n_samples: Input should be a valid integer"),
        (lambda d: d["task"].update(objectives=["peak_torque", "speed"]), r"task.objectives.1: Input should be"),
        (lambda d: d["sweep"].update({"task.speed": []}), r"sweep.task.speed must be a non-empty list"),
        (lambda d: d["task"].update(kind="squatt"), r"task: Input tag 'squatt' found using 'kind' does not match"),
        (lambda d: d["exoskeleton"][0].update(segmnt="thigh"), r"exoskeleton.0.segmnt: unknown key \(did you mean 'segment'\?\)"),
        (lambda d: d.update(subjekt=d["subject"]), r"subjekt: unknown key \(did you mean 'subject'\?\)"),
        (lambda d: d["sweep"].update({"subject.mass": [70, -1]}), r"(?s)\[case [^]]*subject.mass=-1[^]]*\].*subject.mass: Input should be greater than 0"),
    ],
)
def test_bad_configs_name_file_field_and_expectation(tmp_path, mutate, expected):
    d = base()
    mutate(d)
    p = write(tmp_path, d)
    with pytest.raises(ConfigError, match=expected) as e:
        load_study(p)
    assert str(p) in str(e.value)


def test_yaml_syntax_error_gives_line_and_column(tmp_path):
    p = write(tmp_path, "study: x\nsubject: {height: 1.8, mass: 70\n")
    with pytest.raises(ConfigError, match=r"study.yaml:3:1: YAML syntax error"):
        load_study(p)


def test_yaml_tags_are_not_constructed(tmp_path):
    p = write(tmp_path, "study: !!python/object/apply:os.system ['echo hi']\n")
    with pytest.raises(ConfigError, match="YAML syntax error"):
        load_study(p)


def test_cli_exits_2_and_writes_nothing_on_a_bad_config(tmp_path, capsys):
    d = base()
    d["task"]["motor"]["curent_limit"] = 8
    p = write(tmp_path, d)
    out = tmp_path / "results"
    assert main(["run", str(p), "--out", str(out)]) == 2
    assert "did you mean 'current_limit'" in capsys.readouterr().err
    assert not out.exists()
    assert main(["check", str(p)]) == 2
    assert main(["check", str(GAIT)]) == 0
