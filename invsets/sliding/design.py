"""Sliding-surface design for square linear systems (thesis section 4.2.1-4.2.5).

For ``x+ = A x + B u``, ``y = C x`` with ``m`` inputs and outputs, each output
``i`` gets a Schur polynomial ``sum_j alpha_ij z^j`` of degree
``l_i = d_i - 1`` (``d_i`` its relative degree, ``alpha_{i,l_i} = 1``), and the
sliding variable (4.6)

    ``s_k = G x_k - H r~``                                           (4.7)

with ``G`` rows ``c_i^T sum_j alpha_ij A^j`` and ``H = diag(sum_j alpha_ij)``.
The equivalent control ``u = K x + L r~`` (4.8) puts the state on the surface
in one step; ``u = K̄ x`` (4.13) keeps ``s`` constant; ``[N; M]`` (4.18) maps a
reference to its steady state and input.

Gains follow the thesis' sign convention ``u = K x`` (python-control's
``dlqr`` returns ``K`` for ``u = -K x``).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .. import _validate as check
from ..errors import ArgumentTypeError, AssumptionError, DimensionError, NonFiniteError
from ..interop.control import is_system
from .polynomials import is_schur, polynomial_from_roots, polynomial_roots

__all__ = ["SlidingDesign", "relative_degrees", "transmission_zeros"]


def _mat(name, M, shape=None):
    return check.as_matrix(name, M, shape)


def relative_degrees(A, B, C, atol: float = 1e-10) -> tuple[int, ...]:
    """Relative degree ``d_i`` of each output: the smallest ``d`` with ``c_i A^(d-1) B != 0``.

    Raises
    ------
    AssumptionError
        If some output is not influenced by the input at all (infinite
        relative degree), or the decoupling matrix ``[c_i A^(d_i-1) B]_i`` is
        singular (the vector relative degree of assumption 4.1 is not defined).
    ParameterError
        If ``atol`` (the threshold below which ``c_i A^j B`` counts as zero, relative to
        ``|c_i| |A|^j |B|``, spectral norms) is not a finite number ``>= 0``.
    """
    atol = check.nonneg_float(atol, "atol", func="relative_degrees")
    A, B, C = _mat("A", A), _mat("B", B), _mat("C", C)
    n = A.shape[0]
    # c_i A^(d-1) B counts as zero when it is below atol times the bound |c_i| |A|^(d-1) |B| on
    # its rounding error: the test is then unchanged by a change of units of the state, the
    # inputs or the outputs (a threshold on the largest entry of A, B, C rejected the SISO
    # example with its second state in other units and accepted a non-minimum-phase system)
    nA, nB = np.linalg.norm(A, 2), np.linalg.norm(B, 2)
    degs, rows = [], []
    for i, ci in enumerate(C):
        v = ci.copy()
        bound = np.linalg.norm(ci) * nB
        for d in range(1, n + 1):
            row = v @ B
            if np.max(np.abs(row)) > atol * bound:
                degs.append(d)
                rows.append(row)
                break
            v = v @ A
            bound *= nA
        else:
            raise AssumptionError(
                f"output {i} (row {i} of C) is not affected by any input (c_i A^j B = 0 for j < n): "
                "its relative degree is not defined (assumption 4.1)"
            )
    D = np.array(rows)
    if D.shape[0] == D.shape[1] and _singular(D, 10 * atol):
        raise AssumptionError(
            f"the decoupling matrix [c_i A^(d_i-1) B] for relative degrees {tuple(degs)} is "
            "singular: the vector relative degree of assumption 4.1 is not well defined"
        )
    return tuple(degs)


def _singular(M, rtol: float) -> bool:
    """Whether the square ``M`` is singular once equilibrated (columns, then rows, scaled to unit
    norm): the verdict does not depend on the units of inputs and outputs (``1e-5 I`` is not
    singular); a zero row or column is."""
    cn = np.linalg.norm(M, axis=0)
    if np.any(cn == 0):
        return True
    Mn = M / cn
    rn = np.linalg.norm(Mn, axis=1)
    if np.any(rn == 0):
        return True
    return bool(np.linalg.svd(Mn / rn[:, None], compute_uv=False).min() <= rtol)


def transmission_zeros(A, B, C) -> np.ndarray:
    """Transmission zeros of the square system ``(A, B, C, 0)`` with a vector relative degree.

    They are the eigenvalues of the zero dynamics: with the decoupling matrix
    ``D = [c_i A^(d_i-1) B]`` and ``Γ = [c_i A^(d_i)]``, the output-zeroing feedback
    ``u = -D^-1 Γ x`` leaves the subspace ``N = {x : c_i A^j x = 0, j < d_i}`` of dimension
    ``n - sum(d_i)`` invariant, and the zeros are the eigenvalues of the closed loop restricted
    to ``N`` (Isidori, *Nonlinear Control Systems*, 1995, sec. 4.3 and 5.1, for the linear case).
    Unlike the finite generalised eigenvalues of the Rosenbrock pencil, this never reports the
    infinite zeros as huge finite ones.

    >>> import numpy as np
    >>> A = np.array([[0.0, 1.0], [-0.18, 1.1]])   # (z - 0.5) / ((z - 0.2)(z - 0.9))
    >>> transmission_zeros(A, [[0.0], [1.0]], [[-0.5, 1.0]]).round(12).tolist()
    [0.5]
    """
    from scipy.linalg import null_space

    A, B, C = _mat("A", A), _mat("B", B), _mat("C", C)
    degs = relative_degrees(A, B, C)
    rows, D, Gam = [], [], []
    for ci, d in zip(C, degs):
        v = ci.copy()
        for _ in range(d):
            rows.append(v)
            v = v @ A
        D.append(rows[-1] @ B)
        Gam.append(v)
    D, Gam = np.array(D), np.array(Gam)
    if D.shape[0] != D.shape[1]:
        raise AssumptionError("transmission_zeros needs a square system")
    Z = null_space(np.array(rows), rcond=1e-10)
    if Z.shape[1] == 0:
        return np.zeros(0, dtype=complex)
    Astar = A - B @ np.linalg.solve(D, Gam)
    return np.linalg.eigvals(Z.T @ Astar @ Z)




class SlidingDesign:
    """A sliding-surface design for the square system ``x+ = A x + B u``, ``y = C x``.

    Parameters
    ----------
    A, B, C : array_like
        System matrices, shapes ``(n, n)``, ``(n, m)``, ``(m, n)``.  A discrete-time
        python-control ``StateSpace`` (``dt > 0``, or ``dt=True`` read as 1; ``D = 0``) may
        take the place of all three: ``SlidingDesign(sys, alphas)`` (see
        :mod:`invsets.interop.control`); its ``dt`` is kept as :attr:`dt`.
    alphas : sequence of sequences of float
        One list per output with the coefficients of (4.6) in ascending powers
        of ``z``; the list for output ``i`` has ``d_i`` entries and ends with 1.
        SISO example of section 4.4.1: ``[[-0.6, 1.0]]``; MIMO example of
        4.4.2: ``[[-0.3, 1.0], [1.0]]``.

    Raises
    ------
    DimensionError, NonFiniteError
        For malformed matrices.
    AssumptionError
        If the system is not square, assumption 4.1 fails (relative degree not
        defined, non-minimum-phase), a polynomial has the wrong degree, does
        not end with 1, or is not Schur; for a StateSpace also: continuous time
        (``dt = 0``: discretise with ``sys.sample(Ts)`` or ``control.c2d``),
        ``dt = None``, or ``D != 0``.

    Attributes
    ----------
    dt : float or None
        Sampling period of the StateSpace the design was built from (``None`` for
        matrices); :func:`invsets.interop.sliding_closed_loop` uses it.

    Notes
    -----
    Gains ``K``, ``L``, ``K̄`` follow the thesis' sign convention ``u = K x``;
    python-control writes ``u = -K x`` (:func:`invsets.interop.gain_to_control`).

    Examples
    --------
    >>> from invsets import SlidingDesign
    >>> d = SlidingDesign([[0.7, 0.5], [-0.8, 1.6]], [[0], [0.7]], [[1, 0]], [[-0.6, 1.0]])
    >>> d.relative_degrees, d.G.round(12).tolist(), d.H.round(12).tolist()
    ((2,), [[0.1, 0.5]], [[0.4]])
    """

    def __setattr__(self, name, value):
        raise AttributeError("SlidingDesign is immutable; build a new one")

    def __repr__(self):
        return f"SlidingDesign(n={self.n}, m={self.m}, relative_degrees={self.relative_degrees}, alphas={self.alphas})"

    def __init__(self, A, B=None, C=None, alphas=None):
        dt = None
        if is_system(A):  # a discrete-time StateSpace in place of (A, B, C): invsets.interop
            from ..interop.control import bind_statespace_args, discrete_system

            (alphas,) = bind_statespace_args("SlidingDesign", [B, C, alphas], ["alphas"], 2)
            s = discrete_system(A, func="SlidingDesign")
            A, B, C, dt = s.A, s.B, s.C, s.dt
        elif B is None or C is None or alphas is None:
            raise ArgumentTypeError("SlidingDesign needs A, B, C and alphas (or a StateSpace and alphas)")
        A = _mat("A", A)
        n = A.shape[0]
        if A.shape != (n, n):
            raise DimensionError(f"A must be square, got shape {A.shape}")
        B = _mat("B", B)
        if B.shape[0] != n:
            B = B.T if B.shape[1] == n and B.shape[0] == 1 else B
        if B.shape[0] != n:
            raise DimensionError(f"B must have {n} rows, got shape {B.shape}")
        m = B.shape[1]
        C = _mat("C", C)
        if C.shape[1] != n:
            raise DimensionError(f"C must have {n} columns, got shape {C.shape}")
        if C.shape[0] != m:
            raise AssumptionError(
                f"the sliding design of chapter 4 needs a square system: {m} inputs but {C.shape[0]} outputs"
            )
        degs = relative_degrees(A, B, C)
        try:
            alist = [list(map(float, a)) for a in alphas]
        except (TypeError, ValueError):
            raise DimensionError("alphas must be a list of coefficient lists, one per output") from None
        if len(alist) != m:
            raise DimensionError(f"alphas needs one coefficient list per output ({m}), got {len(alist)}")
        for i, (a, d) in enumerate(zip(alist, degs)):
            if len(a) != d:
                raise AssumptionError(
                    f"output {i} has relative degree {d}, so alphas[{i}] needs {d} coefficients "
                    f"(a polynomial of degree l = d - 1 = {d - 1}), got {len(a)}: {a}"
                )
            if not np.all(np.isfinite(a)):
                raise NonFiniteError(f"alphas[{i}] contains NaN or inf")
            if abs(a[-1] - 1.0) > 1e-12:
                raise AssumptionError(
                    f"alphas[{i}] must be normalised with last (highest-power) coefficient 1, got {a[-1]}"
                )
            if not is_schur(a):
                roots = polynomial_roots(a)
                raise AssumptionError(
                    f"alphas[{i}] = {a} is not a Schur polynomial: roots {np.round(roots, 6).tolist()} "
                    "must lie strictly inside the unit circle"
                )
        zeros = transmission_zeros(A, B, C)
        if np.any(np.abs(zeros) >= 1.0 - 1e-12):
            raise AssumptionError(
                f"the system is not minimum phase (assumption 4.1): transmission zeros "
                f"{np.round(zeros, 6).tolist()} must lie strictly inside the unit circle"
            )
        for name, val in (("A", A), ("B", B), ("C", C)):
            val = val.copy()
            val.setflags(write=False)
            object.__setattr__(self, name, val)
        object.__setattr__(self, "alphas", tuple(tuple(a) for a in alist))
        object.__setattr__(self, "relative_degrees", degs)
        object.__setattr__(self, "zeros", zeros)
        object.__setattr__(self, "dt", dt)
        if _singular(self.G @ self.B, 1e-9):
            raise AssumptionError("G B is singular: the equivalent control (4.8) does not exist")

    @classmethod
    def from_poles(cls, A, B=None, C=None, poles=None) -> SlidingDesign:
        """Design from the desired error-dynamics poles: one list of ``d_i - 1`` poles per output.

        For a SISO system a flat list is accepted.  A discrete-time StateSpace may replace
        ``A, B, C`` (``SlidingDesign.from_poles(sys, [0.6])``).

        >>> from invsets import SlidingDesign
        >>> SlidingDesign.from_poles([[0.7, 0.5], [-0.8, 1.6]], [[0], [0.7]], [[1, 0]], [0.6]).alphas
        ((-0.6, 1.0),)
        """
        if is_system(A):
            from ..interop.control import bind_statespace_args

            (poles,) = bind_statespace_args("SlidingDesign.from_poles", [B, C, poles], ["poles"], 2)
            B = C = None
        elif B is None or C is None or poles is None:
            raise ArgumentTypeError("SlidingDesign.from_poles needs A, B, C and poles (or a StateSpace and poles)")
        if len(poles) and not isinstance(poles[0], (list, tuple, np.ndarray)):
            poles = [poles]
        alphas = [polynomial_from_roots(p) for p in poles]
        return cls(A, alphas=alphas) if B is None else cls(A, B, C, alphas)

    # -- derived matrices (cached; the object is immutable) -----------------------------------
    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def m(self) -> int:
        return self.B.shape[1]

    @cached_property
    def G(self) -> np.ndarray:
        """Rows ``c_i^T sum_j alpha_ij A^j`` of (4.7)."""
        rows = []
        for ci, a in zip(self.C, self.alphas):
            M = np.zeros_like(self.A)
            P = np.eye(self.n)
            for aj in a:
                M = M + aj * P
                P = P @ self.A
            rows.append(ci @ M)
        return _ro(np.array(rows))

    @cached_property
    def H(self) -> np.ndarray:
        """``diag(sum_j alpha_ij)`` of (4.7)."""
        return _ro(np.diag([sum(a) for a in self.alphas]))

    @cached_property
    def K(self) -> np.ndarray:
        """``-(G B)^-1 G A`` of the equivalent control (4.8), ``u = K x + L r~``."""
        return _ro(-np.linalg.solve(self.G @ self.B, self.G @ self.A))

    @cached_property
    def L(self) -> np.ndarray:
        """``(G B)^-1 H`` of (4.8)."""
        return _ro(np.linalg.solve(self.G @ self.B, self.H))

    @cached_property
    def Kbar(self) -> np.ndarray:
        """``-(G B)^-1 G (A - I)`` of (4.13): the control that keeps ``s`` constant."""
        return _ro(-np.linalg.solve(self.G @ self.B, self.G @ (self.A - np.eye(self.n))))

    @cached_property
    def _NM(self):
        n, m = self.n, self.m
        M = np.block([[self.A - np.eye(n), self.B], [self.C, np.zeros((m, m))]])
        rhs = np.vstack([np.zeros((n, m)), np.eye(m)])
        try:
            sol = np.linalg.solve(M, rhs)
        except np.linalg.LinAlgError:
            raise AssumptionError("[[A - I, B], [C, 0]] is singular: (4.18) has no unique steady state") from None
        return _ro(sol[:n]), _ro(sol[n:])

    @property
    def N(self) -> np.ndarray:
        """Steady state per unit reference, ``x~ = N r~`` (4.18)."""
        return self._NM[0]

    @property
    def M(self) -> np.ndarray:
        """Steady input per unit reference, ``u~ = M r~`` (4.18)."""
        return self._NM[1]

    @cached_property
    def A_eq(self) -> np.ndarray:
        """Augmented closed loop (4.9) of ``w = [x; r~]`` under (4.8)."""
        n, m = self.n, self.m
        return _ro(np.block([[self.A + self.B @ self.K, self.B @ self.L], [np.zeros((m, n)), np.eye(m)]]))

    @cached_property
    def Abar_eq(self) -> np.ndarray:
        """Equivalent dynamics (4.14) ``A + B K̄``."""
        return _ro(self.A + self.B @ self.Kbar)

    def exact(self) -> ExactDesign:
        """The design's matrices in exact rational arithmetic.

        Every input entry is read as the shortest decimal that round-trips to
        the float (``Fraction(repr(v))``: 0.7 becomes 7/10), i.e. the data as
        typed, and G, H, K, L, K̄, the closed loops (4.9) and (4.14) are computed
        exactly from it.  Used by ``exact=True`` set computations, whose
        certificates then refer to this rational system.
        """
        return ExactDesign.from_design(self)

    def sliding_variable(self, x, r) -> np.ndarray:
        """``s = G x - H r`` (4.7) for one state (or states as rows) and a reference."""
        x = np.asarray(x, dtype=float)
        r = np.broadcast_to(np.asarray(r, dtype=float), (self.m,))
        return x @ self.G.T - self.H @ r

    def reference_on_surface(self, x) -> np.ndarray:
        """The unique ``r~ = H^-1 G x`` with ``s = 0`` at ``x`` (proposition 4.1, eq. 4.12)."""
        return np.linalg.solve(self.H, self.G @ np.asarray(x, dtype=float))


class ExactDesign:
    """Rational (``fractions.Fraction``) matrices of a :class:`SlidingDesign`; see :meth:`SlidingDesign.exact`."""

    def __init__(self, **mats):
        self.__dict__.update(mats)

    @classmethod
    def from_design(cls, d: SlidingDesign) -> ExactDesign:
        from fractions import Fraction

        from ..invariance import rational as Q

        def dec(M):
            return [[Fraction(repr(float(v))) for v in row] for row in np.atleast_2d(M)]

        A, B, C = dec(d.A), dec(d.B), dec(d.C)
        n, m = d.n, d.m
        alphas = [[Fraction(repr(a)) for a in al] for al in d.alphas]
        G = []
        for ci, al in zip(C, alphas):
            acc = [Fraction(0)] * n
            P = Q.identity(n)
            for aj in al:
                acc = [x + aj * y for x, y in zip(acc, Q.matvec([list(r) for r in zip(*P)], ci))]
                P = Q.matmul(P, A)
            G.append(acc)
        H = [[sum(al, Fraction(0)) if i == j else Fraction(0) for j in range(m)] for i, al in enumerate(alphas)]
        GBinv = Q.inverse(Q.matmul(G, B))
        GA = Q.matmul(G, A)
        K = [[-v for v in row] for row in Q.matmul(GBinv, GA)]
        L = Q.matmul(GBinv, H)
        AmI = [[A[i][j] - (1 if i == j else 0) for j in range(n)] for i in range(n)]
        Kbar = [[-v for v in row] for row in Q.matmul(GBinv, Q.matmul(G, AmI))]
        BK, BL, BKb = Q.matmul(B, K), Q.matmul(B, L), Q.matmul(B, Kbar)
        A_eq = [[A[i][j] + BK[i][j] for j in range(n)] + list(BL[i]) for i in range(n)]
        A_eq += [[Fraction(0)] * n + [Fraction(int(i == j)) for j in range(m)] for i in range(m)]
        Abar_eq = [[A[i][j] + BKb[i][j] for j in range(n)] for i in range(n)]
        return cls(A=A, B=B, C=C, alphas=alphas, G=G, H=H, K=K, L=L, Kbar=Kbar, A_eq=A_eq, Abar_eq=Abar_eq)


_ro = check.readonly
