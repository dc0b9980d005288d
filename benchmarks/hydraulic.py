"""Mounting-point NLP: CasADi/Ipopt with exact derivatives vs scipy SLSQP with finite differences.

Same case (seed 000 squat, 1.75 m / 80 kg, 100 samples, HC25-12-100 at the hip, knee and ankle,
default boxes), same formulation (minimise the sum of the three peak forces in epigraph form,
same limits, same moment-arm signs), same random starts. exoopt's time includes building the
NLP; SLSQP gets the constraints as one vectorised numpy function and differentiates it by
forward differences (scipy's default when no Jacobian is given).
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.optimize import Bounds, minimize

from exoopt.actuators.hydraulic_cylinder import Mount, catalogue_cylinder, cylinder_mass_torques, geometry
from exoopt.anthropometry import Subject
from exoopt.dynamics.sit_to_stand import from_subject, joint_torques
from exoopt.optimise.mounting import MountingProblem
from exoopt.dynamics.sit_to_stand import JOINTS
from exoopt.optimise.mounting_setup import DEFAULT_BOXES, seed000_motion

N_STARTS = 4
SEED = 0
REPEATS = 2  # the machine is shared: the faster of two repeats of each side is reported


def _problem() -> MountingProblem:
    model = from_subject(Subject(1.75, 80.0, "male"))
    cyl = catalogue_cylinder("HC25-12-100")
    return MountingProblem(model, seed000_motion(), (cyl,) * 3, tuple(DEFAULT_BOXES[j] for j in JOINTS))


def _scipy_solve(problem: MountingProblem, start, sigma):
    """SLSQP on the epigraph NLP of :meth:`MountingProblem.solve` ('peak_force'); x = (12 mounts, 3 z [kN])."""
    tree = problem.model.tree()
    m = problem.motion
    q, qd, qdd = ([a[:, j] for j in range(3)] for a in (m.q, m.qd, m.qdd))
    tau_body = joint_torques(problem.model, m.q, m.qd, m.qdd) / problem.legs
    masses = [c.mass for c in problem.cylinders]
    scales = [max(float(np.max(np.abs(tau_body[:, s.body]))), 1.0) for s in problem.sites]
    sin_mu = math.sin(problem.min_transmission_angle)

    def mounts(x):
        return [Mount(*x[4 * i:4 * i + 4]) for i in range(3)]

    def constraints(x):
        ms = mounts(x)
        extra = cylinder_mass_torques(tree, problem.sites, ms, masses, q, qd, qdd)
        out = []
        for c, (site, mount, cyl) in enumerate(zip(problem.sites, ms, problem.cylinders)):
            j = site.body
            geo = geometry(tree, site, mount, q[j])
            tau = tau_body[:, c] + extra[j]
            s_arm, s_tau = sigma[c] * geo.moment_arm, sigma[c] * tau
            v = geo.moment_arm * qd[j]
            p_lim = problem.pressure_limit(c)
            z = x[12 + c] * 1e3
            out += [(geo.length - cyl.min_length) / cyl.stroke, (cyl.max_length - geo.length) / cyl.stroke,
                    1 - v / cyl.max_speed, 1 + v / cyl.max_speed,
                    s_arm * geo.length / (geo.lever_lower * geo.lever_upper) - sin_mu,
                    (p_lim * cyl.cap_area * s_arm - s_tau) / scales[c],
                    (p_lim * cyl.rod_area * s_arm + s_tau) / scales[c],
                    (z * s_arm - tau) / scales[c], (z * s_arm + tau) / scales[c]]
        return np.concatenate(out)

    ev = problem.evaluate(start)
    z0 = (np.abs(ev.torque) / np.maximum(np.abs(ev.moment_arm), 1e-3)).max(axis=0) / 1e3
    x0 = np.concatenate([*(mm.as_tuple() for mm in start), z0])
    lo = np.concatenate([*(b.lo for b in problem.boxes), np.zeros(3)])
    hi = np.concatenate([*(b.hi for b in problem.boxes), np.full(3, np.inf)])
    t0 = time.perf_counter()
    res = minimize(lambda x: float(np.sum(x[12:])), x0, method="SLSQP", bounds=Bounds(lo, hi),
                   constraints=[{"type": "ineq", "fun": constraints}], options={"maxiter": 1000, "ftol": 1e-10})
    elapsed = time.perf_counter() - t0
    x = np.clip(res.x, lo, hi)
    feasible = bool(np.min(constraints(x)) >= -1e-6)
    return elapsed, tuple(mounts(x)), bool(res.success) and feasible


def bench() -> list[dict]:
    """Rows: name, seconds (exoopt), baseline_seconds (scipy), ratio = baseline / exoopt, note.

    Each side's time is the faster of :data:`REPEATS` runs over the same :data:`N_STARTS` starts.
    """
    rng = np.random.default_rng(SEED)
    boxes = tuple(DEFAULT_BOXES[j] for j in JOINTS)
    starts = [tuple(b.sample(rng) for b in boxes) for _ in range(N_STARTS)]
    ipopt_s = scipy_s = math.inf
    for _ in range(REPEATS):
        problem = _problem()  # fresh, so the NLP build is timed every time
        t0 = time.perf_counter()
        design = problem.solve("peak_force", starts=starts)
        ipopt_s = min(ipopt_s, time.perf_counter() - t0)
        total, best, ok = 0.0, None, 0
        for s in starts:
            sigma = np.where(np.median(problem.evaluate(s).moment_arm, axis=0) < 0, -1.0, 1.0)
            elapsed, mounts, success = _scipy_solve(problem, s, sigma)
            total += elapsed
            if success:
                ok += 1
                value = problem.evaluate(mounts).objective("peak_force")
                best = value if best is None else min(best, value)
        scipy_s = min(scipy_s, total)
    ipopt_f = design.value
    same = best is not None and abs(best - ipopt_f) <= 1e-4 * ipopt_f
    note = (f"sum of peak forces: Ipopt {ipopt_f:.2f} N ({design.converged}/{design.runs} starts converged), "
            f"SLSQP {'%.2f N' % best if best is not None else 'no feasible result'} ({ok}/{N_STARTS}); "
            f"{'same optimum' if same else 'different optimum'} (1e-4 relative); "
            f"ratio = scipy time / exoopt time, exoopt incl. NLP build")
    return [{"name": "hydraulic mounting NLP (peak force, 100 samples, 4 starts)", "seconds": ipopt_s,
             "baseline_seconds": scipy_s, "ratio": scipy_s / ipopt_s, "note": note}]


if __name__ == "__main__":
    for row in bench():
        print(row)
