"""Hydraulic cylinders across joints (seed 000): geometry, hydraulics, mass model, mounting NLP, task."""

import dataclasses
import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from exoopt.actuators.hydraulic_cylinder import (
    CylinderSite,
    HydraulicCylinder,
    Mount,
    catalogue_cylinder,
    cylinder_mass_torques,
    geometry,
    line_of_action,
    load_catalogue,
    pin_body_points,
    pin_vectors,
    supply_flow,
)
from exoopt.anthropometry import Subject
from exoopt.dynamics.numeric import inverse_dynamics_samples
from exoopt.dynamics.sit_to_stand import JOINTS, from_subject
from exoopt.dynamics.tree import PlanarTree, kinematics
from exoopt.motion.trajectory import JointMotion
from exoopt.optimise.mounting import VIOLATION_TOL, MountingProblem
from exoopt.optimise.mounting_setup import DEFAULT_BOXES, SQUAT_SITES, MountBox, seed000_motion
from exoopt.optimise.mounting_studies import catalogue_choice

G = 9.81
EPS = np.finfo(float).eps
MODEL = from_subject(Subject(1.75, 80.0, "male"))
TREE = MODEL.tree()
SITES = tuple(SQUAT_SITES[j] for j in JOINTS)
BOXES = tuple(DEFAULT_BOXES[j] for j in JOINTS)
HC25 = catalogue_cylinder("HC25-12-100")


def random_mounts(rng, n=1):
    return [tuple(b.sample(rng) for b in BOXES) for _ in range(n)]


def problem(**kw):
    kw.setdefault("motion", seed000_motion())
    kw.setdefault("cylinders", (HC25,) * 3)
    kw.setdefault("boxes", BOXES)
    return MountingProblem(MODEL, **kw)


# ------------------------------------------------------------------ geometry
def test_moment_arm_is_central_difference_of_length():
    """r = dL/dq against (L(q+h) - L(q-h)) / 2h, with the difference's own error bound.

    With L^2 = P - 2Q cos(phi - phi0), Q = |a||b|: |L'''| <= Q/L + 3Q^2/L^3 + 3Q^3/L^5,
    so the truncation error is <= h^2/6 of that; rounding adds ~ 10 eps L / h.
    """
    rng = np.random.default_rng(1)
    q = np.linspace(-1.5, 2.0, 200)
    h = 1e-4
    for mounts in random_mounts(rng, 5):
        for site, mount in zip(SITES, mounts):
            geo = geometry(TREE, site, mount, q)
            fd = (geometry(TREE, site, mount, q + h).length - geometry(TREE, site, mount, q - h).length) / (2 * h)
            big_q = geo.lever_lower * geo.lever_upper
            length = np.minimum.reduce([geometry(TREE, site, mount, q + d).length for d in (-h, 0.0, h)])
            l3 = big_q / length + 3 * big_q**2 / length**3 + 3 * big_q**3 / length**5
            tol = h**2 / 6 * l3 + 10 * EPS * geo.length / h
            assert np.all(np.abs(geo.moment_arm - fd) <= tol)
            assert np.max(np.abs(geo.moment_arm)) > 1e-3  # a non-trivial arm was tested


def test_law_of_cosines_forms_of_seed_eqs_7_12_13():
    """Seed 000 Eq. 7 (brackets fixed: the whole numerator over 2ab) and Eqs. 12-13 for the hip B-C-P."""
    mount = Mount(0.27, 0.06, 0.10, 0.06)  # P on the thigh, B on the trunk (seed000_mounts' hip)
    site = SQUAT_SITES["hip"]
    q = np.radians(np.linspace(16, 89, 50))
    geo = geometry(TREE, site, mount, q)
    cp, cb, bp = geo.lever_lower, geo.lever_upper, geo.length
    alpha = np.arccos((cb**2 + cp**2 - bp**2) / (2 * cb * cp))  # Eq. 7, fixed
    np.testing.assert_allclose(alpha, geo.transmission_angle, rtol=1e-12)
    denominator = np.sqrt(cb**2 + cp**2 - 2 * cb * cp * np.cos(alpha))
    np.testing.assert_allclose(denominator, bp, rtol=1e-12)
    force = 1000.0
    moment = force * cb * cp * np.sin(alpha) / denominator  # Eq. 12
    np.testing.assert_allclose(moment, force * np.abs(geo.moment_arm), rtol=1e-12)
    np.testing.assert_allclose(moment * denominator / (cb * cp * np.sin(alpha)), force, rtol=1e-12)  # Eq. 13
    with np.errstate(invalid="ignore"):
        misprinted = np.arccos(cb**2 + cp**2 - bp**2 / (2 * cb * cp))  # Eq. 7 as printed
    assert not np.allclose(misprinted, alpha, atol=1e-3, equal_nan=False)


