"""Tests of the Ipopt (RMS power) problems and of the Pareto tools."""

import math

import numpy as np
import pandas as pd
import pytest

from exoopt.actuators.geared_motor import SEED001_DRIVE
from exoopt.metrics import motor_metrics
from exoopt.optimise import nlp
from exoopt.optimise import status as st
from exoopt.optimise.convex import SpringDesign, SpringProblem
from exoopt.optimise.pareto import DOMINANCE_RTOL, design_table, epsilon_front, knee_point, non_dominated

from spring_cases import FAST, SLOW, spring_torque_gap, zoomed_grid_minimum

# Ipopt (tol 1e-10) and the convex solvers reach ~1e-8 relative; 1e-6 leaves
# margin for conditioning.
VALUE_RTOL = 1e-6
# Designs whose spring torques differ by < 0.1 N m along the motion (~1 % of
# the peak joint torque) are practically the same; the grid argmin drifts
# along flat directions of the objective, so closeness is judged this way.
SPRING_TORQUE_TOL = 0.1




def rms_power_grid(problem, K, PHI0):
    """Combined RMS electrical power on a grid, inf where infeasible."""
    out = np.empty(K.shape)
    phi_min, phi_max = problem.phi_range
    for row, (k, p) in enumerate(zip(K, PHI0)):
        feasible = np.maximum(phi_max - p, p - phi_min) <= problem.max_deflection
        per_case = []
        for c in problem.cases:
            m = motor_metrics(c.tau_joint + k[:, None] * (c.phi - p[:, None]), c.qd, c.qdd, c.weights, problem.motor)
            feasible &= m["current_margin"] >= 0
            per_case.append(m["rms_power"])
        v = np.stack(per_case)
        if problem.combine == "worst":
            combined = v.max(axis=0)
        else:
            combined = np.sqrt(np.asarray(problem.case_weights) @ v**2)
        out[row] = np.where(feasible, combined, np.inf)
    return out


def rms_power_grid_minimum(problem, rate=None):
    """Zoomed grid search of :func:`rms_power_grid` (see :func:`spring_cases.zoomed_grid_minimum`)."""
    return zoomed_grid_minimum(problem, lambda K, P: rms_power_grid(problem, K, P), rate)


@pytest.mark.parametrize(
    "setup",
    [
        dict(cases=[SLOW]),
        dict(cases=[SLOW, FAST], combine="worst"),
        dict(cases=[SLOW, FAST], combine="weighted", case_weights=(0.3, 0.7)),
    ],
    ids=["single", "worst_of_two", "weighted_two"],
)
@pytest.mark.parametrize("rate", [None, 30.8], ids=["free", "catalogue"])
def test_nlp_rms_power_beats_dense_grid(setup, rate):
    problem = SpringProblem(motor=SEED001_DRIVE, **setup)
    design = nlp.solve(problem, "rms_power", rate=rate)
    assert design.status == st.OPTIMAL and design.solver == "IPOPT"
    value = problem.evaluate(design.rate, design.balance_point)["rms_power"]
    assert design.value == pytest.approx(value, rel=VALUE_RTOL)
    f_grid, k_grid, p_grid = rms_power_grid_minimum(problem, rate)
    assert value <= f_grid * (1 + VALUE_RTOL)
    assert spring_torque_gap(problem, (design.rate, design.balance_point), (k_grid, p_grid)) <= SPRING_TORQUE_TOL


def test_nlp_matches_convex_solvers_on_convex_objectives():
    # Ipopt on the smooth epigraph forms must find the convex (global) optima.
    problem = SpringProblem([SLOW, FAST], SEED001_DRIVE)
    for objective in ("peak_torque", "rms_torque", "peak_power"):
        convex = problem.solve(objective)
        design = nlp.solve(problem, objective, starts=[(20.0, 0.1)])
        assert design.value == pytest.approx(convex.value, rel=VALUE_RTOL), objective


