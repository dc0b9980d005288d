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
from pydantic import BaseModel, Field, ValidationError, field_validator, model_validator

from ..anthropometry import Subject, de_leva_table
from .base import Strict
from .tasks import Task


SEGMENTS = tuple(de_leva_table("male"))


class ConfigError(ValueError):
    """A study configuration that cannot be run; the message names file and field."""


class SubjectConfig(Strict):
    height: float = Field(gt=0.5, lt=2.5, description="stature [m]")
    mass: float = Field(gt=0, description="body mass [kg]")
    sex: Literal["male", "female"]
    lengths: dict[str, float] | None = Field(None, description="measured segment lengths [m] by segment name")

    @field_validator("lengths")
    @classmethod
    def _lengths(cls, v):
        for name, length in (v or {}).items():
            if name not in SEGMENTS:
                raise ValueError(f"unknown segment {name!r}; de Leva segments are {', '.join(SEGMENTS)}")
            if not 0 < length < 1.5:
                raise ValueError(f"length of {name!r} must be between 0 and 1.5 m, got {length}")
        return v

    def subject(self) -> Subject:
        """The anthropometric model of this subject."""
        return Subject(self.height, self.mass, self.sex, self.lengths)


class Attachment(Strict):
    """An exoskeleton part lumped on a body segment at its own COM (seed 000 does the same)."""

    segment: Literal["thigh", "shank", "foot"]
    mass: float = Field(ge=0, description="[kg], per leg")
    position: float = Field(description="COM distance from the segment's proximal joint along its axis [m], "
                                        "0 to the segment length; foot parts are lumped at the ankle (0)")
    inertia: float = Field(0.0, ge=0, description="about the part's own COM [kg m^2]")
    note: str = ""


class RunConfig(Strict):
    """How the cases are executed; not part of the configuration hash."""

    executor: Literal["pool", "serial", "dask"] = Field("pool", description="local process pool, this process, or Dask")
    workers: int | None = Field(None, ge=1, description="local worker processes; default all cores")
    dask_address: str | None = Field(None, description="Dask scheduler address; none starts a LocalCluster")
    case_timeout: float | None = Field(None, gt=0, description="per-case time limit [s]")


class Study(Strict):
    study: str = Field(pattern=r"^[A-Za-z0-9_.-]+$", description="name; results go to results/<study>/")
    description: str = ""
    subject: SubjectConfig
    exoskeleton: tuple[Attachment, ...] = ()
    task: Task
    seed: int = Field(0, description="seed of every random choice (multi-start points)")
    run: RunConfig = RunConfig()
    sweep: dict[str, list[Any]] = Field(default_factory=dict, description="dotted field -> list of values")

    @model_validator(mode="after")
    def _parts_on_their_segments(self):
        subject = self.subject.subject()
        for i, part in enumerate(self.exoskeleton):
            length = 0.0 if part.segment == "foot" else subject.segment(part.segment).length
            if not -1e-9 <= part.position <= length + 1e-9:
                raise ValueError(f"exoskeleton.{i}.position: {part.position} m is off the {part.segment} "
                                 f"(0 to {length:.3f} m for this subject; foot parts sit at the ankle, 0)")
        return self

    @field_validator("sweep")
    @classmethod
    def _sweep_lists(cls, v):
        for key, values in v.items():
            if not values:
                raise ValueError(f"sweep.{key} must be a non-empty list")
        return v


def _walk(loc: tuple) -> tuple[type[BaseModel] | None, tuple]:
    """The model that owns the last key of ``loc``, and ``loc`` without union tags."""
    from .tasks import TASKS

    if not loc:
        return None, loc
    model: Any = Study
    shown = []
    for part in loc[:-1]:
        if isinstance(part, int):
            shown.append(part)
            continue
        if model is None:
            return None, loc
        if part in TASKS and model is _TASK_UNION:
            model = TASKS[part][0]
            continue
        shown.append(part)
        field = model.model_fields.get(part)
        if field is None:
            return None, loc
        if part == "task" and model is Study:
            model = _TASK_UNION
            continue
        ann = field.annotation
        args = getattr(ann, "__args__", ())
        model = next((a for a in (ann, *args) if isinstance(a, type) and issubclass(a, BaseModel)), None)
    last = () if model is _TASK_UNION and loc[-1] in TASKS else (loc[-1],)  # a check of the whole task
    return (None if model is _TASK_UNION else model), (*shown, *last)


_TASK_UNION = object()  # marker: the discriminated task union, resolved by its tag


def _format(err: ValidationError, source: str) -> str:
    lines = [f"{source}: invalid study configuration"]
    for e in err.errors():
        model, loc = _walk(tuple(e["loc"]))
        where = ".".join(str(p) for p in loc) or "<top level>"
        if e["type"] == "extra_forbidden":
            keys = list(model.model_fields) if model is not None else []
            close = difflib.get_close_matches(str(loc[-1]), keys, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else (f" (valid keys: {', '.join(keys)})" if keys else "")
            lines.append(f"  {where}: unknown key{hint}")
        elif not loc:  # a check across sections names its own fields
            lines.append(f"  {e['msg'].removeprefix('Value error, ')}")
        else:
            got = e.get("input")
            shown = "" if isinstance(got, dict) else f" (got {got!r})"
            lines.append(f"  {where}: {e['msg'].removeprefix('Value error, ')}{shown}")
    return "\n".join(lines)


def _set_dotted(data: dict, dotted: str, value: Any, source: str) -> None:
    parts = dotted.split(".")
    node = data
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise ConfigError(f"{source}: sweep.{dotted}: {p!r} is not a section")
    node[parts[-1]] = value


def expand(raw: dict, source: str, context: dict | None = None) -> list[tuple[dict[str, Any], Study]]:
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
            cases.append((dict(zip(keys, combo)), Study.model_validate(data, context=context)))
        except ValidationError as e:
            raise ConfigError(_format(e, where)) from None
    return cases


def load_study(path: str | Path) -> tuple[Study, list[tuple[dict[str, Any], Study]]]:
    """Read and validate a study file and all its cases; raise ConfigError on any problem."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such file")
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as e:
        raise ConfigError(f"{path}: not a UTF-8 text file ({e.reason} at byte {e.start})") from None
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark
        raise ConfigError(f"{path}:{mark.line + 1}:{mark.column + 1}: YAML syntax error: {e.problem}") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level, got {type(raw).__name__}")
    context = {"base_dir": path.parent}
    try:
        study = Study.model_validate(raw, context=context)
    except ValidationError as e:
        raise ConfigError(_format(e, str(path))) from None
    return study, expand(raw, str(path), context)
