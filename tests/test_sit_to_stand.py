"""Sit-to-stand / squat motions (seed 001 Eqs. 3-5, seed 000 Sec. 2.2) and their study tasks.

Finite differences: central, step h = 1e-5 s; truncation error h^2/6 |q'''|
<= 1e-10 * 1e3 and round-off ~ 1e-16 / h = 1e-11 -> tolerance 1e-6 (rad/s,
rad/s^2 scaled by the signal). The COG is checked with the Newton-Euler tree's
own centre of mass (not Eq. 5) to 1e-9 m, the crutch-loaded centre of pressure
with the tree's inverse dynamics (ankle joint reaction at rest) to 1e-9 m.
"""

import types

import numpy as np
import pytest
from pydantic import ValidationError

from exoopt.anthropometry import Subject
from exoopt.dynamics.sit_to_stand import JOINTS, cog_x, crutch_force, from_subject, joint_torques, torques_per_leg
from exoopt.dynamics.tree import columns, inverse_dynamics
from exoopt.motion.quintic import quintic_motion
from exoopt.motion.balance import ankle_for_cog, ankle_for_cop, ankle_rates, balanced_motion
from exoopt.motion.sigmoid import SEED001_REPRESENTATIVE, SigmoidParams, fit_sigmoids, hip_angle, knee_angle, sigmoid
from exoopt.motion.sit_to_stand import sit_to_stand_motion
from exoopt.study.config import Attachment, SubjectConfig
from exoopt.study.tasks.sit_to_stand import (SitToStandTask, SquatTimingTask, TimingConfig, pendulum_model, run,
                                             run_squat, squat_path)

H = 1e-5
MODEL = from_subject(Subject(1.78, 72.9, "male"))
FULL = SEED001_REPRESENTATIVE
T = np.linspace(0.0, 3.2, 161)


def fd(f, t):
    """Central differences of f (returns a tuple) at t: first and second derivative of f(t)[0]."""
    lo, mid, hi = f(t - H)[0], f(t)[0], f(t + H)[0]
    return (hi - lo) / (2 * H), (hi - 2 * mid + lo) / H**2


@pytest.mark.parametrize("params", [FULL, FULL.simplified, FULL.reversed(3.2)], ids=["full", "simplified", "sit"])
@pytest.mark.parametrize("angle", [knee_angle, hip_angle])
def test_sigmoid_derivatives_match_finite_differences(params, angle):
    q, qd, qdd = angle(params, T)
    d1, _ = fd(lambda t: angle(params, t), T)
    # second differences lose digits: h^2 in the denominator -> compare with h = 1e-4
    lo, hi = angle(params, T - 1e-4)[0], angle(params, T + 1e-4)[0]
    d2 = (hi - 2 * q + lo) / 1e-8
    np.testing.assert_allclose(qd, d1, atol=1e-6 * max(1.0, np.max(np.abs(qd))))
    np.testing.assert_allclose(qdd, d2, atol=1e-4 * max(1.0, np.max(np.abs(qdd))))
    assert np.max(np.abs(qd)) > 0.5  # the motion moves


def test_sigmoid_is_overflow_free_and_has_the_seed_form():
    v, d, dd = sigmoid(np.array([-1e4, 0.0, 1e4]), 2.0, 3.0, 0.0)
    np.testing.assert_allclose(v, [2.0, 1.0, 0.0])
    assert np.all(np.isfinite(d)) and np.all(np.isfinite(dd)) and d[1] == pytest.approx(-1.5)
    t = 0.7
    assert knee_angle(FULL, t)[0] == pytest.approx(FULL.p0 + FULL.p1 / (1 + np.exp(FULL.p2 * (t - FULL.p3))))
    assert hip_angle(FULL, t)[0] == pytest.approx(FULL.p4 - FULL.p5 / (1 + np.exp(FULL.p6 * (t - FULL.p7)))
                                                  + FULL.p8 / (1 + np.exp(FULL.p9 * (t - FULL.p10))))


