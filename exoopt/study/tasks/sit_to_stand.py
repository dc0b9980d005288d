"""Sit-to-stand with crutch support and squat-to-stand timing (seeds 001 and 000).

``sit_to_stand``: the sigmoid sit-to-stand of seed 001 (Eqs. 3-5) on the
triple pendulum with a vertical crutch force at the shoulder (Eq. 8), the
unactuated ankle holding the feet's static centre of pressure (default) or the
whole-body COG at ``x_balance``: per-leg
knee and hip torques (N m and N m per kg of the subject, as seed 001 Fig. 9),
the heaviest user the nominal torque supports (seed 001's 49.4 N m -> 82 kg
argument), the fastest feasible sit-to-stand for the drives (TOPP-RA) with the
limit that binds, and the duration / energy / peak-torque front.

``squat_timing``: the quintic squat-to-stand of seed 000 Section 2.2 (all
three joints, default 1 s), its fastest feasible timing, the same front and
the predictive squat (trapezoidal direct collocation, minimum squared drive
torque) at the same movement time.

Both legs are lumped (seed 001 Fig. 8), so each joint is moved by two
identical drives that share its torque. Exoskeleton parts on the thigh and
shank are lumped into the segments; parts on the foot stay on the floor.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import pandas as pd
from pydantic import Field, field_validator, model_serializer, model_validator

from ...actuators.geared_motor import GearedMotor
from ...actuators.parallel_spring import ParallelSpring
from ...anthropometry import Subject
from ...dynamics.sit_to_stand import (JOINTS, TriplePendulum, cog_x, crutch_force, from_subject, joint_torques,
                                      torques_per_leg)
from ...motion.quintic import quintic_coefficients
from ...motion.balance import ankle_for_cog
from ...motion.sigmoid import SEED001_REPRESENTATIVE, SigmoidParams
from ...motion.sit_to_stand import sit_to_stand_motion
from ...motion.trajectory import JointMotion
from ...optimise import status as st
from ...optimise.codesign import CodesignProblem, codesign_front
from ...optimise.collocation import predictive_motion
from ...optimise.drives import Drive, limit_utilisation, motion_metrics
from ...optimise.timing import TimingProblem, flag_pareto, scaled_path, sit_to_stand_family, timing_front
from ...optimise.topp import FunctionPath, TimeOptimal, time_optimal
from ..base import CaseResult, Strict
from .gait import MotorConfig

G = 9.81


class SpringSpec(Strict):
    rate: float = Field(ge=0, description="parallel spring rate per drive [N m/rad]")
    balance_point: float = Field(description="joint angle at which the spring is relaxed [rad]")
    max_deflection: float = Field(0.7, gt=0, description="[rad]")


class TimingConfig(Strict):
    duration_factors: tuple[float, ...] = Field(
        (1.3, 1.8, 2.5, 3.5),
        description="front durations as multiples of the fastest duration of the timing family [-]")
    n_eps: int = Field(3, ge=2, le=20, description="points per duration (energy ... peak torque)")
    n_samples: int = Field(81, ge=11, le=2000, description="phase samples of the timing NLP")
    shape: Literal["fixed", "free"] = Field(
        "fixed", description="fixed: path fixed, duration only (TOPP-RA is the exact fast end); "
                             "free: sigmoid steepness and hip phase offset too (sit_to_stand only)")
    max_duration: float = Field(12.0, gt=0, description="upper bound of the duration [s]")

    @field_validator("duration_factors")
    @classmethod
    def _factors(cls, v):
        if any(f < 1.0 for f in v):
            raise ValueError("duration_factors must be >= 1 (multiples of the fastest duration)")
        return v


class DriveSection(Strict):
    motor: MotorConfig = MotorConfig()
    knee_spring: SpringSpec | None = None
    hip_spring: SpringSpec | None = None
    nominal_torque: float = Field(49.4, gt=0, description="continuous torque of one drive [N m] (seed 001 Table 2)")


class CodesignConfig(Strict):
    """Knee and hip parallel springs optimised with the duration (:mod:`exoopt.optimise.codesign`)."""

    enabled: bool = Field(False, description="add the co-design fronts (springs none / free) to the case")
    max_deflection: float = Field(0.7, gt=0, description="spring deflection limit |phi - phi0| [rad] "
                                                         "(seed 001: 0.7 rad)")
    duration_factors: tuple[float, ...] = Field(
        (1.0, 1.3, 1.8, 2.5, 3.5), description="front durations as multiples of the rigid drives' fastest [-]")
    objective: Literal["energy", "peak_torque"] = Field("energy", description="minimised at each duration")
    n_starts: int = Field(4, ge=1, le=50, description="Ipopt starts with free springs (seeded by study.seed)")
    max_rate: float = Field(200.0, gt=0, description="upper bound of each spring rate per drive [N m/rad]")

    @field_validator("duration_factors")
    @classmethod
    def _factors(cls, v):
        if not v or any(f < 1.0 for f in v):
            raise ValueError("duration_factors must be >= 1 (multiples of the fastest duration)")
        return v


class SitToStandTask(Strict):
    kind: Literal["sit_to_stand"]
    direction: Literal["sit_to_stand", "stand_to_sit"] = "sit_to_stand"
    sigmoid: tuple[float, ...] = Field(
        SEED001_REPRESENTATIVE.vector(),
        description="p0..p10 of seed 001 Eqs. 3-4 [rad, 1/s, s] for sit-to-stand on [0, window]")
    simplified: bool = Field(True, description="drop the second hip term (the lean), as seed 001's simulation")
    window: float = Field(3.2, gt=0, description="reference duration [s]")
    balance: Literal["cop", "cog"] = Field(
        "cop", description="what the unactuated ankle holds at x_balance: cop, the feet's static centre of "
                           "pressure with the crutch force (seed 001: the zero moment point at a chosen point of "
                           "the support polygon; with a crutch the feet carry only W - F_c, so the COG is not where "
                           "they push); cog, the whole-body COG (Eq. 5; the same as cop without a crutch)")
    x_balance: float = Field(0.08, description="centre of pressure (or COG) ahead of the ankle, held by the ankle "
                                               "[m] (mid-foot)")
    crutch_fraction: float = Field(0.0, ge=0, le=0.9, description="crutch force / body weight [-]")
    point_masses: bool = Field(False, description="segment inertias zero, as seed 001's point-mass model")
    n_samples: int = Field(321, ge=20, le=100_000, description="samples of the reference motion")
    topp_gridpoints: int = Field(100, ge=10, le=5000, description="TOPP-RA gridpoints")
    drives: DriveSection = DriveSection()
    timing: TimingConfig = TimingConfig()
    codesign: CodesignConfig = CodesignConfig()

    @model_serializer(mode="wrap")
    def _default_codesign_unlisted(self, handler):
        # the default (disabled) section is not written, so configs without it keep their hash and manifest
        data = handler(self)
        if isinstance(data, dict) and self.codesign == CodesignConfig():
            data.pop("codesign", None)
        return data

    @field_validator("sigmoid")
    @classmethod
    def _eleven(cls, v):
        if len(v) != 11:
            raise ValueError(f"sigmoid needs the 11 values p0..p10, got {len(v)}")
        return v

    @model_validator(mode="after")
    def _free_shape_holds_the_cog(self):
        # exoopt.optimise.timing.sit_to_stand_family solves the ankle for the COG only
        if self.timing.shape == "free" and self.balance == "cop" and self.crutch_fraction > 0:
            raise ValueError("timing.shape 'free' holds the whole-body COG (sit_to_stand_family); "
                             "with a crutch force use balance: cog or timing.shape: fixed")
        return self


class SquatTimingTask(Strict):
    kind: Literal["squat_timing"]
    start: tuple[float, float] = Field((1.75, 1.40), description="squat knee and hip flexion [rad]")
    end: tuple[float, float, float] = Field(
        (0.0, 0.0, 0.279), description="standing ankle, knee, hip [rad]; hip 0.279 rad = seed 000's 16 deg trunk")
    duration: float = Field(1.0, gt=0, description="reference movement time [s] (seed 000: 1 s)")
    n_samples: int = Field(100, ge=10, le=100_000, description="samples of the reference motion (seed 000: 100)")
    crutch_fraction: float = Field(0.0, ge=0, le=0.9, description="crutch force / body weight [-]")
    topp_gridpoints: int = Field(100, ge=10, le=5000)
    drives: DriveSection = DriveSection()
    timing: TimingConfig = TimingConfig()
    predictive: bool = Field(True, description="also solve the predictive squat by direct collocation")
    predictive_intervals: int = Field(50, ge=4, le=1000, description="trapezoidal mesh intervals")
    cog_margin: float = Field(0.1, gt=0, description="predictive: COG within +-margin of the standing COG [m]")

    @field_validator("timing")
    @classmethod
    def _fixed_shape(cls, v):
        if v.shape != "fixed":
            raise ValueError("the quintic squat has no shape parameters: timing.shape must be 'fixed'")
        return v


def pendulum_model(study) -> TriplePendulum:
    """Triple pendulum of the study's subject with its thigh and shank exoskeleton parts."""
    s = study.subject
    subject = Subject(s.height, s.mass, s.sex, s.lengths)
    parts = {"thigh": subject.segment("thigh"), "shank": subject.segment("shank")}
    for a in study.exoskeleton:
        if a.segment in parts:  # foot parts stay on the floor with the feet
            parts[a.segment] = parts[a.segment].with_added_mass(a.mass, a.position, a.inertia)
    model = from_subject(subject, thigh=parts["thigh"], shank=parts["shank"])
    if getattr(study.task, "point_masses", False):
        model = TriplePendulum(model.masses, model.l1, model.l2, model.com, (0.0, 0.0, 0.0),
                               model.crutch_lever, model.gravity)
    return model


