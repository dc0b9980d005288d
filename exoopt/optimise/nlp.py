"""Non-convex spring design problems (CasADi Opti + Ipopt).

The RMS electrical power ``sqrt(sum w P**2 / sum w)`` with the convex
quadratic ``P_j(k, s)`` of :mod:`exoopt.optimise.convex` is not convex (``P``
changes sign), so it is minimised -- or bounded by an epsilon constraint --
with Ipopt over the same variables ``(k, s = k phi0)`` and the same
constraints as the convex problems.  The drive signals and the RMS values are
computed by :mod:`exoopt.metrics` on CasADi symbols.  The non-smooth peak and
positive-part objectives are written in smooth epigraph form (slack
variables), which Ipopt needs.

Ipopt finds a local optimum; :func:`solve` therefore starts it from several
points, by default the optima of the four convex objectives, and keeps the
best converged result.  Each combination of (objective, epsilon-constrained
objectives, fixed rate or not, sizes, motor) is built once per worker thread
(:mod:`exoopt.optimise.reuse`); the motions, bounds, epsilon values, the fixed
rate and the start point are Opti parameters / initial values.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import casadi as ca

from exoopt.metrics import drive_signals, rms
from exoopt.optimise import status as st
from exoopt.optimise.convex import CONVEX_OBJECTIVES, SpringDesign, SpringProblem, binding_duals
from exoopt.optimise.reuse import reuse

__all__ = ["solve", "convex_starts"]

_RMS_OBJECTIVES = ("rms_torque", "rms_power")
_IPOPT_PLUGIN = {"print_time": False}
_SIGNALS = ("phi", "tau_joint", "qd", "qdd")  # per-sample parameters of every case
_IPOPT_OPTIONS = {"print_level": 0, "sb": "yes", "tol": 1e-10, "max_iter": 500}


@dataclass(frozen=True)
class _Compiled:
    opti: ca.Opti
    k: ca.MX
    s: ca.MX
    objective: ca.MX
    eps: dict
    rate: ca.MX | None
    named: dict
    params: dict
    owner: list = field(default_factory=lambda: [None])  # [token of the problem whose data are set]


def convex_starts(problem: SpringProblem, eps: Mapping | None = None, rate: float | None = None):
    """Start points from the optima of the convex objectives.

    Parameters
    ----------
    problem : SpringProblem
    eps : mapping of str to float, optional
        Epsilon constraints; those on convex objectives are imposed on the
        convex solves (the others cannot be).
    rate : float, optional
        Fixed spring rate [N m/rad].

    Returns
    -------
    list of SpringDesign
        One per convex objective, in :data:`CONVEX_OBJECTIVES` order
        (failed solves included; check ``status``).
    """
    convex_eps = {key: v for key, v in (eps or {}).items() if key in CONVEX_OBJECTIVES}
    return [
        problem.solve(objective, {k: v for k, v in convex_eps.items() if k != objective}, rate)
        for objective in CONVEX_OBJECTIVES
    ]


def solve(
    problem: SpringProblem,
    objective: str = "rms_power",
    eps: Mapping | None = None,
    rate: float | None = None,
    starts: Sequence | None = None,
) -> SpringDesign:
    """Minimise any objective (typically ``rms_power``) with Ipopt, multi-started.

    Parameters
    ----------
    problem : SpringProblem
        Load cases, drive and constraints.
    objective : str, default "rms_power"
        One of :data:`exoopt.optimise.convex.OBJECTIVES`.
    eps : mapping of str to float, optional
        Epsilon constraints ``f <= eps[f]`` on other objectives (any,
        including ``rms_power``) [objective units].
    rate : float, optional
        Fixed spring rate [N m/rad]; only the balance point is optimised.
    starts : sequence of (rate, balance_point) or SpringDesign, optional
        Start points ([N m/rad], [rad]; a NaN balance point with rate 0 means
        no spring).  Default: :func:`convex_starts`.

    Returns
    -------
    SpringDesign
        The best converged run (lowest objective); ``solver == "IPOPT"``,
        ``solve_time`` summed over all runs (convex start solves excluded).
        If no run converged, the status of the first run.  If no start is
        available because every convex start failed, that (convex) status:
        the convex constraints are a subset of these, so this problem is
        infeasible as well.
    """
    eps = problem.check_request(objective, eps, rate)
    if starts is None:
        designs = convex_starts(problem, eps, rate)
        starts = [d for d in designs if st.is_success(d.status)]
        if not starts:
            first = designs[0]
            return SpringDesign(math.nan, math.nan, objective, math.nan, first.status, "IPOPT", 0.0, {}, eps)
    points = [_as_ks(p, rate) for p in starts]
    if not points:
        raise ValueError("starts must contain at least one start point")
    compiled = _compiled(problem, objective, tuple(sorted(eps)), rate is not None)
    for key, value in eps.items():
        compiled.opti.set_value(compiled.eps[key], value)
    if rate is not None:
        compiled.opti.set_value(compiled.rate, float(rate))
    best = None
    first_status = None
    total = 0.0
    for k0, s0 in points:
        status, result, elapsed = _run(compiled, problem, k0, s0)
        total += elapsed
        first_status = first_status or status
        if result is not None and (best is None or result[2] < best[1][2]):
            best = (status, result)
    if best is None:
        return SpringDesign(math.nan, math.nan, objective, math.nan, first_status, "IPOPT", total, {}, eps)
    status, (k, s, value, duals) = best
    k_rate, balance = SpringProblem.design_from_ks(float(rate) if rate is not None else k, s)
    return SpringDesign(k_rate, balance, objective, value, status, "IPOPT", total, duals, eps)


def _as_ks(point, rate: float | None) -> tuple[float, float]:
    """Initial (k, s) from a SpringDesign or a (rate, balance_point) pair.

    With a fixed ``rate`` the start's balance point is kept and ``k = rate``.
    A NaN balance point (rate-0 design) starts from ``s = 0``.
    """
    if isinstance(point, SpringDesign):
        k0, balance = point.rate, point.balance_point
    else:
        k0, balance = point
    if not (math.isfinite(k0) and k0 >= 0):
        raise ValueError(f"start rate must be finite and >= 0, got {k0!r}")
    if math.isnan(balance) and k0 != 0:
        raise ValueError("a start with a NaN balance point must have rate 0")
    if rate is not None:
        k0 = float(rate)
    return float(k0), 0.0 if math.isnan(balance) else float(k0 * balance)


def _run(compiled: _Compiled, problem: SpringProblem, k0: float, s0: float):
    """One Ipopt run; returns (status, (k, s, value, duals) or None, time [s])."""
    opti = compiled.opti
    opti.set_initial(compiled.k, k0)
    opti.set_initial(compiled.s, s0)
    start = time.perf_counter()
    try:
        sol = opti.solve()
    except RuntimeError:
        return st.from_ipopt(opti.stats()["return_status"]), None, time.perf_counter() - start
    elapsed = time.perf_counter() - start
    status = st.from_ipopt(sol.stats()["return_status"])
    value = float(sol.value(compiled.objective))
    samples = problem._samples()
    for case, (up, lo) in zip(problem.cases, problem.extreme_rows()):
        samples[f"eps_peak_torque_max:{case.name}"], samples[f"eps_peak_torque_min:{case.name}"] = up, lo
    duals = binding_duals({problem._case_named(name): sol.value(opti.dual(c)) for name, c in compiled.named.items()},
                          value, samples)
    return status, (float(sol.value(compiled.k)), float(sol.value(compiled.s)), value, duals), elapsed


def _compiled(problem: SpringProblem, objective: str, eps_keys: tuple, fixed_rate: bool) -> _Compiled:
    """The Opti problem of this structure (built once per worker thread), loaded with this problem's data."""
    rows = problem.extreme_rows()
    key = (objective, eps_keys, fixed_rate, problem.max_spring_torque is not None, problem.motor,
           problem.enforce_current_limit, problem.combine, problem.case_weights,
           tuple((c.t.size, up.size, lo.size) for c, (up, lo) in zip(problem.cases, rows)))
    compiled = reuse("ipopt spring problem", key, lambda: _build(problem, objective, eps_keys, fixed_rate))
    token = problem._cache.setdefault("token", object())
    if compiled.owner[0] is token:
        return compiled
    opti, p = compiled.opti, compiled.params
    for name, value in problem._scalars().items():  # those this structure has
        if name in p:
            opti.set_value(p[name], value)
    for i, (case, (up, lo)) in enumerate(zip(problem.cases, rows)):
        for name in _SIGNALS:
            value = getattr(case, name)
            opti.set_value(p[f"{name}:{i}"], value)
            opti.set_value(p[f"{name}_up:{i}"], value[up])
            opti.set_value(p[f"{name}_lo:{i}"], value[lo])
        opti.set_value(p[f"weights:{i}"], case.weights)
    compiled.owner[0] = token
    return compiled


