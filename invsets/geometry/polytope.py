"""The :class:`Polytope` value object.

A :class:`Polytope` is a convex polyhedron in ``R^n``,

    ``P = {x : A x <= b, Ae x = be}``        (H-representation), or
    ``P = conv(V)``                          (V-representation, bounded sets).

**Rows are halfspaces and rows are vertices**: ``A`` has one inequality per
row, ``vertices`` one point per row, and :meth:`Polytope.contains` takes one
point or an array of points as rows.

Both representations are computed on demand (through cddlib) and cached.  The
object is immutable: every operation returns a new object and the arrays it
hands out are read-only.  Unbounded polyhedra (a half-plane, the preimage of a
set under a singular map) and lower-dimensional sets (a segment in ``R^2``)
are first class; operations that need a bounded set raise
:class:`~invsets.errors.UnboundedSetError`.

The full contracts of the operations are documented on the module-level
functions (:mod:`invsets.geometry.operations`,
:mod:`invsets.geometry.projection`, ...); methods delegate to them.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .. import _validate as check
from ..errors import ArgumentTypeError, DimensionError, NonFiniteError, UnboundedSetError
from ..tolerance import Tolerance, as_tolerance
from . import cddwrap, planar
from .lp import solve_lp
from .redundancy import MinimalHRep, box_hrep, canonical_of_facets, minimal_hrep

__all__ = ["Polytope"]


_ro = check.readonly


def _frozen(a: np.ndarray) -> np.ndarray:
    """``a`` itself, made read-only (for arrays created here, which nobody else holds)."""
    a.setflags(write=False)
    return a


def _matrix(name: str, M, cols: int | None = None) -> np.ndarray:
    try:
        M = np.asarray(M, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DimensionError(f"{name} must be a numeric 2-D array ({exc})") from None
    if M.ndim == 1 and cols is not None and M.size == 0:
        M = M.reshape(0, cols)
    if M.ndim != 2:
        raise DimensionError(f"{name} must be a 2-D array (one row per constraint), got shape {M.shape}")
    if cols is not None and M.shape[1] != cols:
        raise DimensionError(f"{name} must have {cols} columns, got shape {M.shape}")
    if not np.all(np.isfinite(M)):
        raise NonFiniteError(f"{name} contains NaN or inf entries; give finite numbers")
    return M


def _vector(name: str, v, size: int) -> np.ndarray:
    try:
        v = np.asarray(v, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DimensionError(f"{name} must be a numeric vector ({exc})") from None
    if v.ndim == 2 and 1 in v.shape:
        v = v.ravel()
    if v.ndim == 0 and size == 1:
        v = v.reshape(1)
    if v.ndim != 1 or v.shape[0] != size:
        raise DimensionError(f"{name} must be a vector of length {size}, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise NonFiniteError(f"{name} contains NaN or inf entries; give finite numbers")
    return v


def _coordinate_indices(dims, n: int, op: str) -> list[int]:
    """``dims`` as a list of distinct coordinate indices in ``0..n-1`` (integers, or floats with
    integer values); anything else raises :class:`DimensionError` rather than being truncated."""
    raw = np.atleast_1d(np.asarray(dims, dtype=object))
    ok = raw.ndim == 1 and all(
        isinstance(i, (int, np.integer)) and not isinstance(i, bool)
        or isinstance(i, (float, np.floating)) and float(i).is_integer()
        for i in raw
    )
    out = [int(i) for i in raw] if ok else []
    if not ok or len(set(out)) != len(out) or any(i < 0 or i >= n for i in out):
        raise DimensionError(f"{op}: dims must be distinct integer indices in 0..{n - 1}, got {dims!r}")
    return out


class Polytope:
    """Convex polyhedron ``{x : A x <= b, Ae x = be}`` or ``conv(V)`` in ``R^n``.

    Rows are halfspaces and rows are vertices: ``A[i] @ x <= b[i]`` is the
    i-th inequality, ``vertices[k]`` the k-th vertex.

    Parameters
    ----------
    A : array_like, shape (m, n)
        Inequality normals.  ``m`` may be 0 (then give ``n`` through ``A`` of
        shape ``(0, n)`` or through ``Ae``).
    b : array_like, shape (m,)
        Inequality offsets.
    Ae : array_like, shape (p, n), optional
        Equality normals.
    be : array_like, shape (p,), optional
        Equality offsets.

    Examples
    --------
    >>> from invsets import Polytope
    >>> P = Polytope([[1, 0], [0, 1], [-1, -1]], [1, 1, 0])   # a triangle
    >>> P.n, P.dim, P.n_facets, P.n_vertices
    (2, 2, 3, 3)
    >>> float(P.volume())
    2.0
    >>> P.contains([[0.2, 0.2], [2.0, 0.0]]).tolist()
    [True, False]
    >>> S = Polytope.from_vertices([[0, 0], [1, 1]])          # a segment in R^2
    >>> S.dim, S.n_facets, S.A.shape[0] + 0, S.Ae.shape
    (1, 2, 2, (1, 2))
    """

    __array_priority__ = 1000  # so that ``M @ P`` reaches ``__rmatmul__``

    def __init__(self, A, b, Ae=None, be=None):
        if (Ae is None and be is None and type(A) is np.ndarray and type(b) is np.ndarray
                and A.dtype == np.float64 and b.dtype == np.float64 and A.ndim == 2 and b.ndim == 1
                and A.shape[0] == b.shape[0] and A.shape[1] and check._finite(A) and check._finite(b)):
            # the common case, float arrays of matching shapes: validated in one pass, copied once
            n = A.shape[1]
            d = self.__dict__
            d["_n"] = n
            d["_H"] = (_ro(A), _ro(b), _frozen(np.zeros((0, n))), _frozen(np.zeros(0)))
            d["_Vin"] = None
            d["_is_minimal"] = False
            return
        if Ae is not None and A is not None and np.asarray(A).size == 0:
            Ae_ = _matrix("Ae", Ae)
            A_ = _matrix("A", np.asarray(A, dtype=float).reshape(0, Ae_.shape[1]))
        else:
            A_ = _matrix("A", A)
        n = A_.shape[1]
        if n == 0:
            raise DimensionError("a Polytope needs an ambient dimension n >= 1 (A has 0 columns)")
        b_ = _vector("b", b, A_.shape[0])
        if (Ae is None) != (be is None):
            raise DimensionError("give both Ae and be, or neither")
        if Ae is None:
            Ae_, be_ = np.zeros((0, n)), np.zeros(0)
        else:
            Ae_ = _matrix("Ae", Ae, n)
            be_ = _vector("be", be, Ae_.shape[0])
        self._init(n, H=(A_, b_, Ae_, be_), V=None)

    # -- construction -------------------------------------------------------------------------
    def _init(self, n, H=None, V=None, minimal=False):
        d = self.__dict__
        d["_n"] = int(n)
        d["_H"] = None if H is None else tuple(_ro(x) for x in H)
        d["_Vin"] = None if V is None else _ro(V)
        d["_is_minimal"] = minimal

    @classmethod
    def _from_h(cls, A, b, Ae=None, be=None, minimal=False) -> Polytope:
        P = cls.__new__(cls)
        n = A.shape[1]
        Ae = np.zeros((0, n)) if Ae is None else Ae
        be = np.zeros(0) if be is None else be
        P._init(n, H=(A, b, Ae, be), minimal=minimal)
        return P

    @classmethod
    def _from_exact(cls, G, g) -> Polytope:
        """A set known exactly as ``{x : G x <= g}`` with rational (Fraction) entries.

        The float H-representation is the nearest float of each entry; the exact
        rows are kept for certification (:meth:`exact_hrep`).
        """
        # scale each exact row by its largest entry so that the float copy is well conditioned
        scaled = []
        for row, gi in zip(G, g):
            s = max(abs(v) for v in row) or 1
            scaled.append(([v / s for v in row], gi / s))
        A = np.array([[float(v) for v in row] for row, _ in scaled], dtype=float).reshape(len(G), -1)
        b = np.array([float(gi) for _, gi in scaled], dtype=float)
        P = cls._from_h(A, b, minimal=False)
        P.__dict__["_exact"] = (tuple(tuple(r) for r in G), tuple(g))
        return P

    def exact_hrep(self):
        """Exact rational ``(G, g)`` (tuples of Fractions) when the set was computed in rational
        arithmetic (e.g. ``max_positive_invariant(..., exact=True)``), else ``None``."""
        return self.__dict__.get("_exact")

    @classmethod
    def from_vertices(cls, V, n: int | None = None) -> Polytope:
        """The convex hull of the rows of ``V``.

        Parameters
        ----------
        V : array_like, shape (k, n)
            Points, one per row.  Interior and repeated points are allowed (they
            are dropped from :attr:`vertices`).  ``k = 0`` gives the empty set,
            for which ``n`` must be given.
        n : int, optional
            Ambient dimension, needed only when ``V`` has no rows.

        Examples
        --------
        >>> P = Polytope.from_vertices([[0, 0], [2, 0], [0, 2], [0.5, 0.5]])
        >>> P.n_vertices, P.n_facets
        (3, 3)
        """
        try:
            V = np.asarray(V, dtype=float)
        except (TypeError, ValueError) as exc:
            raise DimensionError(f"V must be a numeric 2-D array, one point per row ({exc})") from None
        if V.size == 0:
            if n is None and V.ndim == 2:
                n = V.shape[1]
            if not n:
                raise DimensionError("from_vertices([]) needs the ambient dimension: pass n=")
            return cls.empty(n)
        if V.ndim == 1:
            V = V.reshape(1, -1)
        V = _matrix("V", V, n)
        P = cls.__new__(cls)
        P._init(V.shape[1], V=V)
        return P

    @classmethod
    def box(cls, lo, hi) -> Polytope:
        """The axis-aligned box ``{x : lo <= x <= hi}``.

        Its canonical form (:meth:`minimal`) is written without an LP: the ``2 n`` rows are its
        facets and ``(lo + hi) / 2`` a Chebyshev centre -- unless the box is empty or so thin
        that the tolerance makes it flat, which the general route decides (with its warning).

        >>> Polytope.box([-1, -1], [1, 1]).n_facets
        4
        """
        lo = np.atleast_1d(np.asarray(lo, dtype=float))
        hi = np.atleast_1d(np.asarray(hi, dtype=float))
        if lo.ndim != 1 or lo.shape != hi.shape or lo.size == 0:
            raise DimensionError(f"box(lo, hi) needs two vectors of equal length, got {lo.shape}, {hi.shape}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise NonFiniteError("box bounds must be finite; for a half-space use Polytope(A, b)")
        n = lo.size
        P = cls(np.vstack([np.eye(n), -np.eye(n)]), np.concatenate([hi, 0.0 - lo]))  # 0.0 - 0.0 is +0.0
        can = box_hrep(lo, hi, as_tolerance(None))  # its canonical form needs no LP
        if can is not None:
            P.__dict__["_canonical"] = can
        return P

    @classmethod
    def empty(cls, n: int) -> Polytope:
        """The empty set in ``R^n`` (the single row ``0 x <= -1``)."""
        return cls._from_h(np.zeros((1, n)), -np.ones(1), minimal=True)

    @classmethod
    def full(cls, n: int) -> Polytope:
        """The whole space ``R^n`` (no constraints)."""
        return cls._from_h(np.zeros((0, n)), np.zeros(0), minimal=True)

    # -- the kernel's protected interface -----------------------------------------------------
    # The other modules of the toolkit read a polytope's data through these five methods only,
    # never through its private attributes or ``__dict__`` (tests/geometry/test_structure.py
    # checks the sources), so that the caching below can change in this file alone.
    def _canon(self) -> MinimalHRep:
        """The canonical form (:class:`~invsets.geometry.redundancy.MinimalHRep`) at the default
        tolerance: computed on first use, then cached."""
        return self._canonical

    def _h(self):
        """``(A, b, Ae, be)`` as given, or derived from the vertices (not necessarily minimal)."""
        return self._hrep

    def _given(self):
        """The data the set was built from: ``("H", (A, b, Ae, be))`` or ``("V", V)``."""
        return ("H", self._H) if self._H is not None else ("V", self._Vin)

    def _cached_gens(self):
        """``(V, R, L)`` if the generators were already computed, else None (never computes them)."""
        return self.__dict__.get("_gens")

    def _memo(self, key: str, fn):
        """A derived value cached on this (immutable) object under ``key``: ``fn(self)`` once."""
        slot = "_memo_" + key
        d = self.__dict__
        if slot not in d:
            d[slot] = fn(self)
        return d[slot]

    # -- immutability, equality ---------------------------------------------------------------
    def __setattr__(self, name, value):
        raise AttributeError(f"Polytope is immutable (cannot set {name!r}); operations return new sets")

    def __delattr__(self, name):
        raise AttributeError("Polytope is immutable")

    def _key(self):
        if self._H is not None:
            return ("H",) + tuple(x.tobytes() + bytes(str(x.shape), "ascii") for x in self._H)
        return ("V", self._Vin.tobytes(), self._Vin.shape)

    def __eq__(self, other):
        """Cheap structural equality (same stored data).  For set equality use :meth:`equals`."""
        if self is other:
            return True
        if not isinstance(other, Polytope):
            return NotImplemented
        return self._n == other._n and self._key() == other._key()

    def __hash__(self):
        return hash((self._n, self._key()))

    def __repr__(self):
        parts = [f"n={self._n}"]
        if self._H is not None:
            parts.append(f"{self._H[0].shape[0]} inequalities")
            if self._H[2].shape[0]:
                parts.append(f"{self._H[2].shape[0]} equalities")
        else:
            parts.append(f"{self._Vin.shape[0]} points")
        return f"Polytope({', '.join(parts)})"

    # -- representations ----------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Ambient dimension."""
        return self._n

    @cached_property
    def _hrep(self):
        if self._H is not None:
            return self._H
        if self._Vin.shape[0] == 0:
            return tuple(_ro(x) for x in (np.zeros((1, self._n)), -np.ones(1), np.zeros((0, self._n)), np.zeros(0)))
        H, proved = cddwrap.v_to_h_proved(self._Vin)
        self.__dict__["_facets_proved"] = proved
        return tuple(_ro(x) for x in H)

    @property
    def A(self) -> np.ndarray:
        """Inequality normals, one row per halfspace (read-only)."""
        return self._hrep[0]

    @property
    def b(self) -> np.ndarray:
        """Inequality offsets (read-only)."""
        return self._hrep[1]

    @property
    def Ae(self) -> np.ndarray:
        """Equality normals, shape ``(p, n)``; ``p = 0`` for sets given without equalities."""
        return self._hrep[2]

    @property
    def be(self) -> np.ndarray:
        """Equality offsets."""
        return self._hrep[3]

    @cached_property
    def _canonical(self) -> MinimalHRep:
        A, b, Ae, be = self._hrep
        if self.__dict__.get("_facets_proved"):
            return canonical_of_facets(A, b, Ae, be)
        return minimal_hrep(A, b, Ae, be, as_tolerance(None))

    def minimal(self, tol: Tolerance | float | None = None) -> Polytope:
        """Irredundant H-representation (see :func:`invsets.geometry.redundancy.minimal_hrep`).

        Inequalities are scaled to unit norm, redundant rows are removed (LPs
        with a ray-shooting pre-filter), implicit equalities are detected and
        returned as orthonormal equality rows.  With the default tolerance the
        result is cached.

        >>> P = Polytope([[1, 0], [2, 0], [-1, 0], [0, 1], [0, -1]], [1, 3, 1, 1, 1])
        >>> P.minimal().A.shape
        (4, 2)
        """
        if self._is_minimal and tol is None:
            return self
        if tol is None:
            can = self._canonical
        else:
            A, b, Ae, be = self._hrep
            can = minimal_hrep(A, b, Ae, be, as_tolerance(tol))
        P = Polytope._from_h(can.A, can.b, can.Ae, can.be, minimal=True)
        if tol is None:
            P.__dict__["_canonical"] = can
            if "_gens" in self.__dict__:
                P.__dict__["_gens"] = self.__dict__["_gens"]
        return P

    @property
    def n_facets(self) -> int:
        """Number of irredundant inequalities (facets of the set within its affine hull)."""
        can = self._canonical
        return 0 if can.empty else can.A.shape[0]

    @property
    def n_equalities(self) -> int:
        """Number of independent equalities of the affine hull (``n - dim`` for non-empty sets)."""
        can = self._canonical
        return 0 if can.empty else can.Ae.shape[0]

    @cached_property
    def _gens(self):
        """(V, R, L): vertices, rays and lines, from cddlib."""
        if self._H is None:
            V = self._Vin
            if V.shape[0] > 1:
                V = cddwrap.extreme_points(V)
            V = _dedupe(V)
            z = np.zeros((0, self._n))
            return _ro(V), _ro(z), _ro(z)
        if self.is_empty:
            z = np.zeros((0, self._n))
            return _ro(z), _ro(z), _ro(z)
        can = self._canonical
        if self._n == 2 and can.Ae.shape[0] == 0:
            # a polygon: its certified irredundant rows give the vertices in angular order
            V = planar.polygon_vertices(can.A, can.b)
            if V is not None:
                z = np.zeros((0, 2))
                return _ro(planar.merge_consecutive(V, _DEDUPE_REL)), _ro(z), _ro(z)
        ball = (can.center, can.radius) if can.Ae.shape[0] == 0 and can.center is not None else None
        V, R, L = cddwrap.h_to_v(can.A, can.b, can.Ae, can.be, interior=ball)
        return _ro(_dedupe(V)), _ro(R), _ro(L)

    @property
    def vertices(self) -> np.ndarray:
        """Vertices (extreme points), one per row, shape ``(k, n)``; ``k = 0`` for the empty set.

        Raises
        ------
        UnboundedSetError
            If the set is unbounded (it has rays or lines); see :meth:`generators`.
        """
        V, R, L = self._gens
        if R.shape[0] or L.shape[0]:
            raise UnboundedSetError(
                f"this polyhedron in R^{self._n} is unbounded ({R.shape[0]} rays, {L.shape[0]} lines): "
                "it has no vertex representation as a polytope; intersect it with a box first, "
                "or use .generators() for vertices, rays and lines"
            )
        return V

    def generators(self):
        """``(V, R, L)``: vertices, extreme rays and lines, so that ``P = conv(V) + cone(R) + span(L)``."""
        return self._gens

    @property
    def n_vertices(self) -> int:
        """Number of vertices (bounded sets only)."""
        return self.vertices.shape[0]

    # -- basic predicates ---------------------------------------------------------------------
    @cached_property
    def is_empty(self) -> bool:
        """True when the set has no point (decided by an LP, with the default tolerance)."""
        if self._H is None:
            return self._Vin.shape[0] == 0
        return self._canonical.empty

    @cached_property
    def is_bounded(self) -> bool:
        """True when the set is bounded (a polytope); the empty set is bounded."""
        if self._H is None or self.is_empty:
            return True
        if "_gens" in self.__dict__:
            _, R, L = self._gens
            return R.shape[0] == 0 and L.shape[0] == 0
        can = self._canonical
        # bounded iff the recession cone {d : A d <= 0, Ae d = 0} is {0}: maximise +-d_k over it
        n = self._n
        A_ub = np.vstack([can.A, np.eye(n), -np.eye(n)])
        b_ub = np.concatenate([np.zeros(can.A.shape[0]), np.ones(2 * n)])
        for k in range(n):
            for s in (1.0, -1.0):
                c = np.zeros(n)
                c[k] = -s
                res = solve_lp(c, A_ub, b_ub, can.Ae, np.zeros(can.Ae.shape[0]))
                if res.optimal and -res.fun > 1e-9:
                    if np.max(can.A @ res.x, initial=0.0) <= 1e-12:
                        return False  # a genuine recession direction
                    # the LP's feasibility tolerance (1e-7 for HiGHS) admits "directions" along
                    # thin slivers of bounded sets: let the (verified) generators decide
                    _, R, L = self._gens
                    return R.shape[0] == 0 and L.shape[0] == 0
        return True

    @property
    def dim(self) -> int:
        """Affine dimension (``-1`` for the empty set); the ambient dimension is :attr:`n`."""
        if self.is_empty:
            return -1
        if self._H is None:
            V = self._Vin
            if V.shape[0] == 1:
                return 0
            return int(np.linalg.matrix_rank(V[1:] - V[0], tol=1e-9 * max(1.0, np.abs(V).max())))
        return self._n - self._canonical.Ae.shape[0]

    @property
    def is_full_dim(self) -> bool:
        """True when the set has a non-empty interior in ``R^n``."""
        return self.dim == self._n

    def contains(self, x, tol: Tolerance | float | None = None):
        """Membership of one point (returns bool) or of points as rows (returns a bool array).

        A point is inside when every normalised inequality residual is at most
        ``tol.bound(b_i)`` and every equality residual at most that in absolute
        value.  See :func:`invsets.geometry.predicates.contains`.
        """
        from .predicates import contains

        return contains(self, x, tol)

    def __contains__(self, x) -> bool:
        x = np.asarray(x, dtype=float)
        if x.size != self._n:
            raise DimensionError(f"`x in P` needs one point of length {self._n}, got shape {x.shape}")
        return bool(self.contains(x.reshape(self._n)))

    def chebyshev_center(self, tol: Tolerance | float | None = None):
        """``(center, radius)`` of the largest ball inside the set, within its affine hull.

        The radius is ``inf`` for sets that contain arbitrarily large balls;
        raises :class:`~invsets.errors.EmptySetError` for the empty set.
        """
        from .predicates import chebyshev_center

        return chebyshev_center(self, tol)

    def support(self, d) -> float:
        """Support function ``max {d @ x : x in P}`` (``inf`` if unbounded above)."""
        from .predicates import support

        return support(self, d)

    def issubset(self, Q: Polytope, tol: Tolerance | float | None = None) -> bool:
        """``P ⊆ Q`` up to ``tol``; see :func:`invsets.geometry.predicates.issubset`."""
        from .predicates import issubset

        return issubset(self, Q, tol)

    def equals(self, Q: Polytope, tol: Tolerance | float | None = None) -> bool:
        """Set equality ``P = Q`` up to ``tol`` (two inclusions)."""
        from .predicates import equals

        return equals(self, Q, tol)

    # -- operations ---------------------------------------------------------------------------
    def intersect(self, Q: Polytope) -> Polytope:
        """``P ∩ Q``; see :func:`invsets.geometry.operations.intersection`."""
        from .operations import intersection

        return intersection(self, Q)

    def __and__(self, Q):
        if not isinstance(Q, Polytope):
            return NotImplemented
        return self.intersect(Q)

    def affine_map(self, M, t=None) -> Polytope:
        """Image ``{M x + t : x in P}``; see :func:`invsets.geometry.operations.affine_map`."""
        from .operations import affine_map

        return affine_map(self, M, t)

    def __rmatmul__(self, M):
        return self.affine_map(M)

    def __matmul__(self, M):
        raise ArgumentTypeError(
            "Polytope @ M is not defined: write M @ P for the image {M x : x in P}, or "
            "P.preimage(M) for the preimage {x : M x in P}"
        )

    def preimage(self, M, t=None) -> Polytope:
        """Preimage ``{x : M x + t in P}``; see :func:`invsets.geometry.operations.preimage`."""
        from .operations import preimage

        return preimage(self, M, t)

    def translate(self, t) -> Polytope:
        """``P + t`` for a vector ``t``."""
        return self.affine_map(np.eye(self._n), t)

    def project(self, dims, method: str = "auto") -> Polytope:
        """Projection onto the coordinates ``dims``; see :func:`invsets.geometry.projection.project`."""
        from .projection import project

        return project(self, dims, method=method)

    def slice(self, dims, values) -> Polytope:
        """``{x_rest : x in P, x[dims] = values}``; see :func:`invsets.geometry.operations.slice_set`."""
        from .operations import slice_set

        return slice_set(self, dims, values)

    def minkowski_sum(self, Q: Polytope) -> Polytope:
        """``P ⊕ Q``; see :func:`invsets.geometry.operations.minkowski_sum`."""
        from .operations import minkowski_sum

        return minkowski_sum(self, Q)

    def pontryagin_difference(self, Q: Polytope) -> Polytope:
        """``P ⊖ Q``; see :func:`invsets.geometry.operations.pontryagin_difference`."""
        from .operations import pontryagin_difference

        return pontryagin_difference(self, Q)

    def __add__(self, Q):
        if isinstance(Q, Polytope):
            return self.minkowski_sum(Q)
        return self.translate(Q)

    __radd__ = __add__

    def __sub__(self, Q):
        if isinstance(Q, Polytope):
            return self.pontryagin_difference(Q)
        return self.translate(-np.asarray(Q, dtype=float))

    def __mul__(self, s):
        s = float(s)
        return self.affine_map(s * np.eye(self._n))

    __rmul__ = __mul__

    def convex_hull(self, *others: Polytope) -> Polytope:
        """Closed convex hull of the union with ``others``; see :func:`invsets.geometry.operations.convex_hull`."""
        from .operations import convex_hull

        return convex_hull(self, *others)

    def volume(self, method: str = "qhull") -> float:
        """Volume (Lebesgue measure in ``R^n``); see :func:`invsets.geometry.volume.volume`."""
        from .volume import volume

        return volume(self, method=method)

    def plot(self, ax=None, **style):
        """Draw a 2-D or 3-D set on ``ax``; see :func:`invsets.geometry.plotting.plot`."""
        from .plotting import plot

        return plot(self, ax=ax, **style)

    def save(self, path) -> None:
        """Write the set to ``path``; see :func:`invsets.geometry.io.save`."""
        from .io import save

        save(self, path)

    @classmethod
    def load(cls, path) -> Polytope:
        """Read a set written by :meth:`save`; see :func:`invsets.geometry.io.load`."""
        from .io import load

        return load(path)


_DEDUPE_REL = 1e-9  # points closer than this (each coordinate scaled by 1 + max |V[:, k]|) merge


def _dedupe(V: np.ndarray, rel: float = _DEDUPE_REL) -> np.ndarray:
    """Merge points closer than ``rel`` in each coordinate's own scale, ``1 + max|V[:, k]|``
    (cddlib can repeat degenerate vertices; see ``redundancy._unique_points``)."""
    if V.shape[0] <= 1:
        return V
    from .qhull import _unique_points

    return _unique_points(V, rel)
