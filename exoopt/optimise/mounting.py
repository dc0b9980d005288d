"""Mounting points of the hip, knee and ankle cylinders, optimised over a motion (seed 000 squat).

Model
-----
The squat model, its joints, cylinder sites, motion and design boxes are
set up in :mod:`exoopt.optimise.mounting_setup` (seed 000's squat on
:class:`exoopt.dynamics.sit_to_stand.TriplePendulum`, both legs lumped);
the studies built on this NLP (epsilon-constraint front, catalogue choice)
are in :mod:`exoopt.optimise.mounting_studies`.

Each leg has its own three cylinders and both legs move together, so every
cylinder supplies half the model's torque at its joint plus the torque of
carrying its own leg's cylinders (:func:`cylinder_mass_torques`):
``tau_leg = tau_body / legs + tau_cylinders``. Forces, pressures and
energies are per cylinder or per leg; nothing else loads the joints (seed
000: "the force from human muscles is zero").

Optimisation
------------
Design variables: the four pin coordinates of every cylinder
(:class:`~exoopt.actuators.hydraulic_cylinder.Mount`) inside a box per
cylinder (:class:`~exoopt.optimise.mounting_setup.MountBox`). Objectives,
each summed over the cylinders (each cylinder is sized by its own peak; a
maximum over the cylinders would leave the less loaded ones undetermined):

==================  =====================================================  ======
``peak_force``      sum over cylinders of max_t |F|                        N
``peak_pressure``   sum over cylinders of max_t p                          Pa
``energy``          supply energy per leg, p_s sum_c int Q_supply dt       J
==================  =====================================================  ======

``energy`` is what a valve-controlled drive takes from a supply at constant
pressure ``p_s`` (:func:`~exoopt.actuators.hydraulic_cylinder.supply_energy`).
The hydraulic work at the pistons, ``int max(p Q, 0) dt`` with ``p Q = F v =
tau qd``, is reported as ``work``: it hardly depends on the mounting (only
through the cylinder masses), so it is no design objective.

Limits at every sample, per cylinder: stroke window ``[L_min, L_max]``,
pressure ``<= min(p_max, p_s)``, piston speed ``<= v_max``, transmission
angle ``alpha`` within ``[mu_min, pi - mu_min]``. Peaks are epigraphs, so
everything is smooth; the force and pressure conditions are written
multiplied by ``sigma r`` (``sigma`` = the sign of the moment arm, taken from
the start and fixed for the run; a failed run that ends with an arm of the
other sign is continued once with that sign), which the transmission-angle
limit keeps positive, so no division by ``r`` can blow up. CasADi Opti +
Ipopt with exact first and second derivatives through the shared
Newton-Euler recursion; multi-started from uniform random points in the
boxes (``numpy.random.default_rng(seed)``).

Between samples a limit can be exceeded where it binds. After each solve
the design is checked on ``check_motion`` (by default 10 times finer); the
worst offending instants are added to the constraint samples and the
problem re-solved (at most :data:`REFINE_ROUNDS` times), so the optimum holds
on the fine grid too.

Set-ups that cannot be met are reported with the constraints violated at
the iterate of least violation over all starts (Ipopt ends an infeasible
problem at a local minimiser of the constraint violation).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..actuators.hydraulic_cylinder import (
    HydraulicCylinder,
    Mount,
    cylinder_force,
    cylinder_mass_torques,
    geometry,
    margins,
    movement_energy,
    piston_velocity,
    supply_energy,
)
from ..dynamics.sit_to_stand import TriplePendulum, joint_torques
from ..metrics import quadrature_weights
from ..motion.trajectory import JointMotion
from . import status as st
from .mounting_setup import SQUAT_SITES, MountBox, seed000_mounts

__all__ = [
    "OBJECTIVES",
    "BINDING_TOL",
    "VIOLATION_TOL",
    "REFINE_ROUNDS",
    "MountingEvaluation",
    "MountingDesign",
    "MountingProblem",
]

OBJECTIVES = ("peak_force", "peak_pressure", "energy")

BINDING_TOL = 1e-5
"""A normalised margin below this is reported as binding. Ipopt (tol 1e-8) leaves
active constraints with slacks of the order of its final barrier parameter,
< 1e-8 in the NLP's scaling, which differs from the reported normalisation by
factors of O(1-10)."""

VIOLATION_TOL = 1e-6
"""A normalised margin below minus this is a violation: 100 times Ipopt's bound
relaxation (1e-8, ``bound_relax_factor``), covering the O(1-10) factor between
the NLP's scaling and the reported margins."""

