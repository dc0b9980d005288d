"""The README's commands and Python example are what works today."""

import re
from pathlib import Path

import yaml

from exoopt.study.config import Study

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def test_python_example_runs():
    blocks = re.findall(r"```python\n(.*?)```", README, re.S)
    assert blocks
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})


def test_yaml_example_is_a_valid_study():
    block = re.search(r"```yaml\n(.*?)```", README, re.S).group(1)
    Study.model_validate(yaml.safe_load(block))


def test_first_screen_shows_the_two_commands():
    first = "\n".join(README.splitlines()[:12])
    assert "make demo" in first and "make test" in first
