"""rhsc_linear: receding horizon sliding tracking control of linear systems (thesis chapter 4).

* :class:`TrackingRHSC` -- the controllers (4.23) (terminal set 𝒮̄, default)
  and (4.22) (terminal set 𝒯 with the artificial reference as a variable);
* :class:`TrackingMPC` -- the tracking MPC with artificial reference (2.27)
  (Limon et al.) they are compared with;
* :func:`simulate` -- the closed loop of algorithm 4 (:func:`rhsc_core.simulate`, shared with
  :mod:`rhsc_nonlinear`); results are :class:`rhsc_core.StepResult` and
  :class:`rhsc_core.ClosedLoopResult`.

Each controller assembles its QP once and solves one QP per step with
Clarabel (directly, updating only the parameter-dependent vectors; or through
cvxpy's DPP path, see :class:`SolverSettings`) or, condensed to the inputs, with
DAQP (``backend="daqp"``, :mod:`rhsc_linear.condensed`; ``controller.compile()`` is
the lean microsecond evaluator), and falls back to the shifted previous plan
completed by the terminal control law when the solver does not return an optimal
solution.  :mod:`rhsc_linear.explicit` precomputes the control law of any of them as a
piecewise affine function of ``(x, r)`` (explicit RHSC, thesis section 8.3).
"""

from rhsc_core import FallbackPolicy

from .errors import ConfigurationError
from .mpc import TrackingMPC, dlqr, steady_state_parametrisation
from .result import QPSize, StepResult
from .settings import BACKENDS, SolverSettings
from .simulate import ClosedLoopResult, simulate
from .steady import best_feasible_output
from .tracking import TrackingRHSC, offset_weight_matrix

__all__ = [
    "BACKENDS",
    "ClosedLoopResult",
    "ConfigurationError",
    "FallbackPolicy",
    "QPSize",
    "SolverSettings",
    "StepResult",
    "TrackingMPC",
    "TrackingRHSC",
    "best_feasible_output",
    "dlqr",
    "offset_weight_matrix",
    "simulate",
    "steady_state_parametrisation",
]