def test_one_joint_known_optimum_is_perpendicular_to_the_short_lever():
    """Minimising |F| = |tau|/|r| at one pose with the shank pin fixed maximises r.

    r = |a||b| sin(alpha) / L; dr/dalpha = 0 gives |a||b| cos^2 - (|a|^2 + |b|^2) cos + |a||b| = 0,
    cos(alpha) = |a|/|b| for |a| < |b|: the angle at pin A is 90 deg, the cylinder is
    perpendicular to the lever a and r = |a|, the largest arm possible (r <= min(|a|, |b|)).
    Geometry chosen so that this line crosses the thigh box at 0.5 rad knee flexion.
    """
    pose = np.array([[0.2, 0.5, 0.5]] * 2)
    motion = JointMotion(np.array([0.0, 1.0]), pose, np.zeros((2, 3)), np.zeros((2, 3)), JOINTS)
    ideal = HydraulicCylinder("ideal", 0.05, 0.02, 0.10, 0.02, 0.0, 1e9, 100.0)  # window [0.12, 0.22] m
    box = MountBox((0.038, 0.038), (-0.070, -0.070), (0.12, 0.30), (-0.12, -0.04))
    p = MountingProblem(MODEL, motion, (ideal,), (box,), sites=(SQUAT_SITES["knee"],))
    design = p.solve("peak_force", n_starts=3, seed=4)
    assert design.optimal
    (mount,) = design.mounts
    geo = geometry(TREE, SQUAT_SITES["knee"], mount, 0.5)
    lever = math.hypot(0.038, 0.070)
    assert abs(abs(float(geo.moment_arm)) - lever) < 1e-6 * lever  # Ipopt tol 1e-8 on a smooth max
    a, _ = pin_vectors(SQUAT_SITES["knee"], mount)
    u = geo.direction
    assert abs(u[0] * a[0] + u[1] * a[1]) / lever < 1e-3  # r = |a| cos(beta): 1e-6 in r allows beta ~ 1.4e-3
    tau = abs(p.evaluate(design.mounts).torque[0, 0])
    assert design.value == pytest.approx(tau / lever, rel=1e-6)


