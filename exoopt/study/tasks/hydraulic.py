"""Hydraulic squat task: where to pin the hip, knee and ankle cylinders (seed 000).

One case: the squat-to-stand motion of :mod:`exoopt.optimise.mounting_setup`, the
cylinders chosen per joint (catalogue name or explicit data), a box of
admissible pin positions per cylinder. The case minimises each objective
(multi-started), traces an epsilon-constraint front (default peak force vs
supply energy), evaluates seed 000's own mounting geometry (dimensions
assumed, :func:`~exoopt.optimise.mounting_setup.seed000_mounts`) for comparison
and, optionally, tries every catalogue cylinder at all three joints.

Tables
------
summary: per objective ``best_<objective>_<unit>`` (NaN unless Ipopt
converged to a design within the limits), ``status_<objective>``,
``feasible_<objective>``; the limits binding at the first objective's
optimum (``binding``) or violated if it is infeasible (``violated``); the
seed geometry's peaks, whether it meets the limits with the chosen
cylinders, and the reduction the optimised mounting achieves; which
catalogue cylinders fit at each joint.

pareto rows (``kind``): ``optimum`` (one per objective), ``front``,
``seed_geometry`` and ``catalogue``; columns: mounts
``<joint>_<lower|upper>_<along|across>_m``, ``peak_force_N``,
``peak_pressure_MPa``, ``energy_J``, ``work_J``, per-cylinder peaks,
normalised margins ``margin_<joint>_<kind>``, ``binding``, ``violated``,
``at_bounds``, ``status``, ``solve_time``.

profile: at the first objective's optimum, ``t`` and per cylinder
``<joint>_force_N``, ``_pressure_MPa``, ``_length_m``, ``_moment_arm_m``,
``_velocity_m_s``.

Exoskeleton parts in ``study.exoskeleton`` on the thigh and shank are lumped
into the segments; parts on the foot are on the fixed foot and load no joint,
so they are left out.
"""

from __future__ import annotations

import math
from typing import Literal

import pandas as pd
from pydantic import Field, field_validator, model_validator

from ...actuators.hydraulic_cylinder import HydraulicCylinder, catalogue_cylinder, load_catalogue
from ...anthropometry import Subject
from ...dynamics.sit_to_stand import JOINTS, from_subject
from ...motion.quintic import quintic_motion
from ...optimise.mounting import OBJECTIVES, VIOLATION_TOL, MountingDesign, MountingProblem
from ...optimise.mounting_setup import (
    DEFAULT_BOXES,
    SEED000_END_DEG,
    SEED000_START_DEG,
    SQUAT_SITES,
    MountBox,
)
from ...optimise.mounting_studies import catalogue_choice, pareto_front
from ..base import CaseResult, Strict

Objective = Literal[OBJECTIVES]  # type: ignore[valid-type]
_UNITS = {"peak_force": ("N", 1.0), "peak_pressure": ("MPa", 1e6), "energy": ("J", 1.0)}  # table unit, SI per unit


class CylinderSpec(Strict):
    """A cylinder given by its data instead of a catalogue name."""

    name: str = "custom"
    bore_mm: float = Field(gt=0, description="piston diameter [mm]")
    rod_mm: float = Field(gt=0, description="rod diameter [mm], < bore")
    stroke_mm: float = Field(gt=0, description="[mm]")
    dead_length_mm: float = Field(gt=0, description="retracted pin-to-pin length minus stroke [mm]")
    mass_kg: float = Field(ge=0, description="[kg]")
    max_pressure_mpa: float = Field(gt=0, description="[MPa]")
    max_speed_m_s: float = Field(0.5, gt=0, description="maximum piston speed [m/s]")

    @model_validator(mode="after")
    def _valid(self):
        self.cylinder()
        return self

    def cylinder(self) -> HydraulicCylinder:
        return HydraulicCylinder(self.name, self.bore_mm / 1000, self.rod_mm / 1000, self.stroke_mm / 1000,
                                 self.dead_length_mm / 1000, self.mass_kg, self.max_pressure_mpa * 1e6,
                                 self.max_speed_m_s)


def _cylinder(choice: str | CylinderSpec) -> HydraulicCylinder:
    return choice.cylinder() if isinstance(choice, CylinderSpec) else catalogue_cylinder(choice)


class Cylinders(Strict):
    """Cylinder per joint: a name in ``exoopt/data/cylinders.csv`` or explicit data."""

    ankle: str | CylinderSpec = "HC25-12-100"
    knee: str | CylinderSpec = "HC25-12-100"
    hip: str | CylinderSpec = "HC25-12-100"

    @field_validator("ankle", "knee", "hip")
    @classmethod
    def _known(cls, v):
        if isinstance(v, str):
            catalogue_cylinder(v)  # ValueError names the available cylinders
        return v


