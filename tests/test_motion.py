"""Tests of exoopt.motion: trajectories, Fourier gait, measured import and limit margins."""

from pathlib import Path

import numpy as np
import pytest

from exoopt.motion import (
    PENZLIN_2021_TABLE3,
    FourierSeries,
    JointMotion,
    MeasuredCycle,
    fourier_motion,
    load_cycle_csv,
    motion_from_velocity,
    periodic_grid,
    rom_margin,
    seed_gait,
    speed_margin,
)

GRIMMER = Path("/work/shared/data/grimmer2014_walking")
EPS = np.finfo(float).eps


def _motion(q, qd=None, names=("a",), period=None):
    q = np.asarray(q, dtype=float).reshape(len(q), -1)
    qd = np.zeros_like(q) if qd is None else np.asarray(qd, dtype=float).reshape(q.shape)
    return JointMotion(np.arange(len(q)) * 0.1, q, qd, np.zeros_like(q), names, period)


# --- JointMotion --------------------------------------------------------------------------------


def test_column_and_select():
    t = np.array([0.0, 0.1, 0.2])
    q = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    motion = JointMotion(t, q, 10 * q, 100 * q, ("hip", "knee"), period=0.3)
    knee_q, knee_qd, knee_qdd = motion.column("knee")
    np.testing.assert_array_equal(knee_q, [2.0, 4.0, 6.0])
    np.testing.assert_array_equal(knee_qd, [20.0, 40.0, 60.0])
    np.testing.assert_array_equal(knee_qdd, [200.0, 400.0, 600.0])
    swapped = motion.select(["knee", "hip"])
    assert swapped.names == ("knee", "hip")
    assert swapped.period == 0.3
    np.testing.assert_array_equal(swapped.q, q[:, ::-1])
    with pytest.raises(ValueError, match="ankle"):
        motion.column("ankle")


def test_arrays_are_read_only():
    motion = _motion([0.0, 1.0])
    with pytest.raises(ValueError):
        motion.q[0, 0] = 5.0


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"t": [0.0, 0.2, 0.1]}, "strictly increasing"),
        ({"t": [[0.0, 0.1, 0.2]]}, "t must be 1-D"),
        ({"qd": np.zeros((3, 1))}, "qd must have shape"),
        ({"q": [[0.0, 0.0], [np.nan, 0.0], [0.0, 0.0]]}, "q contains non-finite"),
        ({"names": ("a",)}, "q must have shape"),
        ({"names": ("a", "a")}, "unique"),
        ({"names": "ab"}, "tuple of names"),
        ({"period": 0.2}, "period must exceed"),
    ],
)
def test_joint_motion_rejects_bad_input(change, message):
    kwargs = {
        "t": [0.0, 0.1, 0.2],
        "q": np.zeros((3, 2)),
        "qd": np.zeros((3, 2)),
        "qdd": np.zeros((3, 2)),
        "names": ("a", "b"),
        "period": 0.3,
    }
    with pytest.raises(ValueError, match=message):
        JointMotion(**(kwargs | change))


def test_periodic_grid_excludes_endpoint():
    np.testing.assert_array_equal(periodic_grid(2.0, 4), [0.0, 0.5, 1.0, 1.5])
    with pytest.raises(ValueError, match="n_samples"):
        periodic_grid(1.0, 1)
    with pytest.raises(ValueError, match="period"):
        periodic_grid(0.0, 10)


# --- Fourier gait -------------------------------------------------------------------------------

ALL_SERIES = [
    pytest.param(series, id=f"{joint}-{speed}")
    for speed, joints in PENZLIN_2021_TABLE3.items()
    for joint, series in joints.items()
]


def _derivative_bound(series: FourierSeries, order: int) -> float:
    """Upper bound of |d^order q / dt^order|: sum_k |c_k| (k omega)^order."""
    k_omega = np.arange(1, len(series.c) + 1) * 2 * np.pi / series.period
    return float(np.sum(np.abs(series.c) * k_omega**order))


