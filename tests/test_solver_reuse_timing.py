"""CasADi solvers of timing, co-design and collocation built once per worker and reused (exoopt.optimise.reuse).

Tolerance: none, results are compared with ``==`` (NaN equal to NaN). A reused
solver and a fresh one run the same compiled graph from the same start point,
bounds and parameters, and Ipopt keeps nothing between solves (no warm start:
``warm_start_init_point`` is off, so ``lam_x0``/``lam_g0`` are not read). A
stale solver (a key missing a number built into the graph) would give
different numbers, so every "must rebuild" case also checks that its result
differs from the case it must not reuse.
"""

import dataclasses

import numpy as np
import pytest

from exoopt.actuators.geared_motor import GearedMotor
from exoopt.anthropometry import Subject
from exoopt.dynamics.sit_to_stand import JOINTS, cog_x, crutch_force, from_subject
from exoopt.dynamics.tree import PointForce
from exoopt.motion.balance import ankle_for_cog
from exoopt.motion.sigmoid import SEED001_REPRESENTATIVE
from exoopt.motion.sit_to_stand import sit_to_stand_motion
from exoopt.optimise import reuse
from exoopt.optimise.codesign import CodesignProblem, codesign_front
from exoopt.optimise.collocation import predictive_motion
from exoopt.optimise.drives import Drive
from exoopt.optimise.timing import MotionFamily, TimingProblem, scaled_path, sit_to_stand_family, timing_front
from exoopt.optimise.topp import FunctionPath

PARAMS = SEED001_REPRESENTATIVE.simplified
WINDOW, X_BALANCE = 3.2, 0.08


def model(mass=60.0):
    return from_subject(Subject(1.78, mass, "male"))


def path(m, crutch):
    """Sit-to-stand holding the feet's centre of pressure: the path itself changes with the crutch force."""
    def evaluate(s):
        motion = sit_to_stand_motion(m, PARAMS, s, X_BALANCE, crutch, "cop")
        return motion.q, motion.qd, motion.qdd
    return FunctionPath(evaluate, (0.0, WINDOW), JOINTS)


def drives(current_limit=8.0, **motor):
    m = GearedMotor(current_limit=current_limit, **motor)
    return [Drive("knee", m, count=2), Drive("hip", m, count=2)]


def timing(mass=60.0, crutch=100.0, current_limit=8.0, **motor) -> list[dict]:
    m = model(mass)
    problem = TimingProblem(m.tree(), scaled_path(path(m, crutch)), drives(current_limit, **motor),
                            [crutch_force(m, crutch)], n_samples=41, duration_bounds=(0.3, 8.0))
    return timing_front(problem, (1.5, 3.0))


def fresh(run, *args, **kwargs):
    """``run`` on an empty cache: everything it uses is built for it."""
    reuse.clear()
    return run(*args, **kwargs)


def built(kind: str) -> int:
    return reuse.build_counts().get(kind, 0)


def test_timing_cases_differing_in_crutch_force_and_current_limit_build_once_and_match_fresh_builds():
    """A, B, A again on one solver per objective; each equals its fresh build; A is deterministic."""
    reuse.clear()
    a = timing(crutch=100.0, current_limit=8.0)
    assert reuse.build_counts() == {"casadi timing": 2}  # duration, energy
    b = timing(crutch=200.0, current_limit=14.4)
    a_again = timing(crutch=100.0, current_limit=8.0)
    assert reuse.build_counts() == {"casadi timing": 2}
    assert a != b  # the parameters and bounds took effect
    np.testing.assert_equal(a_again, a)
    np.testing.assert_equal(b, fresh(timing, crutch=200.0, current_limit=14.4))
    np.testing.assert_equal(a, fresh(timing, crutch=100.0, current_limit=8.0))


@pytest.mark.parametrize("change", [{"mass": 62.0}, {"resistance": 0.3}, {"rotor_inertia": 1e-5}])
def test_timing_problems_differing_in_a_built_in_number_do_not_share_a_solver(change):
    """Subject mass (tree), motor constants (drive signals) are in the graph: rebuilt, equal to a fresh build.

    The duration is free: at a fixed one the design would not depend on the
    solver (the metrics are re-evaluated with numpy), hiding a stale solver.
    """
    def solve(**kw):
        m = model(kw.pop("mass", 60.0))
        problem = TimingProblem(m.tree(), scaled_path(path(m, 100.0)), drives(**kw), [crutch_force(m, 100.0)],
                                n_samples=41, duration_bounds=(0.3, 8.0))
        return dataclasses.replace(problem.solve("energy"), solve_seconds=0.0)
    reuse.clear()
    base = solve()
    changed = solve(**change)
    assert built("casadi timing") == 2
    assert changed != base
    assert changed == fresh(solve, **change)


