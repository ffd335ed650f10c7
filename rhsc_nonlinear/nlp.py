"""Horizon NLPs with linear stage constraints, solved by scipy (SLSQP or trust-constr) or by
the package's own SQP (:func:`rhsc_nonlinear.sqp.sqp`, DAQP subproblems).

The problems of this package -- RHSC (3.22)/(3.25), (3.42)/(3.45), (6.23) and
the delta-input MPC (2.33) -- share one structure: a horizon of ``M`` inputs
``u_0 .. u_{M-1}`` and states ``x_1 .. x_M`` linked by ``x_{i+1} = f(x_i, u_i)``
from the measured ``x_0``, polyhedral constraints on each ``x_i`` (𝒳, the
terminal set) and on each ``u_i`` (𝒰, rate bounds ``|u_i - u_{i-1}| <= du``),
and a smooth cost of ``(X, U)``.

Two transcriptions:

* ``"simultaneous"`` -- the thesis' ``min over X_k, U_k`` with the model as
  equality constraints (multiple shooting).  All other constraints are linear.
* ``"sequential"`` -- single shooting: only ``U`` is a variable, states come
  from rolling the model out; state constraints become nonlinear in ``U`` with
  Jacobians from the forward sensitivities ``∂x_{i+1}/∂U = A_i ∂x_i/∂U + B_i ∂u_i/∂U``.

Both give the same optimum (up to the solver tolerance); the benchmark
``benchmarks/rhsc_nonlinear.py`` measures which is faster.  Axis-aligned rows
of a polytope become variable bounds, the others general linear constraints.

Scaling: the solver works on ``ũ = u / d_u`` (and ``x̃ = x / d_x`` for the
simultaneous states), ``d_u`` the half-widths of the bounding box of 𝒰 and
``d_x`` those of the state sets (1 in unbounded directions), with every
constraint row renormalised in the scaled variables and the model equalities
divided by ``d_x``.  The problem the solver sees is thus the same whatever
units the inputs and states are given in; plans are returned in the user's
units.  Finite-difference Jacobians use steps relative to the same scales.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import BFGS, Bounds, LinearConstraint, NonlinearConstraint, minimize

from invsets import Polytope
from invsets.errors import NonFiniteError
from rhsc_core.validate import Rows

from .model import NonlinearModel
from .sqp import HESSIANS, sqp

__all__ = ["HorizonNLP", "NLPOutcome", "TRANSCRIPTIONS", "SOLVERS"]

TRANSCRIPTIONS = ("simultaneous", "sequential")
SOLVERS = ("slsqp", "trust-constr", "sqp")


def _rows(P: Polytope | None, n: int):
    """Normalised ``(A, b, Ae, be)`` of ``P`` (:class:`rhsc_core.validate.Rows`; empty for ``None``)."""
    if P is None:
        return np.zeros((0, n)), np.zeros(0), np.zeros((0, n)), np.zeros(0)
    R = Rows(P)
    return R.F, R.f, R.Fe, R.fe


def _half_widths(sets, n: int) -> np.ndarray:
    """Per-coordinate half-width of the bounding box of the polytopes in ``sets`` (1 if unbounded/flat)."""
    w = np.zeros(n)
    seen = set()
    for P in sets:
        if P is None or id(P) in seen:
            continue
        seen.add(id(P))
        for j in range(n):
            e = np.zeros(n)
            e[j] = 1.0
            hi, lo = P.support(e), -P.support(-e)
            if np.isfinite(hi) and np.isfinite(lo) and hi >= lo:
                w[j] = max(w[j], 0.5 * (hi - lo), 1e-3 * max(abs(hi), abs(lo)))
    w[~(w > 0)] = 1.0
    return w


def _split_box(A, b):
    """Axis-aligned rows -> ``(lo, hi)``; the remaining general rows."""
    n = A.shape[1]
    lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
    general = []
    for a, bi in zip(A, b, strict=False):
        nz = np.flatnonzero(np.abs(a) > 1e-14)
        if nz.size == 1:
            j = nz[0]
            if a[j] > 0:
                hi[j] = min(hi[j], bi / a[j])
            else:
                lo[j] = max(lo[j], bi / a[j])
        else:
            general.append((a, bi))
    if general:
        G = np.array([g[0] for g in general])
        g = np.array([g[1] for g in general])
    else:
        G, g = np.zeros((0, n)), np.zeros(0)
    return lo, hi, G, g


def _scaled_rows(G, g, D):
    """Rows ``G z <= g`` in ``z̃ = z / D``: ``(G D) z̃ <= g``, renormalised to unit rows."""
    if not G.shape[0]:
        return G, g
    Gs = G * D
    nrm = np.linalg.norm(Gs, axis=1)
    nrm[nrm == 0] = 1.0
    return Gs / nrm[:, None], g / nrm


@dataclass(frozen=True)
class NLPOutcome:
    """What the solver returned: inputs (and its own states), status and effort.

    ``X`` holds the solver's own states (simultaneous transcription; ``None`` otherwise);
    ``rollout`` the states rolled out from ``x0`` under ``U`` when the solver evaluated exactly
    that point last (sequential transcription), else ``None``.
    """

    U: np.ndarray
    X: np.ndarray
    success: bool
    status: int
    message: str
    iterations: int
    evaluations: int
    solve_time: float
    rollout: np.ndarray | None = None


class HorizonNLP:
    """One horizon NLP structure, built once and solved for each measured state.

    Parameters
    ----------
    model : NonlinearModel
    M : int
        Number of inputs in the horizon (``N`` or ``N̄ = N + l``).
    state_sets : sequence of Polytope or None, length M
        ``state_sets[i - 1]`` constrains ``x_i``, ``i = 1 .. M``.
    U : Polytope
        Input set 𝒰 for every ``u_i``.
    du_max : array_like or None
        Rate bound ``|u_i - u_{i-1}| <= du_max`` (6.16), with ``u_{-1}`` the
        previously applied input when known.
    transcription : {"simultaneous", "sequential"}
    solver : {"slsqp", "trust-constr", "sqp"}
        ``"sqp"`` is :func:`rhsc_nonlinear.sqp.sqp` (DAQP subproblems).
    tol : float
        SLSQP ``ftol``; trust-constr ``gtol`` and ``xtol``; the ``acc`` of :func:`~.sqp.sqp`.
    max_iterations : int
    hessian : {"auto", "gauss-newton", "bfgs"}
        Hessian of the ``"sqp"`` solver (ignored by the scipy methods).
    """

    def __init__(
        self,
        model: NonlinearModel,
        M: int,
        state_sets,
        U: Polytope,
        du_max,
        transcription: str,
        solver: str,
        tol: float,
        max_iterations: int,
        hessian: str = "auto",
    ) -> None:
        if hessian not in HESSIANS:
            raise ValueError(f"hessian must be one of {HESSIANS}, got {hessian!r}")
        self.hessian = hessian
        self.model, self.M = model, int(M)
        self.transcription, self.solver = transcription, solver
        self.tol, self.max_iterations = float(tol), int(max_iterations)
        n, m = model.n, model.m
        self._stage = [_rows(P, n) for P in state_sets]
        Au, bu, Aue, bue = _rows(U, m)
        self._urows = (Au, bu, Aue, bue)
        # variable scales (see the module docstring): z = D * z̃
        self.u_scale = _half_widths([U], m)
        self.x_scale = _half_widths(state_sets, n)
        self.du_max = None if du_max is None else np.asarray(du_max, dtype=float).reshape(m)
        ulo, uhi, Gu, gu = _split_box(Au, bu)
        self._ubox = (ulo, uhi)
        self._ugen = (Gu, gu)
        nu = self.M * m
        self.nz = nu + (self.M * n if transcription == "simultaneous" else 0)
        self._D = np.concatenate(
            [np.tile(self.u_scale, self.M)]
            + ([np.tile(self.x_scale, self.M)] if transcription == "simultaneous" else [])
        )
        lo = [np.tile(ulo, self.M)]
        hi = [np.tile(uhi, self.M)]
        # general linear constraints in z (rows G z <= g), equality rows Ge z = ge
        Grows, grows, Erows, erows = [], [], [], []
        for i in range(self.M):
            for a, bi in zip(Gu, gu, strict=False):
                r = np.zeros(self.nz)
                r[i * m : (i + 1) * m] = a
                Grows.append(r)
                grows.append(bi)
            for a, bi in zip(Aue, bue, strict=False):
                r = np.zeros(self.nz)
                r[i * m : (i + 1) * m] = a
                Erows.append(r)
                erows.append(bi)
        if transcription == "simultaneous":
            for i, (A, b, Ae, be) in enumerate(self._stage):
                slo, shi, Gs, gs = _split_box(A, b)
                lo.append(slo)
                hi.append(shi)
                off = nu + i * n
                for a, bi in zip(Gs, gs, strict=False):
                    r = np.zeros(self.nz)
                    r[off : off + n] = a
                    Grows.append(r)
                    grows.append(bi)
                for a, bi in zip(Ae, be, strict=False):
                    r = np.zeros(self.nz)
                    r[off : off + n] = a
                    Erows.append(r)
                    erows.append(bi)
        self._lo, self._hi = np.concatenate(lo), np.concatenate(hi)
        self._G = np.array(Grows).reshape(-1, self.nz)
        self._g = np.array(grows, dtype=float)
        self._Ge = np.array(Erows).reshape(-1, self.nz)
        self._ge = np.array(erows, dtype=float)
        # rate rows: u_i - u_{i-1} <= du and -(u_i - u_{i-1}) <= du, i = 1..M-1 (i = 0 per solve)
        if self.du_max is not None:
            R = []
            for i in range(1, self.M):
                for j in range(m):
                    r = np.zeros(self.nz)
                    r[i * m + j], r[(i - 1) * m + j] = 1.0, -1.0
                    R.append(r)
                    R.append(-r)
            self._R = np.array(R).reshape(-1, self.nz)
            self._r = np.tile(np.repeat(self.du_max, 2), self.M - 1) if self.M > 1 else np.zeros(0)
        else:
            self._R, self._r = np.zeros((0, self.nz)), np.zeros(0)
        # stacked state rows (sequential): rows per stage with their stage index
        self._srows = [(i, A, b) for i, (A, b, _, _) in enumerate(self._stage) if A.shape[0]]
        self._serows = [(i, Ae, be) for i, (_, _, Ae, be) in enumerate(self._stage) if Ae.shape[0]]
        # the same rows as one block matrix on the stacked states x_0 .. x_M (one product per
        # evaluation instead of one per stage)
        self._Sblock = self._block(self._srows)
        self._SEblock = self._block(self._serows)

    def _block(self, rows):
        """``(A_big, b_big)`` with ``A_big @ X.ravel()`` the rows of ``rows`` on ``x_{i+1}``."""
        n, M = self.model.n, self.M
        k = sum(A.shape[0] for _, A, _ in rows)
        Ab = np.zeros((k, (M + 1) * n))
        bb = np.zeros(k)
        r = 0
        for i, A, b in rows:
            Ab[r : r + A.shape[0], (i + 1) * n : (i + 2) * n] = A
            bb[r : r + A.shape[0]] = b
            r += A.shape[0]
        return Ab, bb

    # -- helpers ------------------------------------------------------------------------------------
    def pack(self, X, U) -> np.ndarray:
        """Variable vector from states (rows ``x_0 .. x_M``) and inputs."""
        z = [np.asarray(U, dtype=float).ravel()]
        if self.transcription == "simultaneous":
            z.append(np.asarray(X, dtype=float)[1:].ravel())
        return np.concatenate(z)

    def violation(self, X, U, u_prev=None) -> float:
        """Largest constraint violation of ``(X, U)`` (normalised rows; 0 when feasible)."""
        X = np.asarray(X, dtype=float)
        U = np.asarray(U, dtype=float)
        worst = 0.0
        Xf = X[: self.M + 1].ravel()
        Ab, bb = self._Sblock
        if Ab.shape[0]:
            worst = max(worst, float(np.max(Ab @ Xf - bb)))
        Aeb, beb = self._SEblock
        if Aeb.shape[0]:
            worst = max(worst, float(np.max(np.abs(Aeb @ Xf - beb))))
        Au, bu, Aue, bue = self._urows
        if Au.shape[0]:
            worst = max(worst, float(np.max(U @ Au.T - bu)))
        if Aue.shape[0]:
            worst = max(worst, float(np.max(np.abs(U @ Aue.T - bue))))
        if self.du_max is not None:
            prev = U[:-1] if u_prev is None else np.vstack([np.reshape(u_prev, (1, -1)), U[:-1]])
            cur = U[1:] if u_prev is None else U
            if cur.shape[0]:
                worst = max(worst, float(np.max(np.abs(cur - prev) - self.du_max)))
        return max(worst, 0.0)

    # -- solve --------------------------------------------------------------------------------------
    def solve(self, x0, cost: Callable, X_guess, U_guess, u_prev=None, residual=None) -> NLPOutcome:
        """Minimise ``cost(X, U, grad)`` from the initial guess.

        ``cost(X, U, grad) -> J`` when ``grad`` is False, ``(J, dJ/dX, dJ/dU)``
        when True (``dJ/dX`` has the rows of ``X``; row 0 is ignored).

        ``residual`` (optional) is the same cost as a sum of squares, ``J = ||r||^2``:
        ``residual(X, U, False) -> r`` and ``residual(X, U, True) -> (r, dr/dX, dr/dU)`` with
        ``dr/dX`` of shape ``(len(r), M + 1, n)`` and ``dr/dU`` of shape ``(len(r), M, m)``.
        The ``"sqp"`` solver then uses the Gauss-Newton Hessian (``hessian="auto"``); the
        scipy methods ignore it.

        Every quantity at one decision vector (cost, gradient, constraints, their Jacobians)
        comes from one rollout and one set of model Jacobians, cached by the vector.
        """
        mdl = self.model
        n, m, M = mdl.n, mdl.m, self.M
        nu = M * m
        x0 = np.asarray(x0, dtype=float).reshape(n)
        sim = self.transcription == "simultaneous"
        use_res = residual is not None and self.solver == "sqp" and self.hessian != "bfgs"
        cache: dict = {}

        def values(z):
            key = z.tobytes()
            if cache.get("vkey") != key:
                U = z[:nu].reshape(M, m)
                if sim:
                    X = np.vstack([x0, z[nu:].reshape(M, n)])
                    F = np.array([mdl.step(X[i], U[i]) for i in range(M)])
                else:
                    X = mdl.rollout(x0, U)
                    F = None
                cache.clear()
                cache.update(vkey=key, X=X, U=U, F=F, J=None)
            return cache

        def derivs(z):
            c = values(z)
            if "AB" not in c:
                X, U = c["X"], c["U"]
                AB = [
                    mdl.jacobians(X[i], U[i], x_scale=self.x_scale, u_scale=self.u_scale)
                    for i in range(M)
                ]
                c["AB"] = AB
                if not sim:
                    # forward sensitivities dx_i/dU, rows of the stacked states
                    Sx = np.zeros((M + 1, n, nu))
                    for i in range(M):
                        A, B = AB[i]
                        Sx[i + 1, :, : i * m] = A @ Sx[i, :, : i * m]
                        Sx[i + 1, :, i * m : (i + 1) * m] = B
                    c["Sx"] = Sx
            return c

        def cost_derivs(z):
            c = derivs(z)
            if "gU" not in c:
                J, gX, gU = cost(c["X"], c["U"], True)
                c.update(J=J, gX=gX, gU=gU)
            return c

        def fun(z):
            c = values(z)
            if c["J"] is None:
                c["J"] = float(cost(c["X"], c["U"], False))
            return c["J"]

        def grad(z):
            c = cost_derivs(z)
            if sim:
                return np.concatenate([c["gU"].ravel(), c["gX"][1:].ravel()])
            return c["gU"].ravel() + np.einsum("ij,ijk->k", c["gX"][1:], c["Sx"][1:])

        # linear inequality rows (input general rows, state general rows if simultaneous, rates)
        G, g = self._G, self._g
        if self._R.shape[0]:
            G, g = np.vstack([G, self._R]), np.concatenate([g, self._r])
        if self.du_max is not None and u_prev is not None:
            up = np.asarray(u_prev, dtype=float).reshape(m)
            R0 = np.zeros((2 * m, self.nz))
            r0 = np.empty(2 * m)
            for j in range(m):
                R0[2 * j, j], R0[2 * j + 1, j] = 1.0, -1.0
                r0[2 * j], r0[2 * j + 1] = self.du_max[j] + up[j], self.du_max[j] - up[j]
            G, g = np.vstack([G, R0]), np.concatenate([g, r0])

        nl_ineq = nl_ineq_jac = nl_eq = nl_eq_jac = None
        if sim:

            def nl_eq(z):
                c = values(z)
                return (c["X"][1:] - c["F"]).ravel()

            def nl_eq_jac(z):
                c = derivs(z)
                Jc = np.zeros((M * n, self.nz))
                for i in range(M):
                    A, B = c["AB"][i]
                    rows = slice(i * n, (i + 1) * n)
                    Jc[rows, nu + i * n : nu + (i + 1) * n] = np.eye(n)
                    Jc[rows, i * m : (i + 1) * m] = -B
                    if i > 0:
                        Jc[rows, nu + (i - 1) * n : nu + i * n] = -A
                return Jc
        else:
            if self._srows:
                Ab, bb = self._Sblock

                def nl_ineq(z):  # >= 0
                    return bb - Ab @ values(z)["X"].ravel()

                def nl_ineq_jac(z):
                    return -(Ab @ derivs(z)["Sx"].reshape((M + 1) * n, nu))

            if self._serows:
                Aeb, beb = self._SEblock

                def nl_eq(z):
                    return Aeb @ values(z)["X"].ravel() - beb

                def nl_eq_jac(z):
                    return Aeb @ derivs(z)["Sx"].reshape((M + 1) * n, nu)

        # the scaled problem in z̃ = z / D (module docstring): rows renormalised in z̃
        D = self._D
        Gs, gs = _scaled_rows(G, g, D)
        Ges, ges = _scaled_rows(self._Ge, self._ge, D)
        if sim:
            eq_w = 1.0 / np.tile(self.x_scale, M)
        elif nl_eq is not None:
            eq_w = np.concatenate([1.0 / np.linalg.norm(Ae * self.x_scale, axis=1) for _, Ae, _ in self._serows])
        if nl_ineq is not None:
            in_w = np.concatenate([1.0 / np.linalg.norm(A * self.x_scale, axis=1) for _, A, _ in self._srows])

        def fun_s(zt):
            return fun(D * zt)

        def grad_s(zt):
            return grad(D * zt) * D

        eq_s = eq_jac_s = in_s = in_jac_s = None
        if nl_eq is not None:

            def eq_s(zt):
                return eq_w * nl_eq(D * zt)

            def eq_jac_s(zt):
                return (eq_w[:, None] * nl_eq_jac(D * zt)) * D

        if nl_ineq is not None:

            def in_s(zt):
                return in_w * nl_ineq(D * zt)

            def in_jac_s(zt):
                return (in_w[:, None] * nl_ineq_jac(D * zt)) * D

        z0 = np.clip(self.pack(X_guess, U_guess), self._lo, self._hi) / D
        t0 = time.perf_counter()
        try:
            if self.solver == "sqp":
                empty = np.zeros(0)
                empty_rows = np.zeros((0, self.nz))

                def res_derivs(z):
                    c = derivs(z)
                    if "Jr" not in c:
                        r, rX, rU = residual(c["X"], c["U"], True)
                        if sim:
                            Jr = np.hstack([rU.reshape(-1, nu), rX[:, 1:].reshape(-1, M * n)])
                        else:
                            Jr = rU.reshape(-1, nu) + np.einsum("rin,ink->rk", rX[:, 1:], c["Sx"][1:])
                        c.update(r=r, Jr=Jr, J=float(r @ r))
                    return c

                def fun_r(z):
                    c = values(z)
                    if c["J"] is None:
                        r = residual(c["X"], c["U"], False)
                        c["J"] = float(r @ r)
                    return c["J"]

                def evaluate(zt, order):
                    z = D * zt
                    cin = in_s(zt) if in_s is not None else empty
                    ceq = eq_s(zt) if eq_s is not None else empty
                    if order == 0:
                        return (fun_r(z) if use_res else fun(z)), cin, ceq
                    if use_res:
                        c = res_derivs(z)
                        f_, Jr = c["J"], c["Jr"] * D
                        g_ = 2.0 * (Jr.T @ c["r"])
                    else:
                        f_, g_, Jr = fun(z), grad_s(zt), None
                    Jin = in_jac_s(zt) if in_jac_s is not None else empty_rows
                    Jeq = eq_jac_s(zt) if eq_jac_s is not None else empty_rows
                    return f_, g_, cin, Jin, ceq, Jeq, Jr

                res = sqp(
                    evaluate,
                    z0,
                    self._lo / D,
                    self._hi / D,
                    Gs,
                    gs,
                    Ges,
                    ges,
                    tol=self.tol,
                    max_iterations=self.max_iterations,
                    hessian="gauss-newton" if use_res else "bfgs",
                )
                iterations = res.nit
            else:
                bounds = Bounds(self._lo / D, self._hi / D)
                res, iterations = self._minimize(
                    fun_s, grad_s, z0, bounds, Gs, gs, Ges, ges, eq_s, eq_jac_s, in_s, in_jac_s, sim
                )
        except NonFiniteError as exc:  # the model returned NaN/inf at a trial point: a status
            return NLPOutcome(
                U=np.asarray(U_guess, dtype=float).reshape(M, m).copy(),
                X=None,
                success=False,
                status=-1,
                message=f"model evaluation failed during the solve: {exc}",
                iterations=0,
                evaluations=0,
                solve_time=time.perf_counter() - t0,
            )
        elapsed = time.perf_counter() - t0
        z = D * np.asarray(res.x, dtype=float)
        U = z[:nu].reshape(M, m).copy()
        Xs = np.vstack([x0, z[nu:].reshape(M, n)]) if sim else None
        roll = cache["X"].copy() if not sim and cache.get("vkey") == z.tobytes() else None
        return NLPOutcome(
            U=U,
            X=Xs,
            success=bool(res.success),
            status=int(res.status),
            message=str(res.message),
            iterations=iterations,
            evaluations=int(getattr(res, "nfev", 0)),
            solve_time=elapsed,
            rollout=roll,
        )

    def _minimize(
        self, fun, grad, z0, bounds, G, g, Ge, ge, nl_eq, nl_eq_jac, nl_ineq, nl_ineq_jac, sim
    ):
        """Call scipy with the constraints in the form the chosen method takes."""
        M, n = self.M, self.model.n
        if self.solver == "slsqp":
            cons = []
            if G.shape[0]:
                cons.append({"type": "ineq", "fun": lambda z: g - G @ z, "jac": lambda z: -G})
            if Ge.shape[0]:
                cons.append({"type": "eq", "fun": lambda z: Ge @ z - ge, "jac": lambda z: Ge})
            if nl_eq is not None:
                cons.append({"type": "eq", "fun": nl_eq, "jac": nl_eq_jac})
            if nl_ineq is not None:
                cons.append({"type": "ineq", "fun": nl_ineq, "jac": nl_ineq_jac})
            res = minimize(
                fun,
                z0,
                jac=grad,
                method="SLSQP",
                bounds=bounds,
                constraints=cons,
                options={"ftol": self.tol, "maxiter": self.max_iterations},
            )
            iterations = int(res.nit)
        else:
            cons = []
            if G.shape[0]:
                cons.append(LinearConstraint(G, -np.inf, g))
            if Ge.shape[0]:
                cons.append(LinearConstraint(Ge, ge, ge))
            if nl_eq is not None:
                k = M * n if sim else sum(Ae.shape[0] for _, Ae, _ in self._serows)
                cons.append(
                    NonlinearConstraint(nl_eq, np.zeros(k), np.zeros(k), jac=nl_eq_jac, hess=BFGS())
                )
            if nl_ineq is not None:
                k = sum(A.shape[0] for _, A, _ in self._srows)
                cons.append(
                    NonlinearConstraint(
                        nl_ineq, np.zeros(k), np.full(k, np.inf), jac=nl_ineq_jac, hess=BFGS()
                    )
                )
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = minimize(
                    fun,
                    z0,
                    jac=grad,
                    hess=BFGS(),
                    method="trust-constr",
                    bounds=bounds,
                    constraints=cons,
                    options={"gtol": self.tol, "xtol": self.tol, "maxiter": self.max_iterations},
                )
            iterations = int(res.nit)
        return res, iterations