def test_numpy_and_casadi_evaluations_agree():
    rng = np.random.default_rng(2)
    (mounts,) = random_mounts(rng)
    motion = seed000_motion(30)
    q, qd, qdd = ([a[:, j] for j in range(3)] for a in (motion.q, motion.qd, motion.qdd))
    masses = [1.0, 1.5, 2.0]
    num = [geometry(TREE, s, m, q[s.body]) for s, m in zip(SITES, mounts)]
    num_zeta = [line_of_action(TREE, s, m, q) for s, m in zip(SITES, mounts)]
    num_tau = cylinder_mass_torques(TREE, SITES, mounts, masses, q, qd, qdd)
    x = ca.SX.sym("x", 12)
    qs, qds, qdds = (ca.SX.sym(n, 3) for n in ("q", "qd", "qdd"))
    sym_mounts = [Mount(*(x[4 * i + k] for k in range(4))) for i in range(3)]
    ql, qdl, qddl = ([v[i] for i in range(3)] for v in (qs, qds, qdds))
    outs = []
    for s, m in zip(SITES, sym_mounts):
        g = geometry(TREE, s, m, ql[s.body])
        outs += [g.length, g.moment_arm, g.transmission_angle, line_of_action(TREE, s, m, ql)]
    outs += cylinder_mass_torques(TREE, SITES, sym_mounts, masses, ql, qdl, qddl)
    f = ca.Function("f", [x, qs, qds, qdds], [ca.vertcat(*outs)]).map(len(motion.t))
    xv = np.concatenate([m.as_tuple() for m in mounts])
    sym = np.array(f(xv, motion.q.T, motion.qd.T, motion.qdd.T))
    ref = []
    for g, z in zip(num, num_zeta):
        ref += [g.length, g.moment_arm, g.transmission_angle, z]
    ref += [np.broadcast_to(t, q[0].shape) for t in num_tau]
    np.testing.assert_allclose(sym, np.array(ref), rtol=1e-12, atol=1e-12)
    force, v = ca.SX.sym("F"), ca.SX.sym("v")
    hyd = ca.Function("h", [force, v], [HC25.pressure(force), HC25.flow(force, v), supply_flow(HC25, v)])
    for fv, vv in ((1500.0, 0.2), (-1500.0, 0.2), (-800.0, -0.1)):
        np.testing.assert_allclose([float(o) for o in hyd(fv, vv)],
                                   [HC25.pressure(fv), HC25.flow(fv, vv), supply_flow(HC25, np.array(vv))], rtol=1e-15)


# ---------------------------------------------------------------- hydraulics
def test_pressure_sign_areas_and_flows_by_hand():
    c = HC25  # bore 25 mm, rod 12 mm
    assert c.cap_area == pytest.approx(math.pi * 0.025**2 / 4, rel=1e-15)  # 490.87 mm^2
    assert c.rod_area == pytest.approx(math.pi * (0.025**2 - 0.012**2) / 4, rel=1e-15)  # 377.78 mm^2
    # push (F > 0): cap side, 1000 N / 490.87 mm^2; pull: rod side, 1000 N / 377.78 mm^2
    assert c.pressure(1000.0) == pytest.approx(2.03718e6, rel=1e-5)
    assert c.pressure(-1000.0) == pytest.approx(2.64706e6, rel=1e-5)
    # pushing while extending fills the cap side; pulling while retracting fills the rod side
    assert c.flow(1000.0, 0.1) == pytest.approx(4.90874e-5, rel=1e-5)
    assert c.flow(-1000.0, -0.1) == pytest.approx(3.77776e-5, rel=1e-5)
    assert c.hydraulic_power(-1000.0, -0.1) == pytest.approx(100.0, rel=1e-12)  # p Q = F v
    assert c.hydraulic_power(1000.0, -0.1) == pytest.approx(-100.0, rel=1e-12)  # load drives the piston
    np.testing.assert_allclose(supply_flow(c, np.array([0.1, -0.1])), [c.cap_area * 0.1, c.rod_area * 0.1])
    assert (c.min_length, c.max_length) == pytest.approx((0.225, 0.325))


def test_catalogue_rows_and_bad_data():
    cat = load_catalogue()
    assert 5 <= len(cat) <= 8
    assert all(c.rod < c.bore and c.max_pressure >= 10e6 for c in cat)
    with pytest.raises(ValueError, match="rod"):
        HydraulicCylinder("x", 0.02, 0.02, 0.05, 0.1, 1.0, 16e6, 0.5)
    with pytest.raises(ValueError, match="no cylinder"):
        catalogue_cylinder("HC99")
    with pytest.raises(ValueError, match="joint centre"):
        MountBox((-0.01, 0.1), (-0.05, 0.05), (0.1, 0.2), (0.0, 0.1))
    with pytest.raises(ValueError, match="unit vector"):
        CylinderSite("k", 1, (0.0, -2.0), (1.0, 0.0))