def _build(problem: SpringProblem, objective: str, eps_keys: tuple, fixed_rate: bool) -> _Compiled:
    """Build the Opti problem with every number of the motions and bounds as an Opti parameter.

    Only sizes, the motor and the choice of constraints come from ``problem``;
    the extreme samples (:meth:`SpringProblem.extreme_rows`) are parameters of their own. Constraint names
    carry the case index (``current_max:0``), renamed by :func:`_run`.
    """
    opti = ca.Opti()
    params: dict[str, ca.MX] = {}

    def par(name: str, rows: int = 1, cols: int = 1) -> ca.MX:
        params[name] = opti.parameter(rows, cols)
        return params[name]

    k = opti.variable()
    s = opti.variable()
    phi_min, phi_max, dmax = par("phi_min"), par("phi_max"), par("max_deflection")
    named = {
        "k_min": k >= par("k_min"),
        "k_max": k <= par("k_max"),
        "deflection_flexion": k * phi_max - s <= dmax * k,
        "deflection_extension": s - k * phi_min <= dmax * k,
    }
    if problem.max_spring_torque is not None:
        tau_s = par("max_spring_torque")
        named["spring_torque_flexion"] = k * phi_max - s <= tau_s
        named["spring_torque_extension"] = s - k * phi_min <= tau_s
    rate = None
    if fixed_rate:
        rate = opti.parameter()
        named["rate_fixed"] = k == rate
    motor = problem.motor
    signals = []
    for i, (case, (up, lo)) in enumerate(zip(problem.cases, problem.extreme_rows())):
        sig = {"w": par(f"weights:{i}", case.t.size)}
        for tag, n in (("", case.t.size), ("_up", up.size), ("_lo", lo.size)):
            phi, tau_joint, qd, qdd = (par(f"{name}{tag}:{i}", n) for name in _SIGNALS)
            sig[f"tau{tag}"], sig[f"current{tag}"], sig[f"power{tag}"] = drive_signals(
                tau_joint + k * phi - s, qd, qdd, motor)
        signals.append(sig)
        if problem.enforce_current_limit and math.isfinite(motor.current_limit):
            named[f"current_max:{i}"] = sig["current_up"] <= motor.current_limit
            named[f"current_min:{i}"] = sig["current_lo"] >= -motor.current_limit
    eps = {}
    for key in eps_keys:
        eps[key] = opti.parameter()
        if problem.combine == "worst":
            for i, sig in enumerate(signals):
                named.update(_worst_bound(opti, key, i, sig, eps[key]))
        else:
            per_case = [_case_expr(opti, key, sig) for sig in signals]
            named[f"eps_{key}"] = _weighted(problem, key, per_case) <= eps[key]
    per_case = [_case_expr(opti, objective, sig) for sig in signals]
    if len(per_case) == 1:
        f = per_case[0]
    elif problem.combine == "worst":
        f = opti.variable()  # epigraph of the max over cases
        for fc in per_case:
            opti.subject_to(fc <= f)
    else:
        f = _weighted(problem, objective, per_case)
    for constraint in named.values():
        opti.subject_to(constraint)
    opti.minimize(f)
    opti.solver("ipopt", _IPOPT_PLUGIN, _IPOPT_OPTIONS)
    return _Compiled(opti, k, s, f, eps, rate, named, params)


