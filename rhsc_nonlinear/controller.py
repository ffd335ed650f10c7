"""Receding horizon sliding control for nonlinear systems (thesis chapter 3).

:class:`RHSC` solves, at each time step, the CFTOC problem

* ``formulation="psi"`` -- (3.22) SISO / (3.42) MIMO: ``min ||W S_{k+1}||_F^2``
  with ``s_i = Ψ(x_i, r)``, ``i = k+1 .. k+N``, over ``N`` inputs and states;
* ``formulation="difference"`` -- (3.25) / (3.45): ``s_i = D(e)_i`` with
  ``e_i = h(x_i) - r_i`` over ``N̄ = N + l`` inputs and states;

subject to ``x_{i+1} = f(x_i, u_i)``, ``x_i ∈ 𝒳``, ``u_i ∈ 𝒰``, optional rate
bounds ``|u_i - u_{i-1}| <= du`` and the terminal set ``x_{k+N} ∈ 𝒮``.  The
weight ``W`` is that of (6.23) (identity by default: (3.22)).  Both
formulations have the same optimum; the extra inputs ``u_{k+N} ..`` of (3.25)
have no effect on the cost (relative degree), the extra states ``x_{k+N+1} ..
x_{k+N̄-1}`` are kept in 𝒳 as (3.25) states.

Each step is warm-started from the shifted previous plan with the equivalent
control appended (3.33), remark 3.3.  That same sequence is the fallback when
the solver fails or returns a costlier point (theorem 3.1: it is feasible
whenever the previous plan was and the model is exact; (3.30): its cost is
``V*(x(k)) - ||W s_{k+1}||^2``).  The step result says ``fallback=True`` then.

There is no hidden state: :meth:`RHSC.step` takes the previous
:class:`StepResult` explicitly (``previous=``), and the controller object is
immutable.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from invsets import Polytope
from invsets import _validate as check
from invsets.errors import (
    AssumptionError,
    DimensionError,
    EmptySetError,
    NonFiniteError,
    ParameterError,
    UnboundedSetError,
)

from .equivalent import equivalent_control, explicit_value
from .errors import EquivalentControlError
from .model import NonlinearModel, _as_vector
from .nlp import SOLVERS, TRANSCRIPTIONS, HorizonNLP
from .sliding import DifferenceOperator, SlidingSurface, sample_points

__all__ = ["NLPSettings", "StepResult", "RHSC", "FORMULATIONS", "STATUSES"]

FORMULATIONS = ("psi", "difference")
STATUSES = ("optimal", "fallback", "suboptimal", "infeasible")


@dataclass(frozen=True)
class NLPSettings:
    """Solver settings shared by :class:`RHSC` and :class:`~rhsc_nonlinear.DeltaInputMPC`.

    Parameters
    ----------
    solver : {"slsqp", "trust-constr"}
        scipy method.  SLSQP is the default (fewer iterations and less overhead
        on these small problems, see ``benchmarks/results/rhsc_nonlinear.md``).
    transcription : {"sequential", "simultaneous"}
        Single shooting (inputs only) or the thesis' simultaneous form (states
        and inputs, model as equality constraints); see :mod:`rhsc_nonlinear.nlp`.
    tol : float
        SLSQP ``ftol`` (trust-constr ``gtol``/``xtol``).
    max_iterations : int
        Iteration limit per step; reaching it is a solver failure (fallback).
    feasibility_tol : float
        Largest constraint violation (normalised rows) accepted when a plan is
        verified after the solve.
    warm_start : bool
        Start from the shifted plan (3.33); ``False`` starts every step cold
        (and disables the fallback).  Must be a bool (``"no"`` is rejected).
    cost_rtol : float
        The solver's point replaces the shifted plan only when its cost is at
        most ``J_shift * (1 + cost_rtol) + 1e-14``.
    check_samples : int
        Sample points of 𝒳 for the relative-degree and derivative checks.
    relative_degree_tol : float
        Relative change of an output below which it counts as independent of the inputs.
    derivative_rtol : float
        Allowed relative gap between user Jacobians and central differences.
    """

    solver: str = "slsqp"
    transcription: str = "sequential"
    tol: float = 1e-10
    max_iterations: int = 100
    feasibility_tol: float = 1e-6
    warm_start: bool = True
    cost_rtol: float = 1e-9
    check_samples: int = 8
    relative_degree_tol: float = 1e-9
    derivative_rtol: float = 1e-4

    def __post_init__(self) -> None:
        check.choice(self.solver, "NLPSettings.solver", SOLVERS)
        check.choice(self.transcription, "NLPSettings.transcription", TRANSCRIPTIONS)
        # stored as plain float / int (numpy scalars are accepted and converted)
        for name in (
            "tol",
            "feasibility_tol",
            "cost_rtol",
            "relative_degree_tol",
            "derivative_rtol",
        ):
            object.__setattr__(self, name, check.positive_float(getattr(self, name), f"NLPSettings.{name}"))
        for name in ("max_iterations", "check_samples"):
            object.__setattr__(self, name, check.positive_int(getattr(self, name), f"NLPSettings.{name}"))
        if not isinstance(self.warm_start, (bool, np.bool_)):
            raise ParameterError(
                f"NLPSettings.warm_start must be True or False, got {self.warm_start!r}"
            )
        object.__setattr__(self, "warm_start", bool(self.warm_start))


def _ro(a) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class StepResult:
    """One controller step: the applied input, the plan, and how it was obtained.

    Attributes
    ----------
    u : ndarray (m,)
        Input to apply, ``u(k) = u_k*`` (algorithm 2, line 4).
    U : ndarray (M, m)
        Planned inputs ``u_k .. u_{k+M-1}`` (``M = N`` or ``N̄``).
    X : ndarray (M + 1, n)
        Predicted states ``x_k .. x_{k+M}``, the model rolled out under ``U``.
    Y : ndarray (M + 1, p)
        Predicted outputs ``h(x_k) .. h(x_{k+M})``.
    S : ndarray (N, p)
        Sliding variables ``s_{k+1} .. s_{k+N}`` (RHSC; empty for the delta-input MPC).
    cost : float
        Objective of the applied plan (``||W S_{k+1}||_F^2`` for RHSC).
    status : str
        ``"optimal"`` (solver converged, plan verified), ``"fallback"`` (the
        shifted plan (3.33) was applied), ``"suboptimal"`` (solver failed, no
        shifted plan, but its point is feasible), ``"infeasible"`` (no feasible
        plan found; ``u`` is the solver's best effort).
    fallback : bool
        True when the shifted plan (3.33) replaced the solver's point.
    iterations : int
        Solver iterations.
    solve_time : float
        Wall time of the solver call [s].
    solver_success : bool
    solver_message : str
    constraint_violation : float
        Largest violation of the applied plan (normalised rows).
    candidate_cost : float or None
        Cost of the shifted plan (3.33) at this step, ``V(x(k), U°)`` of (3.30);
        ``None`` without a previous plan.
    candidate_certified : bool
        The shifted plan used the equivalent control for its appended inputs
        (else it held the last input because ``u_eq`` did not exist in 𝒰).
    warm_start : str
        ``"shifted"`` or ``"cold"``.
    reference : ndarray
        The reference window used, rows ``r_k ..``.
    """

    u: np.ndarray
    U: np.ndarray
    X: np.ndarray
    Y: np.ndarray
    S: np.ndarray
    cost: float
    status: str
    fallback: bool
    iterations: int
    solve_time: float
    solver_success: bool
    solver_message: str
    constraint_violation: float
    candidate_cost: float | None
    candidate_certified: bool
    warm_start: str
    reference: np.ndarray

    @property
    def ok(self) -> bool:
        """True for ``"optimal"`` and ``"fallback"``: a verified feasible plan is applied."""
        return self.status in ("optimal", "fallback")


def _check_polytope(name: str, P, n: int, bounded: bool = False) -> Polytope:
    if not isinstance(P, Polytope):
        raise DimensionError(f"{name} must be an invsets.Polytope, got {type(P).__name__}")
    if P.n != n:
        raise DimensionError(f"{name} lives in R^{P.n}, expected R^{n}")
    if P.is_empty:
        raise EmptySetError(f"{name} is empty")
    if bounded and not P.is_bounded:
        raise UnboundedSetError(f"{name} must be bounded (a polytope)")
    return P


class _HorizonController:
    """Shared machinery: validation, reference windows, guesses, solve, verify, fall back."""

    def _setup_common(self, model, X, U, du_max, reference, settings, terminal_set):
        if not isinstance(model, NonlinearModel):
            raise DimensionError(f"model must be a NonlinearModel, got {type(model).__name__}")
        settings = NLPSettings() if settings is None else settings
        if not isinstance(settings, NLPSettings):
            raise DimensionError(f"settings must be NLPSettings, got {type(settings).__name__}")
        X = _check_polytope("X", X, model.n)
        U = _check_polytope("U", U, model.m, bounded=True)
        if terminal_set is not None:
            terminal_set = _check_polytope("terminal_set", terminal_set, model.n)
        if du_max is not None:
            du = np.asarray(du_max, dtype=float).ravel()
            if du.size == 1 and model.m > 1:
                du = np.full(model.m, du[0])
            if du.shape != (model.m,):
                raise DimensionError(f"du_max must have {model.m} entries, got shape {du.shape}")
            if not (np.all(np.isfinite(du)) and np.all(du > 0)):
                raise NonFiniteError(f"du_max must be finite and positive, got {du.tolist()}")
            du_max = _ro(du)
        r = np.zeros(model.p) if reference is None else np.asarray(reference, dtype=float).ravel()
        if r.shape != (model.p,):
            raise DimensionError(f"reference must have {model.p} entries, got shape {r.shape}")
        if not np.all(np.isfinite(r)):
            raise NonFiniteError(f"reference contains NaN or inf: {r.tolist()}")
        d = self.__dict__
        d.update(
            model=model,
            X=X,
            U=U,
            du_max=du_max,
            reference=_ro(r),
            settings=settings,
            terminal_set=terminal_set,
        )
        uc, _ = U.chebyshev_center()
        d["_u_center"] = np.asarray(uc, dtype=float)
        V = U.vertices
        d["_u_box"] = (V.min(axis=0), V.max(axis=0))
        # probe the model once at the centres (shapes, finiteness)
        xc, _ = X.chebyshev_center()
        model.output(model.step(np.asarray(xc, dtype=float), self._u_center))

    def __setattr__(self, name, value):
        raise AttributeError(
            f"{type(self).__name__} is immutable; use with_settings() or build a new one"
        )

    def _x(self, x) -> np.ndarray:
        try:
            x = np.asarray(x, dtype=float)
        except (TypeError, ValueError) as exc:
            raise DimensionError(f"x must be numeric ({exc})") from None
        if x.size != self.model.n:
            raise DimensionError(f"x must have {self.model.n} entries, got shape {x.shape}")
        x = x.reshape(self.model.n)
        if not np.all(np.isfinite(x)):
            raise NonFiniteError(f"x contains NaN or inf: {x.tolist()}")
        return x

    def _plan(self, U) -> np.ndarray:
        """An input sequence of the horizon's ``M`` rows, checked (shape, numbers, finiteness)."""
        M, m = self.nlp.M, self.model.m
        try:
            U = np.asarray(U, dtype=float)
        except (TypeError, ValueError) as exc:
            raise DimensionError(f"U must be numeric ({exc})") from None
        if U.size != M * m:
            raise DimensionError(
                f"U must have {M} rows of {m} inputs (the horizon), got shape {U.shape}"
            )
        U = U.reshape(M, m)
        if not np.all(np.isfinite(U)):
            raise NonFiniteError("U contains NaN or inf")
        return U

    def _window(self, r, rows: int) -> np.ndarray:
        """Reference rows ``r_k .. r_{k+rows-1}``: ``None`` (default), a constant, or a preview (held at the end)."""
        p = self.model.p
        R = self.reference if r is None else np.asarray(r, dtype=float)
        if R.ndim == 0 or (R.ndim == 1 and R.size == p):
            R = R.reshape(1, p)
        elif R.ndim == 1 and p == 1:
            R = R.reshape(-1, 1)
        if R.ndim != 2 or R.shape[1] != p or R.shape[0] < 1:
            raise DimensionError(
                f"r must be a vector of {p} entries or a preview of shape (rows, {p}), "
                f"got shape {np.shape(r)}"
            )
        if not np.all(np.isfinite(R)):
            raise NonFiniteError("r contains NaN or inf")
        if R.shape[0] < rows:
            R = np.vstack([R, np.repeat(R[-1:], rows - R.shape[0], axis=0)])
        return R[:rows]

    def _u_prev(self, u_prev, previous):
        if previous is not None and not isinstance(previous, StepResult):
            raise DimensionError(f"previous must be a StepResult, got {type(previous).__name__}")
        if u_prev is not None:
            return _as_vector("u_prev", u_prev, self.model.m)
        if previous is not None:
            return np.asarray(previous.u, dtype=float)
        return None

    def with_settings(self, **changes):
        """A new controller with :class:`NLPSettings` fields replaced (e.g. ``max_iterations=1``)."""
        return self._rebuild(settings=dataclasses.replace(self.settings, **changes))

    # -- the step --------------------------------------------------------------------------------
    def _run(self, x, R, u_prev, previous, cost, extra) -> StepResult:
        st = self.settings
        mdl = self.model
        M = self.nlp.M
        cand = None
        cand_cert = False
        if previous is not None and st.warm_start:
            if previous.U.shape != (M, mdl.m):
                raise DimensionError(
                    f"previous.U has shape {previous.U.shape}, this controller plans "
                    f"({M}, {mdl.m}): pass a result of the same controller"
                )
            try:
                cand, cand_cert = self._shifted(x, R, np.asarray(previous.U))
            except NonFiniteError:
                cand = None
        if cand is not None:
            Xg, Ug = cand
        else:
            Xg, Ug = self._cold(x, R, u_prev)
        out = self.nlp.solve(x, cost, Xg, Ug, u_prev)
        x_ok = bool(self.X.contains(x, st.feasibility_tol))

        def evaluate(Useq):
            try:
                Xs = mdl.rollout(x, Useq)
            except NonFiniteError:
                return None
            J = float(cost(Xs, Useq, False))
            v = self.nlp.violation(Xs, Useq, u_prev)
            return Xs, Useq, J, v

        sol = evaluate(out.U)
        c_eval = evaluate(cand[1]) if cand is not None else None
        sol_feasible = (
            sol is not None and x_ok and np.isfinite(sol[2]) and sol[3] <= st.feasibility_tol
        )
        cand_feasible = (
            c_eval is not None
            and x_ok
            and np.isfinite(c_eval[2])
            and c_eval[3] <= st.feasibility_tol
        )
        fallback = False
        if (
            out.success
            and sol_feasible
            and (not cand_feasible or sol[2] <= c_eval[2] * (1 + st.cost_rtol) + 1e-14)
        ):
            chosen, status = sol, "optimal"
        elif cand_feasible:
            chosen, status, fallback = c_eval, "fallback", True
        elif sol_feasible:
            chosen, status = sol, "suboptimal"
        else:
            status = "infeasible"
            chosen = sol if sol is not None else evaluate(Ug)
            if chosen is None:  # the model blew up on both: report the guess without states
                chosen = (np.full((M + 1, mdl.n), np.nan), np.asarray(Ug), np.nan, np.inf)
        Xs, Us, J, v = chosen
        msg = out.message
        if fallback and out.success:
            msg = f"{out.message}; solver point costlier than the shifted plan (3.33), which was applied"
        if not x_ok:
            msg = f"x(k) is outside X: (3.22) is infeasible ({out.message})"
        Y = (
            np.array([mdl.output(xx) for xx in Xs])
            if np.all(np.isfinite(Xs))
            else np.full((M + 1, mdl.p), np.nan)
        )
        S = (
            extra(Xs, R)
            if np.all(np.isfinite(Xs))
            else np.full((getattr(self, "N", M), mdl.p), np.nan)
        )
        return StepResult(
            u=_ro(Us[0]),
            U=_ro(Us),
            X=_ro(Xs),
            Y=_ro(Y),
            S=_ro(S),
            cost=float(J),
            status=status,
            fallback=fallback,
            iterations=out.iterations,
            solve_time=out.solve_time,
            solver_success=out.success,
            solver_message=msg,
            constraint_violation=float(v),
            candidate_cost=None if c_eval is None else float(c_eval[2]),
            candidate_certified=bool(cand_cert and cand is not None),
            warm_start="shifted" if cand is not None else "cold",
            reference=_ro(R),
        )


class RHSC(_HorizonController):
    """Receding horizon sliding controller for ``x+ = f(x, u)``, ``y = h(x)`` (3.22)/(3.25), (3.42)/(3.45).

    Parameters
    ----------
    model : NonlinearModel
        The prediction model (3.8)-(3.9).
    operators : sequence of DifferenceOperator
        One per output; the number of coefficients is the output's relative
        degree, checked on samples of 𝒳 (assumption 3.1/3.2).  Signs follow
        the user: ``(rho, -1)`` is (3.54), ``(-rho, 1)`` the chapter-4 form.
    X, U : Polytope
        State and input constraints (3.52)-(3.53); 𝒰 must be bounded.
    N : int
        Prediction horizon.
    formulation : {"psi", "difference"}
        (3.22)/(3.42) or (3.25)/(3.45).
    terminal_set : Polytope, optional
        𝒮 of (3.17), e.g. ``invsets.examples.oscillator_sets()["S"]``.
    W : array_like, optional
        Weight of (6.23): a ``(p, p)`` matrix or the ``p`` diagonal entries.
    du_max : array_like, optional
        Rate bounds ``|u_i - u_{i-1}| <= du_max`` (6.16), ``u_{k-1} = u(k-1)``.
        Theorem 3.1 does not cover them (the appended ``u_eq`` may violate a
        rate bound), the shifted plan is then verified like any other.
    reference : array_like, optional
        Default constant reference ``r`` (length ``p``; zeros if omitted).
    equivalent_control : callable, optional
        ``u_eq(x, R1) -> u`` in closed form, ``R1`` the reference rows
        ``r_{k+1} .. r_{k+1+l}``; checked to solve (3.14) on samples.  Root
        finding on (3.14)/(3.34) when omitted (needs ``m == p``).
    settings : NLPSettings

    Raises
    ------
    DimensionError, NonFiniteError
        Wrong shapes or non-finite values from the model or the arguments.
    RelativeDegreeError
        Operators that do not match the model's relative degrees.
    AssumptionError
        Root finding on a non-square system, or an explicit ``u_eq`` that does
        not solve (3.14).
    DerivativeError
        User Jacobians that disagree with finite differences.
    ParameterError
        An all-zero ``W``.

    Examples
    --------
    See ``docs/nonlinear.md`` and :func:`rhsc_nonlinear.examples.oscillator_rhsc`.
    """

    def __init__(
        self,
        model: NonlinearModel,
        operators,
        X: Polytope,
        U: Polytope,
        N: int,
        *,
        formulation: str = "psi",
        terminal_set: Polytope | None = None,
        W=None,
        du_max=None,
        reference=None,
        equivalent_control: Callable | None = None,
        settings: NLPSettings | None = None,
    ) -> None:
        check.choice(formulation, "formulation", FORMULATIONS, func="RHSC")
        N = check.positive_int(N, "N", func="RHSC")
        if isinstance(operators, DifferenceOperator):
            operators = (operators,)
        self._setup_common(model, X, U, du_max, reference, settings, terminal_set)
        settings = self.settings
        d = self.__dict__
        d["_init_args"] = dict(
            model=model,
            operators=tuple(operators),
            X=X,
            U=U,
            N=int(N),
            formulation=formulation,
            terminal_set=terminal_set,
            W=W,
            du_max=du_max,
            reference=reference,
            equivalent_control=equivalent_control,
        )
        surface = SlidingSurface(model, operators, self._u_center)
        d.update(
            N=int(N),
            formulation=formulation,
            surface=surface,
            operators=surface.operators,
            l=surface.l,
            explicit_equivalent_control=equivalent_control,
        )
        p = model.p
        if W is None:
            Wm = np.eye(p)
        else:
            Wm = np.asarray(W, dtype=float)
            if Wm.ndim <= 1:
                Wm = np.diag(Wm.reshape(-1)) if Wm.size == p else None
            if Wm is None or Wm.shape != (p, p):
                raise DimensionError(
                    f"W must be ({p}, {p}) or {p} diagonal entries, got shape {np.shape(W)}"
                )
            if not np.all(np.isfinite(Wm)):
                raise NonFiniteError("W contains NaN or inf")
            if not np.any(Wm):
                raise ParameterError(
                    "W is all zeros: the cost ||W S||^2 would be identically 0 and every feasible "
                    "plan optimal; give nonzero weights (identity by default)"
                )
        d["W"] = _ro(Wm)
        d["_WtW"] = Wm.T @ Wm
        if equivalent_control is None and model.m != p:
            raise AssumptionError(
                f"the equivalent control is found by root finding on (3.34), which needs m = p; "
                f"the model has m = {model.m}, p = {p}: pass equivalent_control="
            )
        if equivalent_control is not None and not callable(equivalent_control):
            raise DimensionError("equivalent_control must be callable u_eq(x, R1) or None")
        # wrong user Jacobians first: the relative-degree test uses them (a wrong B would be
        # reported as a singular decoupling matrix)
        if model.f_jac is not None or model.h_jac is not None:
            surface.check_derivatives(X, U, rtol=settings.derivative_rtol)
        surface.check_relative_degrees(X, U, settings.check_samples, settings.relative_degree_tol)
        if equivalent_control is not None:
            R1 = np.broadcast_to(self.reference, (self.l + 1, p))
            for xs in sample_points(X, settings.check_samples):
                u = explicit_value(equivalent_control, xs, R1, model.m)
                if not np.all(np.isfinite(u)):
                    raise NonFiniteError(
                        f"the explicit equivalent control returned NaN or inf at "
                        f"x = {np.round(xs, 6).tolist()}: u = {u.tolist()}"
                    )
                s = surface.next_sliding(xs, u, R1)
                if np.max(np.abs(s)) > 1e-6 * (1.0 + np.max(np.abs(xs))):
                    raise AssumptionError(
                        f"the explicit equivalent control does not solve s_{{k+1}} = 0 (3.14): at "
                        f"x = {np.round(xs, 6).tolist()} it gives u = {np.round(u, 6).tolist()} and "
                        f"s_{{k+1}} = {np.round(s, 9).tolist()}"
                    )
        M = self.N + (self.l if formulation == "difference" else 0)
        d["horizon"] = M
        term = None
        if terminal_set is not None:
            term = (terminal_set & X).minimal()
            if term.is_empty:
                raise EmptySetError("terminal_set ∩ X is empty")
        sets = []
        for i in range(1, M + 1):
            if i == self.N:
                sets.append(term if term is not None else X)
            elif i < M:
                sets.append(X)
            else:  # last state of the horizon: (3.22) constrains x_{k+N} (terminal), (3.25) not x_{k+N̄}
                sets.append(None)
        d["nlp"] = HorizonNLP(
            model,
            M,
            sets,
            U,
            self.du_max,
            settings.transcription,
            settings.solver,
            settings.tol,
            settings.max_iterations,
        )

    def _rebuild(self, **changes) -> RHSC:
        args = dict(self._init_args)
        settings = changes.pop("settings", self.settings)
        args.update(changes)
        return RHSC(settings=settings, **args)

    # -- sliding variables, equivalent control -----------------------------------------------------
    def sliding_variable(self, x, r=None) -> np.ndarray:
        """``s_k = Ψ(x_k, r_k .. r_{k+l})`` (3.7)/(3.13)."""
        return self.surface.psi(self._x(x), self._window(r, self.l + 1))

    def equivalent_control(self, x, r=None, u_guess=None) -> np.ndarray:
        """``u_eq`` with ``s_{k+1} = 0`` (3.14)/(3.34); ``r`` is the window from ``r_{k+1}`` (or constant).

        Raises
        ------
        EquivalentControlError
            When no such input lies in 𝒰 (``x`` outside 𝒳ᵉᵠ).
        """
        return equivalent_control(
            self.surface,
            self._x(x),
            self._window(r, self.l + 1),
            self.U,
            explicit=self.explicit_equivalent_control,
            u_guess=u_guess,
        )

    # -- cost -----------------------------------------------------------------------------------------
    def _sliding(self, X, R) -> np.ndarray:
        """``s_{k+1} .. s_{k+N}`` (rows) of the predicted states ``X`` (rows ``x_k ..``)."""
        sf = self.surface
        if self.formulation == "psi":
            return np.array([sf.psi(X[i], R[i : i + self.l + 1]) for i in range(1, self.N + 1)])
        Nb = self.N + self.l
        E = np.array([self.model.output(X[t]) for t in range(1, Nb + 1)]) - R[1 : Nb + 1]
        return sf.from_errors(E)

    def _cost(self, R) -> Callable:
        mdl, sf, N, ell, WtW = self.model, self.surface, self.N, self.l, self._WtW

        if self.formulation == "psi":

            def cost(X, U, grad):
                if not grad:
                    S = np.array([sf.psi(X[i], R[i : i + ell + 1]) for i in range(1, N + 1)])
                    return float(np.einsum("ij,jk,ik->", S, WtW, S))
                gX = np.zeros_like(X)
                J = 0.0
                for i in range(1, N + 1):
                    s, Jp = sf.psi_and_jacobian(X[i], R[i : i + ell + 1])
                    ws = WtW @ s
                    J += float(s @ ws)
                    gX[i] = 2.0 * (Jp.T @ ws)
                return J, gX, np.zeros_like(U)
        else:
            Nb = N + ell
            alpha = sf.alpha

            def cost(X, U, grad):
                E = np.array([mdl.output(X[t]) for t in range(1, Nb + 1)]) - R[1 : Nb + 1]
                S = sf.from_errors(E)
                J = float(np.einsum("ij,jk,ik->", S, WtW, S))
                if not grad:
                    return J
                dS = 2.0 * S @ WtW.T  # rows dJ/ds_t, t = 1..N
                dE = np.zeros_like(E)
                for j in range(ell + 1):
                    dE[j : j + N] += dS * alpha[:, j]
                gX = np.zeros_like(X)
                for t in range(1, Nb + 1):
                    gX[t] = mdl.output_jacobian(X[t]).T @ dE[t - 1]
                return J, gX, np.zeros_like(U)

        return cost

    def cost_of(self, x, U, r=None) -> float:
        """``V(x, U) = ||W S_{k+1}||_F^2`` (3.29)/(3.46) of an input sequence ``U`` (``M`` rows)."""
        x = self._x(x)
        U = self._plan(U)
        R = self._window(r, self.horizon + self.l + 1)
        return float(self._cost(R)(self.model.rollout(x, U), U, False))

    # -- guesses -------------------------------------------------------------------------------------
    def _saturated_ueq(self, x, R1, u_guess=None) -> np.ndarray:
        try:
            return equivalent_control(
                self.surface,
                x,
                R1,
                self.U,
                explicit=self.explicit_equivalent_control,
                u_guess=u_guess,
            )
        except EquivalentControlError:
            lo, hi = self._u_box
            if self.explicit_equivalent_control is not None:
                u = np.clip(
                    explicit_value(self.explicit_equivalent_control, x, R1, self.model.m), lo, hi
                )
            else:

                def g(u):
                    return self.surface.next_sliding(x, u, R1)

                u0 = self._u_center if u_guess is None else np.clip(u_guess, lo, hi)
                u = least_squares(g, u0, bounds=(lo, hi)).x
            return u if (np.all(np.isfinite(u)) and self.U.contains(u)) else self._u_center.copy()

    def _cold(self, x, R, u_prev=None):
        """Initial plan without history: the equivalent control, saturated into 𝒰, step by step."""
        M, ell = self.horizon, self.l
        try:
            U = np.empty((M, self.model.m))
            X = np.empty((M + 1, self.model.n))
            X[0] = x
            for i in range(M):
                U[i] = self._saturated_ueq(X[i], R[i + 1 : i + ell + 2], U[i - 1] if i else None)
                X[i + 1] = self.model.step(X[i], U[i])
            return X, U
        except NonFiniteError:
            U = np.tile(self._u_center, (M, 1))
            try:
                return self.model.rollout(x, U), U
            except NonFiniteError:  # the model fails along every guess: let the solver report it
                return np.tile(x, (M + 1, 1)), U

    def _shifted(self, x, R, Uprev):
        """The plan (3.33): previous inputs shifted by one, then the equivalent control."""
        M, N, ell = self.horizon, self.N, self.l
        U = np.empty_like(Uprev)
        X = np.empty((M + 1, self.model.n))
        X[0] = x
        certified = True
        for i in range(M):
            if i < N - 1:
                U[i] = Uprev[i + 1]
            else:
                try:
                    U[i] = equivalent_control(
                        self.surface,
                        X[i],
                        R[i + 1 : i + ell + 2],
                        self.U,
                        explicit=self.explicit_equivalent_control,
                        u_guess=U[i - 1],
                    )
                except EquivalentControlError:
                    U[i] = U[i - 1] if i > 0 else Uprev[-1]
                    certified = False
            X[i + 1] = self.model.step(X[i], U[i])
        return (X, U), certified

    # -- the step ------------------------------------------------------------------------------------
    def step(self, x, r=None, *, u_prev=None, previous: StepResult | None = None) -> StepResult:
        """Solve (3.22)/(3.25) at the measured state and return the plan (algorithm 2, lines 2-4).

        Parameters
        ----------
        x : array_like, shape (n,)
            Measured state ``x(k)``.
        r : array_like, optional
            Reference: ``None`` for the controller's default, a vector of ``p``
            entries (constant), or a preview with rows ``r_k, r_{k+1}, ..``
            (held at its last row beyond its end).
        u_prev : array_like, optional
            ``u(k-1)`` for the rate bounds; ``previous.u`` by default.
        previous : StepResult, optional
            The result of the previous step: warm start and fallback (3.33).

        Returns
        -------
        StepResult
        """
        x = self._x(x)
        R = self._window(r, self.horizon + self.l + 1)
        return self._run(
            x, R, self._u_prev(u_prev, previous), previous, self._cost(R), self._sliding
        )
