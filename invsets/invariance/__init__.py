"""Invariant and controllable sets (thesis chapter 2.2, definitions 2.1-2.2)."""

from .certificate import InvarianceCertificate, Sandwich, certify_invariance, mpi_sandwich
from .controllable import (
    ControlInvariantInfo,
    max_control_invariant,
    n_step_controllable_set,
    one_step_controllable_set,
    pre_set,
)
from .robust import (
    MinimalRPIInfo,
    RobustInvariantSetInfo,
    max_robust_positive_invariant,
    min_robust_invariant_outer,
    robust_pre_set,
)
from .mpi import (
    FiniteDeterminationWarning,
    InvariantSetInfo,
    max_positive_invariant,
    steady_state_projector,
)

__all__ = [
    "ControlInvariantInfo",
    "FiniteDeterminationWarning",
    "InvarianceCertificate",
    "InvariantSetInfo",
    "MinimalRPIInfo",
    "RobustInvariantSetInfo",
    "Sandwich",
    "certify_invariance",
    "max_control_invariant",
    "max_positive_invariant",
    "max_robust_positive_invariant",
    "min_robust_invariant_outer",
    "mpi_sandwich",
    "n_step_controllable_set",
    "one_step_controllable_set",
    "pre_set",
    "robust_pre_set",
    "steady_state_projector",
]
