"""The planar Newton-Euler core against physics identities and Pinocchio.

Tolerances: the recursion is exact arithmetic on O(1) numbers, so agreement
with an independent implementation is limited by double round-off (~1e-13
relative); 1e-8 is the issue's bar and leaves ample room. Identity checks
built from CasADi derivatives are exact up to round-off as well.
"""

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from exoopt.dynamics.numeric import (
    forward_dynamics_samples,
    inverse_dynamics_samples,
    mass_matrix_samples,
)
from exoopt.dynamics.symbolic import symbolic_dynamics
from exoopt.dynamics.tree import Body, PlanarTree, PointForce, center_of_mass, columns, energy

SEEDS = range(6)


def random_tree(rng: np.random.Generator, n: int = 5, prismatic: bool = True) -> PlanarTree:
    """A random tree: random parents, offsets, COMs, masses, axis signs, a few sliders."""
    bodies = []
    for i in range(n):
        joint = "revolute"
        if prismatic and rng.random() < 0.25:
            joint = str(rng.choice(["prismatic_x", "prismatic_y"]))
        bodies.append(
            Body(
                name=f"b{i}",
                parent=int(rng.integers(-1, i)) if i else -1,
                mass=float(rng.uniform(0.5, 10.0)),
                com=tuple(rng.uniform(-0.5, 0.5, 2)),
                inertia=float(rng.uniform(0.01, 0.5)),
                offset=tuple(rng.uniform(-0.6, 0.6, 2)),
                joint=joint,
                axis_sign=float(rng.choice([-1.0, 1.0])),
            )
        )
    return PlanarTree(tuple(bodies), gravity=9.81)


def to_pinocchio(tree: PlanarTree) -> pin.Model:
    """The same tree as a Pinocchio model (z axis out of the sagittal plane)."""
    model = pin.Model()
    model.gravity.linear = np.array([0.0, -tree.gravity, 0.0])
    ids = []
    for b in tree.bodies:
        parent = 0 if b.parent < 0 else ids[b.parent]
        if b.joint == "revolute":
            jm = pin.JointModelRevoluteUnaligned(np.array([0.0, 0.0, b.axis_sign]))
        elif b.joint == "prismatic_x":
            jm = pin.JointModelPX()
        else:
            jm = pin.JointModelPY()
        placement = pin.SE3(np.eye(3), np.array([b.offset[0], b.offset[1], 0.0]))
        jid = model.addJoint(parent, jm, placement, b.name)
        inertia = pin.Inertia(b.mass, np.array([b.com[0], b.com[1], 0.0]), np.diag([0.1, 0.1, b.inertia]))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        ids.append(jid)
    return model


def random_states(rng, n_dof, n_samples=50):
    return (rng.uniform(-np.pi, np.pi, (n_samples, n_dof)),
            rng.uniform(-3, 3, (n_samples, n_dof)),
            rng.uniform(-10, 10, (n_samples, n_dof)))


@pytest.mark.parametrize("seed", SEEDS)
def test_inverse_dynamics_matches_pinocchio_rnea(seed):
    rng = np.random.default_rng(seed)
    tree = random_tree(rng, n=int(rng.integers(2, 8)))
    model = to_pinocchio(tree)
    data = model.createData()
    q, qd, qdd = random_states(rng, tree.n_dof)
    ours = inverse_dynamics_samples(tree, q, qd, qdd)
    ref = np.array([pin.rnea(model, data, q[j], qd[j], qdd[j]) for j in range(len(q))])
    np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-8 * max(1.0, np.abs(ref).max()))
    m = mass_matrix_samples(tree, q)
    # reference M from Pinocchio's RNEA with unit accelerations (its crba output on
    # trees with sliders did not match its own RNEA here, so it is not used)
    z, eye = np.zeros(tree.n_dof), np.eye(tree.n_dof)
    m_ref = np.array([[pin.rnea(model, data, q[j], z, e) - pin.rnea(model, data, q[j], z, z) for e in eye]
                      for j in range(len(q))]).transpose(0, 2, 1)
    np.testing.assert_allclose(m, m_ref, rtol=0, atol=1e-8)


