"""Gait task: hip or knee drive with a clutched parallel spring (seed 001)."""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING, Literal

import numpy as np
import pandas as pd
from pathlib import Path

from pydantic import Field, ValidationInfo, field_validator, model_validator

from ...actuators.geared_motor import GearedMotor
from ...actuators.parallel_spring import motor_torque
from ...metrics import quadrature_weights
from ...motion.files import read_angle_table
from ...motion.fourier import PENZLIN_2021_TABLE3
from ...optimise import nlp
from ...optimise import status as st
from ...optimise.convex import CONVEX_OBJECTIVES, LoadCase, SpringDesign, SpringProblem
from ...optimise.pareto import design_table, epsilon_front, knee_point, non_dominated
from ..base import CaseResult, Strict
from .gait_load import JointLoad, gait_load

if TYPE_CHECKING:
    from ..config import Study

OBJECTIVES = ("peak_torque", "rms_torque", "peak_power", "rms_power", "step_energy")
#: Seed 001 Section 2.2: the actuators' two-sided mechanical end stops [rad]
SEED001_END_STOPS = {"hip": (-0.3, 1.8), "knee": (0.0, 2.1)}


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


class MotionFile(Strict):
    """A measured gait cycle: CSV (header row) or OpenSim .sto/.mot, units stated by the user."""

    path: str = Field(description="file path, relative to the config file's folder (stored resolved)")
    time_column: str = "time"
    time_unit: Literal["s", "percent"] = Field(description="time in seconds or percent of the cycle")
    cycle_time: float = Field(gt=0, description="duration of the cycle [s]")
    angle_unit: Literal["rad", "deg"]
    columns: dict[str, str] = Field(description="hip and knee: column names of their flexion angles")
    n_harmonics: int = Field(8, ge=1, le=50, description="Fourier harmonics fitted to the samples")

    @field_validator("path")
    @classmethod
    def _resolve(cls, v: str, info: ValidationInfo) -> str:
        p = Path(v)
        base = Path((info.context or {}).get("base_dir", "."))
        return str((p if p.is_absolute() else base / p).resolve())

    @model_validator(mode="after")
    def _readable(self):
        if set(self.columns) != {"hip", "knee"}:
            raise ValueError(f"columns must name exactly 'hip' and 'knee', got {sorted(self.columns)}")
        time, _ = read_angle_table(self.path, self.time_column, self.columns, self.angle_unit)
        span = (time[-1] - time[0]) * (self.cycle_time / 100 if self.time_unit == "percent" else 1.0)
        if span >= self.cycle_time:
            raise ValueError(f"{self.path}: the samples span {span:.3f} s, not less than cycle_time "
                             f"{self.cycle_time} s")
        return self