@pytest.mark.parametrize("series", ALL_SERIES)
def test_analytic_derivatives_match_central_differences(series):
    t = np.linspace(0.0, series.period, 101)
    h = 1e-4  # [s]
    q, qd, qdd = series.evaluate(t)
    q_plus, qd_plus, _ = series.evaluate(t + h)
    q_minus, qd_minus, _ = series.evaluate(t - h)
    # Central-difference error <= h^2/6 max|f'''| (truncation) + eps max|f| / h (rounding),
    # with max|q^(m)| <= sum_k |c_k| (k omega)^m. A factor 2 covers the rounding of the sums.
    tol_qd = 2 * (h**2 / 6 * _derivative_bound(series, 3) + EPS * _derivative_bound(series, 0) / h)
    tol_qdd = 2 * (h**2 / 6 * _derivative_bound(series, 4) + EPS * _derivative_bound(series, 1) / h)
    np.testing.assert_allclose(qd, (q_plus - q_minus) / (2 * h), rtol=0, atol=tol_qd)
    np.testing.assert_allclose(qdd, (qd_plus - qd_minus) / (2 * h), rtol=0, atol=tol_qdd)


@pytest.mark.parametrize("series", ALL_SERIES)
def test_series_is_periodic_with_mean_c0(series):
    t = periodic_grid(series.period, 64)
    # Float rounding of cos at phases up to 2 pi x 5 x 2: ~1e-14 rad; 1e-12 leaves margin.
    for now, later in zip(series.evaluate(t), series.evaluate(t + series.period)):
        np.testing.assert_allclose(now, later, rtol=0, atol=1e-12)
    # 64 uniform samples average harmonics 1..5 to zero exactly (up to rounding).
    assert series.evaluate(t)[0].mean() == pytest.approx(series.c0, abs=1e-12)


def test_shifted_advances_time():
    series = PENZLIN_2021_TABLE3[0.31]["hip"]
    t = np.linspace(0.0, 2.0, 50)
    for shifted, direct in zip(series.shifted(0.37).evaluate(t), series.evaluate(t + 0.37)):
        np.testing.assert_allclose(shifted, direct, rtol=0, atol=1e-12)  # float rounding only