class PinBox(Strict):
    along: tuple[float, float] = Field(description="(min, max) distance from the joint along the segment [m]")
    across: tuple[float, float] = Field(description="(min, max) offset, anterior (foot: upward) positive [m]")


class CylinderBox(Strict):
    lower: PinBox = Field(description="pin on the lower segment (foot, shank, thigh)")
    upper: PinBox = Field(description="pin on the upper segment (shank, thigh, trunk)")

    @model_validator(mode="after")
    def _valid(self):
        self.box()
        return self

    def box(self) -> MountBox:
        return MountBox(self.lower.along, self.lower.across, self.upper.along, self.upper.across)


def _default_box(joint: str) -> CylinderBox:
    b = DEFAULT_BOXES[joint]
    return CylinderBox(lower=PinBox(along=b.lower_along, across=b.lower_across),
                       upper=PinBox(along=b.upper_along, across=b.upper_across))


class Boxes(Strict):
    ankle: CylinderBox = _default_box("ankle")
    knee: CylinderBox = _default_box("knee")
    hip: CylinderBox = _default_box("hip")


class SquatMotion(Strict):
    start_deg: dict[Literal["ankle", "knee", "hip"], float] = Field(
        dict(SEED000_START_DEG), description="squat: phi1 shank inclination, phi2 knee, phi3 hip flexion [deg]")
    end_deg: dict[Literal["ankle", "knee", "hip"], float] = Field(dict(SEED000_END_DEG), description="standing [deg]")
    duration: float = Field(1.0, gt=0, description="[s]")
    n_samples: int = Field(100, ge=5, le=2000, description="samples incl. both ends")
    check_factor: int = Field(10, ge=2, le=50, description="limits are verified on n_samples * check_factor samples")

    @model_validator(mode="after")
    def _complete(self):
        for name in ("start_deg", "end_deg"):
            missing = sorted(set(JOINTS) - set(getattr(self, name)))
            if missing:
                raise ValueError(f"{name} needs all of {list(JOINTS)}; missing {missing}")
        return self

    def build(self, n_samples: int):
        start = {k: math.radians(v) for k, v in self.start_deg.items()}
        end = {k: math.radians(v) for k, v in self.end_deg.items()}
        return quintic_motion(start, end, self.duration, n_samples, names=JOINTS)


class FrontConfig(Strict):
    primary: Objective = "peak_force"
    secondary: Objective = "energy"
    points: int = Field(8, ge=0, le=50, description="front points; 0: no front")

    @model_validator(mode="after")
    def _different(self):
        if self.points and self.primary == self.secondary:
            raise ValueError("pareto.primary and pareto.secondary must differ")
        if self.points == 1:
            raise ValueError("pareto.points must be 0 (no front) or >= 2")
        return self


class HydraulicSquatTask(Strict):
    kind: Literal["hydraulic_squat"]
    motion: SquatMotion = SquatMotion()
    cylinders: Cylinders = Cylinders()
    bounds: Boxes = Boxes()
    legs: int = Field(2, ge=1, le=2, description="legs sharing the load, each with its own three cylinders")
    min_transmission_angle_deg: float = Field(
        20.0, gt=0, lt=90, description="angle between the levers kept in [min, 180 - min] [deg]")
    supply_pressure_mpa: float = Field(
        16.0, gt=0, description="constant supply pressure; also caps the chamber pressure [MPa]")
    objectives: tuple[Objective, ...] = OBJECTIVES
    pareto: FrontConfig = FrontConfig()
    catalogue: bool = Field(True, description="also try every catalogue cylinder at all joints")
    catalogue_objective: Objective = "peak_pressure"
    multistart: int = Field(8, ge=1, le=200, description="random starts per optimisation (seed: study.seed)")

    @model_validator(mode="after")
    def _objectives(self):
        if not self.objectives or len(set(self.objectives)) != len(self.objectives):
            raise ValueError("objectives must be a non-empty list without repeats")
        return self


def build_problem(study) -> MountingProblem:
    """The mounting problem of a study case (subject, exoskeleton parts, task options)."""
    task: HydraulicSquatTask = study.task
    s = study.subject
    subject = Subject(s.height, s.mass, s.sex, s.lengths)
    parts = {"thigh": subject.segment("thigh"), "shank": subject.segment("shank")}
    for a in study.exoskeleton:
        if a.segment in parts:
            parts[a.segment] = parts[a.segment].with_added_mass(a.mass, a.position, a.inertia)
    model = from_subject(subject, thigh=parts["thigh"], shank=parts["shank"])
    return MountingProblem(
        model=model,
        motion=task.motion.build(task.motion.n_samples),
        cylinders=tuple(_cylinder(getattr(task.cylinders, j)) for j in JOINTS),
        boxes=tuple(getattr(task.bounds, j).box() for j in JOINTS),
        sites=tuple(SQUAT_SITES[j] for j in JOINTS),
        legs=task.legs,
        min_transmission_angle=math.radians(task.min_transmission_angle_deg),
        supply_pressure=task.supply_pressure_mpa * 1e6,
        check_motion=task.motion.build(task.motion.n_samples * task.motion.check_factor),
    )


