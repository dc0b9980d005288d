"""Joint-angle tables from files: CSV and OpenSim ``.sto``/``.mot``.

:func:`read_angle_table` reads and checks a file; :func:`cycle_from_table`
turns one gait cycle of it into a periodic :class:`JointMotion` with
spectral (FFT) derivatives. Every check raises ValueError naming the file and
what is wrong: missing columns, NaN, non-increasing time, and angles that are
clearly degrees labelled as radians.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from .trajectory import JointMotion, periodic_grid

#: |angle| above this in a file said to be in radians means it is in degrees [rad]
DEGREES_AS_RADIANS = 2 * np.pi


def _read_opensim(path: Path) -> tuple[pd.DataFrame, bool | None]:
    """Table of an OpenSim storage file and its ``inDegrees`` header flag (None if absent)."""
    lines = path.read_text().splitlines()
    try:
        end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    except StopIteration:
        raise ValueError(f"{path}: no 'endheader' line: not an OpenSim .sto/.mot file") from None
    in_degrees = None
    for line in lines[:end]:
        key, _, value = line.partition("=")
        if key.strip().lower() == "indegrees":
            in_degrees = value.strip().lower() == "yes"
    from io import StringIO

    return pd.read_csv(StringIO("\n".join(lines[end + 1:])), sep=r"\s+"), in_degrees


def read_angle_table(path: str | Path, time_column: str, columns: Mapping[str, str],
                     angle_unit: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Read time and joint angles from a CSV or OpenSim file, checked, in rad.

    Parameters
    ----------
    path : str or Path
        ``.csv`` (header row, comma separated) or ``.sto``/``.mot``.
    time_column : str
        Name of the time column (s or percent of the cycle, the caller's unit).
    columns : mapping of joint name -> column name
        e.g. ``{"hip": "hip_flexion_r", "knee": "knee_angle_r"}``.
    angle_unit : {"rad", "deg"}
        Unit of the angle columns. An OpenSim header ``inDegrees=...`` must agree.

    Returns
    -------
    time : ndarray (N,)
        As in the file, strictly increasing.
    angles : dict of joint name -> ndarray (N,) [rad]
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: motion file does not exist")
    if angle_unit not in ("rad", "deg"):
        raise ValueError(f"{path}: angle_unit must be 'rad' or 'deg', got {angle_unit!r}")
    if path.suffix.lower() in (".sto", ".mot"):
        table, in_degrees = _read_opensim(path)
        if in_degrees is not None and in_degrees != (angle_unit == "deg"):
            raise ValueError(f"{path}: header says inDegrees={'yes' if in_degrees else 'no'} "
                             f"but angle_unit is {angle_unit!r}")
    else:
        try:
            table = pd.read_csv(path)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as e:
            raise ValueError(f"{path}: cannot be read as CSV ({e})") from None
    wanted = [time_column, *columns.values()]
    missing = [c for c in wanted if c not in table.columns]
    if missing:
        raise ValueError(f"{path}: missing column(s) {missing}; the file has {list(table.columns)}")
    data = table[wanted].apply(pd.to_numeric, errors="coerce")
    bad = data.columns[data.isna().any()].tolist()
    if bad:
        raise ValueError(f"{path}: column(s) {bad} contain NaN or non-numeric values "
                         f"(first at row {int(data[bad].isna().any(axis=1).to_numpy().argmax()) + 1})")
    if len(data) < 8:
        raise ValueError(f"{path}: {len(data)} rows; at least 8 samples of the cycle are needed")
    time = data[time_column].to_numpy(float)
    if np.any(np.diff(time) <= 0):
        row = int(np.argmax(np.diff(time) <= 0)) + 2
        raise ValueError(f"{path}: time column {time_column!r} is not strictly increasing (row {row})")
    scale = np.pi / 180 if angle_unit == "deg" else 1.0
    angles = {}
    for joint, col in columns.items():
        values = data[col].to_numpy(float)
        if angle_unit == "rad" and np.abs(values).max() > DEGREES_AS_RADIANS:
            raise ValueError(f"{path}: column {col!r} reaches {np.abs(values).max():.1f}, impossible in rad "
                             "for a joint angle: these look like degrees (set angle_unit: deg)")
        angles[joint] = values * scale
    return time, angles


def cycle_from_table(time: np.ndarray, angles: Mapping[str, np.ndarray], cycle_time: float,
                     time_unit: str = "s", n_samples: int = 500, n_harmonics: int = 8) -> JointMotion:
    """One gait cycle as a periodic motion with analytic derivatives.

    Each angle is fitted by least squares, directly on its samples (any
    spacing, within one cycle; the file's time is the time in the cycle), with a Fourier series of ``n_harmonics``
    harmonics (seed 001 Eq. 9 uses 5); the series then gives the angle and
    its derivatives on a uniform grid. Truncating the series is what keeps
    the derivatives of digitised data from being noise.

    Parameters
    ----------
    time : ndarray (N,)
        Sample times, s or percent of the cycle (``time_unit``).
    angles : mapping of name -> ndarray (N,) [rad]
    cycle_time : float
        Duration of the cycle [s].
    time_unit : {"s", "percent"}
    n_samples : int
        Samples of the returned motion.
    n_harmonics : int
        Harmonics fitted; at most (N - 1) / 2.
    """
    if not cycle_time > 0:
        raise ValueError(f"cycle_time must be > 0 s, got {cycle_time}")
    if time_unit not in ("s", "percent"):
        raise ValueError(f"time_unit must be 's' or 'percent', got {time_unit!r}")
    t = np.asarray(time, float) * (cycle_time / 100.0 if time_unit == "percent" else 1.0)
    if t[-1] - t[0] >= cycle_time:
        raise ValueError(f"the samples span {t[-1] - t[0]:.3f} s, one cycle of {cycle_time} s or more")
    if 2 * n_harmonics + 1 > t.size:
        raise ValueError(f"{t.size} samples cannot determine {n_harmonics} harmonics")
    omega = 2 * np.pi / cycle_time
    k = np.arange(1, n_harmonics + 1)

    def basis(x):
        return np.hstack([np.ones((x.size, 1)), np.cos(np.outer(x, k) * omega), np.sin(np.outer(x, k) * omega)])

    grid = periodic_grid(cycle_time, n_samples)
    arg = np.outer(grid, k) * omega
    c, s = np.cos(arg), np.sin(arg)
    cols = []
    for values in angles.values():
        coef, *_ = np.linalg.lstsq(basis(t), np.asarray(values, float), rcond=None)
        a, b = coef[1:n_harmonics + 1], coef[n_harmonics + 1:]
        w = k * omega
        cols.append((coef[0] + c @ a + s @ b, s @ (-a * w) + c @ (b * w), -(c @ (a * w**2) + s @ (b * w**2))))
    q, qd, qdd = (np.column_stack([col[i] for col in cols]) for i in range(3))
    return JointMotion(grid, q, qd, qdd, tuple(angles), cycle_time)
