"""Receding horizon sliding tracking control for linear systems (thesis section 4.3, algorithm 4).

Two problems, both solved as one QP per step:

(4.22), ``formulation="augmented"``::

    min_{X_k, U_k, r~}  Σ_{i=k+1}^{k+N} ||G x_i - H r~||²  +  ||T (r~ - r_k)||_1
    s.t.  x_{i+1} = A x_i + B u_i,  x_i ∈ 𝒳,  u_i ∈ 𝒰,  [x_{k+N}; r~] ∈ 𝒯,  x_k = x(k)

(4.23), ``formulation="reduced"`` (the artificial reference eliminated with
``r~ = H^-1 G x_{k+N}``, eq. 4.12)::

    min_{X_k, U_k}  Σ_{i=k+1}^{k+N} ||G (x_i - x_{k+N})||²  +  ||T (H^-1 G x_{k+N} - r_k)||_1
    s.t.  x_{i+1} = A x_i + B u_i,  x_i ∈ 𝒳,  u_i ∈ 𝒰,  x_{k+N} ∈ 𝒮̄,  x_k = x(k)

(the last term of the sum is zero in (4.23): ``s_{k+N} = G (x_{k+N} - x_{k+N})``).
The 1-norm is written with ``m`` auxiliary variables ``t``:
``-t <= T (·) <= t``, cost ``Σ t``.  The state constraint ``x_k ∈ 𝒳`` involves
only the measured state, which no decision can change, and is not imposed;
``x_{k+N} ∈ 𝒳`` is implied by the terminal set.
"""

from __future__ import annotations

import warnings

import numpy as np

from invsets import (
    FiniteDeterminationWarning,
    Polytope,
    SlidingDesign,
    invariant_sliding_domain,
    reduced_invariant_sliding_domain,
)
from invsets.errors import AssumptionError, DimensionError, EmptySetError
from invsets.interop.control import is_system
from rhsc_core import terminal as TC
from rhsc_core import validate as V
from rhsc_core.errors import ConfigurationError
from rhsc_core.fallback import FallbackPolicy

from ._controller import CvxpyModel, RecedingHorizonController
from .qp import QPAssembler
from .settings import SolverSettings

__all__ = ["TrackingRHSC", "offset_weight_matrix"]

FORMULATIONS = ("reduced", "augmented")

# a terminal set passed in must be invariant and admissible to this (unit-normalised rows); the
# default sets, stopped by the tolerance 1e-6, violate invariance by about 1e-6
_TERMINAL_TOL = 1e-5


def offset_weight_matrix(offset_weight, design: SlidingDesign) -> np.ndarray:
    """Offset weight ``T`` of (4.22)/(4.23): ``"H"``, ``"I"``, a number or a matrix (remark 4.2).

    ``"H"`` makes the offset cost of (4.23) ``||G x_{k+N} - H r_k||_1``: the
    distance of the terminal state from the intersection of the sliding
    hyperplanes of the actual reference; ``"I"`` is the other choice of the
    remark.  ``T`` must be non-singular.

    >>> from invsets import examples
    >>> offset_weight_matrix("H", examples.mimo().design).tolist()
    [[0.7, 0.0], [0.0, 1.0]]
    """
    m = design.m
    if isinstance(offset_weight, str):
        if offset_weight == "H":
            return np.array(design.H, dtype=float)
        if offset_weight == "I":
            return np.eye(m)
        raise ConfigurationError(
            f'offset_weight must be "H", "I", a number or an {m}x{m} matrix, got {offset_weight!r}'
        )
    T = np.asarray(offset_weight, dtype=float)
    if T.ndim == 0:
        T = float(T) * np.eye(m)
    T = V.matrix("offset_weight", T, (m, m))
    if abs(np.linalg.det(T)) <= 1e-12 * max(1.0, np.abs(T).max()) ** m:
        raise AssumptionError(
            f"the offset weight T must be non-singular (section 2.3, remark 4.2), got {T.tolist()}"
        )
    return T


