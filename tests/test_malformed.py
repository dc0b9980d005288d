"""A corpus of malformed studies and motion files, each with the error it must give.

Every entry must stop `exoopt check` / `exoopt run` with exit status 2, a message
that names the file and the field, and nothing written. Hypothesis then feeds
random configs and checks that no input produces a traceback.
"""

import copy
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as hs

from exoopt.cli import main
from exoopt.study.config import ConfigError, load_study

GOOD = {
    "study": "corpus",
    "subject": {"height": 1.8, "mass": 78.0, "sex": "male"},
    "task": {"kind": "gait", "speed": 0.31},
}

MOTION_CSV = "time,hip,knee\n" + "\n".join(f"{i / 50:.3f},{0.2 + 0.01 * i},{0.5 - 0.005 * i}" for i in range(50))


def with_task(**changes):
    d = copy.deepcopy(GOOD)
    d["task"].update(changes)
    return d


def motion(**changes):
    spec = {"path": "motion.csv", "time_unit": "s", "cycle_time": 1.0, "angle_unit": "rad",
            "columns": {"hip": "hip", "knee": "knee"}}
    spec.update(changes)
    return with_task(motion_file=spec)


# (id, config dict or raw YAML text, motion file text or None, expected message regex)
CORPUS = [
    ("yaml-syntax", "study: x\nsubject: [1, 2\n", None, r":3:1: YAML syntax error"),
    ("yaml-tab", "study: x\n\tsubject: 1\n", None, r"YAML syntax error"),
    ("yaml-python-tag", "study: !!python/object/apply:os.system ['true']\n", None, r"YAML syntax error"),
    ("top-level-list", "- 1\n- 2\n", None, r"expected a mapping at the top level, got list"),
    ("empty-file", "", None, r"expected a mapping at the top level, got NoneType"),
    ("unknown-top-key", {**GOOD, "subjects": {}}, None, r"subjects: unknown key \(did you mean 'subject'\?\)"),
    ("unknown-task-key", with_task(sped=0.3), None, r"task.sped: unknown key \(did you mean 'speed'\?\)"),
    ("unknown-motor-key", with_task(motor={"gear_raito": 50}), None, r"task.motor.gear_raito: .*'gear_ratio'"),
    ("unknown-spring-key", with_task(spring={"rate": 10}), None, r"task.spring.rate: unknown key"),
    ("missing-study", {k: v for k, v in GOOD.items() if k != "study"}, None, r"study: Field required"),
    ("missing-subject", {k: v for k, v in GOOD.items() if k != "subject"}, None, r"subject: Field required"),
    ("missing-task", {k: v for k, v in GOOD.items() if k != "task"}, None, r"task: Field required"),
    ("missing-speed", with_task(speed=None), None, r"task.speed: Input should be a valid number"),
    ("unknown-kind", with_task(kind="walk"), None, r"Input tag 'walk' found using 'kind'"),
    ("negative-mass", {**GOOD, "subject": {**GOOD["subject"], "mass": -70}}, None, r"subject.mass: .*greater than 0"),
    ("tall", {**GOOD, "subject": {**GOOD["subject"], "height": 2.8}}, None, r"subject.height: .*less than 2.5"),
    ("short", {**GOOD, "subject": {**GOOD["subject"], "height": 0.3}}, None, r"subject.height: .*greater than 0.5"),
    ("sex", {**GOOD, "subject": {**GOOD["subject"], "sex": "m"}}, None, r"subject.sex: Input should be 'male' or 'female'"),
    ("mass-string", {**GOOD, "subject": {**GOOD["subject"], "mass": "heavy"}}, None, r"subject.mass: Input should be a valid number"),
    ("negative-rate", with_task(spring={"rate_bounds": [-1, 10]}), None, r"task.spring.rate_bounds: .*0 <= min <= max"),
    ("min-above-max", with_task(spring={"rate_bounds": [100, 10]}), None, r"task.spring.rate_bounds: .*0 <= min <= max"),
    ("zero-current", with_task(motor={"current_limit": 0}), None, r"task.motor.current_limit: .*greater than 0"),
    ("efficiency", with_task(motor={"efficiency": 1.3}), None, r"task.motor.efficiency: .*less than or equal to 1"),
    ("deflection", with_task(spring={"max_deflection": -0.7}), None, r"task.spring.max_deflection: .*greater than 0"),
    ("rom-order", with_task(rom=[1.0, -0.3]), None, r"task: rom must satisfy min < max"),
    ("objective", with_task(objectives=["peak_torque", "comfort"]), None, r"task.objectives.1: Input should be"),
    ("objective-repeat", with_task(objectives=["peak_torque", "peak_torque"]), None, r"without repeats"),
    ("speed-outside", with_task(speed=0.9), None, r"speed 0.9 m/s is outside seed 001's Table 3.*allow_extrapolation"),
    ("samples", with_task(n_samples=5), None, r"task.n_samples: .*greater than or equal to 20"),
    ("study-name-path", {**GOOD, "study": "../escape"}, None, r"study: String should match pattern"),
    ("sweep-not-list", {**GOOD, "sweep": {"task.speed": 0.3}}, None, r"sweep.task.speed: Input should be a valid list"),
    ("sweep-empty", {**GOOD, "sweep": {"task.speed": []}}, None, r"sweep.task.speed must be a non-empty list"),
    ("sweep-bad-value", {**GOOD, "sweep": {"subject.mass": [70, 0]}}, None, r"\[case subject.mass=0\]"),
    ("sweep-into-scalar", {**GOOD, "sweep": {"task.speed.x": [1]}}, None, r"sweep.task.speed.x: 'speed' is not a section"),
    ("exo-segment", {**GOOD, "exoskeleton": [{"segment": "arm", "mass": 1, "position": 0}]}, None, r"exoskeleton.0.segment"),
    ("exo-negative", {**GOOD, "exoskeleton": [{"segment": "thigh", "mass": -1, "position": 0}]}, None, r"exoskeleton.0.mass"),
    ("workers", {**GOOD, "run": {"workers": 0}}, None, r"run.workers: .*greater than or equal to 1"),
    ("timeout", {**GOOD, "run": {"case_timeout": -5}}, None, r"run.case_timeout: .*greater than 0"),
    ("infinite-mass", {**GOOD, "subject": {**GOOD["subject"], "mass": float("inf")}}, None,
     r"subject.mass: Input should be a finite number"),
    ("nan-speed", with_task(speed=float("nan")), None, r"task.speed: Input should be a finite number"),
    ("negative-length", {**GOOD, "subject": {**GOOD["subject"], "lengths": {"thigh": -0.4}}}, None,
     r"subject.lengths: length of 'thigh' must be between 0 and 1.5 m"),
    ("unknown-length", {**GOOD, "subject": {**GOOD["subject"], "lengths": {"femur": 0.4}}}, None,
     r"subject.lengths: unknown segment 'femur'"),
    ("catalogue-outside-bounds", with_task(spring={"mode": "catalogue", "rate_bounds": [0, 50]}), None,
     r"task: catalogue springs \[67.0\] N m/rad lie outside spring.rate_bounds"),
    ("part-off-segment", {**GOOD, "exoskeleton": [{"segment": "thigh", "mass": 1, "position": -5.0}]}, None,
     r"exoskeleton.0.position: -5.0 m is off the thigh \(0 to 0.437 m"),
    ("motion-missing-file", motion(path="nowhere.csv"), None, r"nowhere.csv: motion file does not exist"),
    ("motion-missing-column", motion(columns={"hip": "hip", "knee": "knee_flex"}), MOTION_CSV,
     r"missing column\(s\) \['knee_flex'\]; the file has \['time', 'hip', 'knee'\]"),
    ("motion-columns-keys", motion(columns={"hip": "hip"}), MOTION_CSV, r"columns must name exactly 'hip' and 'knee'"),
    ("motion-nan", motion(), MOTION_CSV.replace("0.250,", "nan,", 1).replace(",0.25,", ",nan,"),
     r"contain NaN or non-numeric values"),
    ("motion-text", motion(), MOTION_CSV.replace("0.700", "abc", 1), r"contain NaN or non-numeric values"),
    ("motion-time-order", motion(), MOTION_CSV.replace("0.100,", "0.060,", 1), r"is not strictly increasing \(row"),
    ("motion-degrees", motion(), "time,hip,knee\n" + "\n".join(f"{i / 50:.3f},{10 + i},{40 - i}" for i in range(50)),
     r"look like degrees \(set angle_unit: deg\)"),
    ("motion-too-long", motion(cycle_time=0.5), MOTION_CSV, r"the samples span 0.980 s, not less than cycle_time 0.5 s"),
    ("motion-too-short", motion(), "time,hip,knee\n0,0.1,0.2\n0.1,0.1,0.2\n", r"2 rows; at least 8 samples"),
    ("motion-opensim-units", motion(path="motion.mot", angle_unit="rad"),
     "name\ninDegrees=yes\nendheader\n" + "\n".join(["time hip knee"] + [f"{i / 50} {i} {i}" for i in range(20)]),
     r"header says inDegrees=yes but angle_unit is 'rad'"),
    ("motion-opensim-header", motion(path="motion.mot"), "time hip knee\n0 0 0\n", r"no 'endheader' line"),
]


