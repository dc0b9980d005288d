"""Timing: TOPP-RA through the shared dynamics, and timing as an Ipopt design variable.

Tolerances
----------
* TOPP-RA enforces its limits at the 100 gridpoints (interpolation scheme:
  both ends of every stage); between them the constant-``sdd`` motion drifts
  by O(stage length^2). Measured on these paths: <= 0.5 % over a limit when
  resampled with 3000 samples; the tests allow 1 %.
* The pendulum optimum: Ipopt (tol 1e-9) on a 401-sample trapezoidal rule,
  whose error is O(h^2) ~ 1e-6 of the integrals; T* is asserted to 1e-4.
"""

import math
import types

import numpy as np
import pytest
from scipy.integrate import quad

from exoopt.actuators.geared_motor import GearedMotor
from exoopt.actuators.parallel_spring import ParallelSpring, motor_torque
from exoopt.anthropometry import Subject
from exoopt.dynamics.sit_to_stand import JOINTS, crutch_force, from_subject, joint_torques
from exoopt.dynamics.tree import Body, PlanarTree
from exoopt.motion.sigmoid import SEED001_REPRESENTATIVE
from exoopt.motion.sit_to_stand import sit_to_stand_motion
from exoopt.optimise import status as st
from exoopt.optimise.drives import Drive, limit_utilisation, motion_metrics
from exoopt.optimise.timing import TimingProblem, flag_pareto, scaled_path, sit_to_stand_family, timing_front
from exoopt.optimise.topp import FunctionPath, time_optimal

# time_optimal verifies its result on 2000 samples; these checks resample at 3000, where the maximum
# of a smooth signal can differ by O((T/2000)^2), ~1e-7 relative
DISCRETISATION = 1e-6
MASS = 62.0
MODEL = from_subject(Subject(1.78, MASS, "male"))
PARAMS = SEED001_REPRESENTATIVE.simplified
WINDOW, X_COG = 3.2, 0.08


def sts_path(model=MODEL):
    def evaluate(s):
        m = sit_to_stand_motion(model, PARAMS, s, X_COG)
        return m.q, m.qd, m.qdd
    return FunctionPath(evaluate, (0.0, WINDOW), JOINTS)


def drives(motor=GearedMotor(), hip_spring=None):
    return [Drive("knee", motor, count=2), Drive("hip", motor, hip_spring, count=2)]


def test_toppra_motion_respects_every_limit_when_resampled_through_the_dynamics():
    """Current (spring and rotor inertia included), speed and acceleration, checked independently."""
    motor = GearedMotor(rotor_inertia=2e-5)  # n^2 J = 0.05 kg m^2 at the joint
    spring = ParallelSpring(30.8, 0.5)
    crutch = 0.15 * MASS * 9.81
    acc = {"knee": 12.0}
    res = time_optimal(MODEL.tree(), sts_path(), drives(motor, spring), [crutch_force(MODEL, crutch)], 100, acc)
    assert res.status == st.OPTIMAL and 0.3 < res.duration < WINDOW
    m = res.motion(3000)
    np.testing.assert_allclose(m.q[[0, -1]], sts_path()(np.array([0.0, WINDOW])), atol=1e-12)
    tau = joint_torques(MODEL, m.q, m.qd, m.qdd, crutch) / 2  # per leg
    util = {}
    for k, joint, spr in ((1, "knee", None), (2, "hip", spring)):
        current = motor.current(motor_torque(tau[:, k], m.q[:, k], spr), m.qd[:, k], m.qdd[:, k])
        util[f"current:{joint}"] = np.max(np.abs(current)) / motor.current_limit
        util[f"speed:{joint}"] = np.max(np.abs(m.qd[:, k])) / motor.speed_limit
    util["acceleration:knee"] = np.max(np.abs(m.qdd[:, 1])) / acc["knee"]
    assert max(util.values()) <= 1 + DISCRETISATION, util
    # time-optimal: something binds, and the reported binding matches the dynamics check
    assert max(util.values()) >= 0.99
    assert set(res.binding) <= set(util)
    for name, value in limit_utilisation(MODEL.tree(), m, drives(motor, spring), [crutch_force(MODEL, crutch)],
                                         acc).items():
        assert np.max(value) == pytest.approx(util[name], rel=1e-9)


