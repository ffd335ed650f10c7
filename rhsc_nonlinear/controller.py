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
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.optimize import LinearConstraint, least_squares, minimize

from invsets import Polytope
from invsets import _validate as check
from invsets.errors import (
    ArgumentTypeError,
    AssumptionError,
    DimensionError,
    EmptySetError,
    InvsetsError,
    NonFiniteError,
    ParameterError,
)
from rhsc_core import status as ST
from rhsc_core import terminal as TC
from rhsc_core import validate as V
from rhsc_core.controller import Controller
from rhsc_core.errors import ConfigurationError, TerminalSetWarning
from rhsc_core.fallback import FallbackPolicy, Plan, select_plan, streak_before
from rhsc_core.result import StepResult
from rhsc_core.status import STATUSES

from .equivalent import equivalent_control, explicit_value
from .errors import EquivalentControlError
from .model import NonlinearModel
from .nlp import SOLVERS, TRANSCRIPTIONS, HorizonNLP
from .sqp import HESSIANS
from .sliding import DifferenceOperator, SlidingSurface, sample_points

__all__ = ["NLPSettings", "StepResult", "RHSC", "FORMULATIONS", "STATUSES"]

FORMULATIONS = ("psi", "difference")

#: ``RHSC(relative_degree=...)``: ``"exact"`` (assumption 3.1, the default) or ``"at_least"``
#: (the operator may be shorter than the relative degree, as in the thesis' chapter 5)
RELATIVE_DEGREE_MODES = ("exact", "at_least")


