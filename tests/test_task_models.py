"""Task models (sit-to-stand triple pendulum, swing leg, two-leg gait) on the core.

The sit-to-stand model is checked against equations of motion derived by
CasADi from the seed 001 energies (Eqs. 6-7) with the Lagrange formalism, an
independent derivation from the Newton-Euler recursion; agreement is to
round-off (1e-9 N m on O(100) N m torques).
"""

import casadi as ca
import numpy as np
import pytest

from exoopt.anthropometry import Segment, Subject
from exoopt.dynamics.gait import stance_weights, swing_leg_tree, two_leg_torques, two_leg_tree
from exoopt.dynamics.numeric import inverse_dynamics_samples
from exoopt.dynamics.sit_to_stand import TriplePendulum, cog_x, from_subject, joint_torques, torques_per_leg

G = 9.81
SEED_LIKE = TriplePendulum(masses=(9.0, 20.0, 45.0), l1=0.45, l2=0.43, com=(0.25, 0.24, 0.30),
                           crutch_lever=0.5)


def lagrange_torques(p: TriplePendulum, q, qd, qdd):
    """tau = d/dt dL/dqd - dL/dq from the seed's point-mass energies (Eqs. 6, 7)."""
    x = ca.SX.sym("q", 3)
    v = ca.SX.sym("qd", 3)
    m1, m2, m3 = p.masses
    (d1, d2, d3), l1, l2 = p.com, p.l1, p.l2
    a1, a2, a3 = x[0], x[0] - x[1], x[0] - x[1] + x[2]
    w1, w2, w3 = v[0], v[0] - v[1], v[0] - v[1] + v[2]
    e_pot = G * (m1 * d1 * ca.cos(a1) + m2 * (l1 * ca.cos(a1) + d2 * ca.cos(a2))
                 + m3 * (l1 * ca.cos(a1) + l2 * ca.cos(a2) + d3 * ca.cos(a3)))
    e_kin = (m1 / 2 * w1**2 * d1**2
             + m2 / 2 * ((l1 * w1 * ca.cos(a1) + d2 * w2 * ca.cos(a2)) ** 2
                         + (l1 * w1 * ca.sin(a1) + d2 * w2 * ca.sin(a2)) ** 2)
             + m3 / 2 * ((l1 * w1 * ca.cos(a1) + l2 * w2 * ca.cos(a2) + d3 * w3 * ca.cos(a3)) ** 2
                         + (l1 * w1 * ca.sin(a1) + l2 * w2 * ca.sin(a2) + d3 * w3 * ca.sin(a3)) ** 2))
    lag = e_kin - e_pot
    dl_dv = ca.gradient(lag, v)
    a = ca.SX.sym("qdd", 3)
    tau = ca.jacobian(dl_dv, v) @ a + ca.jacobian(dl_dv, x) @ v - ca.gradient(lag, x)
    f = ca.Function("tau", [x, v, a], [tau])
    return np.array(f.map(len(q))(q.T, qd.T, qdd.T)).T


def test_sit_to_stand_matches_lagrange_derivation_of_seed_energies():
    rng = np.random.default_rng(0)
    q, qd, qdd = rng.uniform(-1.5, 1.5, (50, 3)), rng.uniform(-2, 2, (50, 3)), rng.uniform(-8, 8, (50, 3))
    np.testing.assert_allclose(joint_torques(SEED_LIKE, q, qd, qdd), lagrange_torques(SEED_LIKE, q, qd, qdd),
                               atol=1e-9)


def test_crutch_force_adds_seed_eq8_torques():
    """The crutch changes the required torques by exactly seed 001 Eq. 8."""
    rng = np.random.default_rng(1)
    q, qd, qdd = rng.uniform(-1.5, 1.5, (20, 3)), rng.uniform(-2, 2, (20, 3)), rng.uniform(-8, 8, (20, 3))
    fc = 300.0
    p = SEED_LIKE
    delta = joint_torques(p, q, qd, qdd, fc) - joint_torques(p, q, qd, qdd, 0.0)
    p1, p2, p3 = q.T
    s3 = np.sin(p1 - p2 + p3) * p.crutch_lever
    eq8 = np.column_stack([(s3 + np.sin(p1 - p2) * p.l2 + np.sin(p1) * p.l1) * fc,
                           -(s3 + np.sin(p1 - p2) * p.l2) * fc,
                           s3 * fc])
    np.testing.assert_allclose(delta, eq8, atol=1e-9)


