"""Study configuration: YAML -> validated, typed objects; sweep -> cases.

Every option has a type, a default where one makes sense, a unit in its
description, and unknown keys are errors (a misspelt ``gear_ratio`` must fail,
not be ignored). :func:`load_study` validates the file *and every case the
sweep expands to* before any work starts.
"""

from __future__ import annotations

import copy
import difflib
import itertools
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

OBJECTIVES = ("peak_torque", "rms_torque", "peak_power", "rms_power", "step_energy")


class ConfigError(ValueError):
    """A study configuration that cannot be run; the message names file and field."""


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SubjectConfig(Strict):
    height: float = Field(gt=0.5, lt=2.5, description="stature [m]")
    mass: float = Field(gt=0, description="body mass [kg]")
    sex: Literal["male", "female"]
    lengths: dict[str, float] | None = Field(None, description="measured segment lengths [m] by segment name")


class Attachment(Strict):
    """An exoskeleton part lumped on a body segment at its own COM (seed 000 does the same)."""

    segment: Literal["thigh", "shank", "foot"]
    mass: float = Field(ge=0, description="[kg], per leg")
    position: float = Field(description="COM distance from the segment's proximal joint along its axis [m]")
    inertia: float = Field(0.0, ge=0, description="about the part's own COM [kg m^2]")
    note: str = ""


class GaitTask(Strict):
    kind: Literal["gait"] = "gait"
    model: Literal["swing_leg", "two_leg"] = Field(
        "swing_leg", description="swing_leg: hip pinned, leg moved by the drive all cycle; two_leg: HAT + GRF split")
    speed: float = Field(description="gait speed [m/s]; seed 001 Table 3 has 0.19, 0.31, 0.42")
    n_samples: int = Field(500, ge=20, le=100_000, description="samples per gait cycle")
    joint: Literal["hip", "knee"] = "hip"


class MotorConfig(Strict):
    gear_ratio: float = Field(50.0, gt=0, description="[-]")
    torque_constant: float = Field(0.136, gt=0, description="[N m/A] = [V s/rad]")
    resistance: float = Field(0.29, gt=0, description="winding resistance [ohm]")
    efficiency: float = Field(1.0, gt=0, le=1, description="gear efficiency, applied symmetrically [-]")
    current_limit: float = Field(8.0, gt=0, description="[A]")
    speed_limit: float = Field(4.4, gt=0, description="joint speed limit [rad/s]")
    viscous_friction: float = Field(0.0, ge=0, description="joint-side viscous friction [N m s/rad]")
    rotor_inertia: float = Field(0.0, ge=0, description="motor-side rotor inertia [kg m^2]")


class SpringConfig(Strict):
    mode: Literal["none", "free", "catalogue"] = Field(
        "free", description="none: rigid drive; free: optimise rate and balance point; catalogue: seed springs")
    rate_bounds: tuple[float, float] = Field((0.0, 200.0), description="[N m/rad]")
    max_deflection: float = Field(0.7, gt=0, description="[rad]")
    max_torque: float | None = Field(None, gt=0, description="[N m]")
    catalogue: tuple[float, ...] = Field((10.2, 21.1, 30.8, 67.0), description="rates [N m/rad]")

    @field_validator("rate_bounds")
    @classmethod
    def _ordered(cls, v):
        if v[0] < 0 or v[0] > v[1]:
            raise ValueError(f"rate_bounds must satisfy 0 <= min <= max, got {list(v)}")
        return v


class ParetoConfig(Strict):
    points: int = Field(12, ge=2, le=200, description="points per two-objective front")


