"""Timing benchmarks: TOPP-RA with torque limits and the timing NLP, each beside a baseline.

Rows (``bench()``): ``name``, ``seconds`` (median wall time), ``baseline_seconds``
(median of the baseline measured in the same run), ``ratio`` = seconds /
baseline_seconds, ``note``.

* TOPP-RA on the 100-gridpoint sit-to-stand path (3 joints; knee and hip
  current limits through the shared inverse dynamics, joint speed limits).
  toppra's documentation quotes about 5 ms for such a problem. Baselines: the
  same path with velocity and acceleration constraints only (toppra's own
  constraint classes), and toppra's per-gridpoint ``JointTorqueConstraint``
  fed by the same dynamics.
* Timing NLP (CasADi/Ipopt): energy-optimal duration of the same path, 81
  phase samples, solve only (the NLP is built once, as a study reuses it).
  Baseline: a brute-force grid search over 100 durations with the numpy
  metrics.
* Predictive squat-to-stand by trapezoidal collocation (3 driven joints,
  50 intervals, build + solve; target <= 1 s). Baseline: the same with 100
  intervals; the note gives the objective change under that refinement.
"""

from __future__ import annotations

import statistics
import time

import numpy as np


def _median_seconds(fn, repeat: int) -> float:
    fn()  # warm-up (imports, caches, JIT-free first call)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _setup():
    from exoopt.actuators.geared_motor import GearedMotor
    from exoopt.anthropometry import Subject
    from exoopt.dynamics.sit_to_stand import crutch_force, from_subject
    from exoopt.motion.sigmoid import SEED001_REPRESENTATIVE
    from exoopt.dynamics.sit_to_stand import JOINTS
    from exoopt.motion.sit_to_stand import sit_to_stand_motion
    from exoopt.optimise.drives import Drive
    from exoopt.optimise.topp import FunctionPath

    model = from_subject(Subject(1.78, 62.0, "male"))
    params = SEED001_REPRESENTATIVE.simplified

    def evaluate(s):
        m = sit_to_stand_motion(model, params, s, 0.08)
        return m.q, m.qd, m.qdd
    path = FunctionPath(evaluate, (0.0, 3.2), JOINTS)
    drives = [Drive("knee", GearedMotor(), count=2), Drive("hip", GearedMotor(), count=2)]
    return model, path, drives, [crutch_force(model, 0.15 * 62.0 * 9.81)]