# ---------------------------------------------------------------- mass model
def test_pin_point_forces_equal_masses_merged_into_the_bodies():
    """The PointForce route equals adding the pin masses to the bodies (parallel-axis theorem)."""
    rng = np.random.default_rng(3)
    (mounts,) = random_mounts(rng)
    masses = [1.0, 1.6, 2.2]
    merged = list(TREE.bodies)
    for site, mount, m in zip(SITES, mounts, masses):
        for body, (px, py) in pin_body_points(TREE, site, mount):
            if body < 0:
                continue
            b = merged[body]
            tot = b.mass + m / 2
            cx, cy = (b.mass * b.com[0] + m / 2 * px) / tot, (b.mass * b.com[1] + m / 2 * py) / tot
            inertia = (b.inertia + b.mass * ((b.com[0] - cx) ** 2 + (b.com[1] - cy) ** 2)
                       + m / 2 * ((px - cx) ** 2 + (py - cy) ** 2))
            merged[body] = dataclasses.replace(b, mass=tot, com=(cx, cy), inertia=inertia)
    merged_tree = PlanarTree(tuple(merged), TREE.gravity)
    q, qd, qdd = rng.uniform(-1.5, 1.5, (40, 3)), rng.uniform(-3, 3, (40, 3)), rng.uniform(-20, 20, (40, 3))
    expected = inverse_dynamics_samples(merged_tree, q, qd, qdd) - inverse_dynamics_samples(TREE, q, qd, qdd)
    got = cylinder_mass_torques(TREE, SITES, mounts, masses, *(list(a.T) for a in (q, qd, qdd)))
    np.testing.assert_allclose(np.column_stack(got), expected, rtol=1e-10, atol=1e-10)


