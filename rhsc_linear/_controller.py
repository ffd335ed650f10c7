"""What the three controllers share: one QP built once, one solve per step, the certified fallback.

A subclass provides the problem through a handful of hooks:

* ``_assemble()`` -> :class:`~rhsc_linear.qp.ParametricQP` (blocks ``"x"``
  (x_{k+1..k+N}), ``"u"`` (u_{k..k+N-1}), ``"aux"`` (r~ or θ~, may be empty),
  plus auxiliary variables of the norms);
* ``_param(x, r)`` -> the parameter vector ``p`` of the QP;
* ``_cvxpy_model(x0, r)`` -> :class:`CvxpyModel` (``x0``, ``r`` are cvxpy
  Parameters or numpy constants);
* ``_cost(xs, us, aux, r)``: the thesis' cost function at a plan;
* ``_terminal_input(x, aux)``: the terminal control law;
* ``_terminal_point(x, aux)``: the point that must lie in the terminal set;
* ``_initial_aux(x, r)``: the artificial reference used when there is no plan
  to shift.
"""

from __future__ import annotations

import abc
import threading
import time
import warnings
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from rhsc_core import status as ST
from rhsc_core import validate as V
from rhsc_core.controller import Controller
from rhsc_core.fallback import Plan, select_plan, streak_before
from rhsc_core.result import StepResult

from .condensed import CondensedQP, DaqpQP, status_from_raw
from .qp import ClarabelQP, QPAssembler
from .result import QPSize
from .settings import SolverSettings

__all__ = ["CvxpyModel"]

# statuses whose returned point is worth verifying (a claimed solution, or the last iterate)
_ITERATES = (ST.OPTIMAL, ST.SUBOPTIMAL, ST.ITERATION_LIMIT, ST.TIME_LIMIT)


@dataclass(frozen=True)
class CvxpyModel:
    """A controller's QP written in cvxpy.

    Attributes
    ----------
    problem : cvxpy.Problem
    x0, r : cvxpy.Parameter (or numpy arrays when built with constants)
        The measured state and the reference (``r`` holds ``θ`` for (2.27)).
    X : cvxpy expression, shape (n, N + 1)
        Predicted states as columns (column 0 is constrained to ``x0``); a
        Variable scaled entrywise by the extents of 𝒳 (``D ⊙ X~``, see
        :mod:`rhsc_linear.qp`), so that the solver sees variables of order one.
    U : cvxpy expression, shape (m, N)
        The inputs, a Variable scaled by the extents of 𝒰.
    aux : cvxpy expression or None
        ``r~`` of (4.22), ``θ~`` of (2.27) (scaled by the extents of the
        terminal set), ``None`` for (4.23).
    """

    problem: object
    x0: object
    r: object
    X: object
    U: object
    aux: object