@pytest.mark.parametrize("name, config, motion_text, expected", CORPUS, ids=[c[0] for c in CORPUS])
def test_corpus(tmp_path, capsys, name, config, motion_text, expected):
    cfg = tmp_path / "study.yaml"
    cfg.write_text(config if isinstance(config, str) else yaml.safe_dump(config))
    if motion_text is not None:
        spec = config["task"]["motion_file"]
        (tmp_path / spec["path"]).write_text(motion_text)
    with pytest.raises(ConfigError, match=expected) as err:
        load_study(cfg)
    assert str(cfg) in str(err.value)
    out = tmp_path / "results"
    assert main(["run", str(cfg), "--out", str(out), "--quiet", "--no-report"]) == 2
    assert "error: " in capsys.readouterr().err
    assert not out.exists()


def test_non_utf8_config(tmp_path):
    cfg = tmp_path / "study.yaml"
    cfg.write_bytes(b"study: \xff\xfe\n")
    with pytest.raises(ConfigError, match=r"study.yaml: not a UTF-8 text file"):
        load_study(cfg)


@pytest.mark.parametrize("args", [["--workers", "-3"], ["--workers", "0"], ["--case-timeout", "-1"],
                                  ["--workers", "two"]])
def test_bad_command_line_values_exit_2(tmp_path, args):
    cfg = tmp_path / "study.yaml"
    cfg.write_text(yaml.safe_dump(GOOD))
    with pytest.raises(SystemExit) as e:
        main(["run", str(cfg), "--out", str(tmp_path / "r"), *args])
    assert e.value.code == 2
    assert not (tmp_path / "r").exists()


