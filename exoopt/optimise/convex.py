"""Convex parallel-spring design problems (cvxpy).

Design variables are ``x = (k, s)`` with ``s = k phi0`` [N m], so the drive
torque referred to the joint (see :class:`~exoopt.actuators.GearedMotor`)::

    tau_drive_j = tau_joint_j + b qd_j + n**2 J qdd_j + k phi_j - s

is *affine* in ``x``, the current ``i_j = tau_drive_j / (n K eta)`` is affine,
and the electrical power ``P_j = R i_j**2 + K n qd_j i_j`` (Eq. 11 of seed
001) is a convex quadratic in ``x``.  Hence, over one or several load cases,

==============  ====================================  ===========  ========
objective       definition                            class        solver
==============  ====================================  ===========  ========
``peak_torque``  ``max_j |tau_drive_j|`` [N m]         LP           HiGHS
``rms_torque``   ``sqrt(sum w tau_drive**2 / sum w)``  QP           OSQP
``peak_power``   ``max_j max(P_j, 0)`` [W]             SOCP         Clarabel
``step_energy``  ``sum_j w_j max(P_j, 0)`` [J]         SOCP         Clarabel
==============  ====================================  ===========  ========

``rms_torque`` is solved as its mean square (a QP) and reported as the
root; if OSQP does not reach ``optimal`` the problem is re-solved with
Clarabel.  Problems with several cases combined by ``"worst"`` or with
epsilon constraints go to Clarabel (SOCPs; OSQP's ADMM converges too slowly
with many active constraints).  The power cones are written with only
``(k, s)`` and the epigraph variables (see ``SpringProblem._power_below``),
and current / peak-torque rows are reduced to the samples that can be
extreme (:func:`extreme_samples`), both exactly.  RMS electrical power is
not convex; see :mod:`exoopt.optimise.nlp`.

Constraints: ``k_min <= k <= k_max``; spring deflection ``|phi_j - phi0| <=
d_max`` written as ``|k phi_j - s| <= d_max k`` (linear; only the extreme
angles matter); optional spring torque ``|k (phi_j - phi0)| <= tau_s_max``;
optional current limit ``|i_j| <= i_max``; epsilon constraints ``f(x) <= eps``
on other objectives (Pareto fronts); optionally a fixed catalogue rate
``k == k_fixed``.  Every number of the motions and limits is a cvxpy
parameter (DPP), so a compiled problem depends only on its structure: the
objective, the epsilon-constrained objectives, fixed rate or not, which
limits exist, the sample count and the (padded) number of extreme samples per
motion.  Each structure is compiled once per worker thread
(:mod:`exoopt.optimise.reuse`) and serves every later case and re-solve with
new data, ``eps`` or ``k_fixed``.  The first solve of each
:class:`SpringProblem` starts cold, so results never depend on what a worker
solved before.

A zero rate (``k < RATE_ZERO_TOL``) means the spring is disengaged; the
deflection constraint then forces ``s = 0`` and the balance point is
undefined (reported as NaN).
"""

from __future__ import annotations

import functools
import math
import os
import sys
import time
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np

from exoopt.actuators.geared_motor import GearedMotor
from exoopt.actuators.parallel_spring import ParallelSpring
from exoopt.metrics import drive_metrics
from exoopt.optimise import status as st
from exoopt.optimise.reuse import reuse

__all__ = [
    "CONVEX_OBJECTIVES",
    "OBJECTIVES",
    "RATE_ZERO_TOL",
    "LoadCase",
    "SpringDesign",
    "SpringProblem",
    "binding_duals",
    "extreme_samples",
]

CONVEX_OBJECTIVES = ("peak_torque", "rms_torque", "peak_power", "step_energy")
OBJECTIVES = CONVEX_OBJECTIVES + ("rms_power",)
RATE_ZERO_TOL = 1e-6
"""Rates below this [N m/rad] are reported as 0 (spring disengaged)."""

_RMS_METRICS = ("rms_torque", "rms_current", "rms_power")
_MARGINS = ("current_margin", "speed_margin", "deflection_margin", "spring_torque_margin")
_DUAL_RTOL = 1e-6
# OSQP: 1e-8 tolerances (cvxpy's 1e-5 leave rates of a few 1e-6 N m/rad where
# the optimum is k = 0) and solution polishing, which cvxpy enables only on a
# fresh setup, hence no warm start for OSQP.
_OPTIONS = {"HIGHS": {}, "OSQP": {"eps_abs": 1e-8, "eps_rel": 1e-8, "max_iter": 50_000},
            "CLARABEL": {}}
