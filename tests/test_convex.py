"""Convex spring problems checked against dense (k, phi0) grids and an analytic case.

Every optimum is compared with a brute-force search that evaluates the
objective with the NumPy metrics (exoopt.metrics) on a coarse grid over the
whole admissible box followed by a fine grid around the coarse minimiser.
The solver's design, re-evaluated with the same metrics, must be at least as
good as every feasible grid point (up to VALUE_RTOL), and the grid minimiser
must lie within a few fine cells of it.
"""

import math

import numpy as np
import pytest

from exoopt.actuators.geared_motor import SEED001_DRIVE, GearedMotor
from exoopt.actuators.parallel_spring import SPRING_CATALOGUE
from exoopt.metrics import motor_metrics, quadrature_weights
from exoopt.optimise import nlp, reuse
from exoopt.optimise import status as st
from exoopt.optimise.convex import CONVEX_OBJECTIVES, LoadCase, SpringProblem

from spring_cases import FAST, SLOW, gait, spring_torque_gap, zoomed_grid_minimum

# Solvers stop at ~1e-8 relative (HiGHS, Clarabel, polished OSQP); 1e-6 leaves
# margin for conditioning while still far below the grid resolution effects.
VALUE_RTOL = 1e-6
# Where the minimum is flat (along an active constraint, or in an elongated
# valley) the discrete grid argmin drifts several fine cells from the true
# minimiser, mostly along the flat direction, so closeness of the two designs
# is judged by what matters physically: their spring torques along the
# motions may differ by at most 0.1 N m (about 1 % of the peak joint torque).
SPRING_TORQUE_TOL = 0.1
# Constraint satisfaction of the solver's design, in the constraint's units.
FEAS_TOL = 1e-6

RMS_KEYS = ("rms_torque", "rms_power")




def grid_values(problem, objective, K, PHI0, eps=None):
    """Objective on a grid of designs (2-D arrays K, PHI0), inf where infeasible."""
    return np.array([_grid_row(problem, objective, k, p, eps or {}) for k, p in zip(K, PHI0)])


def _grid_row(problem, objective, k, phi0, eps):
    per_case, feasible = [], np.ones(phi0.shape, dtype=bool)
    for c in problem.cases:
        tau_motor = c.tau_joint + k[:, None] * (c.phi - phi0[:, None])
        m = motor_metrics(tau_motor, c.qd, c.qdd, c.weights, problem.motor)
        per_case.append(m)
        if problem.enforce_current_limit:
            feasible &= m["current_margin"] >= 0
    phi_min, phi_max = problem.phi_range
    deflection = np.maximum(phi_max - phi0, phi0 - phi_min)
    feasible &= (k == 0) | (deflection <= problem.max_deflection)  # k = 0: no spring
    if problem.max_spring_torque is not None:
        feasible &= k * deflection <= problem.max_spring_torque

    def combined(key):
        v = np.stack([m[key] for m in per_case])
        if problem.combine == "worst":
            return v.max(axis=0)
        cw = np.asarray(problem.case_weights)[:, None]
        return np.sqrt((cw * v**2).sum(axis=0)) if key in RMS_KEYS else (cw * v).sum(axis=0)

    for key, bound in eps.items():
        feasible &= combined(key) <= bound
    return np.where(feasible, combined(objective), np.inf)


def grid_minimum(problem, objective, eps=None, rate=None):
    """Zoomed grid search of :func:`grid_values` (see :func:`spring_cases.zoomed_grid_minimum`)."""
    return zoomed_grid_minimum(problem, lambda K, P: grid_values(problem, objective, K, P, eps), rate)


