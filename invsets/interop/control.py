"""python-control in and out: discrete-time ``StateSpace`` systems at the toolkit's boundary.

The toolkit works with the matrices of ``x+ = A x + B u``, ``y = C x``.  Wherever it takes
``A, B, C`` (:class:`invsets.SlidingDesign`, :class:`rhsc_linear.TrackingMPC`,
:func:`rhsc_linear.dlqr`) a python-control ``StateSpace`` may take their place, and the other
arguments follow as usual, by position or by keyword::

    sys = control.ss(A, B, C, 0, 0.1)
    SlidingDesign(sys, [[-0.6, 1.0]])            # = SlidingDesign(A, B, C, [[-0.6, 1.0]])
    TrackingMPC(sys, X, U, 10, Q, R, T)          # = TrackingMPC(A, B, C, X, U, 10, Q, R, T)

The set functions of :mod:`invsets.invariance` take a ``StateSpace`` in the place of ``A``:
:func:`invsets.max_positive_invariant` reads its ``A`` (the response with ``u = 0``; close
the loop first, e.g. with :func:`sliding_closed_loop`), and :func:`invsets.pre_set`,
:func:`invsets.one_step_controllable_set`, :func:`invsets.n_step_controllable_set` and
:func:`invsets.max_control_invariant` read ``A`` and ``B`` from it when ``B`` is ``None``.

**Rules at the boundary.**

* Discrete time only: ``dt > 0`` is the sampling period, ``dt = True`` (python-control's
  "discrete, period unspecified") is read as 1.  ``dt = 0`` (continuous time) and
  ``dt = None`` (time base unspecified) are refused with
  :class:`~invsets.errors.AssumptionError`: discretise first with ``sys.sample(Ts)`` or
  ``control.c2d(sys, Ts)`` (zero-order hold).
* ``D = 0``: the designs of chapter 4 assume ``y = C x``; a nonzero ``D`` is refused.
* Any object with the attributes ``A, B, C, D, dt`` is accepted (duck typing), so python-control
  itself is needed only to build a ``StateSpace`` (:func:`to_statespace`,
  :func:`sliding_closed_loop`); without it those raise
  :class:`~invsets.interop.OptionalDependencyError` (``pip install invsets[control]``).

**Sign convention of gains.**  The thesis and this toolkit write feedback as ``u = K x`` (eq. 2.22, 4.8, 4.13).
python-control's ``lqr``/``dlqr`` (and MATLAB's) return ``K`` for ``u = -K x``.  So
``K_thesis = -K_control``: use :func:`gain_from_control` and :func:`gain_to_control` when a gain
crosses the boundary (``rhsc_linear.dlqr(A, B, Q, R)[0] == -control.dlqr(A, B, Q, R)[0]``).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from .. import _validate as check
from ..errors import ArgumentTypeError, AssumptionError, DimensionError
from ._optional import require

__all__ = [
    "DiscreteSystem",
    "is_statespace",
    "is_system",
    "discrete_system",
    "bind_statespace_args",
    "state_matrix",
    "input_matrices",
    "to_statespace",
    "sliding_closed_loop",
    "gain_from_control",
    "gain_to_control",
]

_HINT = "discretise it first, e.g. sysd = sys.sample(Ts) or control.c2d(sys, Ts) (zero-order hold)"


def is_statespace(obj) -> bool:
    """Whether ``obj`` looks like a state-space system: it has ``A, B, C, D`` and ``dt``.

    Arrays, lists and numbers never do; a python-control ``StateSpace`` does.

    >>> import numpy as np
    >>> is_statespace(np.eye(2)), is_statespace([[1.0]])
    (False, False)
    """
    if isinstance(obj, (np.ndarray, list, tuple, numbers.Number, str)) or obj is None:
        return False
    return all(hasattr(obj, a) for a in ("A", "B", "C", "D", "dt"))


def _looks_like_lti(obj) -> bool:
    """A python-control system that is not a StateSpace (a TransferFunction, say)."""
    return (not isinstance(obj, (np.ndarray, list, tuple, numbers.Number, str)) and obj is not None
            and hasattr(obj, "dt") and not is_statespace(obj))


def is_system(obj) -> bool:
    """Whether ``obj`` is a python-control system given where matrices go: a ``StateSpace``
    (read by :func:`discrete_system`) or another LTI object such as a ``TransferFunction``
    (refused there with the hint to convert it).  The one test the toolkit's functions use.

    >>> import numpy as np
    >>> is_system(np.eye(2)), is_system([[1.0]]), is_system(None)
    (False, False, False)
    """
    return is_statespace(obj) or _looks_like_lti(obj)


@dataclass(frozen=True)
class DiscreteSystem:
    """The checked matrices of a discrete-time state-space system.

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        Read-only, shapes ``(n, n)``, ``(n, m)``, ``(p, n)``, ``(p, m)``.
    dt : float
        Sampling period (``1.0`` for python-control's ``dt=True``).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float


def _sampling_period(dt, func: str) -> float:
    if dt is True:
        return 1.0
    if dt is None:
        raise AssumptionError(
            f"{func}: the StateSpace has dt=None (time base unspecified); this toolkit needs a "
            f"discrete-time system with a sampling period dt > 0 (or dt=True): set dt, or if the "
            f"system is continuous, {_HINT}"
        )
    if dt is False or (isinstance(dt, numbers.Real) and float(dt) == 0.0):
        raise AssumptionError(
            f"{func}: the StateSpace is continuous-time (dt=0); the sets and controllers of this "
            f"toolkit are for discrete time x+ = A x + B u: {_HINT}"
        )
    if isinstance(dt, bool) or not isinstance(dt, numbers.Real) or not math.isfinite(float(dt)) or dt < 0:
        raise AssumptionError(
            f"{func}: the StateSpace's sampling period dt must be a finite number > 0 or True, got {dt!r}"
        )
    return float(dt)


def discrete_system(sys, *, func: str = "discrete_system", zero_D: bool = True) -> DiscreteSystem:
    """Check a discrete-time state-space system and return its matrices.

    Parameters
    ----------
    sys : control.StateSpace or any object with ``A, B, C, D, dt``
    func : str
        Name of the calling function, for the messages.
    zero_D : bool
        Refuse a nonzero feedthrough ``D`` (the designs of chapter 4 assume ``y = C x``).

    Returns
    -------
    DiscreteSystem

    Raises
    ------
    ArgumentTypeError
        ``sys`` is not a state-space system (a TransferFunction: convert it with ``control.ss``).
    AssumptionError
        Continuous time (``dt = 0``), unspecified time base (``dt = None``), a negative or
        non-finite ``dt``, or a nonzero ``D`` with ``zero_D``.
    DimensionError, NonFiniteError
        Matrices of inconsistent shapes, NaN or inf.

    >>> from types import SimpleNamespace
    >>> s = SimpleNamespace(A=[[0.5]], B=[[1.0]], C=[[1.0]], D=[[0.0]], dt=True)
    >>> discrete_system(s).dt
    1.0
    """
    if not is_statespace(sys):
        if _looks_like_lti(sys):
            raise ArgumentTypeError(
                f"{func}: got a {type(sys).__name__}, which has no state-space matrices; "
                f"convert it with control.ss(sys) first"
            )
        raise ArgumentTypeError(
            f"{func}: expected a state-space system (attributes A, B, C, D, dt), got {type(sys).__name__}"
        )
    dt = _sampling_period(sys.dt, func)
    A = check.as_matrix("A", sys.A)
    n = A.shape[0]
    if A.shape != (n, n):
        raise DimensionError(f"{func}: the StateSpace's A must be square, got shape {A.shape}")
    B = np.asarray(sys.B, dtype=float)
    B = B.reshape(n, -1) if B.size == 0 or B.ndim < 2 else check.as_matrix("B", B)
    C = np.asarray(sys.C, dtype=float)
    C = C.reshape(-1, n) if C.size == 0 or C.ndim < 2 else check.as_matrix("C", C)
    if B.shape[0] != n or C.shape[1] != n:
        raise DimensionError(f"{func}: B has shape {B.shape} and C {C.shape}, but A is {n}x{n}")
    D = np.asarray(sys.D, dtype=float)
    D = np.zeros((C.shape[0], B.shape[1])) if D.size == 0 else np.atleast_2d(D)
    if D.shape != (C.shape[0], B.shape[1]):
        raise DimensionError(f"{func}: D must have shape {(C.shape[0], B.shape[1])}, got {D.shape}")
    if zero_D and np.any(D != 0):
        raise AssumptionError(
            f"{func}: the StateSpace has a nonzero feedthrough D = {np.round(D, 6).tolist()}; the "
            f"sliding designs and tracking controllers of chapter 4 assume y = C x (D = 0) -- a "
            f"system with D != 0 has relative degree 0 and no sliding surface of the thesis' form"
        )
    return DiscreteSystem(*(check.readonly(M) for M in (A, B, C, D)), dt)


def bind_statespace_args(func: str, bound, names, n_replaced: int, required=None):
    """Re-bind the arguments of a function whose leading matrices a StateSpace replaces.

    A signature ``f(A, B, C, X, U, ...)`` with a StateSpace in ``A`` is called as
    ``f(sys, X, U, ...)`` (by position) or ``f(sys, X=X, U=U, ...)`` (by keyword), or mixed.
    Python then binds the values to the wrong parameters (``B = X``, ``C = U``, ...); this puts
    them back.  ``bound`` are the values bound to the ``n_replaced`` replaced parameters and to
    ``names`` (in signature order), with ``None`` for those not given.  Returns the values of
    ``names``.

    Raises
    ------
    ArgumentTypeError
        Too many positional arguments (e.g. ``B`` passed beside a StateSpace), a value given
        twice, or a required value (``required``, default: all of ``names``) missing.

    >>> bind_statespace_args("f", ["X", "U", None, None, 5], ["X", "U", "N"], 2)
    ['X', 'U', 5]
    >>> bind_statespace_args("f", [None, None, "X", "U", 5], ["X", "U", "N"], 2)
    ['X', 'U', 5]
    """
    bound = list(bound)
    q = len(names)
    if len(bound) != q + n_replaced:
        raise DimensionError("bind_statespace_args: len(bound) must be len(names) + n_replaced")
    k = next((i for i, v in enumerate(bound) if v is None), len(bound))  # positional count
    if k > q:
        raise ArgumentTypeError(
            f"{func}: too many positional arguments after a StateSpace ({k} for {q} parameters "
            f"{', '.join(names)}): the StateSpace already gives the matrices it replaces"
        )
    gap = bound[k:k + n_replaced]
    if any(v is not None for v in gap):
        raise ArgumentTypeError(
            f"{func}: with a StateSpace, pass {', '.join(names)} after it by position or by "
            f"keyword, each once, and no system matrices"
        )
    values = bound[:k] + bound[k + n_replaced:]
    missing = [nm for nm, v in zip(names, values) if v is None and (required is None or nm in required)]
    if missing:
        raise ArgumentTypeError(f"{func}: missing argument(s) {', '.join(missing)}")
    return values


def state_matrix(A, func: str):
    """``A`` itself, or the ``A`` of a discrete-time StateSpace (``D`` may be nonzero: only the
    state update is read)."""
    if is_system(A):
        return np.array(discrete_system(A, func=func, zero_D=False).A)
    return A


def input_matrices(A, B, func: str):
    """``(A, B)`` from a StateSpace in ``A`` when ``B`` is ``None``; else unchanged.

    Raises :class:`~invsets.errors.ArgumentTypeError` if both a StateSpace and ``B`` are given.
    """
    if not is_system(A):
        return A, B
    if B is not None:
        raise ArgumentTypeError(
            f"{func}: A is a StateSpace, which already gives B: pass B=None (or the matrices A, B)"
        )
    s = discrete_system(A, func=func, zero_D=False)
    return np.array(s.A), np.array(s.B)


def _dt_out(dt):
    """The ``dt`` of a StateSpace built here: ``True`` (discrete, unspecified) for ``None``."""
    if dt is None:
        return True
    return _sampling_period(dt, "to_statespace")


def to_statespace(A, B=None, C=None, D=None, *, dt=None):
    """A python-control ``StateSpace`` of ``x+ = A x + B u``, ``y = C x + D u``.

    Parameters
    ----------
    A : array_like, or an object with attributes ``A, B, C``
        The state matrix, or a model that carries its matrices: a
        :class:`invsets.SlidingDesign`, an :class:`invsets.examples.LinearExample`, a
        controller of :mod:`rhsc_linear` (its plant model).  Its ``dt`` attribute, when set,
        is the default sampling period.
    B, C, D : array_like, optional
        Defaults: no input, ``C = I`` (the state as output), ``D = 0``.
    dt : float or True, optional
        Sampling period; default the model's ``dt``, else ``True`` (discrete time with an
        unspecified period).  ``0`` is refused (this toolkit is discrete-time).

    Returns
    -------
    control.StateSpace

    Raises
    ------
    OptionalDependencyError
        python-control is not installed (``pip install invsets[control]``).
    AssumptionError
        ``dt`` is 0, negative or not finite.
    """
    ct = require("control", "invsets.interop.to_statespace")
    if not isinstance(A, (np.ndarray, list, tuple)) and hasattr(A, "A") and hasattr(A, "B"):
        model = A
        if B is not None or C is not None:
            raise ArgumentTypeError("to_statespace: give a model or matrices, not both")
        A, B = model.A, model.B
        C = getattr(model, "C", None)
        D = getattr(model, "D", None) if D is None else D
        if dt is None:
            dt = getattr(model, "dt", None)
    A = check.as_matrix("A", A)
    n = A.shape[0]
    if A.shape != (n, n):
        raise DimensionError(f"to_statespace: A must be square, got shape {A.shape}")
    B = np.zeros((n, 0)) if B is None else check.as_matrix("B", B)
    if B.shape[0] != n:
        raise DimensionError(f"to_statespace: B must have {n} rows, got shape {B.shape}")
    C = np.eye(n) if C is None else check.as_matrix("C", C)
    if C.shape[1] != n:
        raise DimensionError(f"to_statespace: C must have {n} columns, got shape {C.shape}")
    D = np.zeros((C.shape[0], B.shape[1])) if D is None else check.as_matrix("D", D, (C.shape[0], B.shape[1]))
    return ct.ss(A, B, C, D, _dt_out(dt))


def sliding_closed_loop(design, law: str = "equivalent", *, dt=None):
    """The closed loop of a sliding design as a python-control ``StateSpace``.

    Parameters
    ----------
    design : invsets.SlidingDesign
    law : {"equivalent", "sliding"}
        ``"equivalent"``: the equivalent control (4.8) ``u = K x + L r~``, which puts the state
        on the surface in one step; the system ``x+ = (A + B K) x + B L r~``, ``y = C x`` from
        the reference ``r~`` to the output (its augmented form with ``r~`` as a state is
        ``A_eq`` of (4.9)).  Its DC gain is the identity: ``y`` settles at ``r~``.
        ``"sliding"``: the control (4.13) ``u = K̄ x + v`` that keeps ``s`` constant; the system
        ``x+ = (A + B K̄) x + B v``, ``y = C x`` with the extra input ``v`` (``v = 0`` is the
        equivalent dynamics (4.14), under which 𝒮̄ is invariant; ``G`` is a left eigenvector
        for the eigenvalue 1, ``G (A + B K̄) = G``).
    dt : float or True, optional
        Sampling period; default the design's ``dt`` (set when it was built from a StateSpace),
        else ``True``.

    Returns
    -------
    control.StateSpace

    Notes
    -----
    ``K``, ``L`` and ``K̄`` follow the thesis' convention ``u = K x`` (python-control would
    write the same law as ``u = -(-K) x``).

    Raises
    ------
    OptionalDependencyError
        python-control is not installed.
    ParameterError
        ``law`` is not one of the two names.
    """
    check.choice(law, "law", ("equivalent", "sliding"), func="sliding_closed_loop")
    for attr in ("A", "B", "C", "K", "L", "Kbar"):
        if not hasattr(design, attr):
            raise ArgumentTypeError(
                f"sliding_closed_loop: design must be an invsets.SlidingDesign, got {type(design).__name__}"
            )
    A, B, C = (np.asarray(getattr(design, a), dtype=float) for a in ("A", "B", "C"))
    if dt is None:
        dt = getattr(design, "dt", None)
    if law == "equivalent":
        return to_statespace(A + B @ design.K, B @ design.L, C, dt=dt)
    return to_statespace(A + B @ design.Kbar, B, C, dt=dt)


def gain_from_control(K) -> np.ndarray:
    """A python-control gain (``u = -K x``, as ``control.dlqr`` returns it) in the thesis'
    convention ``u = K x``: ``-K``.

    >>> gain_from_control([[0.5, -1.0]]).tolist()
    [[-0.5, 1.0]]
    """
    return -check.as_matrix("K", K)


def gain_to_control(K) -> np.ndarray:
    """A thesis gain (``u = K x``) in python-control's convention ``u = -K x``: ``-K``.

    >>> gain_to_control([[-0.5, 1.0]]).tolist()
    [[0.5, -1.0]]
    """
    return -check.as_matrix("K", K)