class Study(Strict):
    study: str = Field(pattern=r"^[A-Za-z0-9_.-]+$", description="name; results go to results/<study>/")
    description: str = ""
    subject: SubjectConfig
    exoskeleton: tuple[Attachment, ...] = ()
    task: GaitTask
    motor: MotorConfig = MotorConfig()
    spring: SpringConfig = SpringConfig()
    objectives: tuple[Literal[OBJECTIVES], ...] = ("peak_torque", "rms_power", "step_energy")  # type: ignore[valid-type]
    enforce_current_limit: bool = True
    pareto: ParetoConfig = ParetoConfig()
    sweep: dict[str, list[Any]] = Field(default_factory=dict, description="dotted field -> list of values")

    @model_validator(mode="after")
    def _objectives(self):
        if len(set(self.objectives)) != len(self.objectives) or not self.objectives:
            raise ValueError("objectives must be a non-empty list without repeats")
        for key, values in self.sweep.items():
            if not isinstance(values, list) or not values:
                raise ValueError(f"sweep.{key} must be a non-empty list")
        return self


def _suggest(loc: tuple, root: type[BaseModel]) -> str:
    """Closest valid key for an unknown one, by walking the model along ``loc``."""
    model: Any = root
    for part in loc[:-1]:
        if isinstance(part, int) or model is None:
            continue
        field = getattr(model, "model_fields", {}).get(part)
        if field is None:
            return ""
        ann = field.annotation
        args = getattr(ann, "__args__", ())
        model = next((a for a in (ann, *args) if isinstance(a, type) and issubclass(a, BaseModel)), None)
    if model is None:
        return ""
    close = difflib.get_close_matches(str(loc[-1]), list(model.model_fields), n=1)
    return f" (did you mean {close[0]!r}?)" if close else f" (valid keys: {', '.join(model.model_fields)})"


def _format(err: ValidationError, source: str) -> str:
    lines = [f"{source}: invalid study configuration"]
    for e in err.errors():
        loc = tuple(e["loc"])
        where = ".".join(str(p) for p in loc) or "<top level>"
        if e["type"] == "extra_forbidden":
            lines.append(f"  {where}: unknown key{_suggest(loc, Study)}")
        else:
            lines.append(f"  {where}: {e['msg']} (got {e.get('input')!r})")
    return "\n".join(lines)


def _set_dotted(data: dict, dotted: str, value: Any, source: str) -> None:
    parts = dotted.split(".")
    node = data
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise ConfigError(f"{source}: sweep.{dotted}: {p!r} is not a section")
    node[parts[-1]] = value


def expand(raw: dict, source: str) -> list[tuple[dict[str, Any], Study]]:
    """All cases of a study: (sweep values, validated case config), cartesian product."""
    sweep = raw.get("sweep") or {}
    if not isinstance(sweep, dict):
        raise ConfigError(f"{source}: sweep: expected a mapping of dotted field -> list of values")
    keys = list(sweep)
    cases = []
    for combo in itertools.product(*(sweep[k] if isinstance(sweep[k], list) else [None] for k in keys)):
        data = copy.deepcopy({k: v for k, v in raw.items() if k != "sweep"})
        for k, v in zip(keys, combo):
            _set_dotted(data, k, v, source)
        data["sweep"] = {}
        where = source + (" [case " + ", ".join(f"{k}={v!r}" for k, v in zip(keys, combo)) + "]" if keys else "")
        try:
            cases.append((dict(zip(keys, combo)), Study.model_validate(data)))
        except ValidationError as e:
            raise ConfigError(_format(e, where)) from None
    return cases


def load_study(path: str | Path) -> tuple[Study, list[tuple[dict[str, Any], Study]]]:
    """Read and validate a study file and all its cases; raise ConfigError on any problem."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such file")
    try:
        raw = yaml.safe_load(path.read_text())
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark
        raise ConfigError(f"{path}:{mark.line + 1}:{mark.column + 1}: YAML syntax error: {e.problem}") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level, got {type(raw).__name__}")
    try:
        study = Study.model_validate(raw)
    except ValidationError as e:
        raise ConfigError(_format(e, str(path))) from None
    return study, expand(raw, str(path))