def test_boundary_conditions_and_reversal():
    (k0, h0), (k1, h1) = FULL.start_end()
    assert (k0, h0, k1, h1) == pytest.approx((FULL.p0 + FULL.p1, FULL.p4 - FULL.p5 + FULL.p8, FULL.p0, FULL.p4))
    # the 3.2 s window reaches both postures: each term is >= 6.7/rate away from its half step
    np.testing.assert_allclose([knee_angle(FULL, 3.2)[0], hip_angle(FULL, 3.2)[0]], [k1, h1], atol=2e-3)
    np.testing.assert_allclose([knee_angle(FULL, 0.0)[0], hip_angle(FULL.simplified, 0.0)[0]],
                               [k0, FULL.p4 + FULL.p8], atol=5e-3)
    # stand-to-sit is the exact time reversal, still of the seed's form
    back = FULL.reversed(3.2)
    for angle in (knee_angle, hip_angle):
        q, qd, qdd = angle(FULL, 3.2 - T)
        r, rd, rdd = angle(back, T)
        np.testing.assert_allclose([r, rd, rdd], [q, -qd, qdd], atol=1e-12)
    np.testing.assert_allclose(back.start_end(), FULL.start_end()[::-1], atol=1e-15)
    assert FULL.simplified.p5 == 0.0 and hip_angle(FULL.simplified, T)[0].max() <= FULL.p4 + FULL.p8


def test_quintic_derivatives_and_boundary_conditions():
    start, end = {"knee": 1.75, "hip": 1.4}, {"knee": 0.0, "hip": 0.279}
    vel, acc = {"knee": (0.2, -0.1)}, {"hip": (1.0, 0.5)}
    m = quintic_motion(start, end, 1.0, 2001, velocities=vel, accelerations=acc)
    dt = m.t[1] - m.t[0]
    for i, name in enumerate(m.names):
        np.testing.assert_allclose(np.gradient(m.q[:, i], dt, edge_order=2), m.qd[:, i], atol=1e-5)
        np.testing.assert_allclose(np.gradient(m.qd[:, i], dt, edge_order=2), m.qdd[:, i], atol=1e-4)
        v0, vf = vel.get(name, (0.0, 0.0))
        a0, af = acc.get(name, (0.0, 0.0))
        np.testing.assert_allclose(m.q[[0, -1], i], [start[name], end[name]], atol=1e-12)
        np.testing.assert_allclose(m.qd[[0, -1], i], [v0, vf], atol=1e-10)
        np.testing.assert_allclose(m.qdd[[0, -1], i], [a0, af], atol=1e-9)


@pytest.mark.parametrize("x_cog", [-0.03, 0.0, 0.08, 0.15])
@pytest.mark.parametrize("params", [FULL, FULL.simplified, FULL.reversed(3.2)], ids=["full", "simplified", "sit"])
def test_ankle_holds_the_cog_exactly(params, x_cog):
    m = sit_to_stand_motion(MODEL, params, T, x_cog)
    assert m.names == JOINTS
    np.testing.assert_allclose(cog_x(MODEL, m.q), x_cog, rtol=0, atol=1e-9)
    assert np.all(np.abs(m.q[:, 0]) < np.pi / 2)  # the upright branch
    # the implicit-differentiation rates are the time derivatives of the solved angle
    def ankle(t):
        q2, q3 = knee_angle(params, t)[0], hip_angle(params, t)[0]
        return (ankle_for_cog(MODEL, q2, q3, x_cog),)
    d1, d2 = fd(ankle, T)
    np.testing.assert_allclose(m.qd[:, 0], d1, atol=1e-6)
    lo, hi = ankle(T - 1e-4)[0], ankle(T + 1e-4)[0]
    np.testing.assert_allclose(m.qdd[:, 0], (hi - 2 * m.q[:, 0] + lo) / 1e-8, atol=1e-4 * max(1, np.abs(m.qdd[:, 0]).max()))


def test_ankle_rates_keep_the_cog_velocity_zero():
    """d/dt of the tree's COG with the solved rates vanishes (checked on the energy-free kinematics)."""
    m = sit_to_stand_motion(MODEL, FULL, T, 0.05)
    x_plus = cog_x(MODEL, m.q + H * m.qd + 0.5 * H**2 * m.qdd)
    x_minus = cog_x(MODEL, m.q - H * m.qd + 0.5 * H**2 * m.qdd)
    np.testing.assert_allclose((x_plus - x_minus) / (2 * H), 0.0, atol=1e-8)
    # second order: x(t+h) - 2x(t) + x(t-h) = O(h^3) only if qdd is right
    np.testing.assert_allclose(x_plus - 2 * 0.05 + x_minus, 0.0, atol=1e-12)
    qd1, qdd1 = ankle_rates(MODEL, m.q[:, 0], m.q[:, 1], m.q[:, 2], m.qd[:, 1], m.qd[:, 2], m.qdd[:, 1], m.qdd[:, 2])
    np.testing.assert_allclose([qd1, qdd1], [m.qd[:, 0], m.qdd[:, 0]])


