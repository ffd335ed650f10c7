"""Receding horizon sliding control for nonlinear systems (Hansen 2017, chapter 3).

* :class:`NonlinearModel` -- the prediction model ``x+ = f(x, u)``, ``y = h(x)`` (3.1)-(3.2).
* :class:`DifferenceOperator`, :class:`SlidingSurface` -- sliding variables
  ``D(e)`` (3.6)/(3.12) and ``Ψ`` (3.7)/(3.13); :func:`sliding_q_matrix` (3.58).
* :func:`equivalent_control` -- (3.14)/(3.34), explicit or by root finding.
* :class:`RHSC` -- the controller for (3.22)/(3.25) and (3.42)/(3.45), with
  the weight of (6.23), rate bounds (6.16), terminal set 𝒮 (3.17), warm start
  and fallback (3.33); :class:`StepResult`, :class:`NLPSettings`.
* :class:`DeltaInputMPC` -- the delta-input MPC baseline (2.33).
* :func:`simulate` -- closed loop (algorithm 2/3), :class:`SimulationResult`.
* :mod:`rhsc_nonlinear.examples` -- the oscillator of section 3.5.
* :mod:`rhsc_nonlinear.nlp` -- the horizon NLP (sequential/simultaneous) for scipy's SLSQP
  (the default), trust-constr, or :func:`rhsc_nonlinear.sqp.sqp`, this package's SQP with
  DAQP subproblems (``NLPSettings(solver="sqp")``).

Errors belong to the toolkit's hierarchy (:mod:`invsets.errors`); see
:mod:`rhsc_nonlinear.errors`.
"""

from rhsc_core import ClosedLoopResult, FallbackPolicy, StepResult

from .controller import FORMULATIONS, RHSC, STATUSES, NLPSettings
from .delta_mpc import DeltaInputMPC
from .equivalent import equivalent_control
from .errors import DerivativeError, EquivalentControlError, RelativeDegreeError
from .model import NonlinearModel
from .nlp import SOLVERS, TRANSCRIPTIONS
from .plotting import figure_3_6, plot_tracking
from .simulation import SimulationResult, simulate
from .sliding import DifferenceOperator, SlidingSurface, sliding_q_matrix

__all__ = [
    "ClosedLoopResult",
    "DeltaInputMPC",
    "FallbackPolicy",
    "DerivativeError",
    "DifferenceOperator",
    "EquivalentControlError",
    "FORMULATIONS",
    "NLPSettings",
    "NonlinearModel",
    "RHSC",
    "RelativeDegreeError",
    "SOLVERS",
    "STATUSES",
    "SimulationResult",
    "SlidingSurface",
    "StepResult",
    "TRANSCRIPTIONS",
    "equivalent_control",
    "figure_3_6",
    "plot_tracking",
    "simulate",
    "sliding_q_matrix",
]