@pytest.mark.parametrize("speed", [0.19, 0.31, 0.42])
def test_seed_gait_left_is_right_half_a_cycle_later(speed):
    n = 500
    motion = seed_gait(speed, n_samples=n)
    period = PENZLIN_2021_TABLE3[speed]["hip"].period
    assert motion.names == ("hip_r", "knee_r", "hip_l", "knee_l")
    assert motion.period == period
    np.testing.assert_allclose(motion.t, np.arange(n) * period / n, rtol=1e-15)
    for side in ("hip", "knee"):
        right = np.column_stack(motion.column(f"{side}_r"))
        left = np.column_stack(motion.column(f"{side}_l"))
        # Sample i + n/2 of the right leg is t_i + T/2; float rounding only.
        np.testing.assert_allclose(left, np.roll(right, -n // 2, axis=0), rtol=0, atol=1e-12)


def _peak_phase(series: FourierSeries) -> float:
    t = periodic_grid(series.period, 2000)
    return float(t[np.argmax(series.evaluate(t)[0])] / series.period)


def test_phase_angle_reading_keeps_peak_timing_across_speeds():
    # Why Eq. 9 is read as cos(k omega t + cp_k): with that reading the hip peak stays at
    # 6-9 % and the knee peak at 0-0.4 % of the cycle at all three speeds. Walking faster
    # does not move the peaks by a quarter cycle, so a spread above 5 % of the cycle would
    # mean the reading (or the table) is wrong.
    for joint in ("hip", "knee"):
        phases = [_peak_phase(PENZLIN_2021_TABLE3[v][joint]) for v in (0.19, 0.31, 0.42)]
        assert max(phases) - min(phases) < 0.05, (joint, phases)
    # The literal reading cos(omega k (t + cp_k)) is the same series with phase k omega cp_k;
    # it moves the hip peak by more than 20 % of the cycle (from ~41 % to ~65 %).
    literal = []
    for speed in (0.19, 0.31, 0.42):
        s = PENZLIN_2021_TABLE3[speed]["hip"]
        omega = 2 * np.pi / s.period
        cp = tuple(k * omega * p for k, p in enumerate(s.cp, start=1))
        literal.append(_peak_phase(FourierSeries(s.c0, s.c, cp, s.period)))
    assert max(literal) - min(literal) > 0.2, literal


def test_seed_gait_unknown_speed_lists_available():
    with pytest.raises(ValueError, match=r"0\.19, 0\.31, 0\.42"):
        seed_gait(0.5)


def test_fourier_motion_rejects_mixed_periods():
    a = FourierSeries(0.0, (1.0,), (0.0,), period=1.0)
    b = FourierSeries(0.0, (1.0,), (0.0,), period=2.0)
    with pytest.raises(ValueError, match="period"):
        fourier_motion({"a": a, "b": b}, 10)
    with pytest.raises(ValueError, match="at least one"):
        fourier_motion({}, 10)


def test_fourier_series_rejects_bad_input():
    with pytest.raises(ValueError, match="equal length"):
        FourierSeries(0.0, (1.0, 2.0), (0.0,), period=1.0)
    with pytest.raises(ValueError, match="period"):
        FourierSeries(0.0, (1.0,), (0.0,), period=-1.0)
    with pytest.raises(ValueError, match="finite"):
        FourierSeries(0.0, (np.nan,), (0.0,), period=1.0)


# --- Measured profiles: Grimmer & Seyfarth (2014) -------------------------------------------------


def _grimmer_velocity(joint: str) -> MeasuredCycle:
    # deg/s (the source's "rpm" label is wrong, see the README); extension positive in the
    # source, hence sign=-1 for exoopt's flexion-positive convention; 1.1 s stride.
    return load_cycle_csv(
        GRIMMER / f"{joint}_Angle_Velocity.txt",
        x_unit="percent",
        value_unit="deg/s",
        cycle_time=1.1,
        sign=-1,
    )


def test_grimmer_hip_velocity_integrates_to_28_degrees():
    motion, drift = motion_from_velocity(_grimmer_velocity("Hip"), "hip_r", angle_offset=0.3)
    q = motion.column("hip_r")[0]
    span = np.degrees(q.max() - q.min())
    # README: "about 28 degrees" over a 1.1 s stride. +-2 deg covers that rounding and the
    # choice of interpolation and integration rule; rpm (168 deg) or rad/s would fail.
    assert 26.0 < span < 30.0
    assert q[0] == 0.3  # the offset is the angle at t = 0
    assert motion.period == 1.1
    # Normal walking (flexion positive): peak extension in late stance at ~50-60 % of the
    # stride, peak flexion in late swing at ~80-90 %. This fails if the sign were wrong.
    assert 0.5 < motion.t[np.argmin(q)] / 1.1 < 0.6
    assert 0.8 < motion.t[np.argmax(q)] / 1.1 < 0.9
    # A digitised closed cycle drifts a little: well under a tenth of the span.
    assert abs(np.degrees(drift)) < 0.1 * span


def test_grimmer_hip_torque_peak_is_plausible():
    torque = load_cycle_csv(
        GRIMMER / "Hip_Torque.txt",
        x_unit="percent",
        value_unit="N m/kg",
        cycle_time=1.1,
        body_mass=78.0,
        sign=-1,
    )
    assert torque.unit == "N m"
    assert torque.value.size == 500
    # Walking hip extension moment peaks at ~0.8-1.2 N m/kg in early stance: for 78 kg a
    # peak between 40 and 100 N m (flexion positive, so it is the minimum), before 20 %.
    assert -100.0 < torque.value.min() < -40.0
    assert torque.t[np.argmin(torque.value)] / 1.1 < 0.2


def test_rpm_and_deg_per_s_differ_by_six():
    kwargs = {"x_unit": "percent", "cycle_time": 1.1}
    rpm = load_cycle_csv(GRIMMER / "Knee_Angle_Velocity.txt", value_unit="rpm", **kwargs)
    deg = load_cycle_csv(GRIMMER / "Knee_Angle_Velocity.txt", value_unit="deg/s", **kwargs)
    # 1 rpm = 360 deg / 60 s = 6 deg/s exactly; float rounding only.
    np.testing.assert_allclose(rpm.value, 6.0 * deg.value, rtol=1e-12)


# --- Measured profiles: synthetic files -----------------------------------------------------------


def _write(tmp_path, text, name="cycle.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_periodic_linear_resampling_wraps_around(tmp_path):
    path = _write(tmp_path, "0, 0\n25, 1\n50, 0\n75, -1\n")
    cycle = load_cycle_csv(path, x_unit="percent", value_unit="rad", cycle_time=2.0, n_samples=8)
    # By hand: linear between the samples; from 75 % back to 0 % (= 100 %) wraps around.
    expected = [0.0, 0.5, 1.0, 0.5, 0.0, -0.5, -1.0, -0.5]
    np.testing.assert_allclose(cycle.value, expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(cycle.t, np.arange(8) * 0.25, rtol=0, atol=1e-15)


def test_time_column_with_closing_sample(tmp_path):
    path = _write(tmp_path, "time,angle\n10.0, 0\n10.5, 2\n11.0, 0\n")
    cycle = load_cycle_csv(path, x_unit="s", value_unit="deg", has_header=True, n_samples=4)
    assert cycle.period == 1.0  # span of the time column; the last row closes the cycle
    np.testing.assert_allclose(cycle.value, np.radians([0.0, 1.0, 2.0, 1.0]), rtol=1e-15)


def test_velocity_integration_against_analytic(tmp_path):
    # v(t) = a + b cos(omega t): with drift removed q = q0 + b / omega sin(omega t).
    period, a, b, n = 1.2, 0.3, 2.0, 400
    omega = 2 * np.pi / period
    t = periodic_grid(period, n)
    cycle = MeasuredCycle(a + b * np.cos(omega * t), "rad/s", period)
    motion, drift = motion_from_velocity(cycle, "knee_r", angle_offset=0.1)
    q, qd, qdd = motion.column("knee_r")
    h = period / n
    assert drift == pytest.approx(a * period, rel=1e-12)  # mean of a sampled cosine is 0
    # Trapezoid error <= T h^2 / 12 max|v''|; central-difference error <= h^2 / 6 max|v'''|.
    np.testing.assert_allclose(
        q, 0.1 + b / omega * np.sin(omega * t), rtol=0, atol=period * h**2 / 12 * b * omega**2
    )
    np.testing.assert_allclose(qd, b * np.cos(omega * t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        qdd, -b * omega * np.sin(omega * t), rtol=0, atol=h**2 / 6 * b * omega**3
    )
    open_motion, open_drift = motion_from_velocity(cycle, "knee_r", 0.1, remove_drift=False)
    assert open_motion.period is None
    assert open_drift == drift
    # Without drift removal the angle keeps the mean rate: a (T - h) more at the last sample.
    assert open_motion.q[-1, 0] - motion.q[-1, 0] == pytest.approx(a * (period - h), rel=1e-9)


def test_motion_from_velocity_needs_rad_per_s():
    cycle = MeasuredCycle(np.zeros(10), "N m", 1.0)
    with pytest.raises(ValueError, match="rad/s"):
        motion_from_velocity(cycle, "hip_r", 0.0)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothere.csv"):
        load_cycle_csv(tmp_path / "nothere.csv", x_unit="s", value_unit="rad")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0, 1\n50\n", "line 2: 1 column"),
        ("0, 1\n50, nan\n", "line 2: NaN"),
        ("0, 1\n50, abc\n", "line 2: not a number"),
        ("0, 1\n50, 2\n40, 3\n", "line 3: x = 40.0 does not increase"),
        ("0, 1\n", "at least 2 data rows"),
        ("0, 1\n150, 2\n", "more than one cycle"),
    ],
)
def test_bad_file_content(tmp_path, text, message):
    path = _write(tmp_path, text)
    with pytest.raises(ValueError, match=message):
        load_cycle_csv(path, x_unit="percent", value_unit="rad", cycle_time=1.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"x_unit": "fraction"}, "x_unit"),
        ({"value_unit": "rad/min"}, "value_unit"),
        ({"value_unit": "N m/kg"}, "body_mass"),
        ({"body_mass": 78.0}, "body_mass"),
        ({"cycle_time": None}, "cycle_time"),
        ({"cycle_time": -1.0}, "cycle_time"),
        ({"sign": 2}, "sign"),
        ({"value_column": 0}, "differ"),
    ],
)
def test_bad_arguments(tmp_path, kwargs, message):
    path = _write(tmp_path, "0, 1\n50, 2\n")
    base = {"x_unit": "percent", "value_unit": "rad", "cycle_time": 1.0}
    with pytest.raises(ValueError, match=message):
        load_cycle_csv(path, **(base | kwargs))