def check_against_grid(problem, design, eps=None, rate=None):
    assert design.status == st.OPTIMAL, design
    metrics = problem.evaluate(design.rate, design.balance_point)
    value = metrics[design.objective]
    # the solver's own objective value agrees with the NumPy metrics
    assert design.value == pytest.approx(value, rel=VALUE_RTOL, abs=VALUE_RTOL)
    for key in ("current_margin", "deflection_margin", "spring_torque_margin"):
        if problem.enforce_current_limit or key != "current_margin":
            assert not metrics[key] < -FEAS_TOL, (key, metrics[key])
    for key, bound in (eps or {}).items():
        assert metrics[key] <= bound * (1 + VALUE_RTOL), key
    f_grid, k_grid, p_grid = grid_minimum(problem, design.objective, eps, rate)
    assert np.isfinite(f_grid), "no feasible grid point"
    assert value <= f_grid + VALUE_RTOL * max(1.0, abs(f_grid))
    assert spring_torque_gap(problem, (design.rate, design.balance_point), (k_grid, p_grid)) <= SPRING_TORQUE_TOL
    return metrics


SCENARIOS = {
    "single": dict(cases=[SLOW]),
    "worst_of_two": dict(cases=[SLOW, FAST], combine="worst"),
    "weighted_two": dict(cases=[SLOW, FAST], combine="weighted", case_weights=(0.3, 0.7)),
}


@pytest.fixture(scope="module", params=list(SCENARIOS))
def scenario_problem(request):
    return SpringProblem(motor=SEED001_DRIVE, **SCENARIOS[request.param])


@pytest.mark.parametrize("objective", CONVEX_OBJECTIVES)
def test_optimum_beats_dense_grid(scenario_problem, objective):
    design = scenario_problem.solve(objective)
    check_against_grid(scenario_problem, design)


@pytest.mark.parametrize("objective", CONVEX_OBJECTIVES)
@pytest.mark.parametrize("element", SPRING_CATALOGUE[:3], ids=lambda e: f"k{e.rate}")
def test_catalogue_rate_best_balance_point_beats_grid(objective, element):
    problem = SpringProblem([SLOW, FAST], SEED001_DRIVE)
    design = problem.best_balance_point(element.rate, objective)
    assert design.rate == element.rate
    check_against_grid(problem, design, rate=element.rate)


@pytest.mark.parametrize("mirror, binding", [(1, "deflection_extension"), (-1, "deflection_flexion")])
def test_deflection_limit_binds_and_mirrors(mirror, binding):
    # With 0.45 rad allowed deflection the RMS-torque spring wants its balance
    # point beyond phi_min + 0.45, so the extension-side limit binds.  The
    # mirrored motion (phi, qd, qdd, tau -> minus themselves) is the same
    # physics reflected: same rate, negated balance point, flexion side binds.
    case = LoadCase(SLOW.t, mirror * SLOW.phi, mirror * SLOW.qd, mirror * SLOW.qdd,
                    mirror * SLOW.tau_joint, SLOW.weights)
    problem = SpringProblem([case], SEED001_DRIVE, max_deflection=0.45)
    design = problem.solve("rms_torque")
    metrics = check_against_grid(problem, design)
    assert metrics["deflection_margin"] == pytest.approx(0.0, abs=FEAS_TOL)
    assert set(design.duals) == {binding}
    reference = SpringProblem([SLOW], SEED001_DRIVE, max_deflection=0.45).solve("rms_torque")
    assert design.rate == pytest.approx(reference.rate, rel=VALUE_RTOL)
    assert design.balance_point == pytest.approx(mirror * reference.balance_point, rel=VALUE_RTOL)


@pytest.mark.parametrize(
    "objective, constrained",
    [
        ("peak_torque", "rms_torque"),
        ("rms_torque", "peak_torque"),
        ("step_energy", "peak_power"),
        ("peak_power", "step_energy"),
    ],
)
@pytest.mark.parametrize("combine", ["worst", "weighted"])
def test_active_epsilon_constraint_beats_grid(objective, constrained, combine):
    problem = SpringProblem([SLOW, FAST], SEED001_DRIVE, combine=combine)
    own = problem.solve(objective)
    best = problem.solve(constrained)
    at_own = problem.evaluate(own.rate, own.balance_point)[constrained]
    eps = {constrained: best.value + 0.5 * (at_own - best.value)}  # halfway: active
    design = problem.solve(objective, eps)
    metrics = check_against_grid(problem, design, eps=eps)
    assert metrics[constrained] == pytest.approx(eps[constrained], rel=1e-5)
    assert any(name.startswith(f"eps_{constrained}") for name in design.duals), design.duals
    assert design.value > own.value  # the bound costs something