@pytest.mark.parametrize("seed", SEEDS)
def test_external_point_force_matches_pinocchio(seed):
    rng = np.random.default_rng(100 + seed)
    tree = random_tree(rng, n=4)
    model = to_pinocchio(tree)
    data = model.createData()
    q, qd, qdd = random_states(rng, tree.n_dof, 10)
    body = int(rng.integers(0, tree.n_dof))
    point = tuple(rng.uniform(-0.5, 0.5, 2))
    f = rng.uniform(-50, 50, 3)
    ours = inverse_dynamics_samples(tree, q, qd, qdd, [PointForce(body, point, f[0], f[1], f[2])])
    for j in range(len(q)):
        pin.forwardKinematics(model, data, q[j])
        oMi = data.oMi[body + 1]
        # world-frame force at a body point, as a spatial force in the joint frame
        force_local = oMi.rotation.T @ np.array([f[0], f[1], 0.0])
        lever = np.array([point[0], point[1], 0.0])
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        fext[body + 1] = pin.Force(force_local, np.cross(lever, force_local) + np.array([0, 0, f[2]]))
        ref = pin.rnea(model, data, q[j], qd[j], qdd[j], fext)
        np.testing.assert_allclose(ours[j], ref, rtol=0, atol=1e-8 * max(1.0, np.abs(ref).max()))


def _sym(seed, prismatic=True):
    rng = np.random.default_rng(200 + seed)
    tree = random_tree(rng, n=4, prismatic=prismatic)
    return rng, tree, symbolic_dynamics(tree)


@pytest.mark.parametrize("seed", SEEDS)
def test_mass_matrix_symmetric_positive_definite(seed):
    rng, tree, sd = _sym(seed)
    for _ in range(20):
        m = np.array(sd.mass_matrix(rng.uniform(-np.pi, np.pi, tree.n_dof)))
        np.testing.assert_array_equal(m, m.T)
        assert np.linalg.eigvalsh(m).min() > 0


@pytest.mark.parametrize("seed", SEEDS)
def test_gravity_is_gradient_of_potential_energy(seed):
    rng, tree, sd = _sym(seed)
    q = ca.SX.sym("q", tree.n_dof)
    _, v = energy(tree, [q[i] for i in range(tree.n_dof)], [0.0] * tree.n_dof)
    dv = ca.Function("dv", [q], [ca.gradient(v, q)])
    for _ in range(10):
        qn = rng.uniform(-np.pi, np.pi, tree.n_dof)
        np.testing.assert_allclose(np.array(sd.gravity(qn)), np.array(dv(qn)), atol=1e-10)


@pytest.mark.parametrize("seed", SEEDS)
def test_mdot_minus_2c_is_skew_and_c_qd_matches_recursion(seed):
    rng, tree, sd = _sym(seed)
    q, qd = ca.SX.sym("q", tree.n_dof), ca.SX.sym("qd", tree.n_dof)
    m = sd.mass_matrix(q)
    mdot = ca.Function("mdot", [q, qd], [ca.jtimes(ca.vec(m), q, qd)])
    for _ in range(10):
        qn, qdn = rng.uniform(-np.pi, np.pi, tree.n_dof), rng.uniform(-3, 3, tree.n_dof)
        md = np.array(mdot(qn, qdn)).reshape(tree.n_dof, tree.n_dof, order="F")
        c = np.array(sd.coriolis(qn, qdn))
        s = md - 2 * c
        np.testing.assert_allclose(s, -s.T, atol=1e-9)
        # C qd + G from Christoffel symbols equals the Newton-Euler bias term
        np.testing.assert_allclose(c @ qdn + np.array(sd.gravity(qn)).ravel(),
                                   np.array(sd.bias(qn, qdn)).ravel(), atol=1e-9)