# --- Limits -------------------------------------------------------------------------------------


def test_rom_margin_hand_case():
    motion = _motion([0.0, 0.5, 1.0])
    # Bounds (-0.2, 1.1): 0.2 below the lowest angle, 0.1 above the highest -> 0.1.
    assert rom_margin(motion, {"a": (-0.2, 1.1)})["a"] == pytest.approx(0.1, abs=1e-15)
    # Bounds (0.1, 2.0): q = 0.0 is 0.1 below the lower bound -> -0.1 (violated).
    assert rom_margin(motion, {"a": (0.1, 2.0)})["a"] == pytest.approx(-0.1, abs=1e-15)
    with pytest.raises(ValueError, match="lower < upper"):
        rom_margin(motion, {"a": (1.0, 0.0)})


def test_speed_margin_hand_case():
    motion = _motion([0.0, 0.0, 0.0], qd=[1.0, -2.5, 2.0])
    # Fastest |qd| = 2.5 rad/s: limit 3 -> 0.5, limit 2 -> -0.5 (exceeded).
    assert speed_margin(motion, {"a": 3.0})["a"] == pytest.approx(0.5, abs=1e-15)
    assert speed_margin(motion, {"a": 2.0})["a"] == pytest.approx(-0.5, abs=1e-15)
    with pytest.raises(ValueError, match="max_speed"):
        speed_margin(motion, {"a": 0.0})
    with pytest.raises(ValueError, match="unknown joint"):
        speed_margin(motion, {"b": 1.0})