class GaitTask(Strict):
    kind: Literal["gait"]
    model: Literal["swing_leg", "two_leg"] = Field(
        "swing_leg", description="swing_leg: hip pinned, leg moved by the drive all cycle; two_leg: HAT + GRF split")
    speed: float = Field(gt=0, description="gait speed [m/s]; seed 001 Table 3 has 0.19, 0.31, 0.42, "
                                           "blended in between; a label only with a motion_file")
    allow_extrapolation: bool = Field(False, description="allow speeds outside Table 3's 0.19-0.42 m/s")
    motion_file: MotionFile | None = None
    n_samples: int = Field(500, ge=20, le=100_000, description="samples per gait cycle")
    joint: Literal["hip", "knee"] = "hip"
    motor: MotorConfig = MotorConfig()
    spring: SpringConfig = SpringConfig()
    objectives: tuple[Literal[OBJECTIVES], ...] = ("peak_torque", "rms_power", "step_energy")  # type: ignore[valid-type]
    enforce_current_limit: bool = True
    rom: tuple[float, float] | None = Field(
        None, description="joint range of motion [rad]; default seed 001's end stops (hip -0.3-1.8, knee 0-2.1)")
    pareto: ParetoConfig = ParetoConfig()

    @property
    def range_of_motion(self) -> tuple[float, float]:
        """The joint's range of motion [rad]: ``rom`` or seed 001's mechanical end stops."""
        return self.rom if self.rom is not None else SEED001_END_STOPS[self.joint]

    @model_validator(mode="after")
    def _objectives(self):
        if len(set(self.objectives)) != len(self.objectives) or not self.objectives:
            raise ValueError("objectives must be a non-empty list without repeats")
        if self.rom is not None and not self.rom[0] < self.rom[1]:
            raise ValueError(f"rom must satisfy min < max, got {list(self.rom)}")
        k_lo, k_hi = self.spring.rate_bounds
        outside = [k for k in self.spring.catalogue if not k_lo <= k <= k_hi]
        if self.spring.mode == "catalogue" and outside:
            raise ValueError(f"catalogue springs {outside} N m/rad lie outside spring.rate_bounds {list(self.spring.rate_bounds)}")
        lo, hi = min(PENZLIN_2021_TABLE3), max(PENZLIN_2021_TABLE3)
        if self.motion_file is None and not lo <= self.speed <= hi and not self.allow_extrapolation:
            raise ValueError(f"speed {self.speed} m/s is outside seed 001's Table 3 gaits ({lo}-{hi} m/s); "
                             "set allow_extrapolation: true to extrapolate, or give a motion_file")
        return self


class InfeasibleSetup(ValueError):
    """No design of the case meets its limits; the message names the limit."""


def _solve(problem: SpringProblem, objective: str, rate: float | None = None) -> SpringDesign:
    """Single-objective optimum: exact convex solve, or Ipopt multi-started from the convex optima."""
    if objective in CONVEX_OBJECTIVES:
        return problem.solve(objective, rate=rate)
    return nlp.solve(problem, objective, rate=rate)


def _designs(problem: SpringProblem, task: GaitTask) -> list[tuple[str, SpringDesign]]:
    """(set, design) pairs: single optima and pairwise fronts (free) or per catalogue spring.

    A front is built only between objectives whose optima exist (an infeasible
    set-up has none, and is reported by :func:`run`)."""
    if task.spring.mode == "none":
        return []
    if task.spring.mode == "catalogue":
        return [(f"catalogue {k:g}", _solve(problem, obj, rate=k))
                for k in task.spring.catalogue for obj in task.objectives]
    optima = {obj: _solve(problem, obj) for obj in task.objectives}
    out = [("optimum", d) for d in optima.values()]
    for a, b in itertools.combinations(task.objectives, 2):
        if st.is_success(optima[a].status) and st.is_success(optima[b].status):
            out += [(f"front {a} vs {b}", d) for d in epsilon_front(problem, a, b, task.pareto.points)]
    return out