def test_unreachable_cog_is_a_clear_error():
    with pytest.raises(ValueError, match=r"no ankle angle holds the COG at x_cog = 0\.9000 m at sample 0 .*can reach only"):
        ankle_for_cog(MODEL, np.array([1.5, 0.0]), np.array([1.4, 0.0]), 0.9)
    assert np.isfinite(ankle_for_cog(MODEL, np.array([1.5]), np.array([1.4]), 0.3)).all()


W = MODEL.total_mass * MODEL.gravity
FORCES = [0.0, 0.15 * W, 0.3 * W, 0.5 * W]


def shoulder_x(model, q):
    p1, p2, p3 = q.T
    return model.l1 * np.sin(p1) + model.l2 * np.sin(p1 - p2) + model.crutch_lever * np.sin(p1 - p2 + p3)


@pytest.mark.parametrize("params", [FULL, FULL.simplified, FULL.reversed(3.2)], ids=["full", "simplified", "sit"])
def test_cop_without_crutch_is_the_cog(params):
    q2, qd2, qdd2 = knee_angle(params, T)
    q3, qd3, qdd3 = hip_angle(params, T)
    for x in (-0.03, 0.08, 0.15):
        q1 = ankle_for_cog(MODEL, q2, q3, x)
        np.testing.assert_allclose(ankle_for_cop(MODEL, q2, q3, x, 0.0), q1, rtol=0, atol=1e-12)
        np.testing.assert_allclose(ankle_for_cop(MODEL, q2, q3, x, np.zeros_like(T)), q1, rtol=0, atol=1e-12)
        np.testing.assert_allclose(ankle_rates(MODEL, q1, q2, q3, qd2, qd3, qdd2, qdd3, 0.0),
                                   ankle_rates(MODEL, q1, q2, q3, qd2, qd3, qdd2, qdd3), rtol=0, atol=1e-12)
        cop, cog = sit_to_stand_motion(MODEL, params, T, x), sit_to_stand_motion(MODEL, params, T, x, balance="cog")
        np.testing.assert_allclose(np.hstack([cop.q, cop.qd, cop.qdd]), np.hstack([cog.q, cog.qd, cog.qdd]),
                                   rtol=0, atol=1e-12)


@pytest.mark.parametrize("force", FORCES, ids=["0", "0.15W", "0.3W", "0.5W"])
@pytest.mark.parametrize("x_cop", [-0.03, 0.08, 0.15])
@pytest.mark.parametrize("params", [FULL, FULL.simplified, FULL.reversed(3.2)], ids=["full", "simplified", "sit"])
def test_ankle_holds_the_centre_of_pressure_of_the_tree(params, x_cop, force):
    """The feet-fixed tree at rest: the world (feet) carries W - F and pushes at x_cop.

    Newton-Euler at zero velocity and acceleration gives the force (fx, fy) and
    moment (CCW) the feet apply to the shank at the ankle. The massless feet
    are in equilibrium between that and the floor, so the floor pushes up
    fy = W - F at x_p = moment / fy; the generalised ankle torque is
    -moment (ankle axis sign -1), i.e. tau1 = -(W - F) x_cop.
    """
    m = sit_to_stand_motion(MODEL, params, T, x_cop, force)
    zero = np.zeros_like(m.q)
    res = inverse_dynamics(MODEL.tree(), columns(m.q), columns(zero), columns(zero), [crutch_force(MODEL, force)])
    np.testing.assert_allclose(res.fx[0], 0.0, atol=1e-9)
    np.testing.assert_allclose(res.fy[0], W - force, rtol=1e-12)
    np.testing.assert_allclose(res.moment[0] / res.fy[0], x_cop, rtol=0, atol=1e-9)
    tau = joint_torques(MODEL, m.q, zero, zero, force)
    np.testing.assert_allclose(tau[:, 0], -(W - force) * x_cop, rtol=0, atol=1e-9 * W)
    # the same point from the COG and the shoulder (the definition)
    np.testing.assert_allclose((W * cog_x(MODEL, m.q) - force * shoulder_x(MODEL, m.q)) / (W - force), x_cop,
                               rtol=0, atol=1e-9)
    assert np.all(np.cos(m.q[:, 0]) > 0)  # upright


