"""Co-design of parallel springs and movement duration (exoopt.optimise.codesign).

Tolerances: Ipopt tol 1e-9 on the same trapezoidal rule as TimingProblem, so the rigid optimum
matches it to ~1e-6 relative; the constraints hold at the N samples, and between them (resampled at
3000) the smooth signals may drift by O(h^2): 1 % allowed, as for TOPP-RA in test_timing.
"""

import numpy as np
import pytest
from test_timing import MASS, MODEL, drives, pendulum, sts_path

from exoopt.actuators.geared_motor import GearedMotor
from exoopt.dynamics.numeric import inverse_dynamics_samples
from exoopt.dynamics.sit_to_stand import crutch_force
from exoopt.dynamics.tree import Body, PlanarTree
from exoopt.optimise import status as st
from exoopt.optimise.codesign import CodesignProblem, codesign_front, spring_gain
from exoopt.optimise.drives import Drive, limit_utilisation
from exoopt.optimise.timing import TimingProblem, scaled_path
from exoopt.optimise.topp import FunctionPath

FORCE = [crutch_force(MODEL, 0.15 * MASS * 9.81)]
BOUNDS = (0.3, 8.0)


def sts_problem(n=41, d_max=0.9, **kw):
    return CodesignProblem(MODEL.tree(), sts_path(), drives(), forces=FORCE, n_samples=n, duration_bounds=BOUNDS,
                           max_deflection=d_max, **kw)


def test_rigid_codesign_equals_the_timing_problems_energy_optimum():
    rigid = sts_problem().solve("energy", springs_free=False)
    timing = TimingProblem(MODEL.tree(), scaled_path(sts_path()), drives(), FORCE, n_samples=41,
                           duration_bounds=BOUNDS).solve("energy")
    assert rigid.status == timing.status == st.OPTIMAL
    assert rigid.springs == {"knee": None, "hip": None}
    assert rigid.duration == pytest.approx(timing.duration, rel=1e-5)
    assert rigid.metrics["energy"] == pytest.approx(timing.metrics["energy"], rel=1e-7)


def test_free_springs_never_cost_more_and_the_front_shows_the_gain():
    problem = sts_problem()
    rows = codesign_front(problem, (1.0, 2.0), n_starts=3)
    assert all(st.is_success(r["status"]) for r in rows)
    gain = spring_gain(rows)
    assert len(gain) == 2
    assert np.all(gain["energy_spring"] <= gain["energy_rigid"] * (1 + 1e-7))
    assert np.all(gain["saving"] > 0.2)  # the seed sit-to-stand: springs save a third of the energy
    free_T = {r["springs"]: r["energy"] for r in rows if "free duration" in r["objective"]}
    assert free_T["free"] <= free_T["none"] * (1 + 1e-7)
    # deflection limit: balance point within d_max of every sample of the path
    for r in rows:
        for j, col in (("knee", 1), ("hip", 2)):
            if r[f"k_{j}"] > 0:
                assert np.max(np.abs(problem.q[:, col] - r[f"phi0_{j}"])) <= 0.9 + 1e-6


def test_springs_that_cannot_span_the_motion_are_switched_off():
    """Seed 001's 0.7 rad deflection cannot span the knee's 1.45 rad swing: k = 0 is the only choice."""
    problem = sts_problem(d_max=0.7, sprung=("knee",))
    assert np.ptp(problem.q[:, 1]) > 1.4
    d = problem.solve("energy", duration=2.0, n_starts=2)
    assert st.is_success(d.status) and d.rates["knee"] == pytest.approx(0.0, abs=1e-6)


def test_inverted_pendulum_spring_is_the_exact_quadratic_optimum_and_cancels_linearised_gravity():
    """1 DOF, fixed slow duration, recuperation: E(k, s) = sum w (alpha tau_d^2 + qd tau_d) with
    tau_d = tau + k q - s is quadratic, so the optimum solves a 2x2 linear system. For a small swing
    q = A sin(w t) about upright, tau = J qdd - m g l sin q ~ -(m g l + J w^2) q: the spring cancels the
    linearised gravity torque plus the inertia at the swing's frequency, with phi0 = 0."""
    mass, length, amp, T, n = 2.0, 0.4, 0.15, 4.0, 201
    tree = PlanarTree((Body("pendulum", -1, mass, (0.0, length)),))  # COM above the joint: unstable

    def evaluate(s):
        s = np.asarray(s)
        return ((amp * np.sin(2 * np.pi * s))[:, None], (2 * np.pi * amp * np.cos(2 * np.pi * s))[:, None],
                (-(2 * np.pi) ** 2 * amp * np.sin(2 * np.pi * s))[:, None])
    path = FunctionPath(evaluate, (0.0, 1.0), ("pendulum",))
    motor = GearedMotor()
    problem = CodesignProblem(tree, path, [Drive("pendulum", motor)], sprung=("pendulum",), n_samples=n,
                              duration_bounds=(0.5, 10.0), rate_bounds=(0.0, 100.0), max_deflection=2.0,
                              recuperation=True)
    best = problem.solve("energy", duration=T, n_starts=2)
    assert best.status == st.OPTIMAL
    m = scaled_path(path).motion(problem.u, T)
    tau = inverse_dynamics_samples(tree, m.q, m.qd, m.qdd)[:, 0]
    q, qd = m.q[:, 0], m.qd[:, 0]
    w = T * problem.w_u
    alpha = motor.resistance / motor.torque_per_current**2
    basis = np.column_stack([q, -np.ones(n)])  # d tau_d / d (k, s)
    lhs = 2 * alpha * basis.T @ (w[:, None] * basis)
    rhs = -basis.T @ (w * (2 * alpha * tau + qd))
    k_ref, s_ref = np.linalg.solve(lhs, rhs)
    assert best.rates["pendulum"] == pytest.approx(k_ref, rel=1e-6)
    assert best.preloads["pendulum"] == pytest.approx(s_ref, abs=1e-6 * k_ref)
    omega = 2 * np.pi / T
    assert k_ref == pytest.approx(mass * 9.81 * length + mass * length**2 * omega**2, rel=0.01)
    assert abs(s_ref) < 1e-6 * k_ref