def _weighted(problem: SpringProblem, key: str, per_case: list):
    if key in _RMS_OBJECTIVES:
        return ca.sqrt(sum(w * f**2 for w, f in zip(problem.case_weights, per_case)))
    return sum(w * f for w, f in zip(problem.case_weights, per_case))


def _worst_bound(opti: ca.Opti, key: str, i: int, sig: dict, eps: ca.MX) -> dict:
    """Named constraints ``objective key of case i <= eps``; peaks sample-wise (no slack)."""
    if key == "peak_torque":
        return {f"eps_{key}_max:{i}": sig["tau_up"] <= eps, f"eps_{key}_min:{i}": -sig["tau_lo"] <= eps}
    if key == "peak_power":
        return {f"eps_{key}:{i}": sig["power"] <= eps}
    return {f"eps_{key}:{i}": _case_expr(opti, key, sig) <= eps}


def _case_expr(opti: ca.Opti, key: str, sig: dict):
    """Smooth expression of objective ``key`` for one case (adds epigraph slacks)."""
    if key == "rms_torque":
        return rms(sig["tau"], sig["w"])
    if key == "rms_power":
        return rms(sig["power"], sig["w"])
    if key == "peak_torque":
        z = opti.variable()
        opti.subject_to(sig["tau_up"] <= z)
        opti.subject_to(-sig["tau_lo"] <= z)
        return z
    if key == "peak_power":
        z = opti.variable()
        opti.subject_to(z >= 0)
        opti.subject_to(sig["power"] <= z)
        return z
    u = opti.variable(sig["w"].numel())  # step_energy: u_j >= max(P_j, 0)
    opti.subject_to(u >= 0)
    opti.subject_to(sig["power"] <= u)
    return ca.dot(sig["w"], u)