@pytest.mark.parametrize("force", FORCES[1:], ids=["0.15W", "0.3W", "0.5W"])
@pytest.mark.parametrize("params", [FULL, FULL.reversed(3.2)], ids=["full", "sit"])
def test_cop_ankle_rates_match_finite_differences(params, force):
    x = 0.08
    m = sit_to_stand_motion(MODEL, params, T, x, force)

    def ankle(t):
        return (ankle_for_cop(MODEL, knee_angle(params, t)[0], hip_angle(params, t)[0], x, force),)
    d1, _ = fd(ankle, T)
    np.testing.assert_allclose(m.qd[:, 0], d1, atol=1e-6)
    lo, hi = ankle(T - 1e-4)[0], ankle(T + 1e-4)[0]
    np.testing.assert_allclose(m.qdd[:, 0], (hi - 2 * m.q[:, 0] + lo) / 1e-8,
                               atol=1e-4 * max(1, np.abs(m.qdd[:, 0]).max()))
    # the centre of pressure stands still to second order along the motion
    def cop(q):
        return (W * cog_x(MODEL, q) - force * shoulder_x(MODEL, q)) / (W - force)
    plus, minus = cop(m.q + H * m.qd + 0.5 * H**2 * m.qdd), cop(m.q - H * m.qd + 0.5 * H**2 * m.qdd)
    np.testing.assert_allclose((plus - minus) / (2 * H), 0.0, atol=1e-8)
    np.testing.assert_allclose(plus - 2 * x + minus, 0.0, atol=1e-12)


def test_cop_ankle_rates_with_a_varying_crutch_force():
    """A per-sample force F(t) = F0 (1 + 0.5 sin(2 t)): the F' and F'' terms of the implicit derivative."""
    params, x, f0 = FULL, 0.08, 0.25 * W

    def force(t):
        return f0 * (1 + 0.5 * np.sin(2 * t)), f0 * np.cos(2 * t), -2 * f0 * np.sin(2 * t)

    def ankle(t):
        return (ankle_for_cop(MODEL, knee_angle(params, t)[0], hip_angle(params, t)[0], x, force(t)[0]),)
    f, fd1, fd2 = force(T)
    m = balanced_motion(MODEL, T, knee_angle(params, T), hip_angle(params, T), x, f, crutch_force_rates=(fd1, fd2))
    np.testing.assert_allclose(m.q[:, 0], ankle(T)[0], atol=1e-15)
    d1, _ = fd(ankle, T)
    np.testing.assert_allclose(m.qd[:, 0], d1, atol=1e-6)
    lo, hi = ankle(T - 1e-4)[0], ankle(T + 1e-4)[0]
    np.testing.assert_allclose(m.qdd[:, 0], (hi - 2 * m.q[:, 0] + lo) / 1e-8,
                               atol=1e-4 * max(1, np.abs(m.qdd[:, 0]).max()))
    # the rates are not those of a constant force
    const = ankle_rates(MODEL, m.q[:, 0], m.q[:, 1], m.q[:, 2], m.qd[:, 1], m.qd[:, 2], m.qdd[:, 1], m.qdd[:, 2], f)
    assert np.max(np.abs(const[0] - m.qd[:, 0])) > 1e-3
    with pytest.raises(ValueError, match="varying crutch_force needs its crutch_force_rates"):
        balanced_motion(MODEL, T, knee_angle(params, T), hip_angle(params, T), x, f)
    with pytest.raises(ValueError, match="balance must be one of"):
        balanced_motion(MODEL, T, knee_angle(params, T), hip_angle(params, T), x, balance="zmp")


def test_cop_errors_are_clear():
    knee, hip = np.array([1.5, 0.05]), np.array([1.75, 0.05])
    with pytest.raises(ValueError, match=r"crutch force .* at sample 1 is not below the body weight .*feet would lift"):
        ankle_for_cop(MODEL, knee, hip, 0.08, np.array([0.5 * W, W]))
    with pytest.raises(ValueError, match="feet would lift"):
        ankle_for_cop(MODEL, knee, hip, 0.08, 1.2 * W)
    with pytest.raises(ValueError, match=r"no ankle angle holds the centre of pressure at x_cop = 0\.9000 m at sample 0 "
                                         r"\(knee 1\.500 rad, hip 1\.750 rad, crutch force .* N\): .*can reach only"):
        ankle_for_cop(MODEL, knee, hip, 0.9, 0.3 * W)
    # a crutch carrying most of the weight: the only solution of the branch points the shank below the ankle
    with pytest.raises(ValueError, match=r"no upright ankle angle .* 0\.70 W\).*moves the centre of pressure back"):
        ankle_for_cop(MODEL, knee, hip, 0.08, 0.7 * W)
    assert np.isfinite(ankle_for_cop(MODEL, knee, hip, 0.08, 0.5 * W)).all()