def _mount_columns(problem: MountingProblem, mounts) -> dict:
    out = {}
    for name, m in zip(problem.names, mounts):
        for coord, v in zip(("lower_along", "lower_across", "upper_along", "upper_across"), m.as_tuple()):
            out[f"{name}_{coord}_m"] = float(v)
    return out


def _row(problem: MountingProblem, kind: str, d: MountingDesign, **extra) -> dict:
    row = {"kind": kind, "objective": d.objective, **extra, **_mount_columns(problem, d.mounts), **d.metrics}
    row.update({f"eps_{k}_{_UNITS[k][0]}": v / _UNITS[k][1] for k, v in d.eps.items()})
    row.update(binding=";".join(d.binding), violated=";".join(d.violated), at_bounds=";".join(d.at_bounds),
               status=d.status, solve_time=d.solve_time, converged=f"{d.converged}/{d.runs}")
    return row


def run(study) -> CaseResult:
    """Optimise the mountings of one study case (see the module docstring for the tables)."""
    task: HydraulicSquatTask = study.task
    problem = build_problem(study)
    n, seed = task.multistart, study.seed
    designs = {k: problem.solve(k, n_starts=n, seed=seed) for k in task.objectives}
    rows = [_row(problem, "optimum", d) for d in designs.values()]
    first = designs[task.objectives[0]]
    summary = {}
    for k, d in designs.items():
        unit, si = _UNITS[k]
        summary[f"best_{k}_{unit}"] = d.value / si if d.optimal else math.nan
        summary[f"status_{k}"] = d.status
        summary[f"feasible_{k}"] = d.feasible
    summary["binding"] = ";".join(first.binding)
    summary["violated"] = ";".join(first.violated)

    seed_geo = problem.seed_geometry()
    ev = problem.evaluate(seed_geo)
    mins = ev.min_margins()
    rows.append({"kind": "seed_geometry", "objective": "", **_mount_columns(problem, seed_geo), **ev.row(),
                 "violated": ";".join(f"{k}={v:.3g}" for k, v in sorted(mins.items(), key=lambda kv: kv[1])
                                      if v < -VIOLATION_TOL),
                 "status": "reference", "solve_time": 0.0})
    summary["seed_geometry_feasible"] = min(mins.values()) >= -VIOLATION_TOL
    summary["seed_geometry_peak_force_N"] = ev.objective("peak_force")
    summary["seed_geometry_peak_pressure_MPa"] = ev.objective("peak_pressure") / 1e6
    for k in ("peak_force", "peak_pressure"):
        if k in designs and designs[k].optimal:
            summary[f"{k}_reduction_vs_seed_pct"] = 100 * (1 - designs[k].value / ev.objective(k))

    if task.pareto.points:
        try:
            front = pareto_front(problem, task.pareto.primary, task.pareto.secondary, task.pareto.points, n, seed,
                                 ends=designs)
        except RuntimeError as e:
            summary["pareto_note"] = str(e)
        else:
            rows += [_row(problem, "front", d, point=i) for i, d in enumerate(front)]
    if task.catalogue:
        fits = catalogue_choice(problem, load_catalogue(), task.catalogue_objective, n, seed)
        for f in fits:
            rows.append(_row(problem, "catalogue", f.design, cylinder=f.cylinder.name,
                             **{f"fits_{j}": f.fits[j] for j in problem.names}))
        for j in problem.names:
            summary[f"catalogue_fits_{j}"] = ";".join(f.cylinder.name for f in fits if f.fits[j])

    best = problem.evaluate(first.mounts)
    profile = {"t": best.t}
    for c, name in enumerate(problem.names):
        profile[f"{name}_force_N"] = best.force[:, c]
        profile[f"{name}_pressure_MPa"] = best.pressure[:, c] / 1e6
        profile[f"{name}_length_m"] = best.length[:, c]
        profile[f"{name}_moment_arm_m"] = best.moment_arm[:, c]
        profile[f"{name}_velocity_m_s"] = best.velocity[:, c]
    return CaseResult(summary=summary, pareto=rows, profile=pd.DataFrame(profile))