def test_active_current_limit_beats_grid_and_is_certified():
    # Unconstrained, the RMS-torque optimum peaks at 1.64 A; the peak-torque
    # optimum needs only 1.44 A.  A 1.55 A limit is feasible and binding.
    motor = GearedMotor(current_limit=1.55, viscous_friction=1.6)
    problem = SpringProblem([SLOW], motor)
    free = SpringProblem([SLOW], motor, enforce_current_limit=False).solve("rms_torque")
    assert problem.evaluate(free.rate, free.balance_point)["current_margin"] < 0
    design = problem.solve("rms_torque")
    metrics = check_against_grid(problem, design)
    assert metrics["current_margin"] == pytest.approx(0.0, abs=1e-6)
    assert any(name.startswith("current_") for name in design.duals), design.duals


def test_spring_torque_limit_is_respected():
    problem = SpringProblem([SLOW], SEED001_DRIVE, max_spring_torque=5.0)
    design = problem.solve("rms_torque")
    metrics = check_against_grid(problem, design)
    assert metrics["spring_torque_margin"] == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("rotor_inertia", [0.0, 1e-4])
def test_pure_inertia_analytic_rms_optimum(rotor_inertia):
    # phi = m + a sin(wt) on a uniform periodic grid; tau_joint = I phi_dd.
    # Drive torque = -(I + n^2 J) w^2 (phi - m) + b qd + k (phi - m) + k m - s.
    # qd ~ cos is orthogonal to 1 and sin on this grid, so the least-squares
    # optimum is exactly k = (I + n^2 J) w^2, phi0 = m, leaving RMS(b qd).
    inertia, period, amp, mean = 2.0, 1.2, 0.35, 0.15
    w = 2 * np.pi / period
    t = np.arange(100) * period / 100
    phi = mean + amp * np.sin(w * t)
    qd = amp * w * np.cos(w * t)
    qdd = -amp * w**2 * np.sin(w * t)
    case = LoadCase(t, phi, qd, qdd, inertia * qdd, quadrature_weights(t, period))
    motor = GearedMotor(viscous_friction=1.6, rotor_inertia=rotor_inertia)
    design = SpringProblem([case], motor).solve("rms_torque")
    assert design.status == st.OPTIMAL
    k_expected = (inertia + 50**2 * rotor_inertia) * w**2
    # exact up to solver precision (polished QP: ~1e-9 relative)
    assert design.rate == pytest.approx(k_expected, rel=1e-7)
    assert design.balance_point == pytest.approx(mean, abs=1e-7)
    assert design.value == pytest.approx(1.6 * amp * w / math.sqrt(2), rel=1e-7)


def test_zero_rate_optimum_reports_nan_balance_point():
    # Slow swing (10 s period): gravity dominates, the limb needs an
    # anti-restoring torque, so any spring hurts and the optimum is k = 0.
    case = gait(period=10.0, name="slow_swing")
    problem = SpringProblem([case], SEED001_DRIVE)
    for objective in ("peak_torque", "rms_torque"):
        design = problem.solve(objective)
        assert design.status == st.OPTIMAL
        assert design.rate == 0.0 and math.isnan(design.balance_point)
        rigid = problem.evaluate(0.0, math.nan)
        assert design.value == pytest.approx(rigid[objective], rel=VALUE_RTOL)
        assert np.isnan(rigid["deflection_margin"])


def test_infeasible_catalogue_rate():
    # 200 N m/rad over a 0.8 rad motion cannot stay below 5 N m of spring torque
    problem = SpringProblem([SLOW], SEED001_DRIVE, max_spring_torque=5.0)
    design = problem.best_balance_point(200.0, "peak_torque")
    assert design.status == st.INFEASIBLE
    assert math.isnan(design.rate) and math.isnan(design.value)