def test_quintic_meets_boundary_conditions_and_derivatives_match_fd():
    from exoopt.motion.quintic import quintic_motion

    m = quintic_motion({"knee": 1.9, "hip": 1.4}, {"knee": 0.0, "hip": 0.28}, duration=1.0, n_samples=2001,
                       velocities={"knee": (0.0, 0.3)}, accelerations={"hip": (0.5, -0.2)})
    knee, hip = m.column("knee"), m.column("hip")
    np.testing.assert_allclose([knee[0][0], knee[0][-1], knee[1][0], knee[1][-1]], [1.9, 0.0, 0.0, 0.3], atol=1e-12)
    np.testing.assert_allclose([hip[2][0], hip[2][-1]], [0.5, -0.2], atol=1e-11)
    dt = m.t[1] - m.t[0]
    # central differences: truncation error ~ dt^2/6 * max|q'''| ~ 1e-7 * O(100)
    for q, qd, qdd in (knee, hip):
        np.testing.assert_allclose(np.gradient(q, dt)[1:-1], qd[1:-1], atol=1e-4)
        np.testing.assert_allclose(np.gradient(qd, dt)[1:-1], qdd[1:-1], atol=1e-4)


def test_gait_at_speed_blends_table_gaits_at_equal_phase():
    from exoopt.motion import gait_at_speed, seed_gait

    a, b, mid = seed_gait(0.19, 400), seed_gait(0.31, 400), gait_at_speed(0.25, 400)
    lam = (0.25 - 0.19) / (0.31 - 0.19)
    assert mid.period == pytest.approx((1 - lam) * a.period + lam * b.period, rel=1e-12)
    # same phase grid, so the angles are the plain blend
    np.testing.assert_allclose(mid.q, (1 - lam) * a.q + lam * b.q, atol=1e-12)
    # velocities rescale with the period: q_a(phase) over a shorter cycle is faster
    np.testing.assert_allclose(mid.qd, ((1 - lam) * a.qd * a.period + lam * b.qd * b.period) / mid.period,
                               atol=1e-10)
    np.testing.assert_array_equal(gait_at_speed(0.31, 400).q, b.q)
    with pytest.raises(ValueError, match="outside seed 001's Table 3"):
        gait_at_speed(0.5)
    assert gait_at_speed(0.5, 100, extrapolate=True).period < seed_gait(0.42).period
