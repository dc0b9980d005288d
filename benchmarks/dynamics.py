"""Inverse dynamics of the sit-to-stand model over 100 000 samples.

exoopt's vectorised recursion against Pinocchio's RNEA (C++, one call per
sample from Python, as a user of ``pin`` would loop over a trajectory), on the
same samples; both results are compared. Issue target: <= 0.25 us per sample
on one core.
"""

from __future__ import annotations


import numpy as np
import pinocchio as pin

from exoopt.dynamics.numeric import inverse_dynamics_samples
from exoopt.dynamics.sit_to_stand import TriplePendulum

from clock import best_time  # benchmarks/, on the path when run by benchmarks/run.py

N = 100_000




def _pinocchio_model(model: TriplePendulum) -> pin.Model:
    tree = model.tree()
    pm = pin.Model()
    pm.gravity.linear = np.array([0.0, -tree.gravity, 0.0])
    ids = []
    for b in tree.bodies:
        parent = 0 if b.parent < 0 else ids[b.parent]
        jid = pm.addJoint(parent, pin.JointModelRevoluteUnaligned(np.array([0.0, 0.0, b.axis_sign])),
                          pin.SE3(np.eye(3), np.array([*b.offset, 0.0])), b.name)
        pm.appendBodyToJoint(jid, pin.Inertia(b.mass, np.array([*b.com, 0.0]), np.diag([0.1, 0.1, b.inertia])),
                             pin.SE3.Identity())
        ids.append(jid)
    return pm


def bench() -> list[dict]:
    model = TriplePendulum(masses=(9.0, 20.0, 45.0), l1=0.45, l2=0.43, com=(0.25, 0.24, 0.30),
                           inertia=(0.1, 0.2, 1.0))
    tree = model.tree()
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-1.5, 1.5, (N, 3)) for _ in range(3))
    pm = _pinocchio_model(model)
    data = pm.createData()
    ours = best_time(lambda: inverse_dynamics_samples(tree, q, qd, qdd))
    ref = best_time(lambda: [pin.rnea(pm, data, q[j], qd[j], qdd[j]) for j in range(N)], repeats=2)
    check = np.array([pin.rnea(pm, data, q[j], qd[j], qdd[j]) for j in range(0, N, 997)])
    err = np.abs(inverse_dynamics_samples(tree, q[::997], qd[::997], qdd[::997]) - check).max()
    return [{
        "name": f"inverse dynamics, sit-to-stand model, {N} samples",
        "seconds": ours,
        "baseline": "Pinocchio RNEA, one call per sample",
        "baseline_seconds": ref,
        "note": f"{ours / N * 1e6:.3f} us/sample (target <= 0.25); max |diff| vs Pinocchio {err:.1e} N m",
    }]
