"""Result objects of a controller step and sizes of its QP."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["StepResult", "QPSize"]


def _ro(a):
    if a is None:
        return None
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class StepResult:
    """What one controller step returns (read-only arrays; sequences have one row per step).

    Attributes
    ----------
    u : ndarray, shape (m,)
        The input to apply, ``u(k)`` (line 4 of algorithm 4).  It always lies
        in 𝒰: if a fallback plan (off-nominal: no previous plan, or a state
        the previous plan did not predict) asks for an input outside 𝒰, that
        input is replaced by its Euclidean projection on 𝒰.
    x_pred : ndarray, shape (N + 1, n)
        Predicted states ``x_k ... x_{k+N}`` (row 0 is the measured state).
    u_pred : ndarray, shape (N, m)
        Predicted inputs ``u_k ... u_{k+N-1}`` (row 0 is :attr:`u`).
    r_tilde : ndarray, shape (m,), or None
        The artificial reference: the decision variable of (4.22); for (4.23),
        where it has been eliminated, the value ``H^-1 G x_{k+N}`` it stands
        for (4.12); for (2.27), ``G_θ θ~``.
    theta_tilde : ndarray or None
        The artificial parameter ``θ~`` of (2.27); ``None`` for (4.22), (4.23).
    reference : ndarray, shape (m,)
        The reference ``r_k`` the step was asked to track.
    cost : float
        The cost function of the problem ((4.22)/(4.24), (4.23) or (2.27))
        evaluated at the returned plan; the optimal value ``V*`` when
        :attr:`optimal`.
    status : str
        The solver's status (Clarabel: ``"Solved"``, ``"MaxIterations"``,
        ``"PrimalInfeasible"``, ...; cvxpy: ``"optimal"``, ...;
        ``"SolverError: ..."`` when the solver raised).
    optimal : bool
        The solver returned an optimal solution that violates no constraint by
        more than ``SolverSettings.check_tol``.
    fallback : bool
        The plan is not the solver's: it is the shifted previous plan completed
        by the terminal control law (proof of theorems 4.1, 4.2), or, without
        a previous plan, the terminal control law applied from the current
        state.
    admissible : bool
        The plan satisfies every constraint of the problem (inputs in 𝒰,
        states in 𝒳, terminal state in the terminal set) within ``check_tol``.
        Always true for optimal plans; for a fallback after a nominal step it
        is guaranteed by invariance of the terminal set (up to the tolerance
        the set was computed with).  ``False`` means no admissible plan was
        found: the measured state is outside the feasible set of the problem.
    solve_time : float
        Wall-clock seconds of the whole solve (data update, solver, unpacking).
    solver_time : float
        The solver's own time in seconds: Clarabel's ``solve_time`` (which
        includes its setup time); for the cvxpy backends cvxpy's
        ``solver_stats.solve_time``; ``nan`` when unavailable.
    iterations : int
        Interior-point iterations (``-1`` when unavailable).
    max_violation : float
        Largest violation of a QP constraint by the solver's solution (``0``
        when it satisfies all; ``nan`` when the solver returned nothing).
    """

    u: np.ndarray
    x_pred: np.ndarray
    u_pred: np.ndarray
    r_tilde: np.ndarray | None
    theta_tilde: np.ndarray | None
    reference: np.ndarray
    cost: float
    status: str
    optimal: bool
    fallback: bool
    admissible: bool
    solve_time: float
    solver_time: float
    iterations: int
    max_violation: float

    def __post_init__(self):
        for name in ("u", "x_pred", "u_pred", "r_tilde", "theta_tilde", "reference"):
            object.__setattr__(self, name, _ro(getattr(self, name)))


@dataclass(frozen=True)
class QPSize:
    """Size of a controller's QP as handed to Clarabel.

    ``variables`` counts the decision variables (the measured state is data,
    not a variable); ``constraints = equalities + inequalities`` counts rows
    of ``A z + s = b``; ``nnz_P``, ``nnz_A`` the stored nonzeros (``P`` upper
    triangle).
    """

    variables: int
    equalities: int
    inequalities: int
    nnz_P: int
    nnz_A: int

    @property
    def constraints(self) -> int:
        return self.equalities + self.inequalities

    def __str__(self) -> str:
        return (
            f"{self.variables} variables, {self.constraints} constraints "
            f"({self.equalities} eq + {self.inequalities} ineq)"
        )
