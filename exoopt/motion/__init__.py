"""Joint motions: sampled trajectories, Fourier gait, measured profiles and limit margins."""

from .fourier import PENZLIN_2021_TABLE3, FourierSeries, fourier_motion, gait_at_speed, seed_gait
from .limits import rom_margin, speed_margin
from .measured import (
    VALUE_UNITS,
    IntegratedMotion,
    MeasuredCycle,
    Unit,
    load_cycle_csv,
    motion_from_velocity,
)
from .trajectory import JointMotion, periodic_grid

__all__ = [
    "PENZLIN_2021_TABLE3",
    "VALUE_UNITS",
    "FourierSeries",
    "IntegratedMotion",
    "JointMotion",
    "MeasuredCycle",
    "Unit",
    "fourier_motion",
    "gait_at_speed",
    "load_cycle_csv",
    "motion_from_velocity",
    "periodic_grid",
    "rom_margin",
    "speed_margin",
    "seed_gait",
]