def _drives(section: DriveSection) -> list[Drive]:
    motor = GearedMotor(**section.motor.model_dump())

    def spring(spec):
        return None if spec is None else ParallelSpring(spec.rate, spec.balance_point, spec.max_deflection)
    return [Drive("knee", motor, spring(section.knee_spring), count=2),
            Drive("hip", motor, spring(section.hip_spring), count=2)]


def _timing(model, path, drives, forces, task, family, subject_mass) -> tuple[dict, list[dict], TimeOptimal]:
    """TOPP-RA fast end, then the front over multiples of its duration."""
    topp = time_optimal(model.tree(), path, drives, forces, task.topp_gridpoints)
    summary = {"topp_status": topp.status, "topp_reason": topp.reason,
               "fastest_duration_s": topp.duration if topp.status == st.OPTIMAL else float("nan"),
               "topp_seconds": topp.solve_seconds}
    if topp.status != st.OPTIMAL:
        return summary, [], topp
    for name, share in sorted(topp.binding_fractions().items()):
        summary[f"binds_{name.replace(':', '_')}"] = share
    cfg = task.timing
    # with a free shape the family may beat the TOPP-RA path, hence the lower bound below it
    problem = TimingProblem(model.tree(), family, drives, forces, n_samples=cfg.n_samples,
                            duration_bounds=(0.5 * topp.duration, cfg.max_duration))
    rows = timing_front(problem, cfg.duration_factors, cfg.n_eps, fast_end=topp, free_shape=cfg.shape == "free")
    best = min((r for r in rows if st.is_success(r["status"])), key=lambda r: r["energy"], default=None)
    if best is not None:
        summary.update(energy_optimal_duration_s=best["duration"], energy_optimal_J=best["energy"],
                       energy_optimal_J_per_kg=best["energy"] / subject_mass)
    return summary, rows, topp


