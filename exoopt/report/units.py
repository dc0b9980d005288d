"""Units of the result columns (README "Output"), for table headers and axis labels.

A column's unit comes from its exact name, then from a prefix that names
another column (``rigid_peak_torque`` has the unit of ``peak_torque``), then
from a unit suffix (``fastest_duration_s``). Unknown columns have no unit.
"""

from __future__ import annotations

UNITS = {
    "speed": "m/s", "period_s": "s", "peak_tau_joint": "N m",
    "rate": "N m/rad", "balance_point": "rad", "knee_rate": "N m/rad", "knee_balance_point": "rad",
    "peak_torque": "N m", "rms_torque": "N m", "peak_current": "A", "rms_current": "A",
    "peak_power": "W", "rms_power": "W", "step_energy": "J",
    "current_margin": "A", "speed_margin": "rad/s", "deflection_margin": "rad", "spring_torque_margin": "N m",
    "solver_value": "", "solve_time": "s", "wall_time_s": "s",
    "t": "s", "phi": "rad", "qd": "rad/s", "qdd": "rad/s^2", "tau_joint": "N m",
    "duration": "s", "energy": "J",
    "height": "m", "mass": "kg", "position": "m", "inertia": "kg m^2",
}

# prefix -> unit of what follows it ("rigid_" + an objective) or a fixed unit
_SAME_AS_REST = ("rigid_", "best_", "eps_")
_PREFIX_UNITS = (("tau_", "N m"), ("current_", "A"), ("power_", "W"))
_SUFFIX_UNITS = (("_seconds", "s"), ("_J_per_kg", "J/kg"), ("_Nm_per_kg", "N m/kg"), ("_pct", "%"), ("_rate", "N m/rad"),
                 ("_balance_point", "rad"), ("_rad_s", "rad/s"), ("_rad", "rad"), ("_Nm", "N m"),
                 ("_s", "s"), ("_N", "N"), ("_J", "J"), ("_W", "W"), ("_A", "A"), ("_bar", "bar"),
                 ("_Pa", "Pa"), ("_m", "m"), ("_kg", "kg"))


def unit(column: str) -> str:
    """Unit of a result column, ``""`` if it has none or is unknown.

    Parameters
    ----------
    column : str
        A column of ``cases.csv``, ``pareto.csv`` or a profile.

    Returns
    -------
    str
        E.g. ``"N m"`` for ``best_peak_torque``, ``"%"`` for ``reduction_step_energy_pct``.
    """
    if column in UNITS:
        return UNITS[column]
    for suffix, u in _SUFFIX_UNITS:
        if column.endswith(suffix) and len(column) > len(suffix):
            return u
    for prefix in _SAME_AS_REST:
        if column.startswith(prefix):
            return unit(column[len(prefix):])
    for prefix, u in _PREFIX_UNITS:
        if column.startswith(prefix):
            return u
    return ""


def header(column: str) -> str:
    """Table header: the column name and its unit, ``"peak_torque [N m]"``."""
    u = unit(column)
    return f"{column} [{u}]" if u else column


def words(column: str) -> str:
    """The column name as words, ``"peak torque"``."""
    return column.replace("_", " ")


def axis_label(column: str) -> str:
    """Axis label: the column in words and its unit, ``"peak torque [N m]"``."""
    u = unit(column)
    return f"{words(column)} [{u}]" if u else words(column)