@dataclass(frozen=True)
class NLPSettings:
    """Solver settings shared by :class:`RHSC` and :class:`~rhsc_nonlinear.DeltaInputMPC`.

    Parameters
    ----------
    solver : {"slsqp", "trust-constr", "sqp"}
        ``"slsqp"`` (the default, the reference) and ``"trust-constr"`` are scipy's methods;
        ``"sqp"`` is this package's SQP with dense QP subproblems solved by DAQP
        (:func:`rhsc_nonlinear.sqp.sqp`): the same optimum at a fraction of SLSQP's overhead on
        these small problems (``benchmarks/results/rhsc_nonlinear.md``).  Its status codes are
        SLSQP's and map through :func:`rhsc_core.status.from_scipy` alike.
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
    hessian : {"auto", "gauss-newton", "bfgs"}
        Hessian of the ``"sqp"`` solver: ``"auto"`` (default) and ``"gauss-newton"`` use
        ``2 J_r' J_r`` of the least-squares costs (3.22)/(3.25)/(6.23)/(2.33) (their residuals
        ``W s`` and ``(Q^1/2 e, R^1/2 Δu)``), ``"bfgs"`` a damped BFGS matrix as SLSQP.  Ignored
        by the scipy solvers.
    project_inputs : bool
        ``True``: the plan applied at each step (the solver's point and the fallback plan alike)
        is first projected row by row onto the box 𝒰 and the rate bounds
        ``|u_i - u_{i-1}| <= du_max`` (``u_{-1} = u(k-1)``), ``u_i <- clip(u_i, max(lo,
        u_{i-1} - du), min(hi, u_{i-1} + du))``, and its states, cost and check recomputed, so
        the applied inputs satisfy (6.15)-(6.16) to rounding instead of to the solver's
        tolerance (a fallback plan the projection moves is reported
        ``candidate_certified=False``).  Needs 𝒰 to be a box (``ConfigurationError``
        otherwise).  Default ``False``.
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
    hessian: str = "auto"
    project_inputs: bool = False

    def __post_init__(self) -> None:
        check.choice(self.solver, "NLPSettings.solver", SOLVERS)
        check.choice(self.hessian, "NLPSettings.hessian", HESSIANS)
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
        if not isinstance(self.project_inputs, (bool, np.bool_)):
            raise ParameterError(
                f"NLPSettings.project_inputs must be True or False, got {self.project_inputs!r}"
            )
        object.__setattr__(self, "project_inputs", bool(self.project_inputs))


class _HorizonController(Controller):
    """Shared machinery of RHSC and DeltaInputMPC: validation, reference windows, guesses,
    solve, verify, and the plan choice of :func:`rhsc_core.fallback.select_plan`."""

    def _setup_common(
        self, model, X, U, du_max, reference, settings, terminal_set, fallback_policy
    ):
        self._freeze()  # attributes are written through __dict__ below
        V.instance("model", model, NonlinearModel, "a NonlinearModel")
        settings = NLPSettings() if settings is None else settings
        V.instance("settings", settings, NLPSettings, "NLPSettings")
        X = V.polytope("X", X, model.n, bounded=False)
        U = V.polytope("U", U, model.m, bounded=True)
        if terminal_set is not None:
            terminal_set = V.polytope("terminal_set", terminal_set, model.n, bounded=False)
        if du_max is not None:
            du = np.asarray(du_max, dtype=float).ravel()
            if du.size == 1 and model.m > 1:
                du = np.full(model.m, du[0])
            du = V.vector("du_max", du, model.m)
            if not np.all(du > 0):
                raise NonFiniteError(f"du_max must be finite and positive, got {du.tolist()}")
            du_max = V.readonly(du)
        r = np.zeros(model.p) if reference is None else V.vector("reference", reference, model.p)
        d = self.__dict__
        d.update(
            model=model,
            X=X,
            U=U,
            du_max=du_max,
            reference=V.readonly(r),
            settings=settings,
            terminal_set=terminal_set,
            fallback_policy=self._policy(fallback_policy),
            _warned=[],  # one-time warnings of this controller (the only mutable member)
        )
        uc, _ = U.chebyshev_center()
        d["_u_center"] = np.asarray(uc, dtype=float)
        Uv = U.vertices
        d["_u_box"] = (Uv.min(axis=0), Uv.max(axis=0))
        if settings.project_inputs:
            A = np.asarray(U.A, dtype=float)
            if U.Ae.shape[0] or np.any(np.count_nonzero(np.abs(A) > 1e-14, axis=1) != 1):
                raise ConfigurationError(
                    "NLPSettings(project_inputs=True) projects onto a box, but U has rows that "
                    "are not axis-aligned (or equalities): give U as a box "
                    "(Polytope.box(lo, hi)) or set project_inputs=False"
                )
        # probe the model once at the centres (shapes, finiteness)
        xc, _ = X.chebyshev_center()
        model.output(model.step(np.asarray(xc, dtype=float), self._u_center))

    @property
    def n(self) -> int:
        return self.model.n

    @property
    def m(self) -> int:
        return self.model.m

    @property
    def p(self) -> int:
        return self.model.p

    def output(self, x) -> np.ndarray:
        """``y = h(x)``."""
        return self.model.output(self._x(x))

    def _x(self, x) -> np.ndarray:
        return V.vector("x", x, self.model.n)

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
        """Reference rows ``r_k .. r_{k+rows-1}``: ``None`` (default), a constant, or a preview
        (held at the end); see :func:`rhsc_core.validate.reference_window`."""
        return V.reference_window(r, self.model.p, rows, default=self.reference)

    # -- unreachable references ------------------------------------------------------------------
    def _clip(self, R) -> tuple[np.ndarray, str]:
        """``R`` clipped to the outputs ``h`` takes on 𝒳 (each output's range, see
        :meth:`output_range`), and a note when something was clipped."""
        lo, hi = self._quick_range
        if np.all(R >= lo) and np.all(R <= hi):
            return R, ""
        lo, hi = self.output_range()
        Rc = np.clip(R, lo, hi)
        if np.array_equal(Rc, R):
            return R, ""
        return Rc, (
            f"reference clipped to the outputs reachable in X ([{np.round(lo, 6).tolist()}, "
            f"{np.round(hi, 6).tolist()}])"
        )

    @cached_property
    def _Xrows(self):
        return V.Rows(self.X)

    @cached_property
    def _quick_range(self):
        """Outputs seen at sample points of 𝒳: an inner estimate of :meth:`output_range`."""
        if not self.X.is_bounded:
            return np.full(self.p, -np.inf), np.full(self.p, np.inf)
        pts = np.vstack([self.X.vertices, sample_points(self.X, self.settings.check_samples)])
        Y = np.array([self.model.output(x) for x in pts])
        return Y.min(axis=0), Y.max(axis=0)

    def output_range(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lo, hi)``: per output, the smallest and largest value of ``h_i`` over 𝒳.

        Computed once: the values at the vertices and sample points of 𝒳, improved by SLSQP
        from each vertex and the Chebyshev centre (at most 16 starts) maximising and minimising
        ``h_i`` subject to ``x ∈ 𝒳``.  Exact for a linear ``h``; for a nonlinear ``h`` a local
        search, which can only under-estimate the range.  Unbounded 𝒳: ``(-inf, inf)``.  A
        reference outside the range is clipped to it before each solve (the output cannot reach
        it; the clipped problem keeps the data of the order of the constraints).
        """
        cache = self.__dict__.get("_output_range")
        if cache is not None:
            return cache
        lo, hi = (a.copy() for a in self._quick_range)
        if self.X.is_bounded:
            P = self.X
            cons = [LinearConstraint(np.asarray(P.A, dtype=float), -np.inf, np.asarray(P.b))]
            if P.Ae.shape[0]:
                cons.append(LinearConstraint(np.asarray(P.Ae, dtype=float), P.be, P.be))
            c, _ = P.chebyshev_center()
            starts = np.vstack([np.asarray(c, dtype=float), P.vertices[:15]])
            mdl = self.model
            for i in range(self.p):
                for sign in (1.0, -1.0):

                    def fun(x, i=i, sign=sign):
                        return sign * float(mdl.output(x)[i])

                    def jac(x, i=i, sign=sign):
                        return sign * mdl.output_jacobian(x)[i]

                    for x0 in starts:
                        try:
                            res = minimize(fun, x0, jac=jac, constraints=cons, method="SLSQP")
                        except (ValueError, ArithmeticError, InvsetsError):
                            continue
                        if np.all(np.isfinite(res.x)) and P.contains(res.x, 1e-9):
                            y = float(mdl.output(res.x)[i])
                            lo[i], hi[i] = min(lo[i], y), max(hi[i], y)
        out = (V.readonly(lo), V.readonly(hi))
        self.__dict__["_output_range"] = out
        return out

    def _warn_once(self, key: str, message: str, category) -> None:
        if key not in self._warned:
            self._warned.append(key)
            warnings.warn(message, category, stacklevel=4)

    # -- settings ------------------------------------------------------------------------------------
    def _rebuild(self, settings, fallback_policy):
        args = dict(self._init_args)
        return type(self)(settings=settings, fallback_policy=fallback_policy, **args)

    def _project(self, U, u_prev) -> np.ndarray:
        """``U`` projected row by row onto the box 𝒰 and the rate bounds (``project_inputs``).

        Row ``i`` is clipped to ``[max(lo, u_{i-1} - du), min(hi, u_{i-1} + du)]`` with
        ``u_{i-1}`` the projected previous row (``u_prev`` for ``i = 0``; no rate bound on row 0
        without it); where that interval is empty (``u_prev`` outside 𝒰 by more than ``du``) the
        row is clipped to 𝒰 only.  For row 0 this is the Euclidean projection of ``u_0`` onto
        its feasible interval box.
        """
        lo, hi = self._u_box
        du = self.du_max
        P = np.array(U, dtype=float, copy=True)
        prev = None if u_prev is None else np.asarray(u_prev, dtype=float).reshape(-1)
        for i in range(P.shape[0]):
            if du is not None and prev is not None:
                low, high = np.maximum(lo, prev - du), np.minimum(hi, prev + du)
                empty = low > high
                low, high = np.where(empty, lo, low), np.where(empty, hi, high)
            else:
                low, high = lo, hi
            P[i] = np.minimum(np.maximum(P[i], low), high)
            prev = P[i]
        return P

    # -- the step --------------------------------------------------------------------------------
    def _run(self, x, R, u_prev, previous, cost, extra, note="", residual=None) -> StepResult:
        st = self.settings
        mdl = self.model
        M = self.nlp.M
        cand = None
        cand_cert = False
        if previous is not None and st.warm_start:
            try:
                cand, cand_cert = self._shifted(x, R, np.asarray(previous.u_pred))
            except NonFiniteError:
                cand = None
        if cand is not None:
            Xg, Ug = cand
        else:
            Xg, Ug = self._cold(x, R, u_prev)
        out = self.nlp.solve(x, cost, Xg, Ug, u_prev, residual=residual)
        x_viol = self._Xrows.violation(x)
        x_viol = x_viol if x_viol > st.feasibility_tol else 0.0

        def evaluate(Useq, Xs=None):
            if Xs is None:
                try:
                    Xs = mdl.rollout(x, Useq)
                except NonFiniteError:
                    return None
            J = float(cost(Xs, Useq, False))
            v = max(self.nlp.violation(Xs, Useq, u_prev), x_viol)
            return Plan(Xs, np.asarray(Useq, dtype=float), np.zeros(0), J, float(v))

        # the "sqp" solver reports SLSQP's codes (rhsc_nonlinear.sqp)
        status = ST.from_scipy("slsqp" if st.solver == "sqp" else st.solver, out.status, out.success)
        if x_viol > 0:
            status = ST.INFEASIBLE  # (3.22) constrains x_k ∈ 𝒳: no plan can satisfy it
        project = self._project if st.project_inputs else (lambda Useq, up: Useq)
        Usol = project(out.U, u_prev)
        # the solver's last rollout is that of its point when the projection left it unchanged
        same = out.rollout is not None and np.array_equal(Usol, out.U)
        sol = evaluate(Usol, out.rollout if same else None)
        candidate = None
        if cand is not None:
            Ucand = project(cand[1], u_prev)
            if cand_cert and not np.array_equal(Ucand, cand[1]):
                cand_cert = False  # the projection moved the plan of (3.33): no longer certified
            candidate = evaluate(Ucand)
        if sol is None and candidate is None:  # the model blew up on both: report the guess
            guess = Plan(np.full((M + 1, mdl.n), np.nan), np.asarray(Ug), np.zeros(0), np.nan, np.inf)
            candidate = guess
        choice = select_plan(
            status,
            sol,
            candidate,
            tol=st.feasibility_tol,
            policy=self.fallback_policy,
            compare_costs=True,
            cost_rtol=st.cost_rtol,
            streak=streak_before(previous),
        )
        plan = choice.plan
        if sol is None and cand is None:  # the guess is not a fallback plan
            choice = dataclasses.replace(choice, fallback=False)
        msg = "; ".join(t for t in (out.message, choice.note, note) if t)
        if x_viol > 0:
            msg = f"x(k) is outside X by {x_viol:.3g}: (3.22) is infeasible ({out.message})"
        Xs = plan.x
        finite = bool(np.all(np.isfinite(Xs)))
        Y = np.array([mdl.output(xx) for xx in Xs]) if finite else np.full((M + 1, mdl.p), np.nan)
        S = extra(Xs, R) if finite else np.full((getattr(self, "N", M), mdl.p), np.nan)
        return self._result(
            choice,
            previous,
            solve_time=out.solve_time,
            iterations=out.iterations,
            solver_status=f"{out.message} (status {out.status})",
            message=msg,
            y_pred=Y,
            s_pred=S,
            reference=R,
            max_violation=float("nan") if sol is None else sol.violation,
            candidate_cost=None if candidate is None else float(candidate.cost),
            candidate_certified=bool(cand_cert and cand is not None),
            warm_start="shifted" if cand is not None else "cold",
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
    fallback_policy : rhsc_core.FallbackPolicy, optional
        What a step does when the solver fails (:mod:`rhsc_core.fallback`); default
        ``FallbackPolicy()`` (warn after 5 consecutive fallbacks, no cap).
    terminal_reference : array_like, optional
        The constant reference ``terminal_set`` was built for (𝒮 of (3.17) depends on ``r``);
        default ``reference``.  A step whose reference window differs from it warns once
        (:class:`rhsc_core.TerminalSetWarning`): the terminal constraint then certifies nothing.
    terminal_check : {"warn", "raise", "off"}
        A ``terminal_set`` is checked for invariance under ``x+ = f(x, u_eq(x, r))`` with
        ``u_eq ∈ 𝒰`` (3.14), (3.17) at its vertices, its Chebyshev centre and 64 uniform
        samples (:func:`rhsc_core.terminal.check_sampled`): the images must lie in 𝒮 and
        ``u_eq`` in 𝒰; a violation above ``10 * feasibility_tol`` warns (default), raises
        ``AssumptionError`` or is ignored.
        The outcome is :attr:`terminal_set_check`.
    relative_degree : {"exact", "at_least"}
        ``"exact"`` (default): each operator's length is its output's relative degree
        (assumption 3.1), checked on samples of 𝒳.  ``"at_least"``: the output's relative
        degree may *exceed* the operator's length -- the thesis' controller of chapter 5,
        a first-order operator (5.14) on a cross-track error of relative degree 3.  Then
        ``s_{k+1}`` does not depend on ``u_k`` (a constant in the cost), no equivalent control
        solving (3.14) exists, so none is required (``m != p`` is allowed), the shifted plan
        (3.33) is completed by holding its last input, the cold start is ``u_prev`` clipped
        into 𝒰 (the centre of 𝒰 without it), and theorem 3.1 does not apply (a
        ``terminal_set`` is refused).  The horizon carries the controller: ``s_{k+2} ..``
        depend on the inputs.  Operators *longer* than the relative degree are refused in
        both modes.

    Raises
    ------
    DimensionError, NonFiniteError
        Wrong shapes or non-finite values from the model or the arguments.
    RelativeDegreeError
        Operators that do not match the model's relative degrees (longer ones in the
        ``"at_least"`` mode).
    ConfigurationError
        An unknown ``relative_degree``, or a ``terminal_set`` with ``"at_least"``.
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
        fallback_policy: FallbackPolicy | None = None,
        terminal_reference=None,
        terminal_check: str = "warn",
        relative_degree: str = "exact",
    ) -> None:
        check.choice(formulation, "formulation", FORMULATIONS, func="RHSC")
        if relative_degree not in RELATIVE_DEGREE_MODES:
            raise ConfigurationError(
                f"relative_degree must be one of {RELATIVE_DEGREE_MODES}, got {relative_degree!r}"
            )
        if relative_degree == "at_least" and terminal_set is not None:
            raise ConfigurationError(
                "relative_degree='at_least' has no equivalent control (3.14), so the terminal set "
                "𝒮 (3.17) is not defined and theorem 3.1 does not apply: pass terminal_set=None"
            )
        N = check.positive_int(N, "N", func="RHSC")
        if terminal_check not in TC.TERMINAL_CHECKS:
            raise ConfigurationError(
                f"terminal_check must be one of {TC.TERMINAL_CHECKS}, got {terminal_check!r}"
            )
        if isinstance(operators, DifferenceOperator):
            operators = (operators,)
        self._setup_common(
            model, X, U, du_max, reference, settings, terminal_set, fallback_policy
        )
        settings = self.settings
        d = self.__dict__
        d["terminal_reference"] = (
            None
            if terminal_set is None
            else V.readonly(
                self.reference
                if terminal_reference is None
                else V.vector("terminal_reference", terminal_reference, model.p)
            )
        )
        d["terminal_set_check"] = None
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
            terminal_reference=terminal_reference,
            terminal_check="off",  # a rebuild keeps the set and its check (copied below)
            relative_degree=relative_degree,
        )
        surface = SlidingSurface(model, operators, self._u_center)
        d.update(
            N=int(N),
            formulation=formulation,
            surface=surface,
            operators=surface.operators,
            l=surface.l,
            explicit_equivalent_control=equivalent_control,
            relative_degree=relative_degree,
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
        d["W"] = V.readonly(Wm)
        d["_WtW"] = Wm.T @ Wm
        if equivalent_control is None and model.m != p and relative_degree == "exact":
            raise AssumptionError(
                f"the equivalent control is found by root finding on (3.34), which needs m = p; "
                f"the model has m = {model.m}, p = {p}: pass equivalent_control="
            )
        if equivalent_control is not None and not callable(equivalent_control):
            raise ArgumentTypeError("equivalent_control must be callable u_eq(x, R1) or None")
        # wrong user Jacobians first: the relative-degree test uses them (a wrong B would be
        # reported as a singular decoupling matrix)
        if model.f_jac is not None or model.h_jac is not None:
            surface.check_derivatives(X, U, rtol=settings.derivative_rtol)
        surface.check_relative_degrees(
            X, U, settings.check_samples, settings.relative_degree_tol,
            exact=relative_degree == "exact",
        )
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
            settings.hessian,
        )
        if terminal_set is not None and terminal_check != "off":
            self._check_terminal(terminal_check)

    def _rebuild(self, settings, fallback_policy) -> RHSC:
        new = super()._rebuild(settings, fallback_policy)
        new.__dict__["terminal_set_check"] = self.terminal_set_check
        return new

    def _check_terminal(self, mode: str) -> None:
        """Sampled invariance of 𝒮 under ``x+ = f(x, u_eq(x, r))`` (3.14), (3.17)."""
        R1 = np.broadcast_to(self.terminal_reference, (self.l + 1, self.model.p))
        lo, hi = self._u_box
        half = np.where(hi > lo, 0.5 * (hi - lo), 1.0)
        Urows = V.Rows(np.diag(1.0 / half) @ self.U)  # the distance in units of 𝒰's extent

        def closed_loop(x):
            # u_eq of (3.14) and its distance from 𝒰; found in 𝒰 first, then (if 𝒰 holds no
            # root, e.g. at a vertex of a tolerance-stopped 𝒮 by rounding) in 𝒰 widened three
            # times, so that the check reports how far outside 𝒰 the terminal law is
            if self.explicit_equivalent_control is not None:
                u = explicit_value(self.explicit_equivalent_control, x, R1, self.model.m)
            else:
                try:
                    u = equivalent_control(self.surface, x, R1, self.U)
                except EquivalentControlError:
                    w = hi - lo
                    sol = least_squares(
                        lambda v: self.surface.next_sliding(x, v, R1),
                        self._u_center,
                        bounds=(lo - w, hi + w),
                        xtol=1e-15,
                        ftol=1e-15,
                        gtol=1e-15,
                    )
                    if np.max(np.abs(sol.fun)) > 1e-8 * (1.0 + np.max(np.abs(x))):
                        raise
                    u = sol.x
            return self.model.step(x, u), Urows.violation(u / half)

        chk = TC.check_sampled(
            self.terminal_set, closed_loop, 64, tol=10 * self.settings.feasibility_tol
        )
        self.__dict__["terminal_set_check"] = chk
        TC.report(
            chk,
            mode,
            f"the terminal set (𝒮 of (3.17) for r = {self.terminal_reference.tolist()})",
        )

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

    def _residual(self, R) -> Callable:
        """The cost of :meth:`_cost` as ``||r||^2`` with ``r = (W s_{k+1}, .., W s_{k+N})``
        stacked: ``residual(X, U, jac)`` -> ``r`` or ``(r, dr/dX, dr/dU)`` (see
        :meth:`rhsc_nonlinear.nlp.HorizonNLP.solve`); the Gauss-Newton model of the SQP."""
        mdl, sf, N, ell, W = self.model, self.surface, self.N, self.l, np.asarray(self.W)
        M, n, m, p = self.horizon, mdl.n, mdl.m, mdl.p

        if self.formulation == "psi":

            def residual(X, U, jac):
                if not jac:
                    S = np.array([sf.psi(X[i], R[i : i + ell + 1]) for i in range(1, N + 1)])
                    return (S @ W.T).ravel()
                r = np.empty(N * p)
                rX = np.zeros((N * p, M + 1, n))
                for i in range(1, N + 1):
                    s, Jp = sf.psi_and_jacobian(X[i], R[i : i + ell + 1])
                    rows = slice((i - 1) * p, i * p)
                    r[rows] = W @ s
                    rX[rows, i] = W @ Jp
                return r, rX, np.zeros((N * p, M, m))
        else:
            Nb = N + ell
            alpha = sf.alpha

            memo = {}  # the errors of the last states seen: the solver asks for r, then at the
            # accepted point for r with its Jacobian

            def residual(X, U, jac):
                key = X.tobytes()
                if memo.get("key") == key:
                    r = memo["r"]
                else:
                    E = np.array([mdl.output(X[t]) for t in range(1, Nb + 1)]) - R[1 : Nb + 1]
                    r = (sf.from_errors(E) @ W.T).ravel()
                    memo.update(key=key, r=r)
                if not jac:
                    return r
                C = [mdl.output_jacobian(X[t]) for t in range(1, Nb + 1)]
                rX = np.zeros((N * p, M + 1, n))
                for t in range(N):
                    rows = slice(t * p, (t + 1) * p)
                    for j in range(ell + 1):
                        # s_t uses e_{t+j} (row t + j of E, the state x_{t+j+1})
                        rX[rows, t + j + 1] += W @ (alpha[:, j][:, None] * C[t + j])
                return r, rX, np.zeros((N * p, M, m))

        return residual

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
        """Initial plan without history: the equivalent control, saturated into 𝒰, step by step
        (``relative_degree="at_least"``: ``u_prev`` clipped into 𝒰, or 𝒰's centre, held)."""
        M, ell = self.horizon, self.l
        if self.relative_degree == "at_least":
            lo, hi = self._u_box
            u0 = self._u_center if u_prev is None else np.clip(u_prev, lo, hi)
            if not self.U.contains(u0):
                u0 = self._u_center
            U = np.tile(u0, (M, 1))
            try:
                return self.model.rollout(x, U), U
            except NonFiniteError:
                return np.tile(x, (M + 1, 1)), U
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
        """The plan (3.33): previous inputs shifted by one, then the equivalent control
        (``relative_degree="at_least"``: the last input held; not certified)."""
        M, N, ell = self.horizon, self.N, self.l
        if self.relative_degree == "at_least":
            U = np.vstack([Uprev[1:], Uprev[-1:]])
            return (self.model.rollout(x, U), U), False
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

        Arguments as for every controller (:mod:`rhsc_core.controller`): ``r`` is ``None``
        (the default ``reference``), a constant of ``p`` entries or a preview with rows
        ``r_k, r_{k+1}, ..`` (held at its last row), clipped to :meth:`output_range`;
        ``u_prev`` is ``u(k-1)`` for the rate bounds (``previous.u`` by default); ``previous``
        gives the warm start and the fallback (3.33).
        """
        x = self._x(x)
        previous = self._previous(previous, self.horizon)
        R, note = self._clip(self._window(r, self.horizon + self.l + 1))
        if self.terminal_reference is not None:
            tr = self.terminal_reference
            if np.max(np.abs(R - tr)) > 1e-9 * (1.0 + np.max(np.abs(tr))):
                self._warn_once(
                    "terminal_reference",
                    f"the terminal set was built for r = {tr.tolist()}, but this step tracks "
                    f"r = {np.round(R[0], 6).tolist()}"
                    f"{' (and a varying preview)' if np.ptp(R, axis=0).max() > 0 else ''}: "
                    "𝒮 (3.17) depends on the reference, so the terminal constraint no longer "
                    "certifies feasibility (theorem 3.1); build 𝒮 for this reference or pass "
                    "terminal_set=None",
                    TerminalSetWarning,
                )
        residual = self._residual(R) if self.settings.solver == "sqp" else None
        return self._run(
            x, R, self._u_prev(u_prev, previous), previous, self._cost(R), self._sliding, note,
            residual,
        )