REFINE_ROUNDS = 3
_COORDS = ("lower_along", "lower_across", "upper_along", "upper_across")
_BOUND_TOL = 1e-6  # [m]; Ipopt keeps active bounds within ~1e-8 m (bound_relax_factor, bound_push)
_IPOPT_PLUGIN = {"print_time": False, "expand": True}
_IPOPT_OPTIONS = {"print_level": 0, "sb": "yes", "tol": 1e-8, "max_iter": 1000}
_UNITS = {"peak_force": 1e3, "peak_pressure": 1e6, "energy": 1.0}  # NLP units kN, MPa, J
_FLOW_UNIT = 1e-6  # energy epigraph in cm^3/s


@dataclass(frozen=True, eq=False)
class MountingEvaluation:
    """A mounting evaluated over a motion (numeric).

    Arrays have shape (N, C), C cylinders in problem order: ``length`` [m],
    ``moment_arm`` [m/rad], ``transmission_angle`` [rad], ``torque`` per leg
    incl. cylinder masses [N m], ``force`` [N, > 0 push], ``pressure`` [Pa],
    ``velocity`` piston [m/s], ``power`` p Q [W]; ``margins``: normalised
    margins (N, C) by kind (see
    :func:`~exoopt.actuators.hydraulic_cylinder.margins`); per-cylinder
    ``peak_force`` [N], ``peak_pressure`` [Pa], ``energy`` (supply) [J],
    ``work`` (positive p Q) [J], shape (C,).
    """

    t: np.ndarray
    names: tuple[str, ...]
    length: np.ndarray
    moment_arm: np.ndarray
    transmission_angle: np.ndarray
    torque: np.ndarray
    force: np.ndarray
    pressure: np.ndarray
    velocity: np.ndarray
    power: np.ndarray
    margins: dict
    peak_force: np.ndarray
    peak_pressure: np.ndarray
    energy: np.ndarray
    work: np.ndarray

    def objective(self, name: str) -> float:
        """Objective value summed over the cylinders [N, Pa or J]."""
        if name not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {name!r}")
        return float(np.sum(getattr(self, name)))

    def min_margins(self) -> dict[str, float]:
        """``"<cylinder>:<kind>"`` -> smallest normalised margin over the samples."""
        return {f"{n}:{kind}": float(np.min(m[:, c]))
                for kind, m in self.margins.items() for c, n in enumerate(self.names)}

    def row(self) -> dict:
        """Flat table row: totals, per-cylinder peaks and energies, smallest margins (units in names)."""
        out = {"peak_force_N": self.objective("peak_force"), "peak_pressure_MPa": self.objective("peak_pressure") / 1e6,
               "energy_J": self.objective("energy"), "work_J": float(np.sum(self.work))}
        for c, n in enumerate(self.names):
            out[f"{n}_peak_force_N"] = float(self.peak_force[c])
            out[f"{n}_peak_pressure_MPa"] = float(self.peak_pressure[c]) / 1e6
            out[f"{n}_energy_J"] = float(self.energy[c])
            alpha = self.transmission_angle[:, c]
            out[f"{n}_min_transmission_deg"] = math.degrees(float(np.min(np.minimum(alpha, np.pi - alpha))))
        out.update({f"margin_{k.replace(':', '_')}": v for k, v in self.min_margins().items()})
        return out