def test_toppra_with_viscous_friction_stays_feasible():
    """The friction torque b*qd is bounded conservatively: the resampled current stays within the limit."""
    motor = GearedMotor(viscous_friction=1.6)
    res = time_optimal(MODEL.tree(), sts_path(), drives(motor), [crutch_force(MODEL, 0.15 * MASS * 9.81)], 100)
    assert res.status == st.OPTIMAL
    util = limit_utilisation(MODEL.tree(), res.motion(3000), drives(motor), [crutch_force(MODEL, 0.15 * MASS * 9.81)])
    assert max(np.max(u) for u in util.values()) <= 1 + DISCRETISATION
    frictionless = time_optimal(MODEL.tree(), sts_path(), drives(), [crutch_force(MODEL, 0.15 * MASS * 9.81)], 100)
    assert res.duration > frictionless.duration


def test_vectorised_torque_constraint_equals_toppras_joint_torque_constraint():
    """Same limits through toppra's own per-point JointTorqueConstraint: same parametrisation."""
    import toppra
    import toppra.constraint as tc

    tree, path, force = MODEL.tree(), sts_path(), [crutch_force(MODEL, 100.0)]
    ours = time_optimal(tree, path, drives(), force, 60, verify=False)  # the same single TOPP-RA pass
    lim = GearedMotor().max_joint_torque
    from exoopt.dynamics.numeric import inverse_dynamics_samples

    def inv_dyn(q, qd, qdd):  # per-leg torques of the lumped model
        return inverse_dynamics_samples(tree, q[None], qd[None], qdd[None], force)[0] / 2
    vlim = np.array([[-np.inf, np.inf], [-4.4, 4.4], [-4.4, 4.4]])
    tlim = np.array([[-np.inf, np.inf], [-lim, lim], [-lim, lim]])
    constraints = [tc.JointVelocityConstraint(vlim),
                   tc.JointTorqueConstraint(inv_dyn, tlim, np.zeros(3), tc.DiscretizationType.Interpolation)]
    algo = toppra.algorithm.TOPPRA(constraints, path, gridpoints=ours.gridpoints, solver_wrapper="seidel")
    _, sd, _ = algo.compute_parameterization(0.0, 0.0)
    np.testing.assert_allclose(ours.sd, sd, rtol=1e-7, atol=1e-9)


def test_toppra_reports_a_posture_the_drives_cannot_hold():
    heavy = from_subject(Subject(1.85, 110.0, "male"))
    res = time_optimal(heavy.tree(), sts_path(heavy), drives(), [], 50)
    assert res.status == st.INFEASIBLE and math.isinf(res.duration)
    assert "cannot hold the posture" in res.reason and "'knee'" in res.reason
    with pytest.raises(ValueError, match="no time-optimal motion"):
        res.motion()


def test_flag_pareto_ignores_failed_rows_and_keeps_ties():
    def row(status, *values):
        return {"status": status, **dict(zip(("duration", "energy", "peak_torque"), values))}
    rows = [row("optimal", 1.0, 5.0, 3.0), row("optimal", 1.0, 5.0, 3.0),  # tie: neither dominates
            row("optimal_inaccurate", 2.0, 5.0, 3.0),                     # dominated
            row("infeasible", 0.0, 0.0, 0.0),                             # failed: dominates nothing
            row("optimal", 2.0, 4.0, 3.0), row("optimal", 1.0, math.nan, 1.0)]
    assert flag_pareto(rows) is rows
    assert [r["pareto"] for r in rows] == [True, True, False, False, True, False]
    assert flag_pareto([]) == []


def test_toppra_is_the_fast_end_of_the_timing_front():
    """Uniform time scaling of the same path cannot beat TOPP-RA; its fastest point sits on a limit."""
    force = [crutch_force(MODEL, 0.15 * MASS * 9.81)]
    topp = time_optimal(MODEL.tree(), sts_path(), drives(), force, 100)
    problem = TimingProblem(MODEL.tree(), scaled_path(sts_path()), drives(), force, n_samples=81,
                            duration_bounds=(0.3, 8.0))
    rows = timing_front(problem, (1.5, 3.0), fast_end=topp)
    fast = next(r for r in rows if r["source"] == "toppra")
    uniform = next(r for r in rows if r["source"] == "ipopt" and r["objective"] == "duration")
    assert st.is_success(uniform["status"])
    assert fast["duration"] < uniform["duration"]
    assert min(uniform["current_margin"], uniform["speed_margin"]) == pytest.approx(0.0, abs=1e-4)
    assert fast["pareto"] and all(r["pareto"] for r in rows if r["objective"] == "energy")
    # slow motions pay holding losses: energy rises with duration beyond the energy optimum
    energy = sorted((r["duration"], r["energy"]) for r in rows if r["objective"] == "energy")
    assert energy[-1][1] > energy[0][1]


