"""One solver-status vocabulary for the convex (cvxpy) and NLP (Ipopt) back ends.

=====================  ======================================================
status                 meaning
=====================  ======================================================
``optimal``            converged to the requested tolerances
``optimal_inaccurate`` converged to looser tolerances; use with care
``infeasible``         no design satisfies the constraints (as detected)
``unbounded``          objective unbounded below / iterates diverge
``solver_error``       numerical or internal failure; result unusable
``iteration_limit``    stopped by an iteration, time or user limit
=====================  ======================================================
"""

from __future__ import annotations

__all__ = [
    "OPTIMAL",
    "OPTIMAL_INACCURATE",
    "INFEASIBLE",
    "UNBOUNDED",
    "SOLVER_ERROR",
    "ITERATION_LIMIT",
    "STATUSES",
    "from_cvxpy",
    "from_ipopt",
    "is_success",
]

OPTIMAL = "optimal"
OPTIMAL_INACCURATE = "optimal_inaccurate"
INFEASIBLE = "infeasible"
UNBOUNDED = "unbounded"
SOLVER_ERROR = "solver_error"
ITERATION_LIMIT = "iteration_limit"
STATUSES = (OPTIMAL, OPTIMAL_INACCURATE, INFEASIBLE, UNBOUNDED, SOLVER_ERROR, ITERATION_LIMIT)

_CVXPY = {
    "optimal": OPTIMAL,
    "optimal_inaccurate": OPTIMAL_INACCURATE,
    "infeasible": INFEASIBLE,
    "infeasible_inaccurate": INFEASIBLE,
    # Reported by e.g. HiGHS presolve; our spring problems are bounded
    # (k in [k_min, k_max], |s| <= k (max|phi| + max_deflection)), so it
    # means infeasible here.
    "infeasible_or_unbounded": INFEASIBLE,
    "unbounded": UNBOUNDED,
    "unbounded_inaccurate": UNBOUNDED,
    "user_limit": ITERATION_LIMIT,
    "solver_error": SOLVER_ERROR,
}

_IPOPT = {
    "Solve_Succeeded": OPTIMAL,
    "Solved_To_Acceptable_Level": OPTIMAL_INACCURATE,
    # Only returned for square problems (no degrees of freedom left).
    "Feasible_Point_Found": OPTIMAL_INACCURATE,
    "Infeasible_Problem_Detected": INFEASIBLE,
    "Diverging_Iterates": UNBOUNDED,
    "Maximum_Iterations_Exceeded": ITERATION_LIMIT,
    "Maximum_CpuTime_Exceeded": ITERATION_LIMIT,
    "Maximum_WallTime_Exceeded": ITERATION_LIMIT,
    "User_Requested_Stop": ITERATION_LIMIT,
    "Search_Direction_Becomes_Too_Small": SOLVER_ERROR,
    "Restoration_Failed": SOLVER_ERROR,
    "Error_In_Step_Computation": SOLVER_ERROR,
    "Not_Enough_Degrees_Of_Freedom": SOLVER_ERROR,
    "Invalid_Problem_Definition": SOLVER_ERROR,
    "Invalid_Option": SOLVER_ERROR,
    "Invalid_Number_Detected": SOLVER_ERROR,
    "Unrecoverable_Exception": SOLVER_ERROR,
    "NonIpopt_Exception_Thrown": SOLVER_ERROR,
    "Insufficient_Memory": SOLVER_ERROR,
    "Internal_Error": SOLVER_ERROR,
    "Unknown": SOLVER_ERROR,  # CasADi's placeholder when Ipopt never returned
}


def from_cvxpy(status: str | None) -> str:
    """Map a cvxpy ``problem.status`` to the project vocabulary.

    Parameters
    ----------
    status : str or None
        cvxpy status string; ``None`` (problem never solved) is an error.

    Returns
    -------
    str
        One of :data:`STATUSES`.
    """
    try:
        return _CVXPY[status]
    except KeyError:
        raise ValueError(f"unknown cvxpy status {status!r}") from None


def from_ipopt(return_status: str) -> str:
    """Map an Ipopt ``return_status`` (CasADi ``stats()``) to the vocabulary.

    Parameters
    ----------
    return_status : str
        E.g. ``"Solve_Succeeded"``.

    Returns
    -------
    str
        One of :data:`STATUSES`.
    """
    try:
        return _IPOPT[return_status]
    except KeyError:
        raise ValueError(f"unknown Ipopt return_status {return_status!r}") from None


def is_success(status: str) -> bool:
    """True for ``optimal`` and ``optimal_inaccurate``."""
    if status not in STATUSES:
        raise ValueError(f"{status!r} is not one of {STATUSES}")
    return status in (OPTIMAL, OPTIMAL_INACCURATE)