@pytest.mark.parametrize("seed", SEEDS)
def test_power_balance_along_random_trajectories(seed):
    """tau . qd = d(T + V)/dt, with dE/dt from CasADi derivatives of the energy."""
    rng, tree, sd = _sym(seed)
    n = tree.n_dof
    q, qd, qdd = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd"))
    t_e, v_e = sd.energy(q, qd)
    e = t_e + v_e
    de_dt = ca.Function("de", [q, qd, qdd], [ca.jtimes(e, q, qd) + ca.jtimes(e, qd, qdd)])
    # random smooth trajectories q(t) = a + b sin(w t + c)
    a, b, w, c = (rng.uniform(-1, 1, n) for _ in range(4))
    for t in np.linspace(0, 3, 12):
        qn = a + b * np.sin(3 * w * t + c)
        qdn = 3 * w * b * np.cos(3 * w * t + c)
        qddn = -9 * w**2 * b * np.sin(3 * w * t + c)
        tau = np.array(sd.inverse(qn, qdn, qddn)).ravel()
        assert tau @ qdn == pytest.approx(float(de_dt(qn, qdn, qddn)), abs=1e-9 * max(1, abs(tau @ qdn)))


@pytest.mark.parametrize("seed", SEEDS)
def test_forward_of_inverse_is_identity(seed):
    rng = np.random.default_rng(300 + seed)
    tree = random_tree(rng, n=5)
    q, qd, qdd = random_states(rng, tree.n_dof)
    tau = inverse_dynamics_samples(tree, q, qd, qdd)
    np.testing.assert_allclose(forward_dynamics_samples(tree, q, qd, tau), qdd, atol=1e-8)
    sd = symbolic_dynamics(tree)
    np.testing.assert_allclose(np.array(sd.forward(q[0], qd[0], tau[0])).ravel(), qdd[0], atol=1e-8)


def test_numeric_and_symbolic_paths_agree():
    rng = np.random.default_rng(7)
    tree = random_tree(rng, n=6)
    sd = symbolic_dynamics(tree)
    q, qd, qdd = random_states(rng, tree.n_dof, 20)
    mapped = np.array(sd.inverse.map(20)(q.T, qd.T, qdd.T)).T
    np.testing.assert_allclose(mapped, inverse_dynamics_samples(tree, q, qd, qdd), atol=1e-10)


def test_pendulum_analytic():
    """Point-mass pendulum hanging down: tau = m l^2 qdd + m g l sin(q)."""
    m, l, g = 2.0, 0.7, 9.81
    tree = PlanarTree((Body("p", -1, m, com=(0.0, -l)),), gravity=g)
    q = np.array([[0.3], [1.2], [-2.0]])
    qd = np.array([[1.0], [-2.0], [0.5]])
    qdd = np.array([[0.5], [3.0], [-1.0]])
    tau = inverse_dynamics_samples(tree, q, qd, qdd)
    np.testing.assert_allclose(tau, m * l**2 * qdd + m * g * l * np.sin(q), rtol=1e-14)
    x, y = center_of_mass(tree, columns(q))
    np.testing.assert_allclose(x, l * np.sin(q[:, 0]), rtol=1e-14)
    np.testing.assert_allclose(y, -l * np.cos(q[:, 0]), rtol=1e-14)


def test_invalid_trees_are_rejected():
    with pytest.raises(ValueError, match="parents must come first"):
        PlanarTree((Body("a", 1, 1.0), Body("b", -1, 1.0)))
    with pytest.raises(ValueError, match="joint must be"):
        Body("a", -1, 1.0, joint="ball")
    with pytest.raises(ValueError, match="unique"):
        PlanarTree((Body("a", -1, 1.0), Body("a", 0, 1.0)))
    tree = PlanarTree((Body("a", -1, 1.0),))
    with pytest.raises(ValueError, match=r"shape \(N, 1\)"):
        inverse_dynamics_samples(tree, np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2)))


def test_blocked_numeric_path_equals_one_pass_with_per_sample_forces():
    """Samples are processed in blocks; per-sample force arrays must be cut alike."""
    from exoopt.dynamics import numeric
    from exoopt.dynamics.tree import inverse_dynamics, stack

    rng = np.random.default_rng(11)
    tree = random_tree(rng, n=4)
    n = 2 * numeric.BLOCK + 123
    q, qd, qdd = random_states(rng, tree.n_dof, n)
    f = [PointForce(2, (0.1, -0.3), rng.normal(size=n), rng.normal(size=n), rng.normal(size=n))]
    one_pass = stack(inverse_dynamics(tree, columns(q), columns(qd), columns(qdd), f).tau, n)
    np.testing.assert_array_equal(inverse_dynamics_samples(tree, q, qd, qdd, f), one_pass)