def test_free_shape_keeps_the_end_postures_and_can_only_help():
    force = [crutch_force(MODEL, 0.15 * MASS * 9.81)]
    family = sit_to_stand_family(MODEL, PARAMS, WINDOW, X_COG)
    problem = TimingProblem(MODEL.tree(), family, drives(), force, n_samples=61, duration_bounds=(0.3, 8.0))
    fixed = problem.solve("energy", duration=2.0, free_shape=False)
    free = problem.solve("energy", duration=2.0)
    assert st.is_success(fixed.status) and st.is_success(free.status)
    assert free.metrics["energy"] <= fixed.metrics["energy"] + 1e-6
    for theta in (fixed.theta, free.theta):
        m = family.motion(problem.u, 2.0, list(theta.values()))
        np.testing.assert_allclose(m.q[[0, -1], 1:], [[PARAMS.p0 + PARAMS.p1, PARAMS.p4 + PARAMS.p8],
                                                      [PARAMS.p0, PARAMS.p4]], atol=1e-12)


def pendulum(mass=2.0, length=0.4):
    return PlanarTree((Body("pendulum", -1, mass, (0.0, -length)),))


def test_pendulum_energy_optimal_duration_matches_the_analytic_optimum():
    """1-DOF pendulum, rest to rest along q = q0 + D f(t/T), f the quintic smoothstep.

    tau = J D f''/T^2 + m g l sin q, i = tau / (n K), P = R i^2 + qd tau. With
    recuperation the back-EMF term integrates to the potential energy change
    (rest to rest), so
        E(T) = dV + R/(nK)^2 (A/T^3 + B/T + C T),
        A = J^2 D^2 int f''^2, B = 2 J D m g l int f'' sin q, C = (m g l)^2 int sin^2 q,
    and dE/dT = 0 gives C T^4 - B T^2 - 3A = 0: T*^2 = (B + sqrt(B^2 + 12 A C)) / (2 C).
    """
    mass, length, q0, dq = 2.0, 0.4, 0.0, 1.2
    motor = GearedMotor()
    J, mgl = mass * length**2, mass * 9.81 * length

    def f(u):
        return 10 * u**3 - 15 * u**4 + 6 * u**5

    def f2(u):
        return 60 * u - 180 * u**2 + 120 * u**3

    def qf(u):
        return q0 + dq * f(u)
    A = J**2 * dq**2 * quad(lambda u: f2(u) ** 2, 0, 1, epsabs=1e-13)[0]
    B = 2 * J * dq * mgl * quad(lambda u: f2(u) * np.sin(qf(u)), 0, 1, epsabs=1e-13)[0]
    C = mgl**2 * quad(lambda u: np.sin(qf(u)) ** 2, 0, 1, epsabs=1e-13)[0]
    t_star = math.sqrt((B + math.sqrt(B**2 + 12 * A * C)) / (2 * C))
    k = motor.resistance / motor.torque_per_current**2
    e_star = mgl * (math.cos(q0) - math.cos(q0 + dq)) + k * (A / t_star**3 + B / t_star + C * t_star)

    def evaluate(s):
        s = np.asarray(s)
        q = q0 + dq * f(s)
        qs = dq * (30 * s**2 - 60 * s**3 + 30 * s**4)
        return q[:, None], qs[:, None], (dq * f2(s))[:, None]
    tree = pendulum(mass, length)
    problem = TimingProblem(tree, scaled_path(FunctionPath(evaluate, (0.0, 1.0), ("pendulum",))),
                            [Drive("pendulum", motor)], n_samples=401, duration_bounds=(0.05, 20.0),
                            recuperation=True)
    best = problem.solve("energy")
    assert best.status == st.OPTIMAL
    assert best.duration == pytest.approx(t_star, rel=1e-4)
    assert best.metrics["energy"] == pytest.approx(e_star, rel=1e-5)
    # an interior optimum: both faster and slower cost more
    assert problem.evaluate(0.7 * t_star)["energy"] > e_star < problem.evaluate(1.4 * t_star)["energy"]


def test_timing_inputs_are_checked():
    tree, motor = pendulum(), GearedMotor()
    with pytest.raises(ValueError, match="count"):
        Drive("pendulum", motor, count=0)
    with pytest.raises(ValueError, match="one Drive per joint"):
        time_optimal(MODEL.tree(), sts_path(), [Drive("knee", motor), Drive("knee", motor)])
    with pytest.raises(ValueError, match="no body 'elbow'"):
        time_optimal(MODEL.tree(), sts_path(), [Drive("elbow", motor)])
    path = FunctionPath(lambda s: (s[:, None], np.ones((len(s), 1)), np.zeros((len(s), 1))), (0, 1), ("pendulum",))
    problem = TimingProblem(tree, scaled_path(path), [Drive("pendulum", motor)], n_samples=11)
    with pytest.raises(ValueError, match="objective must be one of"):
        problem.solve("speed")
    with pytest.raises(ValueError, match="eps keys"):
        problem.solve("energy", eps={"energy": 1.0})
    with pytest.raises(ValueError, match="outside duration_bounds"):
        problem.solve("energy", duration=100.0)
    with pytest.raises(ValueError, match="viscous friction needs a finite speed limit"):
        time_optimal(tree, path, [Drive("pendulum", GearedMotor(viscous_friction=1.0, speed_limit=math.inf))])