def bench(repeat: int = 15) -> list[dict]:
    """Run the timing benchmarks; see the module docstring for the rows."""
    import toppra
    import toppra.constraint as tc

    from exoopt.dynamics.numeric import inverse_dynamics_samples
    from exoopt.optimise.timing import TimingProblem, scaled_path
    from exoopt.optimise.topp import time_optimal

    model, path, drives, forces = _setup()
    tree = model.tree()
    grid = np.linspace(0.0, 3.2, 100)
    lim = drives[0].torque_limit
    vlim = np.array([[-np.inf, np.inf], [-4.4, 4.4], [-4.4, 4.4]])

    def topp_ours():
        res = time_optimal(tree, path, drives, forces, 100, verify=False)
        assert res.status == "optimal"

    def topp_verified():
        res = time_optimal(tree, path, drives, forces, 100)
        assert res.status == "optimal"

    def topp_kinematic():
        alim = np.array([[-np.inf, np.inf], [-20.0, 20.0], [-20.0, 20.0]])
        cons = [tc.JointVelocityConstraint(vlim),
                tc.JointAccelerationConstraint(alim, tc.DiscretizationType.Interpolation)]
        algo = toppra.algorithm.TOPPRA(cons, path, gridpoints=grid, solver_wrapper="seidel")
        assert algo.compute_parameterization(0.0, 0.0)[1] is not None

    def inv_dyn(q, qd, qdd):
        return inverse_dynamics_samples(tree, q[None], qd[None], qdd[None], forces)[0] / 2

    def topp_per_point():
        tlim = np.array([[-np.inf, np.inf], [-lim, lim], [-lim, lim]])
        cons = [tc.JointVelocityConstraint(vlim),
                tc.JointTorqueConstraint(inv_dyn, tlim, np.zeros(3), tc.DiscretizationType.Interpolation)]
        algo = toppra.algorithm.TOPPRA(cons, path, gridpoints=grid, solver_wrapper="seidel")
        assert algo.compute_parameterization(0.0, 0.0)[1] is not None

    ours = _median_seconds(topp_ours, repeat)
    verified = _median_seconds(topp_verified, max(3, repeat // 3))
    kinematic = _median_seconds(topp_kinematic, repeat)
    per_point = _median_seconds(topp_per_point, max(3, repeat // 3))
    rows = [
        {"name": "toppra_sit_to_stand_100_torque", "seconds": ours, "baseline_seconds": kinematic,
         "ratio": ours / kinematic,
         "note": "3 joints, current limits via vectorised inverse dynamics; baseline: velocity+acceleration "
                 "limits only; toppra docs quote ~5 ms"},
        {"name": "toppra_sit_to_stand_100_torque_vs_per_point", "seconds": ours, "baseline_seconds": per_point,
         "ratio": ours / per_point,
         "note": "baseline: toppra JointTorqueConstraint calling the same inverse dynamics once per gridpoint"},
        {"name": "toppra_sit_to_stand_100_torque_verified", "seconds": verified, "baseline_seconds": ours,
         "ratio": verified / ours,
         "note": "what exoopt returns: the TOPP-RA pass, resampled at 2000 points through the dynamics and "
                 "re-solved with tightened limits where it overshot; baseline: the single pass"},
    ]

    problem = TimingProblem(tree, scaled_path(path), drives, forces, n_samples=81, duration_bounds=(0.3, 8.0))
    problem.solve("energy")  # build once (CasADi graph + Ipopt set-up), as a study reuses it
    nlp = _median_seconds(lambda: problem.solve("energy"), max(3, repeat // 3))
    durations = np.linspace(0.6, 8.0, 100)

    def grid_search():
        best = min((problem.evaluate(d) for d in durations),
                   key=lambda m: m["energy"] if m["current_margin"] >= 0 and m["speed_margin"] >= 0 else np.inf)
        assert np.isfinite(best["energy"])
    brute = _median_seconds(grid_search, 3)
    rows.append({"name": "timing_nlp_energy_duration", "seconds": nlp, "baseline_seconds": brute,
                 "ratio": nlp / brute,
                 "note": "Ipopt, 81 samples, solve + numpy re-evaluation; baseline: grid search over 100 "
                         "durations (numpy), 0.074 s resolution only"})
    rows.append(_collocation_row())
    return rows


def _collocation_row() -> dict:
    """Predictive 3-joint squat-to-stand, 50 trapezoidal intervals; baseline: the same with 100."""
    from exoopt.actuators.geared_motor import GearedMotor
    from exoopt.anthropometry import Subject
    from exoopt.dynamics.sit_to_stand import cog_x, crutch_force, from_subject
    from exoopt.motion.balance import ankle_for_cog
    from exoopt.dynamics.sit_to_stand import JOINTS
    from exoopt.optimise.collocation import predictive_motion
    from exoopt.optimise.drives import Drive

    model = from_subject(Subject(1.75, 60.0, "male"))
    end = np.array([0.0, 0.0, 0.279])
    x_end = cog_x(model, end[None])[0]
    start = np.array([ankle_for_cog(model, np.array([1.75]), np.array([1.4]), x_end)[0], 1.75, 1.4])
    drives = [Drive(j, GearedMotor(), count=2) for j in JOINTS]
    forces = [crutch_force(model, 0.3 * 60.0 * 9.81)]
    bounds = {"ankle": (-0.3, 1.0), "knee": (0.0, 2.1), "hip": (-0.3, 1.8)}
    results = {}

    def solve(n):
        results[n] = predictive_motion(model.tree(), drives, start, end, 1.5, n, forces, "torque_squared",
                                       bounds, (x_end - 0.1, x_end + 0.1))
    coarse = _median_seconds(lambda: solve(50), 3)
    fine = _median_seconds(lambda: solve(100), 3)
    change = abs(results[100].objective / results[50].objective - 1)
    return {"name": "collocation_squat_3joint_50", "seconds": coarse, "baseline_seconds": fine,
            "ratio": coarse / fine,
            "note": f"build + Ipopt solve (Ipopt alone {1e3 * results[50].solve_seconds:.0f} ms, "
                    f"{results[50].iterations} iterations); target <= 1 s; baseline: 100 intervals; "
                    f"objective change 50 -> 100: {100 * change:.3f} %"}


if __name__ == "__main__":
    for row in bench():
        print(f"{row['name']:45s} {1e3 * row['seconds']:9.2f} ms  baseline {1e3 * row['baseline_seconds']:9.2f} ms"
              f"  ratio {row['ratio']:6.2f}  {row['note']}")