def _codesign(model, path, drives, forces, task, seed) -> tuple[dict, list[dict]]:
    """Co-design fronts (``source`` "codesign none" / "codesign free") and the best of each in the summary."""
    cfg = task.codesign
    problem = CodesignProblem(model.tree(), path, drives, ("knee", "hip"), forces, n_samples=task.timing.n_samples,
                              duration_bounds=(0.2, task.timing.max_duration), rate_bounds=(0.0, cfg.max_rate),
                              max_deflection=cfg.max_deflection)
    rows = [{"source": f"codesign {r['springs']}", **r}
            for r in codesign_front(problem, cfg.duration_factors, cfg.objective, cfg.n_starts, seed)]
    value, unit = ("energy", "J") if cfg.objective == "energy" else ("peak_torque", "Nm")

    def best(springs):
        ok = [r for r in rows if r["springs"] == springs and st.is_success(r["status"])]
        return min(ok, key=lambda r: r[value], default=None)
    rigid, sprung = best("none"), best("free")
    nan = float("nan")
    summary = {"codesign_status": st.INFEASIBLE if rigid is None or sprung is None else st.OPTIMAL,
               f"codesign_{value}_rigid_{unit}": rigid[value] if rigid else nan,
               f"codesign_{value}_spring_{unit}": sprung[value] if sprung else nan,
               "codesign_saving_pct": (100 * (1 - sprung[value] / rigid[value])
                                       if rigid and sprung and rigid[value] else nan),
               "codesign_duration_rigid_s": rigid["duration"] if rigid else nan,
               "codesign_duration_spring_s": sprung["duration"] if sprung else nan}
    for j in ("knee", "hip"):
        summary[f"codesign_{j}_rate"] = sprung[f"k_{j}"] if sprung else nan
        summary[f"codesign_{j}_balance_point"] = sprung[f"phi0_{j}"] if sprung else nan
    return summary, rows