def test_problems_are_dpp_and_resolving_does_not_recompile():
    reuse.clear()
    problem = SpringProblem([SLOW, FAST], SEED001_DRIVE)
    rms_min = problem.solve("rms_torque").value
    first = problem.solve("peak_torque", {"rms_torque": rms_min * 1.02})
    compiled, warm = problem._compiled("peak_torque", ("rms_torque",), False)
    assert warm  # this problem solved it before
    program = compiled.problem._cache.param_prog
    assert program is not None
    tighter = problem.solve("peak_torque", {"rms_torque": rms_min * 1.005})
    assert compiled.problem._cache.param_prog is program  # same canonical program
    assert tighter.value > first.value  # ... but the new eps was used
    for rate in (10.2, 30.8):
        problem.best_balance_point(rate, "step_energy")
    fixed, _ = problem._compiled("step_energy", (), True)
    assert fixed.problem._cache.param_prog is not None and fixed.problem.is_dpp()
    assert reuse.build_counts() == {"cvxpy spring problem": 3}  # rms_torque, peak_torque|eps, step_energy|rate


def _designs(problem):
    """Every convex optimum, epsilon-constrained and catalogue ones, the RMS-power (Ipopt) ones:
    (rate, phi0, value, status, duals)."""
    out = [problem.solve(o) for o in CONVEX_OBJECTIVES]
    out.append(problem.solve("peak_torque", {"step_energy": out[3].value * 1.1}))
    out.append(problem.best_balance_point(21.1, "rms_torque"))
    out.append(nlp.solve(problem, "rms_power"))  # Ipopt, multi-started from the convex optima
    out.append(nlp.solve(problem, "rms_power", {"peak_torque": out[0].value * 1.2}, rate=21.1))
    return [(d.rate, d.balance_point, d.value, d.status, d.duals) for d in out]


def test_compiled_problems_are_shared_by_motions_of_one_structure_and_forget_them():
    """A second motion with the same sizes reuses every compiled problem (no build), and
    the results depend only on the motion: solving A, then B, then A's problem again gives
    A's results exactly (==), as fresh builds do. Motions of another sample count build anew."""
    slow_like = gait(period=1.7, name="other")  # same sample count as SLOW, other numbers
    reuse.clear()
    fresh_a = _designs(SpringProblem([SLOW], SEED001_DRIVE))
    reuse.clear()
    fresh_b = _designs(SpringProblem([slow_like], SEED001_DRIVE))
    builds = reuse.build_counts()
    reuse.clear()
    problem_a = SpringProblem([SLOW], SEED001_DRIVE)
    a = _designs(problem_a)
    b = _designs(SpringProblem([slow_like], SEED001_DRIVE))
    again = _designs(problem_a)  # the same problem after B: its data reloaded, its solves cold
    assert reuse.build_counts() == builds  # B and the second A built nothing
    # repr: exact floats, and NaN (balance point of a zero rate) equal to itself
    assert repr(a) == repr(fresh_a) == repr(again) and repr(b) == repr(fresh_b)
    assert repr(a) != repr(b)  # ... and the data did change
    _designs(SpringProblem([gait(period=1.2, n=150, name="short")], SEED001_DRIVE))
    assert reuse.build_counts() == {kind: 2 * n for kind, n in builds.items()}


def test_each_thread_builds_its_own_problems():
    """Compiled problems hold parameter values, so threads (Dask workers) must not share them."""
    import threading

    reuse.clear()
    SpringProblem([SLOW], SEED001_DRIVE).solve("peak_torque")
    counts = []
    worker = threading.Thread(target=lambda: (SpringProblem([SLOW], SEED001_DRIVE).solve("peak_torque"),
                                              counts.append(reuse.build_counts())))
    worker.start()
    worker.join()
    assert counts == [{"cvxpy spring problem": 1}]
    assert reuse.build_counts() == {"cvxpy spring problem": 1}