def test_nlp_epsilon_constraint_on_rms_power_is_active_and_certified():
    problem = SpringProblem([SLOW], SEED001_DRIVE)
    power = nlp.solve(problem, "rms_power")
    torque = problem.solve("peak_torque")
    at_torque = problem.evaluate(torque.rate, torque.balance_point)["rms_power"]
    eps = power.value + 0.5 * (at_torque - power.value)
    design = nlp.solve(problem, "peak_torque", eps={"rms_power": eps})
    metrics = problem.evaluate(design.rate, design.balance_point)
    assert metrics["rms_power"] == pytest.approx(eps, rel=1e-5)
    assert design.value > torque.value
    assert set(design.duals) == {"eps_rms_power:slow"}  # the only binding constraint


def test_nlp_keeps_the_best_converged_start(monkeypatch):
    # rms_power has a single minimum on these motions, so the multi-start
    # selection is checked with canned runs: (status, (k, s, value, duals), time)
    runs = {
        10.0: (st.OPTIMAL, (10.0, 1.0, 5.0, {}), 0.1),
        20.0: (st.OPTIMAL_INACCURATE, (20.0, 3.0, 3.0, {"k_max": 1.0}), 0.2),
        30.0: (st.SOLVER_ERROR, None, 0.3),
    }
    monkeypatch.setattr(nlp, "_run", lambda compiled, problem, k0, s0: runs[k0])
    problem = SpringProblem([SLOW], SEED001_DRIVE)
    design = nlp.solve(problem, starts=[(30.0, 0.1), (10.0, 0.1), (20.0, 0.1)])
    assert (design.rate, design.balance_point, design.value) == (20.0, 0.15, 3.0)
    assert design.status == st.OPTIMAL_INACCURATE and design.duals == {"k_max": 1.0}
    assert design.solve_time == pytest.approx(0.6, rel=1e-12)
    failed = nlp.solve(problem, starts=[(30.0, 0.1)])
    assert failed.status == st.SOLVER_ERROR and math.isnan(failed.rate)


def test_nlp_rejects_bad_starts():
    problem = SpringProblem([SLOW], SEED001_DRIVE)
    with pytest.raises(ValueError, match="at least one"):
        nlp.solve(problem, starts=[])
    with pytest.raises(ValueError, match="NaN balance point"):
        nlp.solve(problem, starts=[(10.0, math.nan)])


@pytest.fixture(scope="module")
def problem():
    return SpringProblem([SLOW, FAST], SEED001_DRIVE)


def check_front(problem, primary, secondary, front):
    table = design_table(problem, front)
    assert (table["status"].map(st.is_success)).all()
    assert non_dominated(table, [primary, secondary]).all()
    # along increasing eps: primary non-increasing, secondary non-decreasing
    # (tolerance: solver accuracy relative to the objective)
    tol = VALUE_RTOL * table[[primary, secondary]].abs().max()
    assert (np.diff(table[primary]) <= tol[primary]).all()
    assert (np.diff(table[secondary]) >= -tol[secondary]).all()
    # the ends are the two single-objective optima
    ends = {obj: problem.evaluate(d.rate, d.balance_point)[obj]
            for obj, d in ((primary, front[-1]), (secondary, front[0]))}
    solver = nlp.solve if "rms_power" in (primary, secondary) else None
    for obj in (primary, secondary):
        best = solver(problem, obj).value if solver else problem.solve(obj).value
        assert ends[obj] == pytest.approx(best, rel=1e-5), obj
    # the secondary bound is active at every point but the last
    eps = table[f"eps_{secondary}"].to_numpy()
    np.testing.assert_allclose(table[secondary].to_numpy()[:-1], eps[:-1], rtol=1e-5)
    return table


@pytest.mark.parametrize(
    "primary, secondary", [("peak_torque", "rms_torque"), ("step_energy", "peak_power")]
)
def test_convex_front_is_non_dominated_and_monotone(problem, primary, secondary):
    front = epsilon_front(problem, primary, secondary, n_points=8)
    assert len(front) == 8
    table = check_front(problem, primary, secondary, front)
    assert table["solver"].eq("CLARABEL").all()


def test_rms_power_front_uses_ipopt(problem):
    front = epsilon_front(problem, "rms_power", "peak_torque", n_points=5)
    table = check_front(problem, "rms_power", "peak_torque", front)
    assert table["solver"].eq("IPOPT").all()


def test_front_rejects_bad_arguments(problem):
    with pytest.raises(ValueError):
        epsilon_front(problem, "peak_torque", "peak_torque")
    with pytest.raises(ValueError):
        epsilon_front(problem, "peak_torque", "rms_torque", n_points=1)