@dataclass(frozen=True)
class MountingDesign:
    """Result of one mounting optimisation.

    Attributes
    ----------
    mounts : tuple of Mount
        Per cylinder (floats) [m]; the best converged run, or the iterate of
        least violation if none converged.
    objective : str
    value : float
        Objective at ``mounts`` evaluated on the problem's motion [N, Pa or J].
    status : str
        :mod:`exoopt.optimise.status` vocabulary.
    solve_time : float
        Wall-clock time of all Ipopt runs incl. refinement [s].
    eps : dict
        Epsilon bounds imposed on other objectives [their units].
    metrics : dict
        :meth:`MountingEvaluation.row` at ``mounts``; margins are the smaller
        of the motion's and the check motion's.
    binding : tuple of str
        ``"<cylinder>:<kind>"`` limits with margin < :data:`BINDING_TOL`.
    violated : tuple of str
        Limits with margin < -:data:`VIOLATION_TOL`, worst first, as
        ``"<cylinder>:<kind>=<margin>"``: the constraints that cannot be met.
    at_bounds : tuple of str
        Mount coordinates on their box bounds, ``"<cylinder>:<coordinate>=min|max"``
        (a larger box would help).
    runs, converged : int
        Ipopt starts and how many of them converged.
    """

    mounts: tuple
    objective: str
    value: float
    status: str
    solve_time: float
    eps: dict
    metrics: dict
    binding: tuple
    violated: tuple
    at_bounds: tuple
    runs: int
    converged: int

    @property
    def feasible(self) -> bool:
        """No limit violated at ``mounts`` (whether or not Ipopt converged)."""
        return not self.violated

    @property
    def optimal(self) -> bool:
        """Ipopt converged (a local optimum) and no limit is violated."""
        return st.is_success(self.status) and not self.violated


@dataclass(frozen=True)
class _Compiled:
    opti: ca.Opti
    x: ca.MX
    sigma: ca.MX
    objective: ca.MX
    eps: dict
    epigraphs: dict


