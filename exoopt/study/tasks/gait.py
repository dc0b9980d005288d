"""Gait task: hip or knee drive with a clutched parallel spring (seed 001)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator, model_validator

from ..base import Strict

OBJECTIVES = ("peak_torque", "rms_torque", "peak_power", "rms_power", "step_energy")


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


class GaitTask(Strict):
    kind: Literal["gait"]
    model: Literal["swing_leg", "two_leg"] = Field(
        "swing_leg", description="swing_leg: hip pinned, leg moved by the drive all cycle; two_leg: HAT + GRF split")
    speed: float = Field(description="gait speed [m/s]; seed 001 Table 3 has 0.19, 0.31, 0.42")
    n_samples: int = Field(500, ge=20, le=100_000, description="samples per gait cycle")
    joint: Literal["hip", "knee"] = "hip"
    motor: MotorConfig = MotorConfig()
    spring: SpringConfig = SpringConfig()
    objectives: tuple[Literal[OBJECTIVES], ...] = ("peak_torque", "rms_power", "step_energy")  # type: ignore[valid-type]
    enforce_current_limit: bool = True
    pareto: ParetoConfig = ParetoConfig()

    @model_validator(mode="after")
    def _objectives(self):
        if len(set(self.objectives)) != len(self.objectives) or not self.objectives:
            raise ValueError("objectives must be a non-empty list without repeats")
        return self


def run(study) -> "CaseResult":
    raise NotImplementedError
