"""Tracking MPC with artificial reference (thesis section 2.3, eq. 2.18-2.27; Limon et al.).

The baseline that chapter 4 compares with: the steady states are parametrised
by ``θ`` (2.18)-(2.21), the LQR of (2.22) ``u = K (x - N_θ θ) + M_θ θ =
K x + L θ`` is the terminal law, the invariant set for tracking 𝒯 (2.26) is
the maximal positive invariant set of the augmented system (2.23) in 𝒲
(2.25), and each step solves::

    min_{X_k, U_k, θ~}  ||x_{k+N} - N_θ θ~||²_P
                        + Σ_{i=k}^{k+N-1} ||x_i - N_θ θ~||²_Q + ||u_i - M_θ θ~||²_R
                        + ||T (θ~ - θ)||_∞                                                  (2.27)
    s.t.  x_{i+1} = A x_i + B u_i,  x_i ∈ 𝒳,  u_i ∈ 𝒰,  [x_{k+N}; θ~] ∈ 𝒯,  x_k = x(k)

with ``r = G_θ θ``.  The ∞-norm is written with one auxiliary variable ``t``:
``-t 1 <= T (θ~ - θ) <= t 1``, cost ``t``.  As in :mod:`rhsc_linear.tracking`,
``x_k ∈ 𝒳`` (a condition on data only) is not imposed.

Sign convention: gains act as ``u = K x`` (the thesis' convention).
python-control's ``dlqr`` returns ``K`` for ``u = -K x``; :func:`dlqr` here
returns the thesis' ``K``, i.e. minus python-control's.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from invsets import Polytope, max_positive_invariant
from invsets.errors import ArgumentTypeError, AssumptionError, DimensionError, EmptySetError
from invsets.interop.control import is_system
from rhsc_core import terminal as TC
from rhsc_core import validate as V
from rhsc_core.errors import ConfigurationError
from rhsc_core.fallback import FallbackPolicy

from ._controller import CvxpyModel, RecedingHorizonController
from .qp import QPAssembler
from .settings import SolverSettings
from .tracking import (
    _TERMINAL_TOL,
    _clip_bounds,
    _clip_reference,
    _polytope_constraints,
    _warn_if_max_iter,
)

__all__ = ["TrackingMPC", "dlqr", "steady_state_parametrisation"]


def _system_args(func, A, bound, names, n_replaced, n_matrices):
    """``(A, B[, C], *rest, dt)``: the matrices and the other arguments of ``func``, from
    matrices (``dt = None``) or from a discrete-time StateSpace in ``A``
    (:func:`invsets.interop.bind_statespace_args`; ``D = 0`` required when ``C`` is used)."""
    if not is_system(A):
        missing = [nm for nm, v in zip(["B", "C"][:n_replaced] + list(names), bound) if v is None]
        if missing:
            raise ArgumentTypeError(f"{func}: missing argument(s) {', '.join(missing)}")
        return (A, *bound, None)
    from invsets.interop.control import bind_statespace_args, discrete_system

    rest = bind_statespace_args(func, bound, names, n_replaced)
    s = discrete_system(A, func=func, zero_D=n_matrices == 3)
    return (s.A, s.B, s.C)[:n_matrices] + tuple(rest) + (s.dt,)


def _pd(name, M, k):
    M = V.matrix(name, M, (k, k))
    if not np.allclose(M, M.T, rtol=1e-10, atol=1e-12):
        raise AssumptionError(f"{name} must be symmetric, got {M.tolist()}")
    if np.min(np.linalg.eigvalsh(0.5 * (M + M.T))) <= 0:
        raise AssumptionError(
            f"{name} must be positive definite (section 2.3), its eigenvalues are "
            f"{np.round(np.linalg.eigvalsh(M), 6).tolist()}"
        )
    return 0.5 * (M + M.T)


def dlqr(A, B=None, Q=None, R=None):
    """Discrete-time LQR in the thesis' sign convention ``u = K x`` (2.22).

    Returns ``(K, P)`` with ``P`` the stabilising solution of the Riccati
    equation (2.22) (``scipy.linalg.solve_discrete_are``) and
    ``K = -(R + Bᵀ P B)^-1 Bᵀ P A``.  python-control's ``dlqr`` returns
    ``-K`` (its convention is ``u = -K x``; :func:`invsets.interop.gain_from_control`
    converts).  As in python-control, a discrete-time ``StateSpace`` may replace
    ``A, B``: ``dlqr(sys, Q, R)``.

    Raises
    ------
    AssumptionError
        If ``Q`` or ``R`` is not symmetric positive definite or no stabilising
        solution exists (``(A, B)`` not stabilisable).

    >>> import numpy as np
    >>> K, P = dlqr([[1.0]], [[1.0]], [[1.0]], [[1.0]])
    >>> float(K[0, 0].round(6)), float(P[0, 0].round(6))      # P = (1 + sqrt 5)/2
    (-0.618034, 1.618034)
    """
    A, B, Q, R, _ = _system_args("dlqr", A, [B, Q, R], ["Q", "R"], 1, 2)
    A, B, _ = V.system(A, B)
    n, m = B.shape
    Q, R = _pd("Q", Q, n), _pd("R", R, m)
    try:
        P = sla.solve_discrete_are(A, B, Q, R)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise AssumptionError(
            f"the Riccati equation (2.22) has no stabilising solution: (A, B) must be "
            f"stabilisable ({exc})"
        ) from None
    K = -np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    if np.max(np.abs(np.linalg.eigvals(A + B @ K))) >= 1.0:
        raise AssumptionError(
            "the LQR closed loop A + B K is not stable: (A, B) must be stabilisable"
        )
    return K, P


def steady_state_parametrisation(A, B, C):
    """``(N_θ, M_θ, G_θ)`` of (2.19)-(2.21): ``x~ = N_θ θ``, ``u~ = M_θ θ``, ``r = G_θ θ``.

    ``θ`` spans the null space of the matrix of (2.18) (``D = 0``).  When that
    null space is parametrised by the output (``G_θ`` square and invertible,
    as for the square systems of chapter 4), ``θ = r`` is used: ``G_θ = I``,
    ``N_θ = N``, ``M_θ = M`` of (4.18).  Otherwise ``θ`` has an orthonormal basis.

    >>> from invsets import examples
    >>> ex = examples.siso()
    >>> Nt, Mt, Gt = steady_state_parametrisation(ex.A, ex.B, ex.C)
    >>> Nt.round(6).tolist(), Mt.round(6).tolist(), Gt.tolist()
    ([[1.0], [0.6]], [[0.628571]], [[1.0]])
    """
    A, B, C = V.matrix("A", A), V.matrix("B", B), V.matrix("C", C)
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    Mss = np.block([[A - np.eye(n), B, np.zeros((n, p))], [C, np.zeros((p, m)), -np.eye(p)]])
    Z = sla.null_space(Mss)
    if Z.shape[1] == 0:
        raise AssumptionError(
            "(2.18) has only the trivial solution: no steady state other than the origin"
        )
    Nz, Mz, Gz = Z[:n], Z[n : n + m], Z[n + m :]
    if Gz.shape[0] == Gz.shape[1] and np.linalg.cond(Gz) < 1e10:
        Gi = np.linalg.inv(Gz)
        Nz, Mz, Gz = Nz @ Gi, Mz @ Gi, np.eye(p)
    for M in (Nz, Mz, Gz):
        M[np.abs(M) < 1e-13] = 0.0
    return Nz, Mz, Gz


class TrackingMPC(RecedingHorizonController):
    """Tracking MPC with artificial reference (2.27) and the invariant set for tracking (2.26).

    Parameters
    ----------
    A, B, C : array_like
        ``x+ = A x + B u``, ``y = C x`` (``D = 0``), shapes ``(n, n)``,
        ``(n, m)``, ``(p, n)``; ``(A, B)`` stabilisable.  A discrete-time
        python-control ``StateSpace`` (``dt > 0`` or ``True``, ``D = 0``) may replace all
        three, the other arguments following by position or keyword:
        ``TrackingMPC(sys, X, U, N, Q, R, T)`` (:mod:`invsets.interop.control`).
    X, U : invsets.Polytope
        State and input constraints (2.16), (2.17).
    N : int
        Prediction horizon (>= 1).
    Q, R : array_like
        Positive definite stage weights; ``P`` and the terminal gain come from
        the Riccati equation (2.22) (:func:`dlqr`).
    T : float or (l, l) array
        Non-singular weight of the offset cost ``||T (θ~ - θ)||_∞``; a
        number means ``T · I``.
    terminal_set : invsets.Polytope, optional
        A precomputed 𝒯 in ``R^(n+l)`` (``w = [x; θ]``).  By default the
        maximal positive invariant set of (2.23) in 𝒲 (2.25) from
        :func:`invsets.max_positive_invariant` (tolerance stop ``1e-6``; the
        eigenvalue one of ``θ`` makes it invariant up to about ``1e-6``).  If
        the iteration stops at its bound instead, invariance is not
        guaranteed and a :class:`invsets.FiniteDeterminationWarning` is
        emitted (see ``terminal_set_info``).
    contraction : float in (0, 1), optional
        Passed to :func:`invsets.max_positive_invariant` for the λ-contractive
        (exactly invariant) variant of Limon et al.
    settings : SolverSettings, optional
    fallback_policy : rhsc_core.FallbackPolicy, optional
        See :class:`~rhsc_linear.TrackingRHSC`.
    terminal_check : {"raise", "warn", "off"}
        A ``terminal_set`` passed in is certified to be invariant under ``A_aug`` (2.23) and
        admissible in 𝒲 (2.25); see :class:`~rhsc_linear.TrackingRHSC`.

    Attributes
    ----------
    K, P : LQR gain (``u = K x``, minus python-control's ``dlqr`` gain) and Riccati solution of (2.22)
    dt : sampling period of the StateSpace given (``None`` for matrices)
    N_theta, M_theta, G_theta : the parametrisation (2.19)-(2.21)
    L : ``-K N_θ + M_θ``
    A_aug : the augmented closed loop (2.23)
    terminal_set : 𝒯 (2.26)
    terminal_set_info : invsets.InvariantSetInfo or None
        How the default 𝒯 was obtained (``reason``: ``"finitely
        determined"``, ``"tolerance"`` or ``"max_iter"``); ``None`` when given.

    :meth:`step` may be called from several threads (solves are serialised by
    a lock); controllers can be pickled and deep-copied.

    Examples
    --------
    >>> import numpy as np
    >>> from invsets import examples
    >>> from rhsc_linear import TrackingMPC
    >>> ex = examples.siso()
    >>> mpc = TrackingMPC(ex.A, ex.B, ex.C, ex.X, ex.U, 5, np.eye(2), np.eye(1), 100.0)
    >>> res = mpc.step([0.0, 0.0], 0.5)
    >>> res.status, res.theta_tilde.round(6).tolist(), str(mpc.qp_size)
    ('optimal', [0.5], '17 variables, 66 constraints (10 eq + 56 ineq)')
    """

    def __init__(
        self,
        A,
        B=None,
        C=None,
        X=None,
        U=None,
        N=None,
        Q=None,
        R=None,
        T=None,
        *,
        terminal_set: Polytope | None = None,
        contraction: float | None = None,
        settings: SolverSettings | None = None,
        fallback_policy: FallbackPolicy | None = None,
        terminal_check: str = "raise",
    ):
        if terminal_check not in TC.TERMINAL_CHECKS:
            raise ConfigurationError(
                f"terminal_check must be one of {TC.TERMINAL_CHECKS}, got {terminal_check!r}"
            )
        self.terminal_set_info = None
        self.terminal_set_check = None
        A, B, C, X, U, N, Q, R, T, self.dt = _system_args(
            "TrackingMPC", A, [B, C, X, U, N, Q, R, T], ["X", "U", "N", "Q", "R", "T"], 2, 3
        )
        A, B, C = V.system(A, B, C)
        n, m, p = A.shape[0], B.shape[1], C.shape[0]
        self.A, self.B, self.C = A, B, C
        self.n, self.m, self.p = n, m, p
        self.X = V.polytope("X", X, n)
        self.U = V.polytope("U", U, m)
        self.N = V.horizon(N)
        self.K, self.P = dlqr(A, B, Q, R)
        self.Q, self.R = _pd("Q", Q, n), _pd("R", R, m)
        self.N_theta, self.M_theta, self.G_theta = steady_state_parametrisation(A, B, C)
        nl = self.N_theta.shape[1]
        self.l = nl
        T = V.matrix("T", T)
        T = float(T[0, 0]) * np.eye(nl) if T.shape == (1, 1) else V.matrix("T", T, (nl, nl))
        if abs(np.linalg.det(T)) <= 1e-12 * max(1.0, np.abs(T).max()) ** nl:
            raise AssumptionError(f"T must be non-singular (section 2.3), got {T.tolist()}")
        self.T = T
        self.L = -self.K @ self.N_theta + self.M_theta
        self.A_aug = np.block([[A + B @ self.K, B @ self.L], [np.zeros((nl, n)), np.eye(nl)]])
        self._theta_of_r = np.linalg.pinv(self.G_theta)
        if terminal_set is None:
            W = self.X.preimage(np.hstack([np.eye(n), np.zeros((n, nl))])) & self.U.preimage(
                np.hstack([self.K, self.L])
            )
            terminal_set, self.terminal_set_info = max_positive_invariant(
                self.A_aug, W, tol=1e-6, contraction=contraction, warn=False, info=True
            )
            _warn_if_max_iter(self.terminal_set_info, "𝒯 (2.26)")
            if terminal_set.is_empty:
                raise EmptySetError(
                    "the invariant set for tracking (2.26) is empty for these constraints"
                )
        else:
            V.instance("terminal_set", terminal_set, Polytope, "an invsets.Polytope")
            if terminal_set.n != n + nl:
                raise DimensionError(
                    f"terminal_set must be 𝒯 in R^(n+l) = R^{n + nl} (w = [x; θ]), "
                    f"got R^{terminal_set.n}"
                )
            V.polytope("terminal_set", terminal_set, n + nl)
            if terminal_check != "off":
                cons = [
                    (np.hstack([np.eye(n), np.zeros((n, nl))]), self.X),
                    (np.hstack([self.K, self.L]), self.U),
                ]
                self.terminal_set_check = TC.check_linear(
                    terminal_set, self.A_aug, cons, tol=_TERMINAL_TOL
                )
                TC.report(self.terminal_set_check, terminal_check, "the terminal set of (2.27)")
        self.terminal_set = terminal_set.minimal()
        Dv = np.hstack([np.zeros((nl, n)), self.T])  # range of T θ~ over 𝒯 (see _param)
        self._Tv_hi = np.array([self.terminal_set.support(d) for d in Dv])
        self._Tv_lo = np.array([-self.terminal_set.support(-d) for d in Dv])
        self._clip = _clip_bounds(self._Tv_lo, self._Tv_hi)
        self._LQ = np.linalg.cholesky(self.Q).T  # ||v||_Q^2 = ||LQ v||^2
        self._LR = np.linalg.cholesky(self.R).T
        self._LP = np.linalg.cholesky(0.5 * (self.P + self.P.T)).T
        self._finish_init(settings, fallback_policy)

    def __repr__(self) -> str:
        return (
            f"TrackingMPC((2.27), n={self.n}, m={self.m}, N={self.N}, "
            f"terminal set {self.terminal_set.n_facets} facets, backend={self.settings.backend!r})"
        )

    def _rebuild(self, settings, fallback_policy) -> TrackingMPC:
        """The same controller (same terminal set) with other settings (see ``with_settings``)."""
        new = TrackingMPC(
            self.A,
            self.B,
            self.C,
            self.X,
            self.U,
            self.N,
            self.Q,
            self.R,
            self.T,
            terminal_set=self.terminal_set,
            settings=settings,
            fallback_policy=fallback_policy,
            terminal_check="off",
        )
        new.__dict__["terminal_set_info"] = self.terminal_set_info  # same set, same provenance
        new.__dict__["terminal_set_check"] = self.terminal_set_check
        new.__dict__["dt"] = self.dt
        return new

    def theta(self, r) -> np.ndarray:
        """``θ`` with ``r = G_θ θ`` (least squares when ``G_θ`` is not invertible)."""
        return self._theta_of_r @ V.vector("r", r, self.p)

    # -- the QP ------------------------------------------------------------------------------------
    def _param(self, x, r):
        theta = self.T @ (self._theta_of_r @ r)  # the QP's parameter is T θ (as in TrackingRHSC)
        if self.l == 1:
            # ||T (θ~ - θ)||_∞ = |T (θ~ - θ)| is affine in θ~ over 𝒯 when T θ is outside the range
            # of T θ~ there: moving it to within a margin changes the cost by a constant only (as
            # in TrackingRHSC._param); with l > 1 the max does not allow this
            theta = _clip_reference(theta, self._clip)
        return np.concatenate([x, theta])

    def _condense_gain(self):
        """The pre-stabilising gain of the condensed QP: the LQR gain ``K`` of (2.22)."""
        return self.K

    def _param_map(self):
        """``(Tc, bounds)`` with ``_param(x, r) = [x; clip(Tc r, *bounds)]`` (no clipping for
        l > 1: ``bounds`` is ``None``), for compile()."""
        return np.ascontiguousarray(self.T @ self._theta_of_r), self._clip if self.l == 1 else None

    def _aux_extent(self):
        ext_v = np.maximum(np.abs(self._Tv_lo), np.abs(self._Tv_hi))
        return {
            "aux": self._extent(self.terminal_set, range(self.n, self.n + self.l)),
            "t": np.array([max(float(ext_v.max()), 1e-12) if ext_v.size else 1.0]),
        }

    def _assemble(self):
        n, m, nl, N = self.n, self.m, self.l, self.N
        qa = QPAssembler([("x", n * N), ("u", m * N), ("aux", nl), ("t", 1)], n + nl)
        ox, ou = qa.blocks["x"].start, qa.blocks["u"].start

        def xs(i):
            return slice(ox + n * (i - 1), ox + n * i)

        def us(i):
            return slice(ou + m * i, ou + m * (i + 1))

        In = np.eye(n)
        qa.add_rows("eq", [(xs(1), In), (us(0), -self.B)], E=np.hstack([self.A, np.zeros((n, nl))]))
        for i in range(1, N):
            qa.add_rows("eq", [(xs(i + 1), In), (xs(i), -self.A), (us(i), -self.B)])
        LQ, LR, LP, Nt, Mt = self._LQ, self._LR, self._LP, self.N_theta, self.M_theta
        # ||x_k - N θ~||_Q^2 with x_k = x(k) data:  || -LQ N θ~ - (-LQ x0) ||^2
        qa.add_squares([("aux", -LQ @ Nt)], E=np.hstack([-LQ, np.zeros((n, nl))]))
        for i in range(1, N):
            qa.add_squares([(xs(i), LQ), ("aux", -LQ @ Nt)])
        qa.add_squares([(xs(N), LP), ("aux", -LP @ Nt)])
        for i in range(N):
            qa.add_squares([(us(i), LR), ("aux", -LR @ Mt)])
        # ||T (θ~ - θ)||_inf:  ±T θ~ - t 1 <= ±T θ
        Eth = np.hstack([np.zeros((nl, n)), np.eye(nl)])  # the parameter holds T θ
        qa.add_rows("ineq", [("aux", self.T), ("t", -np.ones((nl, 1)))], E=Eth)
        qa.add_rows("ineq", [("aux", -self.T), ("t", -np.ones((nl, 1)))], E=-Eth)
        qa.add_linear("t", np.ones(1))
        Ur, Xr, Tr = self._Urows, self._Xrows, self._Trows
        for i in range(N):
            qa.add_polytope([(us(i), np.eye(m))], Ur.F, Ur.f, Ur.Fe, Ur.fe)
        for i in range(1, N):
            qa.add_polytope([(xs(i), In)], Xr.F, Xr.f, Xr.Fe, Xr.fe)
        self._add_augmented_terminal(qa, xs(N), Tr, n, nl)
        return qa.build()

    def _cvxpy_model(self, x0, theta) -> CvxpyModel:
        import cvxpy as cp

        n, m, nl, N = self.n, self.m, self.l, self.N
        X, U, aux_var = self._scaled_cvxpy_variables(cp)
        th = aux_var
        cons = [X[:, 0] == x0, X[:, 1:] == self.A @ X[:, :-1] + self.B @ U]
        cons += _polytope_constraints(self._Urows, U)
        if N > 1:
            cons += _polytope_constraints(self._Xrows, X[:, 1:N])
        cons += _polytope_constraints(
            self._Trows, cp.reshape(cp.hstack([X[:, N], th]), (n + nl, 1), order="F")
        )
        xt = cp.reshape(self.N_theta @ th, (n, 1), order="F") @ np.ones((1, N))
        ut = cp.reshape(self.M_theta @ th, (m, 1), order="F") @ np.ones((1, N))
        cost = (
            cp.sum_squares(self._LQ @ (X[:, :N] - xt))
            + cp.sum_squares(self._LR @ (U - ut))
            + cp.sum_squares(self._LP @ (X[:, N] - self.N_theta @ th))
            + cp.norm_inf(self.T @ th - theta)  # theta holds T θ (see _param)
        )
        return CvxpyModel(cp.Problem(cp.Minimize(cost), cons), x0, theta, X, U, th)

    # -- plans -------------------------------------------------------------------------------------
    def _cost(self, xs, us, aux, r):
        xt, ut = self.N_theta @ aux, self.M_theta @ aux
        dx, du = xs[:-1] - xt, us - ut
        stage = np.sum((dx @ self._LQ.T) ** 2) + np.sum((du @ self._LR.T) ** 2)
        term = np.sum((self._LP @ (xs[-1] - xt)) ** 2)
        return float(stage + term + np.max(np.abs(self.T @ (aux - self._theta_of_r @ r))))

    def _terminal_input(self, x, aux):
        return self.K @ x + self.L @ aux

    def _terminal_point(self, x, aux):
        return np.concatenate([x, aux])

    def _initial_aux(self, x, r):
        return self._theta_of_r @ r

    def _aux_of(self, previous):
        if previous.theta_tilde is None:
            raise DimensionError("previous has no θ~; it was not produced by a TrackingMPC")
        return np.asarray(previous.theta_tilde, dtype=float)

    def _r_tilde(self, xs, aux):
        return self.G_theta @ aux

    def _theta(self, aux):
        return aux