class RecedingHorizonController(Controller, abc.ABC):
    """Base class of :class:`~rhsc_linear.TrackingRHSC` and :class:`~rhsc_linear.TrackingMPC`."""

    def _finish_init(self, settings, fallback_policy=None):
        if settings is None:
            settings = SolverSettings()
        V.instance("settings", settings, SolverSettings, "a rhsc_linear.SolverSettings")
        self.settings = settings
        self.fallback_policy = self._policy(fallback_policy)
        self._Xrows = V.Rows(self.X)
        self._Urows = V.Rows(self.U)
        self._Trows = V.Rows(self.terminal_set)
        self._qp = self._assemble()
        self._scale = self._variable_scale()
        self._clarabel = (
            ClarabelQP(self._qp, settings, scale=self._scale, iterate=True)
            if settings.backend == "clarabel"
            else None
        )
        self._daqp = (
            DaqpQP(self.condensed_qp, settings) if settings.backend == "daqp" else None
        )
        self._lock = threading.RLock()
        self._freeze()

    # -- copying and pickling: the solver objects are rebuilt, cached cvxpy models dropped ------
    def __getstate__(self):
        state = self.__dict__.copy()
        for k in ("_lock", "cvxpy_problem", "_U_projector"):
            state.pop(k, None)
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.__dict__["_lock"] = threading.RLock()

    # -- public ---------------------------------------------------------------------------------
    @property
    def qp_size(self) -> QPSize:
        """Variables and constraints of the QP solved each step (:class:`~rhsc_linear.QPSize`)."""
        return self._qp.size

    @cached_property
    def cvxpy_problem(self) -> CvxpyModel:
        """The QP written in cvxpy with ``Parameter`` objects (DPP), built on first access.

        The ``"cvxpy"`` backend solves it every step; with the default backend
        it serves as an independent formulation of the same problem
        (``cvxpy_problem.problem.is_dpp()`` is true).
        """
        import cvxpy as cp

        x0 = cp.Parameter(self.n, name="x0")
        r = cp.Parameter(self._qp.Qp.shape[1] - self.n, name="r")
        return self._cvxpy_model(x0, r)

    def output(self, x) -> np.ndarray:
        """``y = C x``."""
        return self.C @ V.vector("x", x, self.n)

    def step(self, x, r=None, *, u_prev=None, previous: StepResult | None = None) -> StepResult:
        """One step of algorithm 4: solve the QP for the measured state ``x`` and reference ``r``.

        The arguments are those of every controller (:mod:`rhsc_core.controller`).  Here ``r``
        is a vector of ``p`` entries (a scalar for one output) or a 2-D preview window whose
        first row is ``r_k``, ``None`` meaning ``r = 0`` (``p = m`` for the square systems of
        chapter 4); ``u_prev`` is only checked (no rate bounds).  Without an optimal solution
        the controller falls back to ``previous``'s plan shifted by one step and completed by
        the terminal control law (the candidate of the proofs of theorems 4.1, 4.2), without
        ``previous`` to the terminal law from ``x``.

        Returns
        -------
        StepResult
            Never raises for solver trouble: a failed or inaccurate solve is reported by
            ``status`` (:mod:`rhsc_core.status`), ``optimal=False`` and ``fallback=True`` (see
            :mod:`rhsc_core.fallback`); only :class:`~rhsc_core.FallbackStreakError` when
            ``FallbackPolicy.max_streak`` is set and exceeded.
        """
        x = V.vector("x", x, self.n)
        if r is None or np.ndim(r) == 2:  # a preview window (rows r_k, ...): its first row
            r = V.reference_window(r, self.p, 1)[0]
        else:
            r = V.vector("r", r, self.p)
        if u_prev is not None:
            V.vector("u_prev", u_prev, self.m)
        previous = self._previous(previous, self.N)
        t0 = time.perf_counter()
        sol, status, raw, iters, solver_time, resid = self._solve(x, r)
        choice = select_plan(
            status,
            sol,
            lambda: self._plan(*self._fallback_plan(x, r, previous), r),
            tol=self.settings.check_tol,
            policy=self.fallback_policy,
            compare_costs=False,
            streak=streak_before(previous),
        )
        wall = time.perf_counter() - t0
        xs, aux = choice.plan.x, choice.plan.aux
        return self._result(
            choice,
            previous,
            solve_time=wall,
            iterations=iters,
            solver_status=raw,
            message=choice.note,
            y_pred=xs @ self.C.T,
            s_pred=self._sliding(xs, aux),
            reference=r,
            r_tilde=self._r_tilde(xs, aux),
            theta_tilde=self._theta(aux),
            solver_time=solver_time,
            max_violation=resid,
            candidate_cost=None if choice.candidate is None else float(choice.candidate.cost),
        )

    def _plan(self, xs, us, aux, r, violation=None) -> Plan:
        """A Plan with its cost; its violation is ``violation`` when known (the QP residual of
        the Clarabel backend covers every constraint of the plan), else measured."""
        viol = self._violation(xs, us, aux) if violation is None else violation
        return Plan(xs, us, aux, float(self._cost(xs, us, aux, r)), float(viol))

    def _sliding(self, xs, aux):
        return None

    @staticmethod
    def _add_augmented_terminal(qa, xN, rows, n: int, k: int) -> None:
        """``[x_{k+N}; aux] ∈ 𝒯`` (``aux`` of ``k`` entries) as rows of the QP."""
        qa.add_polytope(
            [
                (xN, np.vstack([np.eye(n), np.zeros((k, n))])),
                ("aux", np.vstack([np.zeros((n, k)), np.eye(k)])),
            ],
            rows.F,
            rows.f,
            rows.Fe,
            rows.fe,
        )

    @cached_property
    def condensed_qp(self) -> CondensedQP:
        """The QP with the predicted states eliminated (:class:`~rhsc_linear.condensed.CondensedQP`).

        ``min ½ vᵀ H v + (f0 + F p)ᵀ v  s.t.  G v <= w0 + E p`` in ``v = [c; aux; t]``, with
        the parameter ``p`` of :meth:`parameter` and the inputs pre-stabilised by the terminal
        gain, ``u_i = K x_i + c_i`` (``K̄`` of (4.13) for RHSC, the LQR gain of (2.22) for
        MPC); the ``"daqp"`` back end solves it, and :mod:`rhsc_linear.explicit` solves it for
        every ``p`` at once.
        """
        return CondensedQP.from_qp(self._qp, "x", feedback=self._condense_gain())

    def parameter(self, x, r=None) -> np.ndarray:
        """The QP's parameter ``p`` for the state ``x`` and reference ``r`` (see :meth:`step`).

        ``p = [x; c]`` with ``c = T r`` ((4.22)/(4.23)) or ``c = T θ`` ((2.27)), each entry of
        ``c`` moved to within a margin of the range it can affect (an exact change of the
        problem, see the comments of ``_param``).
        """
        x = V.vector("x", x, self.n)
        r = np.zeros(self.p) if r is None else V.vector("r", r, self.p)
        return self._param(x, r)

    def compile(self):
        """A lean evaluator ``u = f(x, r)`` of this controller's first input (condensed QP, DAQP).

        Returns a :class:`~rhsc_linear.condensed.CompiledStep`; see it for what is skipped (no
        argument checks, no :class:`~rhsc_core.StepResult`) and what is kept (the same QP,
        the same solution, the fallback of :meth:`step` when DAQP does not return optimal).
        """
        from .condensed import CompiledStep

        return CompiledStep(self)

    # -- solving ---------------------------------------------------------------------------------
    def _solve(self, x, r):
        """``(Plan or None, status, raw status, iterations, solver time, QP residual)``."""
        backend = self.settings.backend
        if backend == "clarabel" or backend == "daqp":
            p = self._param(x, r)
            if backend == "clarabel":
                z, raw, iters, stime, _ = self._clarabel.solve(p)
                status = ST.from_clarabel(raw)
            else:
                with self._lock:  # the daqp.Model is shared state
                    z, raw, iters, stime, _ = self._daqp.solve(p)
                status = status_from_raw(raw)
            if z is None or status not in _ITERATES or not np.all(np.isfinite(z)):
                return None, status, raw, iters, stime, float("nan")
            # the QP's rows are the plan's constraints (dynamics, 𝒰, 𝒳, terminal set) and the
            # norm rows
            resid = self._qp.residual(z, p)
            return self._plan(*self._unpack(z, x), r, resid), status, raw, iters, stime, resid
        with self._lock:  # the cvxpy Parameters of cvxpy_problem are shared state
            plan, raw, iters, stime = self._solve_cvxpy(x, r, rebuild=backend == "cvxpy-rebuild")
        status = ST.from_cvxpy(raw, iters, self.settings.max_iter)
        if raw.startswith("SolverError"):
            status = ST.SOLVER_FAILURE
        if plan is None:
            return None, status, raw, iters, stime, float("nan")
        P = self._plan(*plan, r)
        return P, status, raw, iters, stime, P.violation

    def _solve_cvxpy(self, x, r, rebuild):
        import cvxpy as cp

        p = self._param(x, r)
        if rebuild:
            model = self._cvxpy_model(p[: self.n].copy(), p[self.n :].copy())
        else:
            model = self.cvxpy_problem
            model.x0.value = p[: self.n]
            model.r.value = p[self.n :]
        try:
            with warnings.catch_warnings():  # an inaccurate solve is reported through the status
                warnings.simplefilter("ignore")
                model.problem.solve(solver=cp.CLARABEL, **self.settings.cvxpy_options())
            status = str(model.problem.status)
            stats = model.problem.solver_stats
        except cp.error.SolverError as exc:
            status, stats = f"SolverError: {exc}", None
        stime = (
            float(stats.solve_time)
            if stats is not None and stats.solve_time is not None
            else float("nan")
        )
        iters = int(stats.num_iters) if stats is not None and stats.num_iters is not None else -1
        if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE, cp.USER_LIMIT) or model.X.value is None:
            return None, status, iters, stime
        xs = np.asarray(model.X.value, dtype=float).T.copy()
        us = np.asarray(model.U.value, dtype=float).T.reshape(self.N, self.m)
        aux = (
            np.asarray(model.aux.value, dtype=float).ravel()
            if model.aux is not None
            else np.zeros(0)
        )
        xs[0] = x
        return (xs, us, aux), status, iters, stime

    def _unpack(self, z, x):
        b = self._qp.blocks
        xs = np.vstack([x, z[b["x"]].reshape(self.N, self.n)])
        us = z[b["u"]].reshape(self.N, self.m)
        aux = z[b["aux"]].copy()
        return xs, us, aux

    # -- plans -------------------------------------------------------------------------------------
    def _violation(self, xs, us, aux) -> float:
        """Largest violation of the constraints by a plan (dynamics, 𝒰, 𝒳, terminal set)."""
        dyn = xs[1:] - xs[:-1] @ self.A.T - us @ self.B.T
        v = float(np.max(np.abs(dyn))) if dyn.size else 0.0
        v = max(v, self._Urows.violation(us))
        if self.N > 1:
            v = max(v, self._Xrows.violation(xs[1:-1]))
        v = max(v, self._Trows.violation(self._terminal_point(xs[-1], aux)))
        return v

    def _fallback_plan(self, x, r, previous):
        """Shifted previous plan + terminal law (proofs of thm 4.1, 4.2), rolled out from ``x``."""
        if previous is not None:
            aux = self._aux_of(previous)
            u_head = np.asarray(previous.u_pred[1:], dtype=float)
        else:
            aux = self._initial_aux(x, r)
            u_head = np.zeros((0, self.m))
        xs = [x]
        us = []
        for i in range(self.N):
            u = u_head[i] if i < len(u_head) else self._terminal_input(xs[-1], aux)
            if self._Urows.violation(u) > self.settings.check_tol:
                u = self._project_on_U(u)  # only off-nominal: never hand out an input outside 𝒰
            us.append(u)
            xs.append(self.A @ xs[-1] + self.B @ u)
        return np.array(xs), np.array(us).reshape(self.N, self.m), aux

    @cached_property
    def _U_projector(self):
        qa = QPAssembler([("v", self.m)], self.m)
        qa.add_squares([("v", np.eye(self.m))], E=np.eye(self.m))  # ||v - u||^2, u the parameter
        r = self._Urows
        qa.add_polytope([("v", np.eye(self.m))], r.F, r.f, r.Fe, r.fe)
        return ClarabelQP(qa.build(), SolverSettings())

    def _project_on_U(self, u):
        """Euclidean projection of ``u`` on 𝒰 (a small QP); 𝒰's Chebyshev centre if that fails."""
        z, status, *_ = self._U_projector.solve(u)
        if z is None or status != "Solved":
            return np.asarray(self.U.chebyshev_center()[0], dtype=float)
        return z

    # -- scaling ---------------------------------------------------------------------------------
    @staticmethod
    def _extent(P, coords=None):
        """``max |w_i|`` over the polytope ``P`` for the coordinates ``coords`` (all by default)."""
        idx = range(P.n) if coords is None else coords
        e = np.eye(P.n)
        out = np.array([max(abs(P.support(e[i])), abs(P.support(-e[i]))) for i in idx])
        return np.where(np.isfinite(out) & (out > 0), out, 1.0)

    def _variable_scale(self) -> np.ndarray:
        """The diagonal ``D`` (``z = D z~``) of :class:`~rhsc_linear.qp.ClarabelQP`: the extents of
        𝒳 for the states, of 𝒰 for the inputs and :meth:`_aux_extent` for the rest."""
        b = self._qp.blocks
        d = np.ones(self._qp.P.shape[0])
        d[b["x"]] = np.tile(self._extent(self.X), self.N)
        d[b["u"]] = np.tile(self._extent(self.U), self.N)
        for name, ext in self._aux_extent().items():
            d[b[name]] = ext
        return d

    def _scaled_cvxpy_variables(self, cp):
        """``X, U, aux`` of the cvxpy model as ``D ⊙ Variable`` (the scaling of the Clarabel QP)."""
        b, d, n, m, N = self._qp.blocks, self._scale, self.n, self.m, self.N
        dx, du, da = d[b["x"]][:n], d[b["u"]][:m], d[b["aux"]]
        X = cp.multiply(dx[:, None] @ np.ones((1, N + 1)), cp.Variable((n, N + 1), name="X"))
        U = cp.multiply(du[:, None] @ np.ones((1, N)), cp.Variable((m, N), name="U"))
        aux = None
        if da.size:
            name = "r_tilde" if self.p == self.m and self._theta(da) is None else "theta_tilde"
            aux = cp.multiply(da, cp.Variable(da.size, name=name))
        return X, U, aux

    def _aux_extent(self) -> dict:
        return {}

    # -- per-controller hooks (overridden) ---------------------------------------------------------
    @abc.abstractmethod
    def _r_tilde(self, xs, aux):
        """The artificial reference of a prediction (formulation-specific)."""

    def _theta(self, aux):
        return None

    @abc.abstractmethod
    def _aux_of(self, previous: StepResult) -> np.ndarray:
        """The auxiliary decision variables of a previous step's solution (formulation-specific)."""
