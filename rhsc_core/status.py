"""The status vocabulary of every controller step (one word for one outcome, both packages).

A step's :attr:`~rhsc_core.StepResult.status` says what the solver achieved, in one of six
words; :attr:`~rhsc_core.StepResult.fallback` says whether the applied plan is the solver's or
the fallback plan (the shifted previous plan completed by the terminal law or the equivalent
control, the candidate of the feasibility proofs: theorems 3.1, 4.1, 4.2);
:attr:`~rhsc_core.StepResult.admissible` whether the applied plan satisfies every constraint;
:attr:`~rhsc_core.StepResult.solver_status` keeps the solver's own word.

===================== ========================================================================
status                meaning
===================== ========================================================================
``"optimal"``         the solver converged and its point passed the feasibility check
``"suboptimal"``      the solver finished but its point is not a verified optimum: reduced
                      accuracy (Clarabel ``AlmostSolved``), a constraint violated beyond the
                      check tolerance, or (nonlinear) a local optimum costlier than the certified
                      fallback plan
``"infeasible"``      infeasibility was proved: Clarabel's certificate ``PrimalInfeasible``, or a
                      measured state outside 𝒳 for the nonlinear problems, which constrain it
``"solver_failure"``  the solver stopped for numerical reasons without a proof of anything
                      (SLSQP's "Inequality constraints incompatible" or "Positive directional
                      derivative", Clarabel's ``NumericalError``/``InsufficientProgress``, an
                      exception in the solver, an almost-infeasibility certificate)
``"iteration_limit"`` the solver's iteration limit was reached
``"time_limit"``      the solver's time limit was reached
===================== ========================================================================

A step is *optimal* (``StepResult.optimal``) when ``status == "optimal"`` and no fallback was
applied; every other step counts as non-optimal in :class:`~rhsc_core.ClosedLoopResult`.
"""

from __future__ import annotations

__all__ = [
    "OPTIMAL",
    "SUBOPTIMAL",
    "INFEASIBLE",
    "SOLVER_FAILURE",
    "ITERATION_LIMIT",
    "TIME_LIMIT",
    "STATUSES",
    "from_clarabel",
    "from_cvxpy",
    "from_scipy",
]

OPTIMAL = "optimal"
SUBOPTIMAL = "suboptimal"
INFEASIBLE = "infeasible"
SOLVER_FAILURE = "solver_failure"
ITERATION_LIMIT = "iteration_limit"
TIME_LIMIT = "time_limit"

#: Every value :attr:`rhsc_core.StepResult.status` can take.
STATUSES = (OPTIMAL, SUBOPTIMAL, INFEASIBLE, SOLVER_FAILURE, ITERATION_LIMIT, TIME_LIMIT)

#: Statuses under which the solver claims a solution (it is verified before it is applied).
CONVERGED = (OPTIMAL, SUBOPTIMAL)

_CLARABEL = {
    "Solved": OPTIMAL,
    "AlmostSolved": SUBOPTIMAL,
    "PrimalInfeasible": INFEASIBLE,
    "MaxIterations": ITERATION_LIMIT,
    "MaxTime": TIME_LIMIT,
}


def from_clarabel(status: str) -> str:
    """The vocabulary's word for a Clarabel ``SolverStatus`` (its ``str``)."""
    return _CLARABEL.get(str(status), SOLVER_FAILURE)


def from_cvxpy(status: str, iterations: int = -1, max_iter: int | None = None) -> str:
    """The vocabulary's word for a cvxpy problem status.

    cvxpy reports both of Clarabel's limits as ``"user_limit"``; the iteration count tells
    them apart (``iterations >= max_iter`` is the iteration limit).
    """
    s = str(status)
    if s == "optimal":
        return OPTIMAL
    if s == "optimal_inaccurate":
        return SUBOPTIMAL
    if s == "infeasible":
        return INFEASIBLE
    if s == "user_limit":
        if max_iter is not None and iterations >= max_iter:
            return ITERATION_LIMIT
        return TIME_LIMIT
    return SOLVER_FAILURE


def from_scipy(method: str, status: int, success: bool) -> str:
    """The vocabulary's word for ``scipy.optimize.minimize``'s ``status`` (SLSQP, trust-constr).

    SLSQP: 0 converged, 9 iteration limit, everything else a failure (its mode 4, "Inequality
    constraints incompatible", concerns the linearised subproblem and proves nothing about the
    problem itself).  trust-constr: 1 and 2 converged, 0 the iteration limit.
    """
    if method == "slsqp":
        if status == 0 and success:
            return OPTIMAL
        return ITERATION_LIMIT if status == 9 else SOLVER_FAILURE
    if status in (1, 2) and success:
        return OPTIMAL
    return ITERATION_LIMIT if status == 0 else SOLVER_FAILURE
