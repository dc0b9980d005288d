"""Tests of the drive and parallel-spring models (seed 001 data)."""

import numpy as np
import pytest

from exoopt.actuators.geared_motor import SEED001_DRIVE, GearedMotor
from exoopt.actuators.parallel_spring import (
    SPRING_CATALOGUE,
    ParallelSpring,
    SpringElement,
    motor_torque,
)

# Values below are exact decimal arithmetic; 1e-12 relative only absorbs
# binary floating-point rounding.
RTOL = 1e-12


def test_current_limit_gives_54_4_Nm_at_the_joint():
    # 8 A x 50 x 0.136 N m/A = 54.4 N m ("about 55 N m" in seed 001, Sec. 3.2)
    assert GearedMotor().max_joint_torque == pytest.approx(54.4, rel=RTOL)


def test_seed_drive_parameters():
    m = SEED001_DRIVE
    assert (m.gear_ratio, m.torque_constant, m.resistance) == (50.0, 0.136, 0.29)
    assert (m.current_limit, m.speed_limit, m.viscous_friction) == (8.0, 4.4, 1.6)


def test_electrical_power_eq11_hand_check():
    m = GearedMotor()
    # 2 A at 1 rad/s joint speed: motor speed 50 rad/s, back EMF 0.136*50 = 6.8 V,
    # P = 2 (0.29*2 + 6.8) = 14.76 W
    assert m.motor_speed(1.0) == 50.0
    assert m.electrical_power(2.0, 1.0) == pytest.approx(14.76, rel=RTOL)
    # braking (current against the motion): -2 (-0.58 + 6.8) = -12.44 W regenerated
    assert m.electrical_power(-2.0, 1.0) == pytest.approx(-12.44, rel=RTOL)


def test_drive_torque_and_current_include_friction_rotor_inertia_and_efficiency():
    m = GearedMotor(efficiency=0.9, viscous_friction=1.6, rotor_inertia=1e-4)
    # 10 + 1.6*2 + 50**2 * 1e-4 * 3 = 10 + 3.2 + 0.75 = 13.95 N m
    assert m.drive_torque(10.0, 2.0, 3.0) == pytest.approx(13.95, rel=RTOL)
    assert m.current(10.0, 2.0, 3.0) == pytest.approx(13.95 / (50 * 0.136 * 0.9), rel=RTOL)
    # symmetric efficiency: the current is odd in the load
    assert m.current(-10.0, -2.0, -3.0) == pytest.approx(-m.current(10.0, 2.0, 3.0), rel=RTOL)
    assert m.max_joint_torque == pytest.approx(8 * 50 * 0.136 * 0.9, rel=RTOL)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"gear_ratio": 0.0},
        {"torque_constant": -0.1},
        {"resistance": 0.0},
        {"efficiency": 1.2},
        {"efficiency": 0.0},
        {"current_limit": 0.0},
        {"viscous_friction": -1.0},
        {"rotor_inertia": float("nan")},
    ],
)
def test_motor_rejects_bad_parameters(kwargs):
    with pytest.raises(ValueError):
        GearedMotor(**kwargs)


def _oscillating_inertia(inertia=2.0, period=1.2, amplitude=0.35, mean=0.15, n=240):
    w = 2 * np.pi / period
    t = np.arange(n) * period / n
    phi = mean + amplitude * np.sin(w * t)
    phi_dd = -amplitude * w**2 * np.sin(w * t)
    return phi, inertia * phi_dd, inertia * w**2, mean


def test_spring_sign_cancels_a_spring_like_limb():
    # A pure inertia oscillating about phi_m needs tau_joint = I phi_dd
    # = -I w^2 (phi - phi_m): a restoring torque.  The spring k = I w^2,
    # phi0 = phi_m supplies exactly that, so the motor torque vanishes.
    phi, tau_joint, k, mean = _oscillating_inertia()
    spring = ParallelSpring(rate=k, balance_point=mean)
    scale = np.max(np.abs(tau_joint))
    np.testing.assert_allclose(spring.torque_on_limb(phi), tau_joint, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(motor_torque(tau_joint, phi, spring), 0.0, rtol=0, atol=1e-12 * scale)


def test_spring_sign_doubles_the_opposite_load():
    # The opposite load, tau_joint = +k (phi - phi_m) (e.g. holding a hanging
    # pendulum against gravity), is pushed the wrong way by the same spring:
    # the motor must supply twice the load.
    phi, tau_joint, k, mean = _oscillating_inertia()
    spring = ParallelSpring(rate=k, balance_point=mean)
    np.testing.assert_allclose(
        motor_torque(-tau_joint, phi, spring), -2 * tau_joint, rtol=0, atol=1e-12 * np.max(np.abs(tau_joint))
    )


def test_no_spring_leaves_the_load_to_the_motor():
    tau = np.array([1.0, -2.0, 3.0])
    np.testing.assert_array_equal(motor_torque(tau, np.zeros(3), None), tau)


def test_spring_torque_limit_and_deflection():
    spring = ParallelSpring(30.8, 0.1)
    assert spring.torque_limit == pytest.approx(30.8 * 0.7, rel=RTOL)
    assert spring.deflection(0.5) == pytest.approx(0.4, rel=RTOL)
    assert ParallelSpring(30.8, 0.1, max_torque=15.0).torque_limit == 15.0


def test_catalogue_matches_seed_001():
    assert [s.rate for s in SPRING_CATALOGUE] == [10.2, 21.1, 30.8, 67.0]
    assert all(s.max_deflection == 0.7 for s in SPRING_CATALOGUE)
    spring = SPRING_CATALOGUE[2].at(0.2)
    assert (spring.rate, spring.balance_point, spring.max_deflection) == (30.8, 0.2, 0.7)
    # seed: "about 21 N m" for 30.8 N m/rad; 30.8 * 0.7 = 21.56 N m, so 0.6 N m
    # covers the seed's rounding
    assert spring.torque_limit == pytest.approx(21.0, abs=0.6)


@pytest.mark.parametrize(
    "args",
    [(-1.0, 0.0), (10.0, float("nan")), (10.0, 0.0, 0.0), (10.0, 0.0, 0.7, -5.0)],
)
def test_spring_rejects_bad_parameters(args):
    with pytest.raises(ValueError):
        ParallelSpring(*args)


def test_spring_element_rejects_negative_rate():
    with pytest.raises(ValueError):
        SpringElement(-3.0)