def test_standing_upright_needs_no_torque_and_cog_is_over_ankle():
    q = np.zeros((1, 3))
    np.testing.assert_allclose(joint_torques(SEED_LIKE, q, q, q), 0.0, atol=1e-12)
    np.testing.assert_allclose(cog_x(SEED_LIKE, q), 0.0, atol=1e-15)
    # leaning the whole body forward by a: ankle torque balances m g x_cog
    a = 0.2
    q = np.array([[a, 0.0, 0.0]])
    tau = joint_torques(SEED_LIKE, q, np.zeros_like(q), np.zeros_like(q))
    m = SEED_LIKE.total_mass
    np.testing.assert_allclose(tau[0, 0], -m * G * cog_x(SEED_LIKE, q)[0], rtol=1e-12)
    np.testing.assert_allclose(torques_per_leg(tau), tau / 2)


def test_from_subject_lumps_both_legs():
    s = Subject(1.8, 78.0, "male")
    p = from_subject(s)
    assert p.masses[0] == pytest.approx(2 * s.segment("shank").mass)
    assert p.masses[1] == pytest.approx(2 * s.segment("thigh").mass)
    assert p.com[1] == pytest.approx(s.segment("thigh").length - s.segment("thigh").com)


def test_swing_leg_static_gravity_torque():
    thigh = Segment("thigh", 0.42, 8.0, 0.18, 0.1)
    shank = Segment("shank", 0.43, 4.0, 0.2, 0.05)
    tree = swing_leg_tree(thigh, shank)
    hip, knee = 0.4, 0.7
    q = np.array([[hip, knee]])
    tau = inverse_dynamics_samples(tree, q, 0 * q, 0 * q)
    # shank absolute angle from the downward vertical: hip - knee
    x_shank = thigh.length * np.sin(hip) + shank.com * np.sin(hip - knee)
    hip_tau = G * (thigh.mass * thigh.com * np.sin(hip) + shank.mass * x_shank)
    knee_tau = -G * shank.mass * shank.com * np.sin(hip - knee)
    np.testing.assert_allclose(tau[0], [hip_tau, knee_tau], rtol=1e-12)


def _walking(n=400, period=1.2):
    t = np.arange(n) * period / n
    w = 2 * np.pi / period
    def leg(shift):
        ph = w * (t + shift)
        hip = 0.2 + 0.35 * np.sin(ph)
        knee = 0.5 + 0.45 * np.sin(ph - 1.8)
        return (np.column_stack([hip, knee]), np.column_stack([0.35 * w * np.cos(ph), 0.45 * w * np.cos(ph - 1.8)]),
                np.column_stack([-0.35 * w**2 * np.sin(ph), -0.45 * w**2 * np.sin(ph - 1.8)]))
    r, l = leg(0.0), leg(period / 2)
    base = np.zeros((n, 3))
    base[:, 1] = 0.02 * np.cos(2 * w * t)  # pelvis bob at twice the stride frequency
    base_d = np.zeros((n, 3))
    base_d[:, 1] = -0.04 * w * np.sin(2 * w * t)
    base_dd = np.zeros((n, 3))
    base_dd[:, 1] = -0.08 * w**2 * np.cos(2 * w * t)
    q = np.hstack([base, r[0], l[0]])
    qd = np.hstack([base_d, r[1], l[1]])
    qdd = np.hstack([base_dd, r[2], l[2]])
    return t, q, qd, qdd, period


def test_two_leg_ground_reactions_balance_the_body():
    s = Subject(1.8, 78.0, "male")
    shank = s.segment("shank").with_added_mass(s.segment("foot").mass, s.segment("shank").length)
    tree = two_leg_tree(s.hat(), s.segment("thigh"), shank)
    t, q, qd, qdd, period = _walking()
    res = two_leg_torques(tree, t, q, qd, qdd, period, shank.length)
    # the ground reactions leave no wrench on the floating base (round-off only)
    np.testing.assert_allclose(res.residual, 0.0, atol=1e-9)
    np.testing.assert_allclose(res.weights.sum(axis=1), 1.0, rtol=1e-14)
    # over a periodic cycle the mean vertical ground reaction is the body weight:
    # mean COM acceleration is zero; the tolerance covers the trapezoid sum of a
    # smooth periodic signal (spectrally accurate) and the mass sum
    mass = sum(b.mass for b in tree.bodies)
    assert res.grf[:, :, 1].sum(axis=1).mean() == pytest.approx(mass * G, rel=1e-9)
    # single support exists and the shares are within [0, 1]
    assert ((res.weights == 1.0).any(axis=1)).sum() > 0.5 * len(t)
    assert res.weights.min() >= 0 and res.weights.max() <= 1


def test_stance_weights_rejects_flight_phase():
    t = np.linspace(0, 1, 100, endpoint=False)
    # both feet in phase, each in stance for a quarter of the cycle: gaps remain
    x = np.sin(4 * np.pi * t)
    with pytest.raises(ValueError, match="flight phase"):
        stance_weights(t, np.column_stack([x, x]), 1.0)
