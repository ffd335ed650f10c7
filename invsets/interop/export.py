"""Any :class:`~invsets.Polytope` as a constraint of the optimisation tool a user already has.

Each export writes the irredundant H-representation (:meth:`Polytope.minimal`)

    ``A x <= b`` (one unit-norm row per facet),   ``Ae x = be`` (the affine hull of a flat set)

in the tool's own terms:

* :func:`to_cvxpy` -- a list of cvxpy constraints ``[A @ x <= b, Ae @ x == be]``;
* :func:`to_casadi` -- CasADi constraint expressions for ``casadi.Opti.subject_to``;
  :func:`casadi_function` -- a ``casadi.Function`` ``x -> (g, h)`` with ``g(x) <= 0``,
  ``h(x) = 0``; :func:`casadi_bounds` -- ``(g, lbg, ubg)`` for ``casadi.nlpsol``;
* :func:`to_acados` -- the fields ``C_e, lg_e, ug_e`` of a polytopic terminal constraint
  ``lg_e <= C_e x <= ug_e`` of ``acados_template.AcadosOcpConstraints`` (or ``C, D, lg, ug``
  of a stage constraint ``lg <= C x + D u <= ug``);
* :func:`to_dict` / :func:`to_json` and their inverses -- the plain format of
  :mod:`invsets.geometry.io` (also read by :meth:`Polytope.load`).

**What each does with the special sets.**

* An **empty** set raises :class:`~invsets.errors.EmptySetError` in the constraint exports
  (as a constraint it would make every problem infeasible, which is almost always a bug
  upstream); :func:`to_dict` writes it honestly (the infeasible row ``0 x <= -1``) and it
  reads back empty.
* An **unbounded** set is exported as it is (fewer rows); ``R^n`` gives no constraint at all
  (an empty list, functions with zero outputs, acados arrays with 0 rows).
* A **flat** set (lower-dimensional, e.g. a segment in ``R^2``) has equality rows: cvxpy
  ``==``, CasADi ``h(x) == 0`` (and ``lbg = ubg = 0`` rows), acados rows with
  ``lg = ug``.  Note that a point a solver returns on a flat set satisfies the equalities only
  up to the solver's tolerance.

``margin`` (a distance, the rows being unit-norm) tightens every inequality to
``A x <= b - margin`` so that a solver's constraint tolerance (IPOPT: ``1e-8`` by default)
cannot push a point out of the set; equalities are not tightened.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as check
from ..errors import ArgumentTypeError, DimensionError, EmptySetError
from ..geometry import io as _io
from ..geometry.polytope import Polytope
from ._optional import require

__all__ = [
    "ACADOS_INFTY",
    "HRep",
    "hrep",
    "to_cvxpy",
    "to_casadi",
    "casadi_function",
    "casadi_bounds",
    "to_acados",
    "to_dict",
    "from_dict",
    "to_json",
    "from_json",
]

#: acados' stand-in for an infinite bound (``acados_template.utils.ACADOS_INFTY``); rows with a
#: bound of this size are treated as one-sided by acados' QP solvers that support it.
ACADOS_INFTY = 1e10


@dataclass(frozen=True)
class HRep:
    """The irredundant H-representation that every export writes.

    Attributes
    ----------
    A, b : numpy.ndarray
        ``A x <= b - margin``, unit-norm rows, shapes ``(m, n)``, ``(m,)``.
    Ae, be : numpy.ndarray
        ``Ae x = be``, orthonormal rows, shapes ``(p, n)``, ``(p,)``.
    """

    A: np.ndarray
    b: np.ndarray
    Ae: np.ndarray
    be: np.ndarray

    @property
    def n(self) -> int:
        return self.A.shape[1]


def hrep(P: Polytope, *, margin: float = 0.0, func: str = "hrep") -> HRep:
    """The rows the exports write: ``P.minimal()`` with the inequalities tightened by ``margin``.

    Raises
    ------
    ArgumentTypeError
        ``P`` is not a Polytope.
    EmptySetError
        ``P`` is empty, or ``margin`` is so large that the tightened set is.
    ParameterError
        ``margin`` is not a finite number ``>= 0``.

    >>> from invsets import Polytope
    >>> H = hrep(Polytope.box([-1, -1], [1, 1]), margin=0.25)
    >>> H.A.shape, sorted(H.b.tolist()), H.Ae.shape
    ((4, 2), [0.75, 0.75, 0.75, 0.75], (0, 2))
    """
    if not isinstance(P, Polytope):
        raise ArgumentTypeError(f"{func}: expected an invsets.Polytope, got {type(P).__name__}")
    margin = check.nonneg_float(margin, "margin", func=func)
    if P.is_empty:
        raise EmptySetError(
            f"{func}: the set is empty, and as a constraint it would make every problem "
            f"infeasible; check P.is_empty before exporting (to_dict writes empty sets)"
        )
    M = P.minimal()
    A, b, Ae, be = (np.array(a, dtype=float) for a in (M.A, M.b, M.Ae, M.be))
    b = b - margin
    if margin > 0 and Polytope(A, b, Ae, be).is_empty:
        raise EmptySetError(
            f"{func}: margin={margin} empties the set (its inradius is smaller); use a smaller margin"
        )
    for a in (A, b, Ae, be):
        a.setflags(write=False)
    return HRep(A, b, Ae, be)


# -- cvxpy ---------------------------------------------------------------------------------------


def to_cvxpy(P: Polytope, x, *, margin: float = 0.0) -> list:
    """``x ∈ P`` as cvxpy constraints: ``[A @ x <= b]`` plus ``[Ae @ x == be]`` for a flat set.

    Parameters
    ----------
    P : Polytope
    x : cvxpy expression of shape ``(n,)`` or ``(n, 1)``
        A Variable, Parameter or any affine expression (``X[:, N]``, ``x - x_ref``).
    margin : float
        Tighten the inequalities to ``A x <= b - margin`` (module docstring).

    Returns
    -------
    list of cvxpy.Constraint
        Empty for ``P = R^n``.

    Raises
    ------
    EmptySetError
        ``P`` is empty.
    DimensionError
        ``x`` does not have ``n`` entries.

    >>> import cvxpy as cp
    >>> from invsets import Polytope
    >>> x = cp.Variable(2)
    >>> cons = to_cvxpy(Polytope.box([-1, -1], [1, 1]), x)
    >>> prob = cp.Problem(cp.Maximize(x[0] + x[1]), cons)
    >>> round(float(prob.solve()), 6)
    2.0
    """
    H = hrep(P, margin=margin, func="to_cvxpy")
    shape = tuple(getattr(x, "shape", ()))
    n = H.n
    if shape not in ((n,), (n, 1)):
        raise DimensionError(f"to_cvxpy: x must have shape ({n},) or ({n}, 1), got {shape}")
    col = shape == (n, 1)
    out = []
    if H.A.shape[0]:
        out.append(H.A @ x <= (H.b[:, None] if col else H.b))
    if H.Ae.shape[0]:
        out.append(H.Ae @ x == (H.be[:, None] if col else H.be))
    return out


# -- CasADi --------------------------------------------------------------------------------------


def _casadi_rows(ca, H: HRep, x, func):
    n = H.n
    shape = getattr(x, "shape", None)
    if shape is None:
        x = ca.DM(np.asarray(x, dtype=float).reshape(-1, 1))
        shape = x.shape
    if tuple(shape) not in ((n, 1), (1, n)):
        raise DimensionError(f"{func}: x must be a CasADi vector with {n} entries, got shape {tuple(shape)}")
    if tuple(shape) == (1, n) and n != 1:
        x = x.T
    g = ca.mtimes(ca.DM(H.A), x) - ca.DM(H.b.reshape(-1, 1))
    h = ca.mtimes(ca.DM(H.Ae), x) - ca.DM(H.be.reshape(-1, 1))
    return g, h


def to_casadi(P: Polytope, x, *, margin: float = 0.0) -> list:
    """``x ∈ P`` as CasADi constraint expressions, for ``casadi.Opti.subject_to``.

    Parameters
    ----------
    P : Polytope
    x : CasADi ``MX``/``SX`` column of ``n`` entries (an ``Opti`` variable or a column of one)
    margin : float
        Tighten the inequalities to ``A x <= b - margin``.

    Returns
    -------
    list
        ``[A x - b <= 0]`` plus ``[Ae x - be == 0]`` for a flat set; empty for ``R^n``.
        ``opti.subject_to(c)`` for each ``c`` (or ``opti.subject_to(to_casadi(P, x))``).

    Raises
    ------
    OptionalDependencyError
        CasADi is not installed (``pip install invsets[casadi]``).
    EmptySetError
        ``P`` is empty.

    >>> import casadi
    >>> from invsets import Polytope
    >>> opti = casadi.Opti()
    >>> x = opti.variable(2)
    >>> opti.subject_to(to_casadi(Polytope.box([-1, -1], [1, 1]), x))
    >>> opti.minimize(-x[0] - 2 * x[1])
    >>> opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes"})
    >>> sol = opti.solve()
    >>> [round(float(v), 6) for v in sol.value(x)]
    [1.0, 1.0]
    """
    ca = require("casadi", "invsets.interop.to_casadi")
    H = hrep(P, margin=margin, func="to_casadi")
    g, h = _casadi_rows(ca, H, x, "to_casadi")
    out = []
    if H.A.shape[0]:
        out.append(g <= 0)
    if H.Ae.shape[0]:
        out.append(h == 0)
    return out


def casadi_function(P: Polytope, name: str = "polytope", *, margin: float = 0.0, symbolic: str = "SX"):
    """``x ∈ P`` as a ``casadi.Function`` ``name(x) -> (g, h)``: ``x ∈ P`` iff ``g(x) <= 0`` and
    ``h(x) = 0``.

    ``g = A x - b + margin`` has one entry per facet, ``h = Ae x - be`` one per equality of a
    flat set (size 0 for a full-dimensional set).  The function has derivatives, can be
    ``map``-ped over many points, and code-generated like any CasADi function.

    Parameters
    ----------
    P : Polytope
    name : str
        Name of the function.
    margin : float
        Tighten the inequalities.
    symbolic : {"SX", "MX"}
        Symbolic type of the input.

    Returns
    -------
    casadi.Function

    Raises
    ------
    OptionalDependencyError, EmptySetError
        As for :func:`to_casadi`.

    >>> from invsets import Polytope
    >>> f = casadi_function(Polytope.box([-1, -1], [1, 1]), "in_box")
    >>> g, h = f([0.5, 2.0])
    >>> float(g.full().max()), h.shape
    (1.0, (0, 1))
    """
    ca = require("casadi", "invsets.interop.casadi_function")
    if not isinstance(name, str) or not name.isidentifier():
        raise ArgumentTypeError(f"casadi_function: name must be an identifier string, got {name!r}")
    check.choice(symbolic, "symbolic", ("SX", "MX"), func="casadi_function")
    H = hrep(P, margin=margin, func="casadi_function")
    x = getattr(ca, symbolic).sym("x", H.n)
    g, h = _casadi_rows(ca, H, x, "casadi_function")
    return ca.Function(name, [x], [g, h], ["x"], ["g", "h"])


def casadi_bounds(P: Polytope, x, *, margin: float = 0.0):
    """``x ∈ P`` in ``casadi.nlpsol`` form: ``(g, lbg, ubg)`` with ``lbg <= g <= ubg``.

    ``g`` stacks ``A x`` (bounds ``-inf`` and ``b - margin``) and ``Ae x`` (bounds
    ``be`` and ``be``).  Append it to the problem's ``g`` and the bounds to ``lbg``/``ubg``.

    Returns
    -------
    (casadi expression, numpy.ndarray, numpy.ndarray)
    """
    ca = require("casadi", "invsets.interop.casadi_bounds")
    H = hrep(P, margin=margin, func="casadi_bounds")
    g, h = _casadi_rows(ca, H, x, "casadi_bounds")
    G = ca.vertcat(g + ca.DM(H.b.reshape(-1, 1)), h + ca.DM(H.be.reshape(-1, 1)))
    lbg = np.concatenate([np.full(H.A.shape[0], -np.inf), H.be])
    ubg = np.concatenate([H.b, H.be])
    return G, lbg, ubg


# -- acados --------------------------------------------------------------------------------------


def _merge_antiparallel(A, b, tol=1e-9):
    """Pair rows ``a`` and ``-a`` (unit rows): one two-sided row ``-b_j <= a x <= b_i`` each."""
    used = np.zeros(A.shape[0], dtype=bool)
    rows, lo, hi = [], [], []
    for i in range(A.shape[0]):
        if used[i]:
            continue
        used[i] = True
        j = None
        if A.shape[0] > 1:
            d = np.linalg.norm(A + A[i], axis=1)
            d[used] = np.inf
            k = int(np.argmin(d))
            if d[k] <= tol:
                j = k
        rows.append(A[i])
        hi.append(b[i])
        if j is None:
            lo.append(-np.inf)
        else:
            used[j] = True
            lo.append(-b[j])
    n = A.shape[1]
    return np.array(rows).reshape(-1, n), np.array(lo), np.array(hi)


def to_acados(P: Polytope, *, terminal: bool = True, nu: int | None = None, merge_antiparallel: bool = True,
              lower: str = "infty", margin: float = 0.0) -> dict:
    """``x ∈ P`` as the polytopic constraint fields of ``acados_template.AcadosOcpConstraints``.

    acados writes a general linear constraint at the terminal node ``N`` as
    ``lg_e <= C_e x <= ug_e`` with ``C_e`` of shape ``(ng_e, nx)`` and ``lg_e``, ``ug_e`` of
    shape ``(ng_e,)`` (``ng_e`` is read from them), and at the stages ``0..N-1`` as
    ``lg <= C x + D u <= ug`` with ``C`` ``(ng, nx)``, ``D`` ``(ng, nu)``.  Set the fields
    with ``for k, v in to_acados(S).items(): setattr(ocp.constraints, k, v)``.

    Parameters
    ----------
    P : Polytope
        A set of states (``nx = P.n``).
    terminal : bool
        ``True``: ``C_e, lg_e, ug_e``; ``False``: ``C, D, lg, ug`` (needs ``nu``).
    nu : int, optional
        Number of inputs, for the zero ``D`` of a stage constraint.
    merge_antiparallel : bool
        Write a pair of parallel facets ``a x <= b_i``, ``-a x <= b_j`` (every pair of a box or
        a symmetric set) as one two-sided row ``-b_j <= a x <= b_i``; halves ``ng_e`` for
        symmetric sets.
    lower : {"infty", "support"}
        Lower bound of the rows that remain one-sided: ``-ACADOS_INFTY`` (``-1e10``, acados'
        "no bound"), or the support value ``min {a x : x in P}`` (finite for bounded sets,
        ``-ACADOS_INFTY`` along unbounded directions), for QP solvers that refuse one-sided
        rows.
    margin : float
        Tighten the upper bounds of the inequalities by ``margin`` (and raise support lower
        bounds by it).

    Returns
    -------
    dict
        ``{"C_e", "lg_e", "ug_e"}`` (or ``{"C", "D", "lg", "ug"}``) as float numpy arrays;
        equality rows of a flat set come last, with ``lg = ug = be``.

    Raises
    ------
    EmptySetError
        ``P`` is empty.
    ParameterError, DimensionError
        An unknown ``lower``, ``nu`` missing or negative for a stage constraint.

    >>> from invsets import Polytope
    >>> d = to_acados(Polytope.box([-1, -2], [1, 2]))
    >>> d["C_e"].shape, d["lg_e"].tolist(), d["ug_e"].tolist()
    ((2, 2), [-1.0, -2.0], [1.0, 2.0])
    """
    check.choice(lower, "lower", ("infty", "support"), func="to_acados")
    H = hrep(P, margin=margin, func="to_acados")
    if merge_antiparallel:
        C, lo, hi = _merge_antiparallel(H.A, H.b)  # lo = -(b_j - margin): tightened as well
    else:
        C, lo, hi = H.A, np.full(H.A.shape[0], -np.inf), H.b
    one_sided = ~np.isfinite(lo)
    if lower == "support" and np.any(one_sided):
        for i in np.flatnonzero(one_sided):
            s = -P.support(-C[i])
            lo[i] = s + margin if math.isfinite(s) else -np.inf
    lo = np.where(np.isfinite(lo), lo, -ACADOS_INFTY)
    C = np.vstack([C, H.Ae]).reshape(-1, H.n)
    lg = np.concatenate([lo, H.be])
    ug = np.concatenate([hi, H.be])
    if terminal:
        return {"C_e": C, "lg_e": lg, "ug_e": ug}
    if nu is None:
        raise DimensionError("to_acados: a stage constraint (terminal=False) needs nu, the number of inputs")
    nu = check.nonneg_int(nu, "nu", func="to_acados")
    return {"C": C, "D": np.zeros((C.shape[0], nu)), "lg": lg, "ug": ug}


# -- plain dict / JSON ---------------------------------------------------------------------------


def to_dict(P: Polytope, *, minimal: bool = True) -> dict:
    """``P`` as the JSON-ready dictionary of :mod:`invsets.geometry.io`.

    With ``minimal`` (default) the irredundant H-representation is written (keys ``A, b, Ae,
    be``: ``A x <= b``, ``Ae x = be``, which any tool can read); otherwise the set as it was
    defined (H or V).  An empty set is written as the infeasible row ``0 x <= -1``.
    :func:`from_dict` (or :meth:`Polytope.load` of the JSON file) reads it back.

    >>> from invsets import Polytope
    >>> d = to_dict(Polytope.box([0], [2]))
    >>> d["representation"], sorted(d["b"])
    ('H', [0.0, 2.0])
    """
    if not isinstance(P, Polytope):
        raise ArgumentTypeError(f"to_dict: expected an invsets.Polytope, got {type(P).__name__}")
    return _io.to_dict(P.minimal() if minimal else P)


def from_dict(data: dict) -> Polytope:
    """The Polytope of a dictionary written by :func:`to_dict`; raises
    :class:`~invsets.errors.FormatError` for anything else."""
    return _io.from_dict(data)


def to_json(P: Polytope, *, minimal: bool = True, indent: int | None = None) -> str:
    """:func:`to_dict` as a JSON string (numbers in shortest round-tripping form)."""
    return json.dumps(to_dict(P, minimal=minimal), indent=indent)


def from_json(text: str) -> Polytope:
    """Inverse of :func:`to_json`."""
    from ..errors import FormatError

    if not isinstance(text, (str, bytes, bytearray)):
        raise ArgumentTypeError(f"from_json: expected a JSON string, got {type(text).__name__}")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise FormatError(f"from_json: not valid JSON ({exc})") from None
    return _io.from_dict(data)