def test_design_table_re_evaluates_metrics(problem):
    good = problem.solve("rms_torque")
    wrong_value = SpringDesign(good.rate, good.balance_point, "rms_torque", 123.0, st.OPTIMAL, "X", 0.0)
    failed = SpringDesign(math.nan, math.nan, "peak_torque", math.nan, st.INFEASIBLE, "HIGHS", 0.01, {}, {"rms_torque": 1.0})
    table = design_table(problem, [good, wrong_value, failed])
    expected = problem.evaluate(good.rate, good.balance_point)
    for key in ("rms_torque", "rms_power", "step_energy", "current_margin", "deflection_margin"):
        assert table.loc[1, key] == expected[key]  # from the metrics, not the solver
    assert table.loc[1, "solver_value"] == 123.0
    assert table.loc[2, ["peak_torque", "deflection_margin"]].isna().all()
    assert table.loc[2, "eps_rms_torque"] == 1.0 and np.isnan(table.loc[0, "eps_rms_torque"])
    assert list(table.columns[:3]) == ["objective", "rate", "balance_point"]


def test_non_dominated_by_hand():
    df = pd.DataFrame({"a": [1, 2, 3, 2, np.nan, 1], "b": [3, 2, 1, 3, 0, 3]})
    # (2, 3) is dominated by (2, 2); NaN rows are never on the front; the
    # duplicate (1, 3) rows do not dominate each other
    np.testing.assert_array_equal(non_dominated(df, ["a", "b"]), [True, True, True, False, False, True])


def test_solver_noise_neither_dominates_nor_is_dominated():
    """Two solves of one design differ in the last digits: both stay on the front. A design
    that ties another within the noise in one objective and is clearly worse in the other is
    dominated (the single-objective optimum beside the front's end point, 2e-6 J apart)."""
    rel = 0.1 * DOMINANCE_RTOL
    df = pd.DataFrame({"peak": [14.964876, 14.964876 * (1 + rel), 14.983845, 13.08],
                       "energy": [1.909661, 1.909661 * (1 - rel), 1.909659, 2.06]})
    np.testing.assert_array_equal(non_dominated(df, ["peak", "energy"]), [True, True, False, True])
    # ties are not transitive: three designs each a tie away from the next must not dominate in a circle
    t = DOMINANCE_RTOL * 100.0  # one tolerance at values of about 100
    ring = pd.DataFrame({"x": [100, 100 + 1.1 * t, 100 + 0.5 * t], "y": [100 + 0.5 * t, 100, 100 + 1.1 * t],
                         "z": [100 + 1.1 * t, 100 + 0.5 * t, 100]})
    assert non_dominated(ring, ["x", "y", "z"]).all()
    # beyond the tolerance the comparison is exact again
    df.loc[1, "peak"] = 14.964876 * (1 + 10 * DOMINANCE_RTOL)
    np.testing.assert_array_equal(non_dominated(df, ["peak", "energy"]), [True, False, False, True])


def test_knee_point_by_hand():
    df = pd.DataFrame({"a": [0.0, 0.5, 0.2, 1.0, 0.9], "b": [1.0, 0.45, 0.2, 0.0, 0.9]}, index=list("pqrst"))
    # normalised distances below the line a + b = 1: q 0.05, r 0.6; t is dominated
    assert knee_point(df, ["a", "b"]) == "r"
    three = pd.DataFrame({"a": [0, 1, 1, 0.3], "b": [1, 0, 1, 0.3], "c": [1, 1, 0, 0.3]})
    assert knee_point(three, ["a", "b", "c"]) == 3
    with pytest.raises(ValueError, match="degenerate"):
        knee_point(pd.DataFrame({"a": [1.0, 1.0], "b": [2.0, 2.0]}), ["a", "b"])
    with pytest.raises(ValueError, match="not in the table"):
        knee_point(df, ["a", "zzz"])
    # only the extremes and a design on their line: no knee, rather than whichever rounds highest
    on_line = pd.DataFrame({"a": [0.0, 0.25, 1.0], "b": [1.0, 0.75, 0.0]})
    with pytest.raises(ValueError, match="beyond the plane"):
        knee_point(on_line, ["a", "b"])
