"""Interoperability: python-control systems in and out, polytopes as constraints of other tools.

* :mod:`invsets.interop.control` -- discrete-time ``control.StateSpace`` at the boundary
  (:func:`discrete_system`, :func:`to_statespace`, :func:`sliding_closed_loop`) and the sign
  convention of gains (:func:`gain_from_control`: the thesis' ``u = K x`` against
  python-control's ``u = -K x``).
* :mod:`invsets.interop.export` -- a :class:`~invsets.Polytope` as cvxpy constraints
  (:func:`to_cvxpy`), CasADi expressions and Functions (:func:`to_casadi`,
  :func:`casadi_function`, :func:`casadi_bounds`), acados terminal-constraint fields
  (:func:`to_acados`) and a plain dict/JSON (:func:`to_dict`, :func:`to_json`).

None of python-control, CasADi or acados is needed to import this package: each is imported
when a function needs it, and its absence raises :class:`OptionalDependencyError` with the
``pip install invsets[...]`` command.  See ``docs/interop.md``.
"""

from ._optional import OptionalDependencyError
from .control import (
    DiscreteSystem,
    discrete_system,
    gain_from_control,
    gain_to_control,
    is_statespace,
    sliding_closed_loop,
    to_statespace,
)
from .export import (
    ACADOS_INFTY,
    HRep,
    casadi_bounds,
    casadi_function,
    from_dict,
    from_json,
    hrep,
    to_acados,
    to_casadi,
    to_cvxpy,
    to_dict,
    to_json,
)

__all__ = [
    "ACADOS_INFTY",
    "DiscreteSystem",
    "HRep",
    "OptionalDependencyError",
    "casadi_bounds",
    "casadi_function",
    "discrete_system",
    "from_dict",
    "from_json",
    "gain_from_control",
    "gain_to_control",
    "hrep",
    "is_statespace",
    "sliding_closed_loop",
    "to_acados",
    "to_casadi",
    "to_cvxpy",
    "to_dict",
    "to_json",
    "to_statespace",
]