def test_fit_recovers_the_sigmoids_and_reports_the_rmse():
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 3.2, 385)  # 120 Hz, as seed 001's motion capture
    noise = 0.01
    knee = knee_angle(FULL, t)[0] + rng.normal(0, noise, t.size)
    hip = hip_angle(FULL, t)[0] + rng.normal(0, noise, t.size)
    fit = fit_sigmoids(t, knee, hip)
    assert fit.success
    # a correct model leaves just the noise: RMSE within 10 % of sigma (385 samples: sd of RMSE ~ 4 %)
    assert fit.rmse_knee == pytest.approx(noise, rel=0.1) and fit.rmse_hip == pytest.approx(noise, rel=0.1)
    np.testing.assert_allclose(knee_angle(fit.params, t)[0], knee_angle(FULL, t)[0], atol=3 * noise / 2)
    np.testing.assert_allclose(hip_angle(fit.params, t)[0], hip_angle(FULL, t)[0], atol=3 * noise / 2)
    simple = fit_sigmoids(t, knee, hip, simplified=True)
    assert simple.params.p5 == 0.0
    assert simple.rmse_hip > 2 * noise  # the lean is real: dropping it leaves a visible misfit
    with pytest.raises(ValueError, match="equal length >= 11"):
        fit_sigmoids(t[:5], knee[:5], hip[:5])


def test_params_are_checked():
    with pytest.raises(ValueError, match="11 sigmoid parameters"):
        SigmoidParams.from_vector([1.0] * 10)
    with pytest.raises(ValueError, match="p3 must be finite"):
        SigmoidParams(0, 1, 1, float("nan"), 0, 0, 0, 0, 0, 0, 0)


def test_crutch_relief_is_bounded_by_its_lever():
    """Eq. 8: a force F at the shoulder cuts the lumped hip torque by at most F l4, the knee's by F (l2 + l4)."""
    m = sit_to_stand_motion(MODEL, FULL.simplified, T, 0.08)
    base = np.abs(joint_torques(MODEL, m.q, m.qd, m.qdd, 0.0)).max(axis=0)
    for fraction in (0.1, 0.2, 0.3, 0.4):
        force = fraction * 72.9 * 9.81
        peak = np.abs(joint_torques(MODEL, m.q, m.qd, m.qdd, force)).max(axis=0)
        assert base[2] - peak[2] <= force * MODEL.crutch_lever + 1e-9
        assert base[1] - peak[1] <= force * (MODEL.l2 + MODEL.crutch_lever) + 1e-9
    assert peak[2] < 0.5 * base[2]  # and the hip relief is large


def study(task, mass=60.0, exo=()):
    return types.SimpleNamespace(subject=SubjectConfig(height=1.78, mass=mass, sex="male"), exoskeleton=exo,
                                 task=task)