def test_report_of_a_folder_that_is_not_a_results_folder(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    assert "not a results folder of exoopt run (no manifest.json)" in capsys.readouterr().err


def test_corpus_is_large_enough():
    assert len(CORPUS) >= 30


def test_a_good_motion_file_loads(tmp_path):
    (tmp_path / "motion.csv").write_text(MOTION_CSV)
    cfg = tmp_path / "study.yaml"
    cfg.write_text(yaml.safe_dump(motion()))
    study, _ = load_study(cfg)
    assert Path(study.task.motion_file.path) == (tmp_path / "motion.csv").resolve()


# random edits of a valid config: any path, any JSON-like value
values = hs.recursive(hs.none() | hs.booleans() | hs.integers(-10**6, 10**6) | hs.floats(allow_nan=True)
                      | hs.text(max_size=8), lambda c: hs.lists(c, max_size=3)
                      | hs.dictionaries(hs.text(max_size=6), c, max_size=3), max_leaves=6)
paths = hs.lists(hs.sampled_from(["study", "subject", "height", "mass", "sex", "task", "kind", "speed",
                                  "motor", "spring", "gear_ratio", "rate_bounds", "objectives", "sweep",
                                  "task.speed", "run", "workers", "exoskeleton", "motion_file", "path", "x"]),
                 min_size=1, max_size=3)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(edits=hs.lists(hs.tuples(paths, values), max_size=4))
def test_random_configs_never_raise_anything_but_config_error(tmp_path, edits):
    data = copy.deepcopy(GOOD)
    for path, value in edits:
        node = data
        for key in path[:-1]:
            if not isinstance(node.get(key) if isinstance(node, dict) else None, dict):
                if isinstance(node, dict):
                    node[key] = {}
                else:
                    break
            node = node[key]
        if isinstance(node, dict):
            node[path[-1]] = value
    cfg = tmp_path / "random.yaml"
    cfg.write_text(yaml.safe_dump(data))
    try:
        load_study(cfg)
    except ConfigError as e:
        assert str(cfg) in str(e)