def _peaks(model, motion, crutch_n, mass) -> dict:
    tau = torques_per_leg(joint_torques(model, motion.q, motion.qd, motion.qdd, crutch_n))
    return {"peak_knee_Nm": float(np.max(np.abs(tau[:, 1]))), "peak_hip_Nm": float(np.max(np.abs(tau[:, 2]))),
            "peak_knee_Nm_per_kg": float(np.max(np.abs(tau[:, 1]))) / mass,
            "peak_hip_Nm_per_kg": float(np.max(np.abs(tau[:, 2]))) / mass}, tau


def run(study) -> CaseResult:
    """One sit-to-stand case: torques with crutch support, fastest timing and the timing front."""
    task = study.task
    model = pendulum_model(study)
    mass = study.subject.mass
    params = SigmoidParams.from_vector(task.sigmoid)
    if task.simplified:
        params = params.simplified
    if task.direction == "stand_to_sit":
        params = params.reversed(task.window)
    crutch_n = task.crutch_fraction * mass * G
    forces = [crutch_force(model, crutch_n)]
    t = np.linspace(0.0, task.window, task.n_samples)
    motion = sit_to_stand_motion(model, params, t, task.x_balance, crutch_n, task.balance)
    peaks, tau = _peaks(model, motion, crutch_n, mass)
    worst = max(peaks["peak_knee_Nm_per_kg"], peaks["peak_hip_Nm_per_kg"])
    summary = {"crutch_force_N": crutch_n, **peaks,
               # seed 001's argument: nominal torque / worst per-kg joint torque (linear in mass)
               "max_mass_at_nominal_kg": task.drives.nominal_torque / worst}

    def evaluate(s):
        m = sit_to_stand_motion(model, params, s, task.x_balance, crutch_n, task.balance)
        return m.q, m.qd, m.qdd
    path = FunctionPath(evaluate, (0.0, task.window), JOINTS)
    family = (sit_to_stand_family(model, params, task.window, task.x_balance) if task.timing.shape == "free"
              else scaled_path(path))
    timing, rows, topp = _timing(model, path, _drives(task.drives), forces, task, family, mass)
    summary.update(timing)
    if task.codesign.enabled:
        cd_summary, cd_rows = _codesign(model, path, _drives(task.drives), forces, task, study.seed)
        summary.update(cd_summary)
        rows = [*rows, *cd_rows]
    profile = pd.DataFrame({"t_s": t, **{f"{j}_rad": motion.q[:, i] for i, j in enumerate(JOINTS)},
                            **{f"{j}_torque_per_leg_Nm": tau[:, i] for i, j in enumerate(JOINTS)},
                            **_fastest_utilisation(model, topp, _drives(task.drives), forces, len(t))})
    return CaseResult(summary=summary, pareto=rows, profile=profile)


def _fastest_utilisation(model, topp: TimeOptimal, drives, forces, n: int) -> dict:
    """The fastest (TOPP-RA) motion resampled at ``n`` points: ``fastest_t_s`` and each limit's
    utilisation through the dynamics, ``fastest_<current|speed>_<joint>_pct`` [% of the limit]."""
    if topp.status != st.OPTIMAL:
        return {}
    fast = topp.motion(n)
    used = limit_utilisation(model.tree(), fast, drives, forces)
    return {"fastest_t_s": fast.t,
            **{f"fastest_{name.replace(':', '_')}_pct": 100 * u for name, u in used.items()}}


