"""Convex spring optima on a 500-sample gait cycle, against a dense grid search.

Case: seed 001's subject, hip, 0.42 m/s, swing-leg model (the default study's
heaviest case). Issue targets: one optimum <= 20 ms after the problem is built;
a 20-point two-objective front <= 0.5 s. The baseline evaluates every design of
a 200 x 200 (k, phi0) grid with the vectorised metrics (the obvious way to do
without an optimiser), and reaches a worse value than the exact optimum.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from exoopt.actuators.geared_motor import GearedMotor
from exoopt.metrics import quadrature_weights
from exoopt.optimise.convex import LoadCase, SpringProblem
from exoopt.optimise.pareto import epsilon_front
from exoopt.study.config import load_study
from exoopt.study.tasks.gait_load import gait_load

from clock import best_time  # benchmarks/, on the path when run by benchmarks/run.py

GRID = 200


def _problem() -> SpringProblem:
    _, cases = load_study(Path(__file__).resolve().parents[1] / "configs" / "hip_pea_gait.yaml")
    study = next(c for v, c in cases if v["task.speed"] == 0.42 and v["task.spring.mode"] == "free")
    load = gait_load(study)
    case = LoadCase(load.t, load.phi, load.qd, load.qdd, load.tau_joint, quadrature_weights(load.t, load.period))
    return SpringProblem(case, GearedMotor(**study.task.motor.model_dump()), k_bounds=(0.0, 200.0))


def _grid(problem: SpringProblem):
    """All grid designs' peak torque and step energy (current and deflection limits applied)."""
    c = problem.cases[0]
    m = problem.motor
    k = np.linspace(0.0, 200.0, GRID)[:, None, None]
    lo, hi = problem.phi_range
    phi0 = np.linspace(hi - problem.max_deflection, lo + problem.max_deflection, GRID)[None, :, None]
    tau_motor = c.tau_joint + k * (c.phi - phi0)
    tau = m.drive_torque(tau_motor, c.qd, c.qdd)  # what peak_torque measures: with friction, rotor inertia
    i = m.current(tau_motor, c.qd, c.qdd)
    p = m.electrical_power(i, c.qd)
    peak = np.abs(tau).max(axis=2)
    energy = (np.maximum(p, 0.0) * c.weights).sum(axis=2)
    feasible = np.abs(i).max(axis=2) <= m.current_limit
    return np.where(feasible, peak, np.inf), np.where(feasible, energy, np.inf)




def bench() -> list[dict]:
    problem = _problem()
    rows = []
    grid_time = best_time(lambda: _grid(problem), 3)
    peak_grid, energy_grid = _grid(problem)
    for objective, grid_value in (("peak_torque", peak_grid.min()), ("step_energy", energy_grid.min())):
        problem.solve(objective)  # build (compile) once
        solve_time = best_time(lambda: problem.solve(objective), 10)
        value = problem.solve(objective).value
        rows.append({"name": f"one convex optimum ({objective}), 500 samples, built problem",
                     "seconds": solve_time, "baseline": f"{GRID}x{GRID} grid search", "baseline_seconds": grid_time,
                     "note": f"optimum {value:.4f} vs grid {grid_value:.4f} (target <= 20 ms)"})
    front_time = best_time(lambda: epsilon_front(problem, "peak_torque", "step_energy", 20), 3)
    rows.append({"name": "20-point front peak_torque vs step_energy, 500 samples",
                 "seconds": front_time, "baseline": f"{GRID}x{GRID} grid, both objectives",
                 "baseline_seconds": grid_time, "note": "target <= 0.5 s"})
    return rows