_WARM_START = {"HIGHS": True, "OSQP": False, "CLARABEL": True}


def _readonly(x: np.ndarray) -> np.ndarray:
    x = np.array(x, dtype=float)  # copy
    x.flags.writeable = False
    return x


@dataclass(frozen=True, eq=False)
class LoadCase:
    """One motion the spring must serve, sampled at N instants.

    Parameters
    ----------
    t : array_like, shape (N,)
        Strictly increasing sample times [s].
    phi : array_like, shape (N,)
        Joint angle [rad] (flexion positive).
    qd : array_like, shape (N,)
        Joint speed [rad/s].
    qdd : array_like, shape (N,)
        Joint acceleration [rad/s^2].
    tau_joint : array_like, shape (N,)
        Torque the actuator must apply to the limb [N m] (inverse dynamics).
    weights : array_like, shape (N,)
        Quadrature weights [s], >= 0 with positive sum, e.g.
        :func:`exoopt.metrics.quadrature_weights`.  ``sum(weights)`` is the
        duration over which ``step_energy`` is integrated.
    name : str, default "case"
        Identifier (unique within a :class:`SpringProblem`).
    """

    t: np.ndarray
    phi: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau_joint: np.ndarray
    weights: np.ndarray
    name: str = "case"

    def __post_init__(self) -> None:
        arrays = {f: getattr(self, f) for f in ("t", "phi", "qd", "qdd", "tau_joint", "weights")}
        for key, value in arrays.items():
            value = _readonly(value)
            if value.ndim != 1:
                raise ValueError(f"LoadCase {self.name!r}: {key} must be 1-D, got shape {value.shape}")
            if not np.all(np.isfinite(value)):
                raise ValueError(f"LoadCase {self.name!r}: {key} contains non-finite values")
            object.__setattr__(self, key, value)
        n = self.t.size
        if n < 2:
            raise ValueError(f"LoadCase {self.name!r}: need at least 2 samples, got {n}")
        for key in arrays:
            if getattr(self, key).size != n:
                raise ValueError(
                    f"LoadCase {self.name!r}: {key} has {getattr(self, key).size} samples, t has {n}"
                )
        if np.any(np.diff(self.t) <= 0):
            raise ValueError(f"LoadCase {self.name!r}: t must be strictly increasing")
        if np.any(self.weights < 0) or not self.weights.sum() > 0:
            raise ValueError(f"LoadCase {self.name!r}: weights must be >= 0 with a positive sum")


@dataclass(frozen=True)
class SpringDesign:
    """Result of one spring optimisation.

    Attributes
    ----------
    rate : float
        Spring rate ``k`` [N m/rad]; 0 if the optimum has ``k < RATE_ZERO_TOL``
        (spring disengaged); NaN if the solve failed.
    balance_point : float
        ``phi0 = s / k`` [rad]; NaN if ``rate == 0`` (undefined: a disengaged
        spring has no balance point, and the deflection constraint forces
        ``s = 0``) or if the solve failed.
    objective : str
        The minimised objective.
    value : float
        Optimal objective value as computed by the solver, in the objective's
        units (RMS, not mean square); NaN if the solve failed.
    status : str
        See :mod:`exoopt.optimise.status`.
    solver : str
        Back end used (``"HIGHS"``, ``"OSQP"``, ``"CLARABEL"``, ``"IPOPT"``).
    solve_time : float
        Wall-clock time of the solve call(s) [s].
    duals : dict of str to float
        Lagrange multipliers of the binding design constraints (bounds,
        fixed rate, deflection, spring torque, current limit, epsilon
        constraints) -- the optimality certificate.  Vector constraints are
        keyed ``"name:case[j]"`` with sample index ``j``.  Multipliers refer
        to the problem as solved (the mean square for ``rms_torque`` /
        ``rms_power`` objectives).
    eps : dict of str to float
        Epsilon bounds imposed on other objectives.
    """

    rate: float
    balance_point: float
    objective: str
    value: float
    status: str
    solver: str
    solve_time: float
    duals: dict = field(default_factory=dict)
    eps: dict = field(default_factory=dict)