def test_motion_metrics_energy_is_work_plus_copper_losses():
    """Recuperating energy = mechanical work of the drives + R i^2 (independent bookkeeping)."""
    path = sts_path()
    m = scaled_path(path).motion(np.linspace(0, 1, 801), 2.0)
    d = drives()
    force = [crutch_force(MODEL, 100.0)]
    metrics = motion_metrics(MODEL.tree(), m, d, force, recuperation=True)
    tau = joint_torques(MODEL, m.q, m.qd, m.qdd, 100.0)
    w = np.full(len(m.t), m.t[1] - m.t[0])
    w[[0, -1]] /= 2
    motor = GearedMotor()
    current = tau[:, 1:] / 2 / motor.torque_per_current
    expected = np.sum(w[:, None] * (tau[:, 1:] * m.qd[:, 1:] + 2 * motor.resistance * current**2))
    assert metrics["energy"] == pytest.approx(expected, rel=1e-12)
    assert types.SimpleNamespace(**metrics).duration == pytest.approx(2.0)


def test_predictive_squat_by_collocation_converges_under_mesh_refinement():
    """3-joint squat-to-stand, trapezoidal collocation: constraints hold, refining 50 -> 100 changes < 1 %."""
    from exoopt.dynamics.sit_to_stand import cog_x
    from exoopt.motion.balance import ankle_for_cog
    from exoopt.optimise.collocation import predictive_motion

    model = from_subject(Subject(1.75, 60.0, "male"))
    end = np.array([0.0, 0.0, 0.279])
    x_end = cog_x(model, end[None])[0]
    start = np.array([ankle_for_cog(model, np.array([1.75]), np.array([1.4]), x_end)[0], 1.75, 1.4])
    d3 = [Drive(j, GearedMotor(), count=2) for j in JOINTS]
    force = [crutch_force(model, 0.3 * 60.0 * 9.81)]
    bounds = {"ankle": (-0.3, 1.0), "knee": (0.0, 2.1), "hip": (-0.3, 1.8)}
    cog = (x_end - 0.1, x_end + 0.1)
    coarse = predictive_motion(model.tree(), d3, start, end, 1.5, 50, force, "torque_squared", bounds, cog)
    fine = predictive_motion(model.tree(), d3, start, end, 1.5, 100, force, "torque_squared", bounds, cog)
    assert coarse.status == fine.status == st.OPTIMAL
    assert abs(fine.objective / coarse.objective - 1) < 0.01
    m = coarse.motion
    np.testing.assert_allclose(m.q[[0, -1]], [start, end], atol=1e-9)
    np.testing.assert_allclose(m.qd[[0, -1]], 0.0, atol=1e-9)
    h = m.t[1] - m.t[0]
    np.testing.assert_allclose(np.diff(m.q, axis=0), h / 2 * (m.qd[1:] + m.qd[:-1]), atol=1e-7)
    np.testing.assert_allclose(np.diff(m.qd, axis=0), h / 2 * (m.qdd[1:] + m.qdd[:-1]), atol=1e-7)
    x = cog_x(model, m.q)
    assert np.all((x >= cog[0] - 1e-7) & (x <= cog[1] + 1e-7))
    util = limit_utilisation(model.tree(), m, d3, force)
    assert max(np.max(u) for u in util.values()) <= 1 + 1e-6
    # Ipopt relaxes bounds by bound_relax_factor = 1e-8 (relative, at least 1e-8 absolute)
    assert all(lo - 2e-8 <= v <= hi + 2e-8 for j, (lo, hi) in bounds.items() for v in m.q[:, JOINTS.index(j)])
    # the optimum beats the quintic guess it starts from
    from exoopt.motion.quintic import quintic_motion
    guess = quintic_motion(dict(zip(JOINTS, start)), dict(zip(JOINTS, end)), 1.5, 51)
    tau = joint_torques(model, guess.q, guess.qd, guess.qdd, 0.3 * 60.0 * 9.81) / 2
    w = np.full(51, h)
    w[[0, -1]] /= 2
    assert coarse.objective < 2 * np.sum(w[:, None] * tau**2)