def squat_path(model: TriplePendulum, task: SquatTimingTask) -> FunctionPath:
    """Seed 000's quintic squat-to-stand, rest to rest, as a path over ``s in [0, duration]``.

    The squat's ankle angle holds the whole-body COG where the standing
    posture has it, so both end postures balance over the same point.
    """
    end = np.asarray(task.end, dtype=float)
    x_end = float(cog_x(model, end[None, :])[0])
    knee0, hip0 = task.start
    ankle0 = float(ankle_for_cog(model, np.array([knee0]), np.array([hip0]), x_end)[0])
    start = np.array([ankle0, knee0, hip0])
    coeffs = np.array([quintic_coefficients(a, b, task.duration) for a, b in zip(start, end)])  # (3, 6)

    def evaluate(s):
        powers = np.asarray(s, dtype=float)[:, None] ** np.arange(6)
        d1 = coeffs[:, 1:] * np.arange(1, 6)
        d2 = d1[:, 1:] * np.arange(1, 5)
        return powers @ coeffs.T, powers[:, :5] @ d1.T, powers[:, :4] @ d2.T
    return FunctionPath(evaluate, (0.0, task.duration), JOINTS)


#: Range of motion for the predictive squat [rad]: seed 001's knee and hip end
#: stops (knee 0-2.1, hip -0.3-1.8); the ankle's -0.35-0.9 rad is assumed.
SQUAT_ROM = {"ankle": (-0.35, 0.9), "knee": (0.0, 2.1), "hip": (-0.3, 1.8)}


def _predictive(model, path, drives, forces, task, rows) -> dict:
    """Collocation row (minimum integrated squared drive torque) added to ``rows``; summary fields.

    The collocation drives the ankle as well (seed 000's third actuator, same
    motor): with the feet fixed, an undriven ankle would let the floor supply
    any ankle torque. Its row is evaluated with the knee and hip drives only,
    like the other rows, so it sits on the same front.
    """
    ends = path(np.array(path.path_interval))
    ankle = Drive("ankle", drives[0].motor, count=2)
    x_end = float(cog_x(model, ends[1:])[0])
    res = predictive_motion(model.tree(), [ankle, *drives], ends[0], ends[1], task.duration,
                            task.predictive_intervals, forces, "torque_squared", SQUAT_ROM,
                            (x_end - task.cog_margin, x_end + task.cog_margin))
    rows.append({"source": "collocation", "objective": "torque_squared", "status": res.status,
                 **motion_metrics(model.tree(), res.motion, drives, forces)})
    flag_pareto(rows)
    ok = st.is_success(res.status)
    return {"predictive_status": res.status, "predictive_torque_squared": res.objective if ok else float("nan"),
            "predictive_seconds": res.solve_seconds, "predictive_energy_J": rows[-1]["energy"] if ok else float("nan")}


def run_squat(study) -> CaseResult:
    """One squat-to-stand timing case: reference torques, fastest timing, timing front."""
    task = study.task
    model = pendulum_model(study)
    mass = study.subject.mass
    crutch_n = task.crutch_fraction * mass * G
    forces = [crutch_force(model, crutch_n)]
    path = squat_path(model, task)
    s = np.linspace(0.0, task.duration, task.n_samples)
    q, qs, qss = path.samples(s)
    motion = JointMotion(s, q, qs, qss, JOINTS)
    peaks, tau = _peaks(model, motion, crutch_n, mass)
    summary = {"crutch_force_N": crutch_n, "squat_ankle_rad": float(q[0, 0]), **peaks}
    drives = _drives(task.drives)
    timing, rows, _ = _timing(model, path, drives, forces, task, scaled_path(path), mass)
    summary.update(timing)
    if task.predictive:
        summary.update(_predictive(model, path, drives, forces, task, rows))
    profile = pd.DataFrame({"t_s": s, **{f"{j}_rad": q[:, i] for i, j in enumerate(JOINTS)},
                            **{f"{j}_torque_per_leg_Nm": tau[:, i] for i, j in enumerate(JOINTS)}})
    return CaseResult(summary=summary, pareto=rows, profile=profile)