def test_static_forces_equal_dynamic_ones_at_the_rest_ends():
    """Seed 000's check: at the start and end of a rest-to-rest motion the dynamic forces are static.

    Static torques from the weights alone (seed Eq. 15's method): the actuator of joint j holds
    dV/dq_j = g s_j sum m_k (x_k - x_j) over the masses beyond j (body COMs and pin masses).
    """
    motion = seed000_motion()
    assert np.max(np.abs(motion.qd[[0, -1]])) < 1e-9 and np.max(np.abs(motion.qdd[[0, -1]])) < 1e-9
    heavy = dataclasses.replace(HC25, mass=3.0)
    p = problem(cylinders=(heavy,) * 3)
    mounts = p.seed_geometry()
    ev = p.evaluate(mounts)
    for i in (0, -1, len(motion.t) // 2):
        q = list(motion.q[i])
        k = kinematics(TREE, q, [0.0] * 3, [0.0] * 3)
        points = [(b.mass / p.legs, k.cx[j], j) for j, b in enumerate(TREE.bodies)]
        for site, mount in zip(SITES, mounts):
            for body, (px, py) in pin_body_points(TREE, site, mount):
                if body >= 0:
                    x = k.ox[body] + k.cos[body] * px - k.sin[body] * py
                    points.append((heavy.mass / 2, x, body))
        for c, site in enumerate(SITES):
            j = site.body
            tau = G * TREE.bodies[j].axis_sign * sum(m * (x - k.ox[j]) for m, x, body in points if body >= j)
            static = tau / ev.moment_arm[i, c]
            if i == len(motion.t) // 2:  # mid-motion the inertia terms matter: the check has teeth
                assert abs(static - ev.force[i, c]) > 0.05 * abs(ev.force[i, c])
            else:
                assert static == pytest.approx(ev.force[i, c], rel=1e-9)


# ---------------------------------------------------------------- optimiser
def test_seed_motion_reproduces_the_seed_travels():
    """Start angles rounded to whole degrees: 1 deg moves the shank COM ~4 mm, the HAT COM ~6 mm."""
    m = seed000_motion()
    k = kinematics(TREE, list(m.q.T), list(m.qd.T), list(m.qdd.T))
    assert abs(abs(k.cx[0][-1] - k.cx[0][0]) - 0.072) < 0.002
    assert abs(abs(k.cx[2][-1] - k.cx[2][0]) - 0.28) < 0.003


def test_optimum_holds_when_resampled_finely():
    """A 30-sample optimum where an interior limit binds violates it between samples; refinement on
    the 1000-sample check grid removes that."""
    fine = seed000_motion(1000)
    kw = dict(motion=seed000_motion(30), supply_pressure=10e6)  # the knee pressure binds
    refined = problem(check_motion=fine, **kw).solve("energy", n_starts=2, seed=0)
    assert refined.optimal
    coarse_problem = problem(**kw)
    coarse = coarse_problem.solve("energy", starts=[refined.mounts])
    assert st_ok(coarse.status)
    worst = min(coarse_problem.evaluate(coarse.mounts, fine).min_margins().values())
    assert worst < -VIOLATION_TOL  # without refinement the fine grid sees a violation
    margins = problem(**kw).evaluate(refined.mounts, fine).min_margins()
    assert min(margins.values()) >= -VIOLATION_TOL


def st_ok(status):
    return status in ("optimal", "optimal_inaccurate")


def test_infeasible_catalogue_cylinder_reports_the_unmet_limits():
    small = [c for c in load_catalogue() if c.name == "HC16-8-50"]
    (fit,) = catalogue_choice(problem(motion=seed000_motion(40)), small, "peak_pressure", n_starts=2)
    assert not fit.design.feasible
    assert not fit.fits["knee"] and fit.fits["ankle"] and fit.fits["hip"]
    assert any(v.startswith("knee:pressure=") for v in fit.design.violated)


# --------------------------------------------------------------------- task
def test_task_config_and_end_to_end_case(tmp_path):
    import json

    import pydantic
    import yaml

    from exoopt.study.config import Study, SubjectConfig
    from exoopt.study.store import write_case
    from exoopt.study.tasks.hydraulic import HydraulicSquatTask, run

    raw = yaml.safe_load((Path(__file__).parents[1] / "configs" / "hydraulic_squat_mounts.yaml").read_text())
    assert HydraulicSquatTask.model_validate(raw["task"]) == HydraulicSquatTask(kind="hydraulic_squat")
    for bad in ({"cylinders": {"knee": "HC99"}}, {"multistart": 0}, {"gear_ratio": 3},
                {"bounds": {"knee": {"lower": {"along": [-0.1, 0.1], "across": [-0.1, 0.1]},
                                     "upper": {"along": [0.1, 0.3], "across": [0.0, 0.1]}}}}):
        with pytest.raises(pydantic.ValidationError):
            HydraulicSquatTask.model_validate({"kind": "hydraulic_squat", **bad})
    task = HydraulicSquatTask.model_validate({
        "kind": "hydraulic_squat", "motion": {"n_samples": 20, "check_factor": 5}, "multistart": 2,
        "objectives": ["peak_force", "energy"], "pareto": {"points": 3}, "catalogue": False,
        "cylinders": {"ankle": {"bore_mm": 25, "rod_mm": 12, "stroke_mm": 100, "dead_length_mm": 125,
                                "mass_kg": 1.05, "max_pressure_mpa": 16}}})
    study = Study.model_construct(study="t", description="", subject=SubjectConfig(height=1.75, mass=80.0, sex="male"),
                                  exoskeleton=(), task=task, seed=0, sweep={})
    result = run(study)
    s = result.summary
    assert s["feasible_peak_force"] and s["best_peak_force_N"] > 0 and s["binding"]
    assert s["peak_force_reduction_vs_seed_pct"] == pytest.approx(
        100 * (1 - s["best_peak_force_N"] / s["seed_geometry_peak_force_N"]))
    assert not s["seed_geometry_feasible"]  # its knee cylinder needs more than the 100 mm stroke
    kinds = [r["kind"] for r in result.pareto]
    assert kinds == ["optimum", "optimum", "seed_geometry", "front", "front", "front"]
    front = [r for r in result.pareto if r["kind"] == "front"]
    assert all(r["status"] == "optimal" for r in front)
    assert front[0]["energy_J"] <= front[-1]["energy_J"] and front[0]["peak_force_N"] >= front[-1]["peak_force_N"]
    assert {"t", "knee_force_N", "knee_pressure_MPa", "knee_length_m"} <= set(result.profile.columns)
    write_case(tmp_path, "000", {"summary": s, "pareto": result.pareto}, result.profile)
    assert json.loads((tmp_path / "cases" / "000.json").read_text())["summary"]["status_energy"] == "optimal"