class TrackingRHSC(RecedingHorizonController):
    """Receding horizon sliding tracking controller: (4.23) with terminal set 𝒮̄, or (4.22) with 𝒯.

    Parameters
    ----------
    design : invsets.SlidingDesign
        Sliding surface of the square system ``x+ = A x + B u``, ``y = C x``
        (gives ``G, H, K, L, K̄`` of (4.7), (4.8), (4.13)).  For a python-control
        ``StateSpace`` build it with ``SlidingDesign(sys, alphas)``; its ``dt`` becomes
        :attr:`dt` of the controller.
    X, U : invsets.Polytope
        State and input constraints (4.3), (4.4); the origin must be interior.
    N : int
        Prediction horizon (>= 1).
    formulation : {"reduced", "augmented"}
        ``"reduced"`` (default): (4.23), terminal set 𝒮̄ (4.16), no artificial
        reference variable.  ``"augmented"``: (4.22), terminal set 𝒯 (4.11)
        on ``[x_{k+N}; r~]`` with ``r~`` a decision variable.
    offset_weight : "H", "I", float or (m, m) array
        ``T`` of the offset cost ``||T (r~ - r)||_1`` (remark 4.2); default ``"H"``.
    terminal_set : invsets.Polytope, optional
        A precomputed 𝒮̄ (in ``R^n``) or 𝒯 (in ``R^(n+m)``), e.g. to share it
        between controllers or to use a λ-contractive (exactly invariant)
        set.  By default it is computed with
        :func:`invsets.reduced_invariant_sliding_domain` /
        :func:`invsets.invariant_sliding_domain`.  When that iteration stops
        by its tolerance (``1e-6``, the usual case) the set is invariant up to
        about ``1e-6``, and no warning is shown; when it stops at its
        iteration bound (e.g. a sliding pole near 1) nothing is guaranteed
        and a :class:`invsets.FiniteDeterminationWarning` is emitted; read
        :attr:`terminal_set_info` for the details.
    settings : SolverSettings, optional
        Backend and solver options.
    fallback_policy : rhsc_core.FallbackPolicy, optional
        What a step does when the QP is not solved (:mod:`rhsc_core.fallback`); default
        ``FallbackPolicy()`` (warn after 5 consecutive fallbacks, no cap).
    terminal_check : {"raise", "warn", "off"}
        A ``terminal_set`` passed in is certified exactly (:func:`invsets.certify_invariance`)
        to be invariant under the terminal dynamics (``A + B K̄`` for 𝒮̄, ``A_eq`` of (4.10)
        for 𝒯) and admissible (𝒳, and the terminal law in 𝒰); a violation above ``1e-5``
        raises :class:`invsets.errors.AssumptionError` (default), warns
        (:class:`rhsc_core.TerminalSetWarning`) or is ignored.  The result is
        :attr:`terminal_set_check`.

    Attributes
    ----------
    terminal_set_info : invsets.InvariantSetInfo or None
        How the default terminal set was obtained (``reason`` is
        ``"finitely determined"``, ``"tolerance"`` or ``"max_iter"``);
        ``None`` for a ``terminal_set`` passed in.
    terminal_set_check : rhsc_core.TerminalCheck or None
        The check of a ``terminal_set`` passed in (``None`` for the default set).

    Raises
    ------
    ArgumentTypeError, DimensionError, EmptySetError, UnboundedSetError
        For arguments of the wrong type, shape or kind.
    AssumptionError
        Origin not interior to ``X`` or ``U`` (section 4.2.1), singular ``T``, a
        ``terminal_set`` that is not invariant (``terminal_check="raise"``).
    ConfigurationError
        ``N < 1`` or an unknown ``formulation``.

    Notes
    -----
    Thread safety and copies: :meth:`step` may be called from several threads
    (solves of one controller are serialised by a lock); controllers can be
    pickled and deep-copied (the solver is rebuilt).

    Examples
    --------
    >>> import numpy as np
    >>> from invsets import examples
    >>> from rhsc_linear import TrackingRHSC
    >>> ex = examples.siso()
    >>> ctrl = TrackingRHSC(ex.design, ex.X, ex.U, N=5)
    >>> res = ctrl.step([0.0, 0.0], 0.5)
    >>> res.status, res.solver_status, res.u.round(4).tolist(), res.r_tilde.round(6).tolist()
    ('optimal', 'Solved', [0.5714], [0.5])
    >>> str(ctrl.qp_size)
    '16 variables, 44 constraints (10 eq + 34 ineq)'
    """

    def __init__(
        self,
        design,
        X,
        U,
        N,
        formulation: str = "reduced",
        *,
        offset_weight="H",
        terminal_set: Polytope | None = None,
        settings: SolverSettings | None = None,
        fallback_policy: FallbackPolicy | None = None,
        terminal_check: str = "raise",
    ):
        if not isinstance(design, SlidingDesign) and is_system(design):
            from invsets.errors import ArgumentTypeError

            raise ArgumentTypeError(
                "TrackingRHSC takes a sliding design, not a system: build it from the StateSpace "
                "with invsets.SlidingDesign(sys, alphas) (e.g. alphas=[[-0.6, 1.0]])"
            )
        V.instance("design", design, SlidingDesign, "an invsets.SlidingDesign")
        if terminal_check not in TC.TERMINAL_CHECKS:
            raise ConfigurationError(
                f"terminal_check must be one of {TC.TERMINAL_CHECKS}, got {terminal_check!r}"
            )
        n, m = design.n, design.m
        self.design = design
        self.A, self.B, self.C = (np.array(M, dtype=float) for M in (design.A, design.B, design.C))
        self.dt = getattr(design, "dt", None)  # from a StateSpace design (invsets.interop)
        self.n, self.m, self.p = n, m, m
        self.X = V.polytope("X", X, n)
        self.U = V.polytope("U", U, m)
        self.N = V.horizon(N)
        if formulation not in FORMULATIONS:
            raise ConfigurationError(
                f"formulation must be one of {FORMULATIONS}, got {formulation!r}"
            )
        self.formulation = formulation
        self.T = offset_weight_matrix(offset_weight, design)
        self.W = np.linalg.solve(design.H, design.G)  # r~ = W x on the surface, (4.12)
        self._Gt, self._H = np.array(design.G, dtype=float).T, np.array(design.H, dtype=float)
        dim = n if formulation == "reduced" else n + m
        self.terminal_set_info = None
        self.terminal_set_check = None
        if terminal_set is None:
            fn = (
                reduced_invariant_sliding_domain
                if formulation == "reduced"
                else invariant_sliding_domain
            )
            terminal_set, self.terminal_set_info = fn(
                design, self.X, self.U, warn=False, info=True
            )
            what = "𝒮̄ (4.16)" if formulation == "reduced" else "𝒯 (4.11)"
            _warn_if_max_iter(self.terminal_set_info, what)
            if terminal_set.is_empty:
                raise EmptySetError(
                    f"the terminal set of {self._eq} is empty for these constraints"
                )
        else:
            V.instance("terminal_set", terminal_set, Polytope, "an invsets.Polytope")
            if terminal_set.n != dim:
                what = "𝒮̄ in R^n (x)" if formulation == "reduced" else "𝒯 in R^(n+m) (w = [x; r~])"
                raise DimensionError(
                    f"terminal_set for formulation={formulation!r} must be {what}, i.e. R^{dim}; "
                    f"got R^{terminal_set.n}"
                )
            V.polytope("terminal_set", terminal_set, dim)
            V.origin_interior("X", self.X)
            V.origin_interior("U", self.U)
            if terminal_check != "off":
                self.terminal_set_check = self._check_terminal(terminal_set)
                TC.report(self.terminal_set_check, terminal_check, f"the terminal set of {self._eq}")
        self.terminal_set = terminal_set.minimal()
        # range [lo, hi] of T v over the terminal set (v = H^-1 G x_N or r~): see _param
        if formulation == "reduced":
            Dv = np.asarray(self.T @ self.W)
        else:
            Dv = np.hstack([np.zeros((m, n)), self.T])
        self._Tv_hi = np.array([self.terminal_set.support(d) for d in Dv])
        self._Tv_lo = np.array([-self.terminal_set.support(-d) for d in Dv])
        self._clip = _clip_bounds(self._Tv_lo, self._Tv_hi)
        self._finish_init(settings, fallback_policy)

    def _check_terminal(self, P) -> TC.TerminalCheck:
        """Exact invariance and admissibility of a user's 𝒮̄ (4.16) or 𝒯 (4.11)."""
        d, n, m = self.design, self.n, self.m
        if self.formulation == "reduced":
            A_cl = np.asarray(d.Abar_eq, dtype=float)
            cons = [(np.eye(n), self.X), (np.asarray(d.Kbar, dtype=float), self.U)]
        else:
            A_cl = np.asarray(d.A_eq, dtype=float)
            cons = [
                (np.hstack([np.eye(n), np.zeros((n, m))]), self.X),
                (np.hstack([np.asarray(d.K, dtype=float), np.asarray(d.L, dtype=float)]), self.U),
            ]
        return TC.check_linear(P, A_cl, cons, tol=_TERMINAL_TOL)

    @property
    def _eq(self) -> str:
        return "(4.23)" if self.formulation == "reduced" else "(4.22)"

    def __repr__(self) -> str:
        return (
            f"TrackingRHSC({self._eq}, n={self.n}, m={self.m}, N={self.N}, "
            f"terminal set {self.terminal_set.n_facets} facets, backend={self.settings.backend!r})"
        )

    def _rebuild(self, settings, fallback_policy) -> TrackingRHSC:
        """The same controller (same terminal set) with other settings (see ``with_settings``).

        >>> from invsets import examples
        >>> ex = examples.siso()
        >>> c = TrackingRHSC(ex.design, ex.X, ex.U, 5)
        >>> c.with_settings(max_iter=1).step([0, 0], 0.5).fallback
        True
        """
        new = TrackingRHSC(
            self.design,
            self.X,
            self.U,
            self.N,
            self.formulation,
            offset_weight=self.T,
            terminal_set=self.terminal_set,
            settings=settings,
            fallback_policy=fallback_policy,
            terminal_check="off",
        )
        # same set, same provenance and check
        new.__dict__["terminal_set_info"] = self.terminal_set_info
        new.__dict__["terminal_set_check"] = self.terminal_set_check
        return new

    # -- the QP ------------------------------------------------------------------------------------
    def _param(self, x, r):
        # The reference enters the QP only through c = T r, in the 1-norm term |T v - c|.  Each
        # term |(T v)_j - c_j| is affine in v over the terminal set when c_j lies outside the
        # range [lo_j, hi_j] of (T v)_j there, so moving c_j to within a margin of that range
        # changes the cost by a constant only: the same minimiser, and the QP data stay of the
        # order of the constraints (a reference of 1e6 otherwise makes Clarabel report
        # PrimalInfeasible).  c is clipped itself, not r, so no cancellation can occur (r = 1e17
        # was mapped back to 0).  StepResult.cost is evaluated with the given r.
        return np.concatenate([x, _clip_reference(self.T @ r, self._clip)])

    def _condense_gain(self):
        """The pre-stabilising gain of the condensed QP: ``K̄`` of (4.13)."""
        return np.asarray(self.design.Kbar, dtype=float)

    def _param_map(self):
        """``(Tc, bounds)`` with ``_param(x, r) = [x; clip(Tc r, *bounds)]`` (for compile())."""
        return np.ascontiguousarray(self.T), self._clip

    def _aux_extent(self):
        ext_v = np.maximum(np.abs(self._Tv_lo), np.abs(self._Tv_hi))
        out = {"t": np.where(ext_v > 0, ext_v, 1.0)}
        if self.formulation == "augmented":
            out["aux"] = self._extent(self.terminal_set, range(self.n, self.n + self.m))
        return out

    def _assemble(self):
        n, m, N = self.n, self.m, self.N
        G, H, T = np.asarray(self.design.G), np.asarray(self.design.H), self.T
        reduced = self.formulation == "reduced"
        qa = QPAssembler(
            [("x", n * N), ("u", m * N), ("aux", 0 if reduced else m), ("t", m)], n + m
        )
        ox, ou = qa.blocks["x"].start, qa.blocks["u"].start

        def xs(i):  # x_{k+i}, i = 1..N
            return slice(ox + n * (i - 1), ox + n * i)

        def us(i):  # u_{k+i}, i = 0..N-1
            return slice(ou + m * i, ou + m * (i + 1))

        In = np.eye(n)
        # dynamics x_{i+1} = A x_i + B u_i, x_k = x(k) enters through the parameter
        qa.add_rows("eq", [(xs(1), In), (us(0), -self.B)], E=np.hstack([self.A, np.zeros((n, m))]))
        for i in range(1, N):
            qa.add_rows("eq", [(xs(i + 1), In), (xs(i), -self.A), (us(i), -self.B)])
        # ||S_{k+1}||_F^2
        if reduced:
            for i in range(1, N):
                qa.add_squares([(xs(i), G), (xs(N), -G)])
        else:
            for i in range(1, N + 1):
                qa.add_squares([(xs(i), G), ("aux", -H)])
        # ||T (v - r)||_1 with v = H^-1 G x_N (4.23) or v = r~ (4.22):  ±T v - t <= ±T r
        Er = np.hstack([np.zeros((m, n)), np.eye(m)])  # the parameter holds c = T r
        vterm = (xs(N), T @ self.W) if reduced else ("aux", T)
        qa.add_rows("ineq", [vterm, ("t", -np.eye(m))], E=Er)
        qa.add_rows("ineq", [(vterm[0], -vterm[1]), ("t", -np.eye(m))], E=-Er)
        qa.add_linear("t", np.ones(m))
        # constraints
        Ur, Xr, Tr = self._Urows, self._Xrows, self._Trows
        for i in range(N):
            qa.add_polytope([(us(i), np.eye(m))], Ur.F, Ur.f, Ur.Fe, Ur.fe)
        for i in range(1, N):
            qa.add_polytope([(xs(i), In)], Xr.F, Xr.f, Xr.Fe, Xr.fe)
        if reduced:
            qa.add_polytope([(xs(N), In)], Tr.F, Tr.f, Tr.Fe, Tr.fe)
        else:
            self._add_augmented_terminal(qa, xs(N), Tr, n, m)
        return qa.build()

    def _cvxpy_model(self, x0, r) -> CvxpyModel:
        import cvxpy as cp

        n, m, N = self.n, self.m, self.N
        G, H, T = np.asarray(self.design.G), np.asarray(self.design.H), self.T
        X, U, aux_var = self._scaled_cvxpy_variables(cp)
        cons = [X[:, 0] == x0, X[:, 1:] == self.A @ X[:, :-1] + self.B @ U]
        cons += _polytope_constraints(self._Urows, U)
        if N > 1:
            cons += _polytope_constraints(self._Xrows, X[:, 1:N])
        ones = lambda k: np.ones((1, k))  # noqa: E731
        if self.formulation == "reduced":
            aux = None
            xN = X[:, N]
            S = (
                G @ X[:, 1:N] - cp.reshape(G @ xN, (m, 1), order="F") @ ones(N - 1)
                if N > 1
                else None
            )
            offset = cp.norm1((T @ self.W) @ xN - r)  # r holds c = T r (see _param)
            cons += _polytope_constraints(self._Trows, cp.reshape(xN, (n, 1), order="F"))
        else:
            aux = aux_var
            S = G @ X[:, 1:] - cp.reshape(H @ aux, (m, 1), order="F") @ ones(N)
            offset = cp.norm1(T @ aux - r)
            cons += _polytope_constraints(
                self._Trows, cp.reshape(cp.hstack([X[:, N], aux]), (n + m, 1), order="F")
            )
        cost = offset if S is None else cp.sum_squares(S) + offset
        return CvxpyModel(cp.Problem(cp.Minimize(cost), cons), x0, r, X, U, aux)

    # -- plans -------------------------------------------------------------------------------------
    def _cost(self, xs, us, aux, r):
        if self.formulation == "reduced":
            S = ((xs[1:] - xs[-1]) @ self._Gt).ravel()
            off = self.T @ (self.W @ xs[-1] - r)
        else:
            S = (xs[1:] @ self._Gt - self._H @ aux).ravel()
            off = self.T @ (aux - r)
        return float(S @ S + np.abs(off).sum())

    def _sliding(self, xs, aux):
        """``s_i = G x_i - H r~``, ``i = k+1 .. k+N`` (4.7)."""
        return xs[1:] @ self._Gt - self._H @ self._r_tilde(xs, aux)

    def _terminal_input(self, x, aux):
        if self.formulation == "reduced":
            return np.asarray(self.design.Kbar) @ x  # (4.13) = K x + L H^-1 G x
        return np.asarray(self.design.K) @ x + np.asarray(self.design.L) @ aux  # (4.8)

    def _terminal_point(self, x, aux):
        return x if self.formulation == "reduced" else np.concatenate([x, aux])

    def _initial_aux(self, x, r):
        return np.zeros(0) if self.formulation == "reduced" else self.W @ x

    def _aux_of(self, previous):
        if self.formulation == "reduced":
            return np.zeros(0)
        if previous.r_tilde is None:
            raise DimensionError(
                "previous has no artificial reference; it was not produced by a (4.22) controller"
            )
        return np.asarray(previous.r_tilde, dtype=float)

    def _r_tilde(self, xs, aux):
        return self.W @ xs[-1] if self.formulation == "reduced" else aux