def test_shape_family_is_keyed_by_what_it_builds_in_and_reuses_across_bounds():
    m = model()

    def solve(**kw):
        family = sit_to_stand_family(m, PARAMS, WINDOW, **{"x_cog": X_BALANCE, **kw})
        problem = TimingProblem(m.tree(), family, drives(), n_samples=31, duration_bounds=(0.3, 8.0))
        return dataclasses.replace(problem.solve("energy", duration=2.0), solve_seconds=0.0)
    reuse.clear()
    base = solve()
    narrow = solve(steepness_bounds=(0.9, 1.1))  # bounds only: same solver
    assert built("casadi timing") == 1
    assert narrow == fresh(solve, steepness_bounds=(0.9, 1.1)) != base
    reuse.clear()
    base = solve()
    moved = solve(x_cog=0.06)  # built into the ankle motion: a new solver
    assert built("casadi timing") == 2
    assert moved == fresh(solve, x_cog=0.06) != base


def test_family_without_structure_is_keyed_by_identity_and_forces_must_be_constant():
    m = model()
    families = [scaled_path(path(m, crutch)) for crutch in (0.0, 100.0)]
    reuse.clear()
    for f in families:  # the same callables and data, but no structure: keyed by the family object
        bare = MotionFamily(f.names, f.evaluate, samples=f.samples)
        TimingProblem(m.tree(), bare, drives(), n_samples=21).solve("duration")
    assert built("casadi timing") == 2
    varying = PointForce(2, (0.0, m.crutch_lever), fy=np.full(21, 100.0))
    with pytest.raises(ValueError, match="constant components"):
        TimingProblem(m.tree(), families[0], drives(), [varying], n_samples=21)


def squat(mass=60.0, crutch=0.0, current_limit=14.4, duration=1.5):
    m = model(mass)
    end = np.array([0.0, 0.0, 0.279])
    x_end = float(cog_x(m, end[None])[0])
    start = np.array([ankle_for_cog(m, np.array([1.75]), np.array([1.4]), x_end)[0], 1.75, 1.4])
    d3 = [Drive(j, GearedMotor(current_limit=current_limit), count=2) for j in JOINTS]
    res = predictive_motion(m.tree(), d3, start, end, duration, 20, [crutch_force(m, crutch)], "torque_squared",
                            {"ankle": (-0.35, 0.9), "knee": (0.0, 2.1), "hip": (-0.3, 1.8)},
                            (x_end - 0.1, x_end + 0.1))
    return dataclasses.replace(res, solve_seconds=0.0)


def test_collocation_reuses_across_crutch_force_current_limit_and_duration_and_rebuilds_for_the_mass():
    reuse.clear()
    a = squat(crutch=0.0, current_limit=14.4)
    b = squat(crutch=0.3 * 60.0 * 9.81, current_limit=8.0, duration=1.2)
    a_again = squat(crutch=0.0, current_limit=14.4)
    assert reuse.build_counts() == {"casadi collocation": 1}
    assert a.objective != b.objective
    np.testing.assert_equal(dataclasses.asdict(a_again), dataclasses.asdict(a))
    np.testing.assert_equal(dataclasses.asdict(b),
                            dataclasses.asdict(fresh(squat, crutch=0.3 * 60.0 * 9.81, current_limit=8.0,
                                                     duration=1.2)))
    reuse.clear()
    squat()
    heavier = squat(mass=62.0)
    assert built("casadi collocation") == 2
    np.testing.assert_equal(dataclasses.asdict(heavier), dataclasses.asdict(fresh(squat, mass=62.0)))


def codesign(mass=60.0, crutch=100.0, max_deflection=0.9, current_limit=8.0, **motor) -> list[dict]:
    m = model(mass)
    problem = CodesignProblem(m.tree(), path(m, crutch), drives(current_limit, **motor),
                              forces=[crutch_force(m, crutch)], n_samples=31, duration_bounds=(0.3, 8.0),
                              max_deflection=max_deflection)
    return codesign_front(problem, (1.0, 2.0), n_starts=2)


def test_codesign_cases_differing_in_model_path_and_limits_build_once_and_match_fresh_builds():
    """The tree, path and forces enter only through parameters: one Opti per objective and spring setting."""
    reuse.clear()
    a = codesign()
    builds = reuse.build_counts()
    assert builds == {"casadi codesign": 3}  # duration rigid, energy rigid, energy free
    b = codesign(mass=62.0, crutch=150.0, max_deflection=1.1, current_limit=9.0)
    a_again = codesign()
    assert reuse.build_counts() == builds
    assert a != b
    np.testing.assert_equal(a_again, a)
    np.testing.assert_equal(b, fresh(codesign, mass=62.0, crutch=150.0, max_deflection=1.1, current_limit=9.0))
    np.testing.assert_equal(a, fresh(codesign))
    reuse.clear()
    base = codesign()
    lossy = codesign(resistance=0.35)  # built into the electrical power: new Opti problems
    assert built("casadi codesign") == 6
    assert lossy != base
    np.testing.assert_equal(lossy, fresh(codesign, resistance=0.35))