@dataclass(frozen=True)
class _Compiled:
    """One compiled cvxpy problem and the handles to update/read it."""

    problem: cp.Problem
    k: cp.Variable
    s: cp.Variable
    eps: dict
    rate: cp.Parameter | None
    named: dict
    params: dict
    solver: str
    mean_square: bool
    # [token of the SpringProblem whose data the parameters hold]; a token, not the problem's
    # id, which a later problem could reuse
    owner: list = field(default_factory=lambda: [None])


@dataclass(frozen=True)
class SpringProblem:
    """Choose one parallel spring (rate, balance point) for a set of motions.

    Parameters
    ----------
    cases : LoadCase or sequence of LoadCase
        Motions the spring must serve (unique names).
    motor : GearedMotor
        The drive.
    k_bounds : (float, float), default (0.0, 200.0)
        Admissible spring rates [N m/rad], ``0 <= k_min <= k_max < inf``.
    max_deflection : float, default 0.7
        Largest admissible ``|phi - phi0|`` [rad].
    max_spring_torque : float or None, default None
        Spring torque limit [N m]; ``None``: only the deflection limit.
    enforce_current_limit : bool, default True
        Impose ``|i_j| <= motor.current_limit`` at every sample.
    combine : {"worst", "weighted"}, default "worst"
        How per-case objectives are combined: the worst (largest) case, or
        the weighted mean with ``case_weights``.  For RMS objectives the
        weighted combination is ``sqrt(sum_c w_c rms_c**2)``, i.e. the RMS
        over the pooled, weighted motions.
    case_weights : sequence of float or None, default None
        Relative frequency of each case (``"weighted"`` only; normalised to
        sum to one; default equal).

    Notes
    -----
    The dataclass is frozen; it memoises its solver data (and a token that
    tells the shared compiled problems whose data they hold) in a private
    dict, which does not take part in comparisons.
    """

    cases: tuple
    motor: GearedMotor
    k_bounds: tuple = (0.0, 200.0)
    max_deflection: float = 0.7
    max_spring_torque: float | None = None
    enforce_current_limit: bool = True
    combine: str = "worst"
    case_weights: tuple | None = None
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        cases = (self.cases,) if isinstance(self.cases, LoadCase) else tuple(self.cases)
        if not cases or not all(isinstance(c, LoadCase) for c in cases):
            raise ValueError("cases must be a LoadCase or a non-empty sequence of LoadCase")
        names = [c.name for c in cases]
        if len(set(names)) != len(names):
            raise ValueError(f"LoadCase names must be unique, got {names}")
        object.__setattr__(self, "cases", cases)
        if not isinstance(self.motor, GearedMotor):
            raise ValueError("motor must be a GearedMotor")
        lo, hi = (float(v) for v in self.k_bounds)
        if not (0 <= lo <= hi and math.isfinite(hi)):
            raise ValueError(f"k_bounds must satisfy 0 <= k_min <= k_max < inf, got {self.k_bounds}")
        object.__setattr__(self, "k_bounds", (lo, hi))
        if not (self.max_deflection > 0 and math.isfinite(self.max_deflection)):
            raise ValueError(f"max_deflection must be finite and > 0 rad, got {self.max_deflection!r}")
        if self.max_spring_torque is not None and not (
            self.max_spring_torque > 0 and math.isfinite(self.max_spring_torque)
        ):
            raise ValueError(
                f"max_spring_torque must be None or finite and > 0 N m, got {self.max_spring_torque!r}"
            )
        if self.combine not in ("worst", "weighted"):
            raise ValueError(f"combine must be 'worst' or 'weighted', got {self.combine!r}")
        if self.case_weights is not None:
            if self.combine != "weighted":
                raise ValueError("case_weights only apply to combine='weighted'")
            cw = np.asarray(self.case_weights, dtype=float)
            if cw.shape != (len(cases),) or np.any(cw < 0) or not cw.sum() > 0:
                raise ValueError(
                    f"case_weights must be {len(cases)} non-negative numbers with a positive sum"
                )
            object.__setattr__(self, "case_weights", tuple(float(x) for x in cw / cw.sum()))
        elif self.combine == "weighted":
            object.__setattr__(self, "case_weights", (1.0 / len(cases),) * len(cases))

    # ------------------------------------------------------------------ data
    @property
    def phi_range(self) -> tuple[float, float]:
        """Smallest and largest joint angle over all cases [rad]."""
        return (
            min(float(c.phi.min()) for c in self.cases),
            max(float(c.phi.max()) for c in self.cases),
        )

    def combine_values(self, values, kind: str = "sum") -> float:
        """Combine per-case values of one metric as this problem does.

        Parameters
        ----------
        values : array_like, shape (C,)
            One value per case, in case order.
        kind : {"sum", "rms", "margin"}
            ``"sum"``: worst = max, weighted = weighted mean; ``"rms"``:
            worst = max, weighted = ``sqrt(sum w v**2)``; ``"margin"``: min.

        Returns
        -------
        float
        """
        if kind not in ("sum", "rms", "margin"):
            raise ValueError(f"kind must be 'sum', 'rms' or 'margin', got {kind!r}")
        v = np.asarray(values, dtype=float)
        if kind == "margin":
            return float(np.min(v))
        if self.combine == "worst":
            return float(np.max(v))
        cw = np.asarray(self.case_weights)
        return float(np.sqrt(cw @ v**2)) if kind == "rms" else float(cw @ v)

    def spring(self, rate: float, balance_point: float) -> ParallelSpring | None:
        """The spring of a design; ``None`` if ``rate < RATE_ZERO_TOL``."""
        if not math.isfinite(rate):
            raise ValueError(f"rate must be finite, got {rate!r}")
        if rate < RATE_ZERO_TOL:
            return None
        return ParallelSpring(rate, balance_point, self.max_deflection, self.max_spring_torque)

    def evaluate(self, rate: float, balance_point: float, recuperation: bool = False) -> dict:
        """All metrics and margins of a design, from :func:`exoopt.metrics.drive_metrics`.

        Parameters
        ----------
        rate : float
            Spring rate [N m/rad] (< ``RATE_ZERO_TOL``: no spring).
        balance_point : float
            Balance point [rad] (ignored, may be NaN, without a spring).
        recuperation : bool, default False
            See :func:`exoopt.metrics.positive_energy`.

        Returns
        -------
        dict of str to float
            The keys of :func:`exoopt.metrics.drive_metrics`, per-case values
            combined with :meth:`combine_values` (margins: the smallest over
            the cases; spring margins NaN without a spring).
        """
        spring = self.spring(rate, balance_point)
        per_case = [
            drive_metrics(c.tau_joint, c.phi, c.qd, c.qdd, c.weights, self.motor, spring, recuperation)
            for c in self.cases
        ]
        out = {}
        for key in per_case[0]:
            kind = "margin" if key in _MARGINS else "rms" if key in _RMS_METRICS else "sum"
            out[key] = self.combine_values([m[key] for m in per_case], kind)
        return out

    # --------------------------------------------------------------- solving
    def check_request(self, objective: str, eps: Mapping | None, rate: float | None) -> dict:
        """Validate an (objective, eps, rate) request; return eps as a dict of floats."""
        if objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
        eps = {} if eps is None else dict(eps)
        for key, value in eps.items():
            if key not in OBJECTIVES:
                raise ValueError(f"eps key must be one of {OBJECTIVES}, got {key!r}")
            if key == objective:
                raise ValueError(f"cannot epsilon-constrain the objective itself ({key!r})")
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"eps[{key!r}] must be finite and >= 0, got {value!r}")
            eps[key] = float(value)
        if rate is not None:
            lo, hi = self.k_bounds
            if not lo <= rate <= hi:
                raise ValueError(f"fixed rate {rate!r} N m/rad is outside k_bounds {self.k_bounds}")
        return eps

    def solve(self, objective: str, eps: Mapping | None = None, rate: float | None = None) -> SpringDesign:
        """Minimise a convex objective.

        Parameters
        ----------
        objective : str
            One of :data:`CONVEX_OBJECTIVES`.
        eps : mapping of str to float, optional
            Epsilon constraints ``f(x) <= eps[f]`` on other convex
            objectives (same units as the objective: N m, W, J).
        rate : float, optional
            Fix the spring rate (catalogue spring) [N m/rad]; only the
            balance point is optimised.

        Returns
        -------
        SpringDesign
        """
        eps = self.check_request(objective, eps, rate)
        for key in (objective, *eps):
            if key not in CONVEX_OBJECTIVES:
                raise ValueError(f"{key!r} is not convex; use exoopt.optimise.nlp.solve")
        compiled, warm = self._compiled(objective, tuple(sorted(eps)), rate is not None)
        for key, value in eps.items():
            compiled.eps[key].value = value
        if rate is not None:
            compiled.rate.value = float(rate)
        status, elapsed = _run(compiled.problem, compiled.solver, warm)
        solver = compiled.solver
        if solver == "OSQP" and status != st.OPTIMAL:
            # ADMM can stall on problems with many active constraints.
            status, extra = _run(compiled.problem, "CLARABEL", warm)
            solver, elapsed = "CLARABEL", elapsed + extra
        if not st.is_success(status):
            return SpringDesign(math.nan, math.nan, objective, math.nan, status, solver, elapsed, {}, eps)
        value = float(compiled.problem.value)
        if compiled.mean_square:
            value = math.sqrt(max(value, 0.0))
        k = float(rate) if rate is not None else float(compiled.k.value)
        k_rate, balance = self.design_from_ks(k, float(compiled.s.value))
        duals = {self._case_named(name): c.dual_value for name, c in compiled.named.items()}
        return SpringDesign(k_rate, balance, objective, value, status, solver, elapsed,
                            binding_duals(duals, float(compiled.problem.value), self._samples()), eps)

    def _case_named(self, name: str) -> str:
        """``"current_max:0"`` -> ``"current_max:<name of case 0>"``; other names unchanged."""
        base, sep, index = name.rpartition(":")
        return f"{base}:{self.cases[int(index)].name}" if sep else name

    def best_balance_point(
        self, rate: float, objective: str = "rms_torque", eps: Mapping | None = None
    ) -> SpringDesign:
        """Best balance point for a given (catalogue) rate [N m/rad].

        Equivalent to ``solve(objective, eps, rate=rate)``; for ``rate == 0``
        the balance point is NaN (undefined).
        """
        return self.solve(objective, eps=eps, rate=rate)

    @staticmethod
    def design_from_ks(k: float, s: float) -> tuple[float, float]:
        """``(rate, balance_point)`` from ``(k, s = k phi0)``; ``(0, nan)`` for ``k < RATE_ZERO_TOL``."""
        if k < RATE_ZERO_TOL:
            return 0.0, math.nan
        return k, s / k

    def _compiled(self, objective: str, eps_keys: tuple, fixed_rate: bool) -> tuple[_Compiled, bool]:
        """The compiled problem of this structure, loaded with this problem's data.

        Returns the problem and whether its last solve was this
        :class:`SpringProblem`'s (only then may the solver start warm: the first
        solve after another problem's starts cold, so results do not depend on
        what a worker solved before).
        """
        data = self._data()
        key = (objective, eps_keys, fixed_rate, self.max_spring_torque is not None, self._limits_current,
               self.combine, self.case_weights, tuple((d["w"].size, d["up_phi"].size, d["lo_phi"].size)
                                                       for d in data))
        compiled = reuse("cvxpy spring problem", key, lambda: self._build(objective, eps_keys, fixed_rate))
        token = self._cache.setdefault("token", object())
        if compiled.owner[0] is token:
            return compiled, True
        for name, value in self._scalars().items():
            if name in compiled.params:
                compiled.params[name].value = value
        for i, d in enumerate(data):
            for name, value in d.items():
                compiled.params[f"{name}:{i}"].value = value
        compiled.owner[0] = token
        return compiled, False

    @property
    def _limits_current(self) -> bool:
        return self.enforce_current_limit and math.isfinite(self.motor.current_limit)

    def _scalars(self) -> dict[str, float]:
        m = self.motor
        phi_min, phi_max = self.phi_range
        return {"k_min": self.k_bounds[0], "k_max": self.k_bounds[1], "phi_min": phi_min, "phi_max": phi_max,
                "max_deflection": self.max_deflection, "max_spring_torque": self.max_spring_torque,
                "current_limit": m.current_limit, "inv_kt": 1.0 / m.torque_per_current}

    def _data(self) -> list[dict[str, np.ndarray]]:
        """Per case, the numbers the compiled problems take as parameters (computed once).

        With ``off`` the drive torque at ``k = s = 0`` [N m] (so the drive
        torque is ``k phi - s + off``) and ``kt`` the torque per current
        [N m/A]: ``w`` the quadrature weights [s]; ``sw = sqrt(w / sum w)``,
        ``sw_phi``, ``sw_off`` (RMS rows); ``phi_a = phi / kt`` [rad A/(N m)],
        ``off_ae = off / kt + e`` [A] and ``c_ra``, ``e2a``, ``a`` (the power
        cones of :meth:`_power_below`); ``up_*`` / ``lo_*``: ``phi`` and
        ``off`` (``*_a``: divided by ``kt``) at the :meth:`extreme_rows`.
        """
        if "data" in self._cache:
            return self._cache["data"]
        m = self.motor
        kt = m.torque_per_current
        data, rows = [], []
        for case in self.cases:
            off = m.drive_torque(case.tau_joint, case.qd, case.qdd)
            up, lo = (_padded(index) for index in extreme_samples(case.phi, off))
            rows.append((up, lo))
            e = m.torque_constant * m.motor_speed(case.qd) / (2 * m.resistance)
            a = np.sqrt(1 + e**2)
            sw = np.sqrt(case.weights / case.weights.sum())
            data.append({
                "w": case.weights, "sw_phi": sw * case.phi, "sw": sw, "sw_off": sw * off,
                "phi_a": case.phi / kt, "off_ae": off / kt + e, "c_ra": 1 / (m.resistance * a), "e2a": e**2 / a,
                "a": a, "up_phi": case.phi[up], "up_off": off[up], "lo_phi": case.phi[lo], "lo_off": off[lo],
                "up_phi_a": case.phi[up] / kt, "up_off_a": off[up] / kt,
                "lo_phi_a": case.phi[lo] / kt, "lo_off_a": off[lo] / kt,
            })
        self._cache["data"], self._cache["rows"] = data, rows
        return data

    def extreme_rows(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per case, the samples that can attain the largest / smallest drive torque.

        :func:`extreme_samples` of ``(phi, drive torque at k = s = 0)``, each
        padded by repeating its last sample to a power-of-two length (at least
        32), so that motions of similar shape have problems of the same size.
        """
        self._data()
        return self._cache["rows"]

    def _samples(self) -> dict[str, np.ndarray]:
        """Sample index of each row of the reduced vector constraints, by constraint name."""
        out = {}
        for case, (up, lo) in zip(self.cases, self.extreme_rows()):
            out[f"current_max:{case.name}"], out[f"current_min:{case.name}"] = up, lo
        return out

    def _build(self, objective: str, eps_keys: tuple, fixed_rate: bool) -> _Compiled:
        """Compile the problem with every number of the cases as a cvxpy parameter.

        Only sizes and the choice of constraints come from ``self``; constraint
        names carry the case index (``current_max:0``), renamed by :meth:`solve`.
        """
        params: dict[str, cp.Parameter] = {}

        def par(name: str, like=None, nonneg: bool = False) -> cp.Parameter:
            shape = () if like is None else np.shape(like)
            params[name] = cp.Parameter(shape, name=name.replace(":", "_"), nonneg=nonneg)
            return params[name]

        k = cp.Variable(name="k")
        s = cp.Variable(name="s")
        phi_min, phi_max, dmax = par("phi_min"), par("phi_max"), par("max_deflection", nonneg=True)
        named = {
            "k_min": k >= par("k_min", nonneg=True),
            "k_max": k <= par("k_max", nonneg=True),
            # phi_max - phi0 <= d_max and phi0 - phi_min <= d_max, times k >= 0
            "deflection_flexion": k * phi_max - s <= dmax * k,
            "deflection_extension": s - k * phi_min <= dmax * k,
        }
        if self.max_spring_torque is not None:
            tau_s = par("max_spring_torque", nonneg=True)
            named["spring_torque_flexion"] = k * phi_max - s <= tau_s
            named["spring_torque_extension"] = s - k * phi_min <= tau_s
        rate = None
        if fixed_rate:
            rate = par("k_fixed", nonneg=True)
            named["rate_fixed"] = k == rate
        inv_kt = par("inv_kt", nonneg=True)
        signals = []
        for i, d in enumerate(self._data()):
            p = {name: par(f"{name}:{i}", value, nonneg=name in ("w", "sw", "c_ra", "e2a", "a"))
                 for name, value in d.items()}
            signals.append({
                "w": p["w"], "a": p["a"], "c_ra": p["c_ra"], "e2a": p["e2a"],
                "tau_up": k * p["up_phi"] - s + p["up_off"], "tau_lo": k * p["lo_phi"] - s + p["lo_off"],
                "rms_scaled": k * p["sw_phi"] - s * p["sw"] + p["sw_off"],
                "current_e": k * p["phi_a"] - s * inv_kt + p["off_ae"],  # i + e [A]
            })
            if self._limits_current:
                i_max = params.get("current_limit") or par("current_limit", nonneg=True)
                named[f"current_max:{i}"] = k * p["up_phi_a"] - s * inv_kt + p["up_off_a"] <= i_max
                named[f"current_min:{i}"] = k * p["lo_phi_a"] - s * inv_kt + p["lo_off_a"] >= -i_max
        epigraphs = []  # auxiliary constraints, not reported as duals
        eps = {}
        for key in eps_keys:
            eps[key] = par(f"eps_{key}", nonneg=True)
            bounds, aux = self._bound(key, signals, eps[key])
            named.update(bounds)
            epigraphs += aux
        # A single or weighted rms_torque objective is a QP in its mean
        # square; the worst of several cases is minimised as a max of norms.
        mean_square = objective == "rms_torque" and (len(self.cases) == 1 or self.combine == "weighted")
        per_case = []
        for sig in signals:
            expr, aux = self._case_expr(objective, sig, mean_square)
            per_case.append(expr)
            epigraphs += aux
        problem = cp.Problem(cp.Minimize(self._combine_expr(per_case)), list(named.values()) + epigraphs)
        if not problem.is_dpp():
            raise RuntimeError("internal error: spring problem is not DPP")
        # OSQP only for the plain QP: with epsilon constraints its ADMM
        # iterations converge too slowly for accurate fronts.
        if problem.is_lp():
            solver = "HIGHS"
        elif problem.is_qp() and not eps_keys:
            solver = "OSQP"
        else:
            solver = "CLARABEL"
        return _Compiled(problem, k, s, eps, rate, named, params, solver, mean_square)

    @staticmethod
    def _power_below(sig: dict, bound) -> cp.Constraint:
        """SOC form of ``P_j <= bound_j`` for the samples of one case.

        ``P = R i**2 + c i`` with ``c = K n qd`` equals ``R (i + e)**2 - R e**2``
        with ``e = c / (2R)`` [A], so ``P <= b`` iff ``x**2 <= y`` with
        ``x = i + e``, ``y = b / R + e**2`` [A^2], iff
        ``||(2x, y/a - a)|| <= y/a + a`` for any ``a > 0``.  ``a = sqrt(1 + e**2)``
        [A] (about ``|x|``) balances the cone entries; unscaled (``a = 1``) the
        cones are badly conditioned.  The cones involve only ``(k, s)`` and
        ``bound``, which keeps the conic problem small.
        """
        y_a = cp.multiply(sig["c_ra"], bound) + sig["e2a"]
        return cp.SOC(y_a + sig["a"], cp.vstack([2 * sig["current_e"], y_a - sig["a"]]), axis=0)

    def _case_expr(self, key: str, sig: dict, mean_square: bool):
        """Convex expression of objective ``key`` for one case, with its epigraph constraints."""
        if key == "peak_torque":
            return cp.maximum(cp.max(sig["tau_up"]), cp.max(-sig["tau_lo"])), []
        if key == "rms_torque":
            return (cp.sum_squares(sig["rms_scaled"]) if mean_square else cp.norm(sig["rms_scaled"], 2)), []
        n = sig["w"].shape[0]
        if key == "peak_power":  # max_j max(P_j, 0)
            t = cp.Variable(nonneg=True)
            return t, [self._power_below(sig, t * np.ones(n))]
        u = cp.Variable(n, nonneg=True)  # step_energy: u_j >= max(P_j, 0)
        return u @ sig["w"], [self._power_below(sig, u)]

    def _combine_expr(self, per_case: list):
        if len(per_case) == 1:
            return per_case[0]
        if self.combine == "worst":
            return cp.maximum(*per_case)
        return sum(w * f for w, f in zip(self.case_weights, per_case))

    def _bound(self, key: str, signals: list, eps: cp.Parameter) -> tuple[dict, list]:
        """Named constraints ``objective key <= eps`` (combined over cases) and their epigraphs."""
        exprs, aux = [], []
        for sig in signals:
            expr, extra = self._case_expr(key, sig, False)
            exprs.append(expr)
            aux += extra
        if self.combine == "worst":
            return {f"eps_{key}:{i}": e <= eps for i, e in enumerate(exprs)}, aux
        if key == "rms_torque":  # sqrt(sum_c w_c rms_c**2) as one norm
            stacked = cp.hstack([math.sqrt(w) * sig["rms_scaled"] for w, sig in zip(self.case_weights, signals)])
            return {f"eps_{key}": cp.norm(stacked, 2) <= eps}, aux
        return {f"eps_{key}": self._combine_expr(exprs) <= eps}, aux


def _padded(index: np.ndarray) -> np.ndarray:
    """``index`` padded with its last entry to a power-of-two length (at least 32)."""
    size = max(32, 1 << (len(index) - 1).bit_length())
    return np.concatenate([index, np.full(size - len(index), index[-1])])


@functools.cache
def _silence_highs_banner() -> None:
    """HiGHS writes a licence banner to the process's stdout (from C++) the first time
    a solver object is built, before cvxpy can switch its output off; build that first
    one with stdout pointed at /dev/null, so quiet runs stay quiet."""
    import highspy

    sys.stdout.flush()
    saved, null = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(null)


def _run(problem: cp.Problem, solver: str, warm: bool) -> tuple[str, float]:
    """Solve; return (status, wall time [s]).  ``warm``: start from the previous
    solution where the solver can (:data:`_WARM_START`).  cvxpy's inaccuracy
    warning is silenced because the status ``optimal_inaccurate`` carries it."""
    if solver == "HIGHS":
        _silence_highs_banner()
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            problem.solve(solver=solver, warm_start=warm and _WARM_START[solver], **_OPTIONS[solver])
        status = st.from_cvxpy(problem.status)
    except cp.SolverError:
        status = st.SOLVER_ERROR
    return status, time.perf_counter() - start


def extreme_samples(phi, offset) -> tuple[np.ndarray, np.ndarray]:
    """Samples that can attain ``max_j`` / ``min_j`` of ``offset_j + k phi_j``.

    For any slope ``k``, ``max_j (offset_j + k phi_j)`` is attained at a
    vertex of the upper convex hull of the points ``(phi_j, offset_j)``, and
    the minimum at a vertex of the lower hull.  A constraint such as
    ``|offset_j + k phi_j - s| <= T`` for all samples is therefore equivalent
    to the same constraint on these few samples (exact, for every ``k`` and
    ``s``), which keeps the current-limit and peak-torque rows small.

    Parameters
    ----------
    phi : array_like, shape (N,)
        Joint angle [rad].
    offset : array_like, shape (N,)
        Torque at ``k = s = 0`` [N m] (any unit).

    Returns
    -------
    upper, lower : numpy.ndarray of int
        Sample indices of the upper and lower hull vertices (by increasing
        ``phi``; may include redundant points, never omits a needed one).
    """
    phi = np.asarray(phi, dtype=float)
    offset = np.asarray(offset, dtype=float)
    return _upper_hull(phi, offset), _upper_hull(phi, -offset)


def _upper_hull(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain, upper part."""
    hull: list[int] = []
    for j in np.lexsort((y, x)):
        while len(hull) >= 2:
            o, a = hull[-2], hull[-1]
            if (x[a] - x[o]) * (y[j] - y[o]) - (y[a] - y[o]) * (x[j] - x[o]) < 0:
                break
            hull.pop()  # a lies on or below the chord o-j
        hull.append(int(j))
    return np.array(hull, dtype=int)


def binding_duals(duals: Mapping, objective_value: float, samples: Mapping) -> dict:
    """Keep the multipliers of binding constraints.

    Parameters
    ----------
    duals : mapping of str to float or array_like
        Multipliers by constraint name.
    objective_value : float
        Optimal objective value; multipliers with magnitude below
        ``1e-6 * max(1, |objective_value|)`` count as inactive.
    samples : mapping of str to numpy.ndarray of int
        For vector constraints, the sample index of each row (rows are the
        samples themselves if a name is absent).

    Returns
    -------
    dict of str to float
        Scalar constraints by name, vector rows as ``"name[j]"`` (sample j).
    """
    threshold = _DUAL_RTOL * max(1.0, abs(objective_value))
    out = {}
    for name, dual in duals.items():
        if dual is None:
            continue
        dual = np.atleast_1d(np.asarray(dual, dtype=float)).ravel()
        if dual.size == 1 and name not in samples:
            if abs(dual[0]) > threshold:
                out[name] = float(dual[0])
            continue
        index = samples.get(name, np.arange(dual.size))
        # a sample repeated in the rows (padding) has the sum of their multipliers
        per_sample = np.bincount(np.searchsorted(np.unique(index), index), weights=dual)
        for sample, value in zip(np.unique(index), per_sample):
            if abs(value) > threshold:
                out[f"{name}[{sample}]"] = float(value)
    return out