@dataclass(frozen=True, eq=False)
class MountingProblem:
    """Where to pin the cylinders of one leg, over one motion.

    Parameters
    ----------
    model : TriplePendulum
        Both legs lumped (with any exoskeleton frame parts already added).
    motion : JointMotion
        Columns named ``ankle``, ``knee``, ``hip`` (phi1, phi2, phi3 [rad]),
        N >= 2 samples; energy is integrated with the trapezoidal rule.
    cylinders : tuple of HydraulicCylinder
        One per site.
    boxes : tuple of MountBox
        One per site.
    sites : tuple of CylinderSite, default all of :data:`~exoopt.optimise.mounting_setup.SQUAT_SITES`
    legs : int, default 2
        Legs sharing the model's torques, each with its own cylinders.
    min_transmission_angle : float, default 20 deg
        [rad], in (0, pi/2).
    supply_pressure : float, default 16 MPa
        Constant supply pressure p_s [Pa]; also caps the chamber pressure.
    check_motion : JointMotion, optional
        Finer sampling of the same motion on which optima are verified and
        refined (e.g. 10 times the samples); ``None``: no check.
    """

    model: TriplePendulum
    motion: JointMotion
    cylinders: tuple
    boxes: tuple
    sites: tuple = tuple(SQUAT_SITES.values())
    legs: int = 2
    min_transmission_angle: float = math.radians(20.0)
    supply_pressure: float = 16e6
    check_motion: JointMotion | None = None
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("cylinders", "boxes", "sites"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        n = len(self.sites)
        if n == 0 or len(self.cylinders) != n or len(self.boxes) != n:
            raise ValueError(f"need one cylinder and one box per site: {n} sites, "
                             f"{len(self.cylinders)} cylinders, {len(self.boxes)} boxes")
        names = [s.name for s in self.sites]
        if len(set(names)) != n or len({s.body for s in self.sites}) != n:
            raise ValueError(f"sites must span different joints, got {names}")
        tree = self.model.tree()
        for s in self.sites:
            s.check(tree)
        if not all(isinstance(c, HydraulicCylinder) for c in self.cylinders):
            raise ValueError("cylinders must be HydraulicCylinder instances")
        if not all(isinstance(b, MountBox) for b in self.boxes):
            raise ValueError("boxes must be MountBox instances")
        if not (isinstance(self.legs, int) and self.legs >= 1):
            raise ValueError(f"legs must be an integer >= 1, got {self.legs!r}")
        if not 0 < self.min_transmission_angle < math.pi / 2:
            raise ValueError(f"min_transmission_angle must be in (0, pi/2) rad, got {self.min_transmission_angle}")
        if not (math.isfinite(self.supply_pressure) and self.supply_pressure > 0):
            raise ValueError(f"supply_pressure must be finite and > 0 Pa, got {self.supply_pressure}")
        for m in (self.motion, self.check_motion):
            if m is not None:
                self._samples(m)  # validates the joint names

    # ---------------------------------------------------------------- data
    @property
    def names(self) -> tuple[str, ...]:
        """Site (cylinder) names in problem order."""
        return tuple(s.name for s in self.sites)

    def pressure_limit(self, c: int) -> float:
        """Chamber pressure limit of cylinder ``c``: min(p_max, p_s) [Pa]."""
        return min(self.cylinders[c].max_pressure, self.supply_pressure)

    def _samples(self, motion: JointMotion):
        """q, qd, qdd (N, n_dof) in tree order and the body's per-leg torques (N, C) at the sites."""
        key = ("samples", id(motion))
        if key not in self._cache:  # the entry keeps the motion alive, so its id stays unique
            tree = self.model.tree()
            m = motion.select(tree.names)
            if len(m.t) < 2:
                raise ValueError("the motion needs at least 2 samples")
            tau = joint_torques(self.model, m.q, m.qd, m.qdd) / self.legs
            self._cache[key] = (motion, m.q, m.qd, m.qdd, tau[:, [s.body for s in self.sites]])
        return self._cache[key][1:]

    # ---------------------------------------------------------- evaluation
    def evaluate(self, mounts: Sequence[Mount], motion: JointMotion | None = None) -> MountingEvaluation:
        """All signals, peaks, energies and margins of a mounting over ``motion`` (default the problem's)."""
        motion = self.motion if motion is None else motion
        mounts = tuple(mounts)
        if len(mounts) != len(self.sites):
            raise ValueError(f"need {len(self.sites)} mounts, got {len(mounts)}")
        q, qd, qdd, tau_body = self._samples(motion)
        tree = self.model.tree()
        cols = [[np.ascontiguousarray(a[:, j]) for j in range(tree.n_dof)] for a in (q, qd, qdd)]
        extra = cylinder_mass_torques(tree, self.sites, mounts, [c.mass for c in self.cylinders], *cols)
        w = quadrature_weights(motion.t)
        out = {k: [] for k in ("length", "moment_arm", "transmission_angle", "torque", "force", "pressure",
                               "velocity", "power")}
        marg = {}
        peaks, energy, work = [], [], []
        for c, (site, mount, cyl) in enumerate(zip(self.sites, mounts, self.cylinders)):
            j = site.body
            geo = geometry(tree, site, mount, q[:, j])
            tau = tau_body[:, c] + np.broadcast_to(extra[j], tau_body[:, c].shape)
            force = cylinder_force(tau, geo.moment_arm)
            v = piston_velocity(geo.moment_arm, qd[:, j])
            for key, val in (("length", geo.length), ("moment_arm", geo.moment_arm),
                             ("transmission_angle", geo.transmission_angle), ("torque", tau), ("force", force),
                             ("pressure", cyl.pressure(force)), ("velocity", v),
                             ("power", cyl.hydraulic_power(force, v))):
                out[key].append(np.asarray(val, dtype=float))
            for kind, m in margins(cyl, geo, force, v, self.min_transmission_angle, self.pressure_limit(c)).items():
                marg.setdefault(kind, []).append(m)
            peaks.append((np.max(np.abs(force)), np.max(out["pressure"][-1])))
            energy.append(supply_energy(cyl, v, w, self.supply_pressure))
            work.append(movement_energy(cyl, force, v, w))
        stacked = {k: np.column_stack(v) for k, v in out.items()}
        return MountingEvaluation(
            t=np.asarray(motion.t), names=self.names, **stacked,
            margins={k: np.column_stack(v) for k, v in marg.items()},
            peak_force=np.array([p[0] for p in peaks]), peak_pressure=np.array([p[1] for p in peaks]),
            energy=np.array(energy), work=np.array(work))

    def seed_geometry(self) -> tuple[Mount, ...]:
        """:func:`~exoopt.optimise.mounting_setup.seed000_mounts` for this model's segment lengths, in site order."""
        mounts = seed000_mounts(self.model.l2, self.model.l1)
        return tuple(mounts[s.name] for s in self.sites)

    # ------------------------------------------------------------- solving
    def solve(self, objective: str, eps: Mapping[str, float] | None = None,
              starts: Sequence[Sequence[Mount]] | None = None, n_starts: int = 8, seed: int = 0) -> MountingDesign:
        """Minimise one objective subject to the limits (and epsilon bounds), multi-started.

        Parameters
        ----------
        objective : str
            One of :data:`OBJECTIVES`.
        eps : mapping, optional
            ``{other objective: bound}`` [N, Pa or J].
        starts : sequence of mount tuples, optional
            Start points; default ``n_starts`` uniform random points in the
            boxes from ``numpy.random.default_rng(seed)``.
        n_starts : int, default 8
        seed : int, default 0

        Returns
        -------
        MountingDesign
        """
        eps = self._check_request(objective, eps)
        if starts is None:
            if not (isinstance(n_starts, int) and n_starts >= 1):
                raise ValueError(f"n_starts must be an integer >= 1, got {n_starts!r}")
            rng = np.random.default_rng(seed)
            starts = [tuple(b.sample(rng) for b in self.boxes) for _ in range(n_starts)]
        starts = [tuple(s) for s in starts]
        if not starts or any(len(s) != len(self.sites) for s in starts):
            raise ValueError(f"starts must be a non-empty sequence of {len(self.sites)}-mount tuples")
        compiled = self._compiled(objective, tuple(sorted(eps)), ())
        runs = [self._run_start(compiled, eps, s) for s in starts]
        total = sum(r[3] for r in runs)
        ok = [r for r in runs if st.is_success(r[0])]
        if not ok:
            least = min(runs, key=lambda r: (self._violation(r[1]), self.evaluate(r[1]).objective(objective)))
            return self._design(objective, least[1], least[0], total, eps, len(runs), 0)
        status, x, value, _ = min(ok, key=lambda r: r[2])
        extra: tuple = ()
        for _ in range(REFINE_ROUNDS):
            new = self._offending_samples(x)
            if not new:
                break
            extra = tuple(sorted(set(extra) | new))
            refined = self._run(self._compiled(objective, tuple(sorted(eps)), extra), eps, x, self._sigma(x))
            total += refined[3]
            status, x = refined[0], refined[1]
            if not st.is_success(status):
                break
        return self._design(objective, x, status, total, eps, len(runs), len(ok))

    def _run_start(self, compiled: _Compiled, eps: dict, start):
        """Run from a start; if Ipopt fails where a moment arm has turned sign, go on once with the new sign.

        The NLP keeps each arm's sign fixed (``sigma``); a failed run can end at
        a mounting that works with the opposite sign.
        """
        sigma = self._sigma(start)
        status, x, value, elapsed = self._run(compiled, eps, start, sigma)
        new_sigma = self._sigma(x)
        if not st.is_success(status) and np.any(new_sigma != sigma):
            status, x, value, more = self._run(compiled, eps, x, new_sigma)
            elapsed += more
        return status, x, value, elapsed

    def _check_request(self, objective: str, eps) -> dict:
        if objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
        eps = dict(eps or {})
        for key, value in eps.items():
            if key not in OBJECTIVES or key == objective:
                raise ValueError(f"eps keys must be objectives other than {objective!r}, got {key!r}")
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"eps[{key!r}] must be finite and > 0, got {value!r}")
            eps[key] = float(value)
        return eps

    def _sigma(self, mounts) -> np.ndarray:
        """Sign of each cylinder's moment arm at a start (median over the motion; +1 if zero)."""
        r = self.evaluate(mounts).moment_arm
        return np.where(np.median(r, axis=0) < 0, -1.0, 1.0)

    def _violation(self, mounts) -> float:
        return float(sum(max(0.0, -m) for m in self._min_margins(mounts).values()))

    def _min_margins(self, mounts) -> dict[str, float]:
        out = self.evaluate(mounts).min_margins()
        if self.check_motion is not None:
            fine = self.evaluate(mounts, self.check_motion).min_margins()
            out = {k: min(v, fine[k]) for k, v in out.items()}
        return out

    def _offending_samples(self, mounts) -> set:
        """Check-motion sample indices where a limit is violated worst, per cylinder and kind."""
        if self.check_motion is None:
            return set()
        ev = self.evaluate(mounts, self.check_motion)
        return {int(np.argmin(m[:, c])) for m in ev.margins.values() for c in range(len(self.sites))
                if np.min(m[:, c]) < -VIOLATION_TOL}

    def _design(self, objective, mounts, status, solve_time, eps, runs, converged) -> MountingDesign:
        mounts = tuple(mounts)
        ev = self.evaluate(mounts)
        metrics = ev.row()
        mins = self._min_margins(mounts)
        metrics.update({f"margin_{k.replace(':', '_')}": v for k, v in mins.items()})
        binding = tuple(k for k, v in mins.items() if v < BINDING_TOL and v >= -VIOLATION_TOL)
        bad = sorted(((v, k) for k, v in mins.items() if v < -VIOLATION_TOL))
        at_bounds = []
        for name, mount, box in zip(self.names, mounts, self.boxes):
            for coord, v, lo, hi in zip(_COORDS, mount.as_tuple(), box.lo, box.hi):
                if v <= lo + _BOUND_TOL or v >= hi - _BOUND_TOL:
                    at_bounds.append(f"{name}:{coord}={'min' if v <= lo + _BOUND_TOL else 'max'}")
        return MountingDesign(mounts, objective, ev.objective(objective), status, solve_time, eps, metrics,
                              binding, tuple(f"{k}={v:.3g}" for v, k in bad), tuple(at_bounds), runs, converged)

    # ------------------------------------------------------------ the NLP
    def _sample_function(self) -> ca.Function:
        """(x (4C,), q, qd, qdd (n_dof,)) -> (L, r, tau_cylinders) (C,) each, for one sample."""
        if "sample_fn" not in self._cache:
            tree = self.model.tree()
            n, c = tree.n_dof, len(self.sites)
            x = ca.SX.sym("x", 4 * c)
            q, qd, qdd = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd"))
            ql, qdl, qddl = ([v[i] for i in range(n)] for v in (q, qd, qdd))
            mounts = [Mount(*(x[4 * i + k] for k in range(4))) for i in range(c)]
            geos = [geometry(tree, s, m, ql[s.body]) for s, m in zip(self.sites, mounts)]
            extra = cylinder_mass_torques(tree, self.sites, mounts, [cy.mass for cy in self.cylinders], ql, qdl, qddl)
            self._cache["sample_fn"] = ca.Function(
                "cylinders", [x, q, qd, qdd],
                [ca.vertcat(*(g.length for g in geos)), ca.vertcat(*(g.moment_arm for g in geos)),
                 ca.vertcat(*(extra[s.body] for s in self.sites)),
                 ca.vertcat(*(ca.vertcat(g.lever_lower, g.lever_upper) for g in geos))],
                ["x", "q", "qd", "qdd"], ["L", "r", "tau", "levers"])
        return self._cache["sample_fn"]

    def _compiled(self, objective: str, eps_keys: tuple, extra: tuple) -> _Compiled:
        key = ("nlp", objective, eps_keys, extra)
        if key not in self._cache:
            self._cache[key] = self._build(objective, eps_keys, extra)
        return self._cache[key]

    def _build(self, objective: str, eps_keys: tuple, extra: tuple) -> _Compiled:
        q, qd, qdd, tau_body = self._samples(self.motion)
        n_base = len(q)
        if extra:
            fq, fqd, fqdd, ftau = self._samples(self.check_motion)
            idx = list(extra)
            q, qd, qdd = (np.vstack([a, b[idx]]) for a, b in ((q, fq), (qd, fqd), (qdd, fqdd)))
            tau_body = np.vstack([tau_body, ftau[idx]])
        n_tot, c_n = len(q), len(self.sites)
        w = quadrature_weights(self.motion.t)
        opti = ca.Opti()
        x = opti.variable(4 * c_n)
        sigma = opti.parameter(c_n)
        lo = np.concatenate([b.lo for b in self.boxes])
        hi = np.concatenate([b.hi for b in self.boxes])
        opti.subject_to(opti.bounded(ca.DM(lo), x, ca.DM(hi)))
        fn = self._sample_function().map(n_tot)
        lengths, arms, tau_cyl, levers = fn(x, ca.DM(q.T), ca.DM(qd.T), ca.DM(qdd.T))
        levers = levers[:, 0]
        needed = set(eps_keys) | {objective}
        epi = {k: opti.variable(c_n) for k in ("peak_force", "peak_pressure") if k in needed}
        if "energy" in needed:
            epi["energy"] = opti.variable(c_n, n_base)
        sin_mu = math.sin(self.min_transmission_angle)
        for c, (site, cyl) in enumerate(zip(self.sites, self.cylinders)):
            length, arm = lengths[c, :], arms[c, :]
            tau = ca.DM(tau_body[:, c]).T + tau_cyl[c, :]
            scale = max(float(np.max(np.abs(tau_body[:, c]))), 1.0)  # [N m]
            s_arm, s_tau = sigma[c] * arm, sigma[c] * tau
            v = arm * ca.DM(qd[:, site.body]).T
            p_lim = self.pressure_limit(c)
            opti.subject_to(opti.bounded(0, (length - cyl.min_length) / cyl.stroke, 1))
            if np.any(qd[:, site.body] != 0):  # a joint at rest has v = 0, no constraint to impose
                opti.subject_to(opti.bounded(-1, v / cyl.max_speed, 1))
            opti.subject_to(s_arm * length / (levers[2 * c] * levers[2 * c + 1]) - sin_mu >= 0)
            opti.subject_to((p_lim * cyl.cap_area * s_arm - s_tau) / scale >= 0)
            opti.subject_to((p_lim * cyl.rod_area * s_arm + s_tau) / scale >= 0)
            if "peak_pressure" in epi:
                y = epi["peak_pressure"][c] * _UNITS["peak_pressure"]
                opti.subject_to((y * cyl.cap_area * s_arm - s_tau) / scale >= 0)
                opti.subject_to((y * cyl.rod_area * s_arm + s_tau) / scale >= 0)
            if "peak_force" in epi:
                z = epi["peak_force"][c] * _UNITS["peak_force"]
                opti.subject_to((z * s_arm - tau) / scale >= 0)
                opti.subject_to((z * s_arm + tau) / scale >= 0)
            if "energy" in epi:
                u = epi["energy"][c, :]
                opti.subject_to(u - cyl.cap_area * v[0, :n_base] / _FLOW_UNIT >= 0)
                opti.subject_to(u + cyl.rod_area * v[0, :n_base] / _FLOW_UNIT >= 0)
        values = {k: ca.sum1(epi[k]) for k in ("peak_force", "peak_pressure") if k in epi}
        if "energy" in epi:
            values["energy"] = self.supply_pressure * _FLOW_UNIT * ca.sum1(epi["energy"] @ ca.DM(w))
        eps = {}
        for k in eps_keys:
            eps[k] = opti.parameter()
            opti.subject_to(values[k] <= eps[k])
        opti.minimize(values[objective])
        opti.solver("ipopt", _IPOPT_PLUGIN, _IPOPT_OPTIONS)
        return _Compiled(opti, x, sigma, values[objective], eps, epi)

    def _run(self, compiled: _Compiled, eps: dict, start, sigma):
        """One Ipopt run: (status, mounts, NLP objective, time [s])."""
        opti = compiled.opti
        start = tuple(start)
        opti.set_value(compiled.sigma, sigma)
        for k, value in eps.items():
            opti.set_value(compiled.eps[k], value / _UNITS[k])
        opti.set_initial(compiled.x, np.concatenate([m.as_tuple() for m in start]))
        ev = self.evaluate(start)
        arm = np.maximum(np.abs(ev.moment_arm), 1e-3)  # a start may have r ~ 0: keep the guess finite
        force = np.abs(ev.torque) / arm
        if "peak_force" in compiled.epigraphs:
            opti.set_initial(compiled.epigraphs["peak_force"], force.max(axis=0) / _UNITS["peak_force"])
        if "peak_pressure" in compiled.epigraphs:
            p = force / np.array([min(c.cap_area, c.rod_area) for c in self.cylinders])
            opti.set_initial(compiled.epigraphs["peak_pressure"], p.max(axis=0) / _UNITS["peak_pressure"])
        if "energy" in compiled.epigraphs:
            areas = np.array([max(c.cap_area, c.rod_area) for c in self.cylinders])
            opti.set_initial(compiled.epigraphs["energy"], (np.abs(ev.velocity) * areas / _FLOW_UNIT).T)
        t0 = time.perf_counter()
        try:
            sol = opti.solve()
            status = st.from_ipopt(sol.stats()["return_status"])
            x, value = sol.value(compiled.x), float(sol.value(compiled.objective))
        except RuntimeError:
            status = st.from_ipopt(opti.stats()["return_status"])
            x, value = opti.debug.value(compiled.x), math.inf
        elapsed = time.perf_counter() - t0
        x = np.asarray(x, dtype=float).ravel()
        mounts = tuple(Mount(*(float(v) for v in x[4 * c:4 * c + 4])) for c in range(len(self.sites)))
        return status, mounts, value, elapsed