def test_limits_hold_when_the_fast_sprung_optimum_is_resampled():
    problem = sts_problem(n=61)
    fastest = problem.solve("duration", n_starts=3)
    rigid = problem.solve("duration", springs_free=False)
    assert st.is_success(fastest.status) and fastest.duration <= rigid.duration * (1 + 1e-6)
    best = problem.solve("peak_torque", duration=fastest.duration * 1.05, n_starts=3)
    assert st.is_success(best.status)
    motion = scaled_path(sts_path()).motion(np.linspace(0, 1, 3000), best.duration)
    util = limit_utilisation(MODEL.tree(), motion, problem.drives_with(best.springs), FORCE)
    assert max(np.max(u) for u in util.values()) <= 1.01
    for j, col in (("knee", 1), ("hip", 2)):
        spring = best.springs[j]
        if spring is not None:
            assert np.max(np.abs(spring.deflection(motion.q[:, col]))) <= spring.max_deflection * 1.01
    assert best.metrics == pytest.approx(problem.evaluate(best.duration, best.springs))


def test_codesign_inputs_are_checked():
    tree = pendulum()
    path = FunctionPath(lambda s: (s[:, None], np.ones((len(s), 1)), np.zeros((len(s), 1))), (0, 1), ("pendulum",))
    d = [Drive("pendulum", GearedMotor())]
    with pytest.raises(ValueError, match="sprung joints"):
        CodesignProblem(tree, path, d, sprung=("knee",))
    with pytest.raises(ValueError, match="rate_bounds"):
        CodesignProblem(tree, path, d, sprung=("pendulum",), rate_bounds=(5.0, 1.0))
    problem = CodesignProblem(tree, path, d, sprung=("pendulum",), n_samples=11)
    with pytest.raises(ValueError, match="objective must be one of"):
        problem.solve("rms_power")
    with pytest.raises(ValueError, match="outside duration_bounds"):
        problem.solve(duration=100.0)


def test_sit_to_stand_codesign_section_is_strict_and_unlisted_when_default():
    """task.codesign: disabled by default and then not serialised (existing configs keep their hash)."""
    from pydantic import ValidationError

    from exoopt.study.tasks.sit_to_stand import CodesignConfig, SitToStandTask

    task = SitToStandTask(kind="sit_to_stand")
    assert task.codesign == CodesignConfig() and not task.codesign.enabled
    assert "codesign" not in task.model_dump() and "codesign" not in task.model_dump_json()
    on = SitToStandTask(kind="sit_to_stand", codesign={"enabled": True, "max_deflection": 0.9})
    assert on.model_dump()["codesign"]["max_deflection"] == 0.9
    assert SitToStandTask.model_validate(on.model_dump()) == on
    for bad in ({"enabled": True, "typo": 1}, {"duration_factors": [0.5]}, {"objective": "duration"},
                {"max_deflection": 0.0}, {"n_starts": 0}):
        with pytest.raises(ValidationError):
            SitToStandTask(kind="sit_to_stand", codesign=bad)


def test_sit_to_stand_task_adds_the_codesign_rows_and_summary(tmp_path):
    """A small enabled case: rows per duration for both spring sets, summary = best of each set."""
    from exoopt.study.config import Study
    from exoopt.study.tasks.sit_to_stand import run

    study = Study.model_validate({
        "study": "cd", "seed": 3, "subject": {"height": 1.78, "mass": MASS, "sex": "male"},
        "task": {"kind": "sit_to_stand", "crutch_fraction": 0.15, "n_samples": 61, "topp_gridpoints": 40,
                 "timing": {"duration_factors": [1.5], "n_eps": 2, "n_samples": 41},
                 "codesign": {"enabled": True, "max_deflection": 0.9, "duration_factors": [1.0, 2.0],
                              "n_starts": 3}}})
    res = run(study)
    rows = [r for r in res.pareto if str(r.get("source", "")).startswith("codesign")]
    assert sorted({r["source"] for r in rows}) == ["codesign free", "codesign none"]
    assert len(rows) == 2 * (2 + 1) and all(st.is_success(r["status"]) for r in rows)
    for r in rows:
        assert {"duration", "energy", "peak_torque", "k_knee", "phi0_knee", "k_hip", "phi0_hip"} <= set(r)
    s = res.summary
    best = {g: min(r["energy"] for r in rows if r["source"] == f"codesign {g}") for g in ("none", "free")}
    assert s["codesign_energy_rigid_J"] == pytest.approx(best["none"])
    assert s["codesign_energy_spring_J"] == pytest.approx(best["free"])
    assert s["codesign_saving_pct"] == pytest.approx(100 * (1 - best["free"] / best["none"]))
    assert s["codesign_saving_pct"] > 20 and s["codesign_knee_rate"] > 0
