"""Tests of exoopt.metrics (NumPy and CasADi paths)."""

import casadi as ca
import numpy as np
import pytest

from exoopt.actuators.geared_motor import SEED001_DRIVE, GearedMotor
from exoopt.actuators.parallel_spring import ParallelSpring, motor_torque
from exoopt.metrics import (
    drive_metrics,
    motor_metrics,
    peak_abs,
    positive_energy,
    quadrature_weights,
    rms,
)

# Hand-computed values are exact decimals; 1e-12 relative absorbs rounding.
RTOL = 1e-12


def test_periodic_weights_on_uniform_grid_are_dt():
    t = 0.3 + np.arange(50) * 0.02
    w = quadrature_weights(t, period=1.0)
    np.testing.assert_allclose(w, 0.02, rtol=RTOL)


def test_periodic_weights_on_nonuniform_grid_match_closed_trapezoid():
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0.0, 0.9, 40))
    period = 1.0
    f = rng.normal(size=40)
    closed_t = np.append(t, t[0] + period)  # close the period with f(t0)
    expected = np.trapezoid(np.append(f, f[0]), closed_t)
    w = quadrature_weights(t, period)
    assert w @ f == pytest.approx(expected, rel=RTOL)
    assert w.sum() == pytest.approx(period, rel=RTOL)


def test_open_weights_integrate_linear_functions_exactly():
    t = np.array([0.0, 0.1, 0.4, 0.45, 1.0])
    # int_0^1 (2t + 1) dt = 2, exact for the trapezoidal rule
    assert quadrature_weights(t) @ (2 * t + 1) == pytest.approx(2.0, rel=RTOL)


@pytest.mark.parametrize(
    "t, period",
    [([0.0, 0.5, 1.0], 1.0), ([0.0, 0.5, 0.5], None), ([0.0], None), ([[0.0, 1.0]], None)],
)
def test_weights_reject_bad_grids(t, period):
    with pytest.raises(ValueError):
        quadrature_weights(t, period)


def test_peak_rms_and_energy_hand_values():
    x = np.array([3.0, -4.0])
    assert peak_abs(x) == 4.0
    assert rms(x, [1.0, 1.0]) == pytest.approx(np.sqrt(12.5), rel=RTOL)
    assert rms(x, [1.0, 3.0]) == pytest.approx(np.sqrt((9 + 48) / 4), rel=RTOL)
    p = np.array([2.0, -1.0, 3.0])
    w = np.array([0.5, 0.5, 1.0])
    assert positive_energy(p, w) == pytest.approx(4.0, rel=RTOL)  # Eq. 12-13: 1 + 0 + 3
    assert positive_energy(p, w, recuperation=True) == pytest.approx(3.5, rel=RTOL)


def test_numpy_metrics_evaluate_batches_along_the_last_axis():
    rng = np.random.default_rng(1)
    x = rng.normal(size=(3, 4, 25))
    w = rng.uniform(0.5, 1.0, 25)
    np.testing.assert_allclose(peak_abs(x), np.abs(x).max(axis=-1), rtol=RTOL)
    np.testing.assert_allclose(rms(x, w)[1, 2], rms(x[1, 2], w), rtol=RTOL)


def test_drive_metrics_margins_by_hand():
    motor = GearedMotor()
    spring = ParallelSpring(20.0, 0.2)
    phi = np.array([0.1, 0.5])
    qd = np.array([1.0, -2.0])
    zeros = np.zeros(2)
    tau_joint = np.array([5.0, -4.0])  # motor torques: 5 - 2 = 3, -4 + 6 = 2 N m
    m = drive_metrics(tau_joint, phi, qd, zeros, [0.5, 0.5], motor, spring)
    assert m["peak_torque"] == pytest.approx(3.0, rel=RTOL)
    assert m["peak_current"] == pytest.approx(3.0 / 6.8, rel=RTOL)
    assert m["current_margin"] == pytest.approx(8.0 - 3.0 / 6.8, rel=RTOL)
    assert m["speed_margin"] == pytest.approx(4.4 - 2.0, rel=RTOL)
    assert m["deflection_margin"] == pytest.approx(0.7 - 0.3, rel=RTOL)
    assert m["spring_torque_margin"] == pytest.approx(20.0 * 0.7 - 20.0 * 0.3, rel=RTOL)
    no_spring = drive_metrics(tau_joint, phi, qd, zeros, [0.5, 0.5], motor)
    assert np.isnan(no_spring["deflection_margin"]) and np.isnan(no_spring["spring_torque_margin"])
    assert no_spring["peak_torque"] == 5.0


def test_peak_power_is_the_peak_of_the_positive_part():
    # braking everywhere: P < 0 at every sample, so the peak supply power is 0
    qd = np.ones(3)
    m = motor_metrics(np.full(3, -1.0), qd, np.zeros(3), np.ones(3), GearedMotor())
    assert m["peak_power"] == 0.0 and m["step_energy"] == 0.0
    assert m["rms_power"] > 0


def _random_trajectory(n=60, seed=2):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, n, endpoint=False)
    phi = 0.2 + 0.3 * np.sin(2 * np.pi * t) + 0.02 * rng.normal(size=n)
    qd = 0.3 * 2 * np.pi * np.cos(2 * np.pi * t)
    qdd = rng.normal(size=n)
    tau = 15 * np.sin(2 * np.pi * t + 1.0) + rng.normal(size=n)  # power changes sign
    return tau, phi, qd, qdd, quadrature_weights(t, 1.0)


@pytest.mark.parametrize("symbol", [ca.SX, ca.MX])
@pytest.mark.parametrize("spring", [None, ParallelSpring(30.8, 0.25)])
def test_casadi_and_numpy_give_the_same_numbers(symbol, spring):
    tau, phi, qd, qdd, w = _random_trajectory()
    motor = GearedMotor(efficiency=0.9, viscous_friction=1.6, rotor_inertia=2e-4)
    expected = drive_metrics(tau, phi, qd, qdd, w, motor, spring)
    sym = [symbol.sym(name, tau.size) for name in ("tau", "phi", "qd", "qdd")]
    out = drive_metrics(*sym, w, motor, spring)
    keys = [k for k in expected if not (spring is None and k in ("deflection_margin", "spring_torque_margin"))]
    f = ca.Function("metrics", sym, [out[k] for k in keys])
    values = f(tau, phi, qd, qdd)
    p = motor.electrical_power(motor.current(motor_torque(tau, phi, spring), qd, qdd), qd)
    assert p.min() < 0 < p.max()  # both branches of max(P, 0) are exercised
    for key, value in zip(keys, values):
        # same formulas in two libraries: agreement to rounding
        assert float(value) == pytest.approx(expected[key], rel=1e-12, abs=1e-12), key


def test_casadi_inputs_mixed_with_numpy_arrays():
    # a symbolic design variable acting on numeric data, as in the NLP
    tau, phi, qd, qdd, w = _random_trajectory()
    k = ca.MX.sym("k")
    tau_motor = ca.DM(tau) + k * ca.DM(phi)
    out = motor_metrics(tau_motor, qd, qdd, w, SEED001_DRIVE)
    f = ca.Function("f", [k], [out["rms_power"], out["step_energy"]])
    expected = motor_metrics(tau + 12.0 * phi, qd, qdd, w, SEED001_DRIVE)
    rms_power, energy = f(12.0)
    assert float(rms_power) == pytest.approx(expected["rms_power"], rel=1e-12)
    assert float(energy) == pytest.approx(expected["step_energy"], rel=1e-12)
