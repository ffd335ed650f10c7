"""Sliding variables of chapter 3: difference operators, ``D(e)`` (3.6)/(3.12) and ``Ψ`` (3.7)/(3.13).

Each output ``i`` gets a linear difference operator of order ``l_i = d_i - 1``
(``d_i`` its relative degree),

    ``s_{i,k} = D(e)_{i,k} = sum_{j=0..l_i} alpha_ij e_{i,k+j}``            (3.4), (3.11)

given by its coefficients in **ascending time order** ``(alpha_i0, ..,
alpha_il_i)``.  The sign is the user's: the thesis' oscillator (3.54) uses
``s = rho e_k - e_{k+1}``, i.e. ``(rho, -1)``; chapter 4 (4.6) uses the monic
``s = -rho e_k + e_{k+1}``, i.e. ``(-rho, 1)``.  Both describe the same error
dynamics ``e_{k+1} = rho e_k`` on ``s = 0`` and the same cost ``||S||^2``.  The
polynomial ``sum_j alpha_ij z^j`` must be Schur (roots strictly inside the unit
circle), which makes ``e = 0`` asymptotically stable on ``s = 0`` (3.5).

``Ψ`` form (3.7), (3.13): with relative degree ``d_i`` the errors
``e_{i,k+j}``, ``j <= l_i``, depend on ``x_k`` (and the reference) only, so

    ``Ψ_i(x_k, r) = sum_j alpha_ij (h_i(φ^j(x_k)) - r_{i,k+j})``,  ``φ(x) = f(x, u°)``,

where ``u°`` is any input (it has no effect on these errors; the code uses the
Chebyshev centre of 𝒰).  This is the recursive substitution of section 3.2
done numerically, for any ``f``; :meth:`SlidingSurface.check_relative_degrees`
verifies the premise (no effect of the inputs for ``j <= l_i``, an effect of
``u_k`` at ``j = d_i``) on sample points of 𝒳.

References are windows ``R`` with one row per time step: ``R[j]`` is
``r_{k+j}``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from invsets import Polytope
from invsets import _validate as check
from invsets.errors import ArgumentTypeError, AssumptionError, DimensionError, NonFiniteError
from invsets.sliding.polynomials import is_schur, polynomial_from_roots, polynomial_roots

from .errors import DerivativeError, RelativeDegreeError
from .model import NonlinearModel

__all__ = ["DifferenceOperator", "SlidingSurface", "sliding_q_matrix", "sample_points"]


@dataclass(frozen=True)
class DifferenceOperator:
    """``s_k = sum_j alpha_j e_{k+j}`` for one output (3.4), coefficients in ascending time order.

    Parameters
    ----------
    coefficients : sequence of float
        ``(alpha_0, ..., alpha_l)`` with ``alpha_l != 0``; ``l + 1`` is the
        relative degree the output must have.  ``(1.0,)`` for a relative-degree-1
        output (``s = e``, as the second and third rows of (6.19)).

    Raises
    ------
    NonFiniteError
        For NaN or inf coefficients.
    AssumptionError
        When ``alpha_l == 0`` or the polynomial ``sum_j alpha_j z^j`` is not Schur.

    Examples
    --------
    >>> import numpy as np
    >>> from rhsc_nonlinear import DifferenceOperator
    >>> D = DifferenceOperator.first_order(0.8)            # thesis (3.54): s = 0.8 e_k - e_{k+1}
    >>> D.coefficients, D.order, D.relative_degree
    ((0.8, -1.0), 1, 2)
    >>> DifferenceOperator.first_order(0.8, convention="monic").coefficients   # chapter 4 (4.6)
    (-0.8, 1.0)
    >>> np.round(D.apply([1.0, 0.5, 0.25]), 12).tolist()   # s_0, s_1 from e_0, e_1, e_2
    [0.3, 0.15]
    """

    coefficients: tuple

    def __post_init__(self) -> None:
        try:
            c = tuple(float(v) for v in np.asarray(self.coefficients, dtype=float).ravel())
        except (TypeError, ValueError) as exc:
            raise DimensionError(
                f"DifferenceOperator coefficients must be numbers ({exc})"
            ) from None
        if len(c) == 0:
            raise DimensionError(
                "DifferenceOperator needs at least one coefficient (alpha_0 for s = alpha_0 e)"
            )
        if not all(np.isfinite(c)):
            raise NonFiniteError(f"DifferenceOperator coefficients contain NaN or inf: {c}")
        if c[-1] == 0.0:
            raise AssumptionError(
                f"DifferenceOperator{c}: the last coefficient (of e_{{k+l}}) must be non-zero; "
                "drop trailing zeros, the order l is the index of the last non-zero coefficient"
            )
        if not is_schur(c):
            roots = polynomial_roots(c)
            raise AssumptionError(
                f"DifferenceOperator{c} is not Schur: roots {np.round(roots, 6).tolist()} of "
                "sum_j alpha_j z^j must lie strictly inside the unit circle for e -> 0 on s = 0 (3.5)"
            )
        object.__setattr__(self, "coefficients", c)


    @classmethod
    def first_order(cls, rho: float, convention: str = "thesis") -> DifferenceOperator:
        """First-order operator with pole ``rho`` (``0 < |rho| < 1``).

        ``convention="thesis"``: ``s = rho e_k - e_{k+1}`` (3.54), 6.19;
        ``convention="monic"``: ``s = -rho e_k + e_{k+1}`` (4.6).
        """
        if convention == "thesis":
            return cls((rho, -1.0))
        if convention == "monic":
            return cls((-rho, 1.0))
        check.choice(convention, "convention", ("thesis", "monic"), func="DifferenceOperator.first_order")

    @classmethod
    def from_poles(cls, poles: Sequence[complex], sign: float = 1.0) -> DifferenceOperator:
        """Operator ``sign * prod_j (z - pole_j)`` in ascending coefficients (poles real or conjugate pairs)."""
        return cls(tuple(polynomial_from_roots(poles, sign)))

    @property
    def order(self) -> int:
        """``l``, the order of the difference equation."""
        return len(self.coefficients) - 1

    @property
    def relative_degree(self) -> int:
        """``d = l + 1``, the relative degree the output must have."""
        return len(self.coefficients)

    @property
    def roots(self) -> np.ndarray:
        """Roots of ``sum_j alpha_j z^j``: the poles of the error dynamics on ``s = 0``."""
        return polynomial_roots(self.coefficients)

    def apply(self, e) -> np.ndarray:
        """``s_t = sum_j alpha_j e_{t+j}`` for ``t = 0 .. len(e) - l - 1`` (a 1-D array)."""
        e = np.asarray(e, dtype=float).ravel()
        L = e.size - self.order
        if L < 1:
            raise DimensionError(f"apply needs at least {self.order + 1} errors, got {e.size}")
        return sum(a * e[j : j + L] for j, a in enumerate(self.coefficients))


def sliding_q_matrix(operator: DifferenceOperator, N: int) -> np.ndarray:
    """``Q`` with ``||S_{k+1}||^2 = E_{k+1} Q E_{k+1}^T`` (3.56), ``E_{k+1} = [e_{k+1} .. e_{k+N+l}]`` (3.57).

    ``Q = D^T D`` with the banded ``N x (N + l)`` Toeplitz matrix ``D[t, t+j] =
    alpha_j``; for ``(rho, -1)`` this is the tridiagonal (3.58).
    """
    N = check.positive_int(N, "N", func="sliding_q_matrix")
    D = np.zeros((N, N + operator.order))
    for t in range(N):
        D[t, t : t + operator.order + 1] = operator.coefficients
    return D.T @ D


def sample_points(P: Polytope, count: int, seed: int = 0) -> np.ndarray:
    """``count`` deterministic points of ``P`` (rows): its Chebyshev centre, then random interior points.

    Bounded sets: Dirichlet-weighted convex combinations of the vertices;
    unbounded ones: points in the Chebyshev ball (radius capped at 1).
    """
    rng = np.random.default_rng(seed)
    c, rad = P.chebyshev_center()
    pts = [np.asarray(c, dtype=float)]
    if count <= 1:
        return np.array(pts)
    if P.is_bounded:
        V = P.vertices
        W = rng.dirichlet(np.ones(V.shape[0]), size=count - 1)
        pts.extend(W @ V)
    else:
        r = min(float(rad), 1.0) if np.isfinite(rad) else 1.0
        D = rng.standard_normal((count - 1, P.n))
        D /= np.linalg.norm(D, axis=1)[:, None]
        pts.extend(c + 0.9 * r * rng.random((count - 1, 1)) * D)
    return np.array(pts)


class SlidingSurface:
    """Per-output difference operators attached to a model: ``D(e)`` (3.11), ``Ψ`` (3.13) and derivatives.

    Parameters
    ----------
    model : NonlinearModel
    operators : sequence of DifferenceOperator
        One per output (``len == model.p``).
    u_nominal : array_like, shape (m,)
        The input ``u°`` used in the compositions ``φ(x) = f(x, u°)`` of the
        ``Ψ`` form; it has no effect when the relative degrees are right.

    Notes
    -----
    ``l = max_i l_i`` is the extra horizon of the ``D(e)`` form, ``N̄ = N + l``.
    Objects are immutable.
    """

    def __init__(self, model: NonlinearModel, operators, u_nominal) -> None:
        if not isinstance(model, NonlinearModel):
            raise ArgumentTypeError(f"model must be a NonlinearModel, got {type(model).__name__}")
        ops = tuple(operators)
        if len(ops) != model.p:
            raise DimensionError(
                f"give one DifferenceOperator per output: the model has p = {model.p} outputs, "
                f"got {len(ops)} operators"
            )
        for i, op in enumerate(ops):
            if not isinstance(op, DifferenceOperator):
                raise ArgumentTypeError(
                    f"operators[{i}] must be a DifferenceOperator, got {type(op).__name__}"
                )
        u0 = np.asarray(u_nominal, dtype=float).reshape(model.m)
        d = self.__dict__
        d["model"] = model
        d["operators"] = ops
        d["orders"] = tuple(op.order for op in ops)
        d["l"] = max(self.orders)
        d["u_nominal"] = u0
        # coefficient matrix: alpha[i, j] for output i and delay j (zero-padded to l)
        alpha = np.zeros((model.p, self.l + 1))
        for i, op in enumerate(ops):
            alpha[i, : op.order + 1] = op.coefficients
        alpha.setflags(write=False)
        d["alpha"] = alpha

    def __setattr__(self, name, value):
        raise AttributeError("SlidingSurface is immutable")

    @property
    def relative_degrees(self) -> tuple[int, ...]:
        """``(d_1, .., d_p)`` implied by the operators."""
        return tuple(o + 1 for o in self.orders)

    # -- D(e) form ---------------------------------------------------------------------------------
    def from_errors(self, E) -> np.ndarray:
        """Sliding variables ``s_t`` (rows) from errors ``e_t`` (rows, ``T`` of them): ``T - l`` rows (3.11).

        Output ``i`` uses ``e_{i,t} .. e_{i,t+l_i}``.
        """
        E = np.asarray(E, dtype=float)
        T = E.shape[0] - self.l
        S = np.zeros((T, self.model.p))
        for j in range(self.l + 1):
            S += E[j : j + T] * self.alpha[:, j]
        return S

    # -- Ψ form ------------------------------------------------------------------------------------
    def _chain(self, x) -> np.ndarray:
        """``φ^j(x)`` for ``j = 0 .. l`` (rows)."""
        P = np.empty((self.l + 1, self.model.n))
        P[0] = x
        for j in range(self.l):
            P[j + 1] = self.model.step(P[j], self.u_nominal)
        return P

    def psi(self, x, R) -> np.ndarray:
        """``Ψ(x, r_k .. r_{k+l})`` (3.13); ``R`` has ``l + 1`` rows of references (or one row, held)."""
        R = self._window(R)
        P = self._chain(np.asarray(x, dtype=float).reshape(self.model.n))
        Y = np.array([self.model.output(pj) for pj in P])
        return np.sum(self.alpha.T * (Y - R), axis=0)

    def psi_and_jacobian(self, x, R) -> tuple[np.ndarray, np.ndarray]:
        """``(Ψ(x, R), ∂Ψ/∂x)``, the Jacobian of shape ``(p, n)`` by the chain rule through ``φ^j``."""
        R = self._window(R)
        mdl = self.model
        P = self._chain(np.asarray(x, dtype=float).reshape(mdl.n))
        s = np.zeros(mdl.p)
        J = np.zeros((mdl.p, mdl.n))
        M = np.eye(mdl.n)  # ∂φ^j/∂x
        for j in range(self.l + 1):
            a = self.alpha[:, j]
            if np.any(a):
                s += a * (mdl.output(P[j]) - R[j])
                J += a[:, None] * (mdl.output_jacobian(P[j]) @ M)
            if j < self.l:
                M = mdl.jacobians(P[j], self.u_nominal)[0] @ M
        return s, J

    def next_sliding(self, x, u, R1) -> np.ndarray:
        """``s_{k+1} = Ψ(f(x, u), R1)`` with ``R1 = r_{k+1} .. r_{k+1+l}``: the left side of (3.14)/(3.34)."""
        return self.psi(self.model.step(x, u), R1)

    def next_sliding_and_input_jacobian(self, x, u, R1) -> tuple[np.ndarray, np.ndarray]:
        """``(s_{k+1}, ∂s_{k+1}/∂u_k)``; the Jacobian ``(p, m)`` is the decoupling matrix."""
        xn = self.model.step(x, u)
        s, J = self.psi_and_jacobian(xn, R1)
        B = self.model.jacobians(x, u)[1]
        return s, J @ B

    def _window(self, R) -> np.ndarray:
        p = self.model.p
        R = np.asarray(R, dtype=float)
        if R.ndim == 0 or (R.ndim == 1 and R.size == p):
            R = R.reshape(1, p)
        elif R.ndim == 1 and p == 1:
            R = R.reshape(-1, 1)
        if R.ndim != 2 or R.shape[1] != p:
            raise DimensionError(
                f"reference window must have shape ({self.l + 1}, {p}), got {R.shape}"
            )
        if R.shape[0] == 1:
            R = np.broadcast_to(R, (self.l + 1, p))
        if R.shape[0] < self.l + 1:
            raise DimensionError(
                f"reference window must have at least {self.l + 1} rows, got {R.shape[0]}"
            )
        return R[: self.l + 1]

    # -- assumption 3.1 / 3.2 ---------------------------------------------------------------------
    def check_relative_degrees(
        self,
        X: Polytope,
        U: Polytope,
        n_samples: int = 8,
        tol: float = 1e-9,
        seed: int = 0,
        *,
        exact: bool = True,
    ) -> None:
        """Check on sample points of 𝒳 that each output has the relative degree of its operator.

        For output ``i`` with ``l_i + 1`` coefficients: ``e_{i,k+j}``, ``j = 1..l_i``,
        must not change when the inputs change, and ``e_{i,k+l_i+1}`` must change
        with ``u_k`` at every sample (assumption 3.1/3.2, "well-defined and
        fixed relative degree everywhere in 𝒳").  For ``p > 1`` the decoupling
        matrix ``∂s_{k+1}/∂u_k`` must have rank ``p``, so that (3.34) has
        isolated solutions.

        ``exact=False`` (``RHSC(relative_degree="at_least")``, the thesis' chapter 5) checks
        only the first half: the relative degree may exceed the operator's length
        (``e_{k+l_i+1}`` may be independent of ``u_k``), and the decoupling matrix is not
        checked (``s_{k+1}`` may not depend on ``u_k`` at all).

        Raises
        ------
        RelativeDegreeError
            With the observed relative degree and the number of coefficients to use.
        """
        mdl = self.model
        xs = sample_points(X, n_samples, seed)
        us = sample_points(U, 2, seed + 1)
        L = self.l + 2
        seqs = [
            np.tile(us[0], (L - 1, 1)),
            np.tile(us[-1], (L - 1, 1)),
            sample_points(U, L, seed + 7)[1:],
        ]
        for x in xs:
            Ys = [np.array([mdl.output(xx) for xx in mdl.rollout(x, seq)]) for seq in seqs]
            Ys = np.array(Ys)  # (sequences, L, p)
            spread = np.max(np.abs(Ys - Ys[0]), axis=0)  # (L, p)
            scale = 1.0 + np.max(np.abs(Ys), axis=0)
            moved = spread > tol * scale
            for i, li in enumerate(self.orders):
                for j in range(1, li + 1):
                    if moved[j, i]:
                        raise RelativeDegreeError(
                            f"output {i}: e_{{k+{j}}} depends on the inputs at x = {np.round(x, 6).tolist()}, "
                            f"so its relative degree is {j}, but its operator has {li + 1} coefficients "
                            f"(relative degree {li + 1}); give a DifferenceOperator with {j} coefficients"
                        )
                if exact and not moved[li + 1, i]:
                    raise RelativeDegreeError(
                        f"output {i}: e_{{k+{li + 1}}} does not depend on u_k at x = {np.round(x, 6).tolist()}, "
                        f"so its relative degree exceeds {li + 1} there (operator with {li + 1} coefficients); "
                        "use an operator with more coefficients, or the relative degree is not well "
                        "defined on X (assumption 3.1)"
                    )
            if exact and mdl.p > 1:
                R1 = np.zeros((self.l + 1, mdl.p))
                _, D = self.next_sliding_and_input_jacobian(x, self.u_nominal, R1)
                sv = np.linalg.svd(D, compute_uv=False)
                if sv.size < mdl.p or sv[-1] <= 1e-9 * max(1.0, sv[0]) or mdl.m < mdl.p:
                    raise RelativeDegreeError(
                        f"the decoupling matrix ∂s_{{k+1}}/∂u_k at x = {np.round(x, 6).tolist()} has "
                        f"singular values {np.round(sv, 9).tolist()}: rank < p = {mdl.p}, the vector "
                        "relative degree is not well defined (assumption 3.2)"
                    )

    def check_derivatives(
        self, X: Polytope, U: Polytope, n_samples: int = 4, rtol: float = 1e-4, seed: int = 0
    ) -> float:
        """Compare the model's analytic Jacobians with central differences on samples; return the worst gap.

        Raises
        ------
        DerivativeError
            When the relative gap exceeds ``rtol`` (a wrong ``f_jac``/``h_jac``).
        """
        worst = 0.0
        for x, u in zip(
            sample_points(X, n_samples, seed), sample_points(U, n_samples, seed + 3), strict=False
        ):
            gap = self.model.check_derivatives(x, u)
            worst = max(worst, gap)
            if gap > rtol:
                raise DerivativeError(
                    f"the given Jacobians differ from central differences by {gap:.3g} (relative) at "
                    f"x = {np.round(x, 6).tolist()}, u = {np.round(u, 6).tolist()}: check f_jac/h_jac "
                    "(A = ∂f/∂x (n, n), B = ∂f/∂u (n, m), C = ∂h/∂x (p, n)) or omit them"
                )
        return worst