def run(study: Study) -> CaseResult:
    """One gait case: the rigid drive, then the spring designs, tabulated.

    Summary columns (one row of ``cases.csv``): ``rigid_<objective>`` (drive
    without spring), ``best_<objective>`` with ``best_<objective>_rate``
    [N m/rad] and ``best_<objective>_balance_point`` [rad] and
    ``reduction_<objective>_pct`` (100 (rigid - best) / rigid), and the knee
    design of the non-dominated set (``knee_rate``, ``knee_balance_point``).
    """
    task = study.task
    load = gait_load(study)
    case = LoadCase(load.t, load.phi, load.qd, load.qdd, load.tau_joint,
                    quadrature_weights(load.t, load.period), name=f"{task.joint} {task.speed} m/s")
    problem = SpringProblem(case, GearedMotor(**task.motor.model_dump()), k_bounds=task.spring.rate_bounds,
                            max_deflection=task.spring.max_deflection,
                            max_spring_torque=task.spring.max_torque,
                            enforce_current_limit=task.enforce_current_limit)
    rigid = problem.evaluate(0.0, math.nan)
    pairs = _designs(problem, task)
    # the rigid drive is a design too: feasible only if it meets the current limit
    rigid_ok = not task.enforce_current_limit or rigid["current_margin"] >= 0
    rigid_row = pd.DataFrame([{"set": "rigid", "objective": "none", "rate": 0.0, "balance_point": math.nan,
                               **rigid, "status": st.OPTIMAL if rigid_ok else st.INFEASIBLE,
                               "solver": "none", "solve_time": 0.0}])
    table = pd.concat([rigid_row, design_table(problem, [d for _, d in pairs]).assign(
        set=[name for name, _ in pairs])], ignore_index=True)
    objectives = list(task.objectives)
    # only designs that meet their limits compete for the front
    feasible = table["status"].map(st.is_success).to_numpy()
    table["non_dominated"] = False
    table.loc[feasible, "non_dominated"] = non_dominated(table[feasible], objectives)
    table["knee"] = False
    lo, hi = task.range_of_motion
    summary: dict = {"period_s": load.period, "peak_tau_joint": float(np.abs(load.tau_joint).max()),
                     "rom_margin": float(np.minimum(load.phi - lo, hi - load.phi).min()),
                     **{f"rigid_{o}": rigid[o] for o in objectives}}
    ok = table[table["status"].map(st.is_success)]
    if ok.empty:
        raise InfeasibleSetup(
            f"no design meets the limits: the rigid drive needs {rigid['peak_current']:.2f} A against the "
            f"{task.motor.current_limit:g} A current limit, and every spring design was "
            f"{sorted(set(table['status']) - {st.OPTIMAL})} (spring mode {task.spring.mode!r}, max deflection "
            f"{task.spring.max_deflection:g} rad)")
    for o in objectives:
        best = ok.loc[ok[o].idxmin()]
        summary.update({f"best_{o}": best[o], f"best_{o}_rate": best["rate"],
                        f"best_{o}_balance_point": best["balance_point"],
                        f"reduction_{o}_pct": 100.0 * (rigid[o] - best[o]) / rigid[o]})
    knee = _knee(table[feasible], objectives)
    if knee is not None:
        table.loc[knee, "knee"] = True
        summary.update(knee_rate=table.loc[knee, "rate"], knee_balance_point=table.loc[knee, "balance_point"])
    spring = problem.spring(summary.get("knee_rate", 0.0), summary.get("knee_balance_point", math.nan))
    profile = _profile(load, problem, spring).assign(rom_margin=np.minimum(load.phi - lo, hi - load.phi))
    return CaseResult(summary=summary, pareto=table.to_dict("records"), profile=profile)


def _knee(table: pd.DataFrame, objectives: list[str]):
    """Knee of the non-dominated designs, or None where the front is degenerate (one point, flat)."""
    try:
        return knee_point(table, objectives)
    except ValueError:
        return None


def _profile(load: JointLoad, problem: SpringProblem, spring) -> pd.DataFrame:
    """Time series: joint motion and torque, and the drive rigid and with the knee spring.

    ``tau_motor_*`` = ``tau_joint + k (phi - phi0)`` (what the actuator must add to the spring);
    ``tau_drive_*`` adds the drive's own viscous friction and reflected rotor inertia: the
    torque the current produces, from which ``peak_torque`` and ``rms_torque`` are taken.
    """
    motor = problem.motor
    out = {"t": load.t, "phi": load.phi, "qd": load.qd, "tau_joint": load.tau_joint}
    for tag, sp in (("rigid", None), ("spring", spring)):
        tau_m = motor_torque(load.tau_joint, load.phi, sp)
        i = motor.current(tau_m, load.qd, load.qdd)
        out.update({f"tau_motor_{tag}": tau_m, f"tau_drive_{tag}": motor.drive_torque(tau_m, load.qd, load.qdd),
                    f"current_{tag}": i,
                    f"power_{tag}": motor.electrical_power(i, load.qd)})
    return pd.DataFrame(out)
