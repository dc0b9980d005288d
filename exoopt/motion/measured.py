"""Measured joint profiles over one cycle: CSV import with stated units, velocity to angle.

Measured data come with their own sampling, units and sign conventions, and often only some of
angle, velocity and torque. Nothing here is guessed: the caller states the x unit, the value unit
and the sign, and every cycle is resampled onto a uniform periodic grid so that integration and
differentiation are periodic too.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from types import MappingProxyType
from typing import NamedTuple

import numpy as np

from .trajectory import JointMotion, periodic_grid

__all__ = [
    "VALUE_UNITS",
    "IntegratedMotion",
    "MeasuredCycle",
    "Unit",
    "load_cycle_csv",
    "motion_from_velocity",
]


@dataclass(frozen=True)
class Unit:
    """Conversion of a value unit to SI: ``si_value = factor * value`` (times body mass if
    ``per_body_mass``)."""

    si: str
    factor: float
    per_body_mass: bool = False


#: Accepted value units and their SI conversion.
VALUE_UNITS = MappingProxyType(
    {
        "rad": Unit("rad", 1.0),
        "deg": Unit("rad", math.pi / 180.0),
        "rad/s": Unit("rad/s", 1.0),
        "deg/s": Unit("rad/s", math.pi / 180.0),
        "rpm": Unit("rad/s", 2.0 * math.pi / 60.0),
        "N m": Unit("N m", 1.0),
        "N m/kg": Unit("N m", 1.0, per_body_mass=True),
    }
)
_X_UNITS = ("percent", "s")


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be finite and > 0, got {value}")
    return value


@dataclass(frozen=True, eq=False)
class MeasuredCycle:
    """One cycle of a measured quantity on a uniform periodic grid.

    Attributes
    ----------
    value : numpy.ndarray, shape (N,)
        Samples in SI units at times ``t`` (read-only).
    unit : str
        SI unit of ``value``, one of the ``si`` entries of ``VALUE_UNITS``.
    period : float
        Cycle duration T [s].
    """

    value: np.ndarray
    unit: str
    period: float

    def __post_init__(self) -> None:
        value = np.array(self.value, dtype=float)
        if value.ndim != 1 or value.size < 2:
            raise ValueError(
                f"MeasuredCycle.value must be 1-D with >= 2 samples, got shape {value.shape}"
            )
        if not np.all(np.isfinite(value)):
            raise ValueError("MeasuredCycle.value contains non-finite values")
        si_units = sorted({u.si for u in VALUE_UNITS.values()})
        if self.unit not in si_units:
            raise ValueError(f"MeasuredCycle.unit must be one of {si_units}, got {self.unit!r}")
        period = _check_positive("MeasuredCycle.period", self.period)
        value.flags.writeable = False
        object.__setattr__(self, "value", value)
        object.__setattr__(self, "period", period)

    @property
    def t(self) -> np.ndarray:
        """Sample times ``arange(N) * T / N`` [s], shape (N,); the endpoint T is excluded."""
        return periodic_grid(self.period, self.value.size)


class IntegratedMotion(NamedTuple):
    """Result of :func:`motion_from_velocity`.

    Attributes
    ----------
    motion : JointMotion
        One joint: angle [rad], velocity [rad/s], acceleration [rad/s^2].
    drift : float
        Angle the measured velocity gains over one cycle, mean velocity x period [rad]; with
        ``remove_drift`` it has been subtracted so that the angle closes.
    """

    motion: JointMotion
    drift: float


def _read_columns(
    path: Path, x_column: int, value_column: int, has_header: bool, delimiter: str
) -> tuple[np.ndarray, np.ndarray]:
    """Read two numeric columns; return x and value, shape (M,) each."""
    if not path.is_file():
        raise FileNotFoundError(f"measured cycle file not found: {path}")
    need = max(x_column, value_column) + 1
    xs, values, lines = [], [], []
    with path.open(newline="") as file:
        for line, row in enumerate(csv.reader(file, delimiter=delimiter), start=1):
            if (has_header and line == 1) or not any(cell.strip() for cell in row):
                continue
            if len(row) < need:
                raise ValueError(
                    f"{path}, line {line}: {len(row)} column(s), but x_column={x_column} and "
                    f"value_column={value_column} need {need}"
                )
            try:
                x, value = float(row[x_column]), float(row[value_column])
            except ValueError:
                raise ValueError(f"{path}, line {line}: not a number in {row!r}") from None
            if not (math.isfinite(x) and math.isfinite(value)):
                raise ValueError(f"{path}, line {line}: NaN or infinite value in {row!r}")
            xs.append(x)
            values.append(value)
            lines.append(line)
    if len(xs) < 2:
        raise ValueError(f"{path}: needs at least 2 data rows, found {len(xs)}")
    x = np.array(xs)
    bad = np.flatnonzero(np.diff(x) <= 0.0)
    if bad.size:
        i = bad[0]
        raise ValueError(
            f"{path}, line {lines[i + 1]}: x = {x[i + 1]} does not increase "
            f"(previous row: x = {x[i]}); x must be strictly increasing"
        )
    return x, np.array(values)


def load_cycle_csv(
    path: str | PathLike[str],
    *,
    x_unit: str,
    value_unit: str,
    cycle_time: float | None = None,
    body_mass: float | None = None,
    sign: int = 1,
    x_column: int = 0,
    value_column: int = 1,
    has_header: bool = False,
    delimiter: str = ",",
    n_samples: int = 500,
) -> MeasuredCycle:
    """Load one measured cycle from a CSV file and resample it onto a uniform periodic grid.

    Parameters
    ----------
    path : str or path-like
        CSV file, one sample per row; blank rows are skipped.
    x_unit : {"percent", "s"}
        Unit of the x column: percent of the cycle (the cycle starts at 0 %) or time in s (the
        cycle starts at the first sample).
    value_unit : str
        Unit of the value column, a key of ``VALUE_UNITS`` (e.g. ``"deg/s"``, ``"N m/kg"``).
    cycle_time : float, optional
        Cycle duration T [s]. Required for ``x_unit="percent"``. For ``"s"`` it defaults to
        the span of x, the last row then being the cycle's closing sample. Whenever the last
        row lies exactly one cycle after the first (e.g. 0 % and 100 %), it is dropped as the
        closing sample.
    body_mass : float, optional
        Body mass [kg]; required for per-kilogram units, refused otherwise.
    sign : {1, -1}
        Multiplies the value: -1 where the source's positive direction is opposite to
        exoopt's (flexion positive), e.g. extension-positive hip and knee data.
    x_column, value_column : int
        0-based column indices.
    has_header : bool
        Skip the first line.
    delimiter : str
        Column separator.
    n_samples : int
        Number of samples N of the uniform grid, >= 2.

    Returns
    -------
    MeasuredCycle
        Value in SI units at ``t = arange(N) * T / N`` [s], by linear interpolation that wraps
        around the cycle (the gap between the last and the first sample is bridged too).

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        Unknown unit, missing or superfluous ``cycle_time``/``body_mass``, too few columns, a
        non-numeric, NaN or infinite entry, x not strictly increasing, or x spanning more than
        one cycle.
    """
    if x_unit not in _X_UNITS:
        raise ValueError(f"x_unit must be one of {list(_X_UNITS)}, got {x_unit!r}")
    if value_unit not in VALUE_UNITS:
        raise ValueError(f"value_unit must be one of {list(VALUE_UNITS)}, got {value_unit!r}")
    unit = VALUE_UNITS[value_unit]
    if unit.per_body_mass and body_mass is None:
        raise ValueError(f"body_mass [kg] is required for value_unit {value_unit!r}")
    if not unit.per_body_mass and body_mass is not None:
        raise ValueError(f"body_mass is only used with per-kg units, not {value_unit!r}")
    if body_mass is not None:
        body_mass = _check_positive("body_mass [kg]", body_mass)
    if cycle_time is not None:
        cycle_time = _check_positive("cycle_time [s]", cycle_time)
    elif x_unit == "percent":
        raise ValueError('cycle_time [s] is required for x_unit="percent"')
    if sign not in (1, -1):
        raise ValueError(f"sign must be 1 or -1, got {sign!r}")
    for name, column in (("x_column", x_column), ("value_column", value_column)):
        if isinstance(column, bool) or not isinstance(column, int) or column < 0:
            raise ValueError(f"{name} must be a non-negative integer, got {column!r}")
    if x_column == value_column:
        raise ValueError(f"x_column and value_column must differ, both are {x_column}")

    path = Path(path)
    x, raw = _read_columns(path, x_column, value_column, has_header, delimiter)
    if x_unit == "percent":
        t = x / 100.0 * cycle_time
    else:
        t = x - x[0]
    span = t[-1] - t[0]
    period = span if cycle_time is None else cycle_time
    grid = periodic_grid(period, n_samples)
    if math.isclose(span, period, rel_tol=1e-9):
        t, raw = t[:-1], raw[:-1]  # the closing sample repeats the first, one cycle later
    elif span > period:
        raise ValueError(
            f"{path}: x spans {span} s, more than one cycle of {period} s"
        )
    scale = sign * unit.factor * (body_mass if unit.per_body_mass else 1.0)
    value = np.interp(grid, t, scale * raw, period=period)
    return MeasuredCycle(value, unit.si, period)


def motion_from_velocity(
    velocity: MeasuredCycle, name: str, angle_offset: float, remove_drift: bool = True
) -> IntegratedMotion:
    """Integrate a measured angular velocity cycle to a joint motion.

    Parameters
    ----------
    velocity : MeasuredCycle
        Angular velocity [rad/s] on its uniform periodic grid, N samples, period T.
    name : str
        Joint name of the resulting motion.
    angle_offset : float
        Joint angle at t = 0, the start of the cycle [rad]; measured data rarely carry it, so
        the caller states it.
    remove_drift : bool, optional
        Subtract the mean velocity, so that the angle closes over the cycle and the motion is
        periodic (``period = T``). If False the velocity is integrated as given and the motion
        is not periodic (``period = None``).

    Returns
    -------
    IntegratedMotion
        ``motion``: angle by trapezoidal integration (exact closure, since the trapezoidal rule
        on a periodic grid sums the samples), velocity, and acceleration by periodic central
        differences of the velocity, all shape (N, 1). ``drift``: mean velocity x T [rad].
    """
    if velocity.unit != "rad/s":
        raise ValueError(f"velocity must be in rad/s, got a cycle in {velocity.unit!r}")
    if not math.isfinite(angle_offset):
        raise ValueError(f"angle_offset must be finite, got {angle_offset}")
    v = velocity.value
    h = velocity.period / v.size  # [s]
    mean_velocity = float(v.mean())  # [rad/s]
    qd = v - mean_velocity if remove_drift else v
    q = angle_offset + np.concatenate(([0.0], np.cumsum(0.5 * (qd[1:] + qd[:-1]) * h)))
    qdd = (np.roll(v, -1) - np.roll(v, 1)) / (2.0 * h)
    motion = JointMotion(
        velocity.t,
        q[:, None],
        qd[:, None],
        qdd[:, None],
        (name,),
        velocity.period if remove_drift else None,
    )
    return IntegratedMotion(motion, mean_velocity * velocity.period)