def _warn_if_max_iter(info, what):
    """Warn when a default terminal set came from the iteration bound, not a convergence test."""
    if info is not None and info.reason == "max_iter":
        warnings.warn(
            f"the terminal set {what} stopped at max_iter={info.iterations} iterations without "
            "converging: its invariance is not guaranteed (see terminal_set_info); pass a "
            "terminal_set, e.g. a λ-contractive one",
            FiniteDeterminationWarning,
            stacklevel=3,
        )


def _clip_bounds(lo, hi):
    """``[lo_j - w_j, hi_j + w_j]``, ``w_j = hi_j - lo_j``: where ``c`` is clipped to."""
    w = np.maximum(hi - lo, 1e-9 * np.maximum(1.0, np.maximum(np.abs(lo), np.abs(hi))))
    return lo - w, hi + w


def _clip_reference(c, bounds):
    """``c`` with each ``c_j`` moved into ``bounds`` (:func:`_clip_bounds`).

    Exact for any finite ``c`` (and ``±inf``): only the clipped entries change, to a bound.
    """
    return np.clip(c, bounds[0], bounds[1])


def _polytope_constraints(rows, W):
    """cvxpy constraints ``F w <= f`` (and ``Fe w == fe``) for every column ``w`` of ``W``."""
    k = W.shape[1]
    cons = [rows.F @ W <= np.outer(rows.f, np.ones(k))]
    if rows.Fe.shape[0]:
        cons.append(rows.Fe @ W == np.outer(rows.fe, np.ones(k)))
    return cons