def test_sit_to_stand_task_runs_and_matches_the_model():
    task = SitToStandTask(kind="sit_to_stand", crutch_fraction=0.15, n_samples=161,
                          timing=TimingConfig(duration_factors=(1.5,), n_samples=41))
    res = run(study(task))
    s = res.summary
    model = pendulum_model(study(task))
    # the ankle holds the crutch-loaded centre of pressure by default
    assert task.balance == "cop" and task.x_balance == 0.08
    m = sit_to_stand_motion(model, FULL.simplified, T, 0.08, 0.15 * 60 * 9.81)
    np.testing.assert_allclose(res.profile["ankle_rad"], m.q[:, 0], atol=1e-12)
    tau = torques_per_leg(joint_torques(model, m.q, m.qd, m.qdd, 0.15 * 60 * 9.81))
    assert s["peak_knee_Nm"] == pytest.approx(np.abs(tau[:, 1]).max(), rel=1e-12)
    assert s["peak_hip_Nm_per_kg"] == pytest.approx(np.abs(tau[:, 2]).max() / 60, rel=1e-12)
    assert s["max_mass_at_nominal_kg"] == pytest.approx(49.4 / max(s["peak_knee_Nm_per_kg"], s["peak_hip_Nm_per_kg"]))
    assert s["topp_status"] == "optimal" and 0.2 < s["fastest_duration_s"] < 3.2
    assert sum(v for k, v in s.items() if k.startswith("binds_")) == pytest.approx(1.0)
    fast = min(res.pareto, key=lambda r: r["duration"])
    assert fast["source"] == "toppra" and fast["duration"] == pytest.approx(s["fastest_duration_s"])
    assert list(res.profile.columns[:4]) == ["t_s", "ankle_rad", "knee_rad", "hip_rad"]
    # exoskeleton mass on the thigh raises the knee load; a foot part does not move
    exo = (Attachment(segment="thigh", mass=3.0, position=0.0), Attachment(segment="foot", mass=5.0, position=0.0))
    heavier = run(study(task.model_copy(update={"timing": TimingConfig(duration_factors=(), n_samples=11)}), exo=exo))
    assert heavier.summary["peak_knee_Nm"] > s["peak_knee_Nm"]
    # balance: cog holds the whole-body COG instead (Eq. 5), whatever the crutch force
    cog = run(study(task.model_copy(update={"balance": "cog",
                                            "timing": TimingConfig(duration_factors=(), n_samples=11)})))
    m = sit_to_stand_motion(model, FULL.simplified, T, 0.08, balance="cog")
    np.testing.assert_allclose(cog.profile["ankle_rad"], m.q[:, 0], atol=1e-12)
    tau = torques_per_leg(joint_torques(model, m.q, m.qd, m.qdd, 0.15 * 60 * 9.81))
    assert cog.summary["peak_knee_Nm"] == pytest.approx(np.abs(tau[:, 1]).max(), rel=1e-12)


def test_stand_to_sit_and_infeasible_cases_are_reported():
    task = SitToStandTask(kind="sit_to_stand", direction="stand_to_sit", n_samples=161)
    res = run(study(task, mass=110.0))
    assert res.summary["topp_status"] == "infeasible" and "cannot hold" in res.summary["topp_reason"]
    assert res.pareto == [] and np.isnan(res.summary["fastest_duration_s"])
    assert res.profile["knee_rad"].iloc[0] < 0.1 < 1.4 < res.profile["knee_rad"].iloc[-1]


def test_squat_task_runs_from_the_seed_squat():
    task = SquatTimingTask(kind="squat_timing", crutch_fraction=0.3,
                           timing=TimingConfig(duration_factors=(2.0,), n_samples=41))
    st = study(task)
    model = pendulum_model(st)
    q = squat_path(model, task)(np.array([0.0, 1.0]))
    np.testing.assert_allclose(q[1], task.end, atol=1e-12)
    np.testing.assert_allclose(q[0, 1:], task.start, atol=1e-12)
    np.testing.assert_allclose(cog_x(model, q[:1]), cog_x(model, q[1:]), atol=1e-9)  # both ends balance
    np.testing.assert_allclose(squat_path(model, task)(np.array([0.0, 1.0]), 1), 0.0, atol=1e-12)
    res = run_squat(st)
    assert res.summary["topp_status"] == "optimal"
    assert {r["source"] for r in res.pareto} == {"toppra", "ipopt", "collocation"}
    # the predictive squat is feasible at the reference 1 s, where the uniformly timed quintic is not
    colloc = next(r for r in res.pareto if r["source"] == "collocation")
    uniform = next(r for r in res.pareto if r["source"] == "ipopt" and r["objective"] == "duration")
    assert res.summary["predictive_status"] == "optimal" and colloc["current_margin"] >= -1e-6
    assert colloc["duration"] == pytest.approx(task.duration)
    assert colloc["duration"] < uniform["duration"]
    with pytest.raises(ValidationError, match="no shape parameters"):
        SquatTimingTask(kind="squat_timing", timing=TimingConfig(shape="free"))
    with pytest.raises(ValidationError, match="11 values"):
        SitToStandTask(kind="sit_to_stand", sigmoid=(1.0, 2.0))
    with pytest.raises(ValidationError, match="holds the whole-body COG"):
        SitToStandTask(kind="sit_to_stand", crutch_fraction=0.2, timing=TimingConfig(shape="free"))
    for ok in ({"balance": "cog"}, {"crutch_fraction": 0.0}):
        SitToStandTask(kind="sit_to_stand", timing=TimingConfig(shape="free"), **{"crutch_fraction": 0.2, **ok})
    with pytest.raises(ValidationError, match="x_cog"):
        SitToStandTask(kind="sit_to_stand", x_cog=0.08)  # renamed x_balance