def test_solvers_follow_the_problem_class():
    problem = SpringProblem([SLOW], SEED001_DRIVE)
    assert problem.solve("peak_torque").solver == "HIGHS"
    assert problem.solve("rms_torque").solver == "OSQP"
    assert problem.solve("peak_power").solver == "CLARABEL"
    assert problem.solve("step_energy").solver == "CLARABEL"


def test_bad_requests_raise_value_errors():
    problem = SpringProblem([SLOW], SEED001_DRIVE)
    with pytest.raises(ValueError, match="objective"):
        problem.solve("peak_speed")
    with pytest.raises(ValueError, match="itself"):
        problem.solve("peak_torque", {"peak_torque": 1.0})
    with pytest.raises(ValueError, match="not convex"):
        problem.solve("rms_power")
    with pytest.raises(ValueError, match="not convex"):
        problem.solve("peak_torque", {"rms_power": 10.0})
    with pytest.raises(ValueError, match="k_bounds"):
        problem.best_balance_point(250.0)
    with pytest.raises(ValueError, match=">= 0"):
        problem.solve("peak_torque", {"rms_torque": -1.0})


def test_bad_problem_data_raise_value_errors():
    with pytest.raises(ValueError, match="unique"):
        SpringProblem([SLOW, SLOW], SEED001_DRIVE)
    with pytest.raises(ValueError, match="case_weights"):
        SpringProblem([SLOW, FAST], SEED001_DRIVE, case_weights=(1.0, 1.0))
    with pytest.raises(ValueError, match="k_bounds"):
        SpringProblem([SLOW], SEED001_DRIVE, k_bounds=(-1.0, 10.0))
    t = np.arange(4.0)
    with pytest.raises(ValueError, match="samples"):
        LoadCase(t, t, t, t, t[:3], np.ones(4))
    with pytest.raises(ValueError, match="increasing"):
        LoadCase(t[::-1], t, t, t, t, np.ones(4))
    with pytest.raises(ValueError, match="weights"):
        LoadCase(t, t, t, t, t, -np.ones(4))


def test_status_vocabulary():
    assert st.from_cvxpy("optimal") == st.OPTIMAL
    assert st.from_cvxpy("infeasible_inaccurate") == st.INFEASIBLE
    assert st.from_cvxpy("user_limit") == st.ITERATION_LIMIT
    assert st.from_ipopt("Solve_Succeeded") == st.OPTIMAL
    assert st.from_ipopt("Solved_To_Acceptable_Level") == st.OPTIMAL_INACCURATE
    assert st.from_ipopt("Infeasible_Problem_Detected") == st.INFEASIBLE
    assert st.from_ipopt("Maximum_Iterations_Exceeded") == st.ITERATION_LIMIT
    assert st.from_ipopt("Restoration_Failed") == st.SOLVER_ERROR
    assert st.is_success(st.OPTIMAL_INACCURATE) and not st.is_success(st.INFEASIBLE)
    with pytest.raises(ValueError):
        st.from_cvxpy(None)
    with pytest.raises(ValueError):
        st.from_ipopt("Everything_Fine")


def test_osqp_failure_falls_back_to_clarabel(monkeypatch):
    import exoopt.optimise.convex as convex

    real_run = convex._run

    def failing_osqp(problem, solver, warm):
        if solver == "OSQP":
            return st.ITERATION_LIMIT, 0.5
        return real_run(problem, solver, warm)

    problem = SpringProblem([SLOW], SEED001_DRIVE)
    reference = problem.solve("rms_torque")
    monkeypatch.setattr(convex, "_run", failing_osqp)
    design = problem.solve("rms_torque")
    assert design.solver == "CLARABEL" and design.status == st.OPTIMAL
    assert design.solve_time > 0.5  # both attempts are timed
    assert design.value == pytest.approx(reference.value, rel=VALUE_RTOL)
