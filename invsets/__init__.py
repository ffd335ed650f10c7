"""invsets: polyhedral invariant sets for receding horizon sliding control.

The package follows the structure of Hansen, *Receding Horizon Sliding Control
with Sliding Surfaces and its Application to Vehicle Dynamics* (UC Berkeley,
2017): :mod:`invsets.geometry` (polytopes), then invariant sets and the
sliding-domain sets of chapters 3-4 built on top of it.
"""

from .errors import (
    AssumptionError,
    DimensionError,
    EmptySetError,
    FormatError,
    InvsetsError,
    NonFiniteError,
    NotConvergedError,
    ParameterError,
    SolverError,
    UnboundedSetError,
)
from .geometry import (
    Polytope,
    affine_map,
    chebyshev_center,
    contains,
    convex_hull,
    equals,
    inclusion_margin,
    intersection,
    issubset,
    minkowski_sum,
    pontryagin_difference,
    preimage,
    project,
    slice_set,
    support,
    volume,
)
from .invariance import (
    ControlInvariantInfo,
    FiniteDeterminationWarning,
    InvarianceCertificate,
    InvariantSetInfo,
    MinimalRPIInfo,
    RobustInvariantSetInfo,
    Sandwich,
    certify_invariance,
    max_control_invariant,
    max_positive_invariant,
    max_robust_positive_invariant,
    min_robust_invariant_outer,
    mpi_sandwich,
    n_step_controllable_set,
    one_step_controllable_set,
    pre_set,
    robust_pre_set,
    steady_state_projector,
)
from .testing import assert_polytopes_equal
from .tolerance import DEFAULT_TOL, ScaleWarning, Tolerance

__version__ = "0.1.0"

__all__ = [
    "AssumptionError",
    "ScaleWarning",
    "ControlInvariantInfo",
    "DEFAULT_TOL",
    "DimensionError",
    "EmptySetError",
    "FiniteDeterminationWarning",
    "FormatError",
    "InvarianceCertificate",
    "InvariantSetInfo",
    "InvsetsError",
    "MinimalRPIInfo",
    "NonFiniteError",
    "NotConvergedError",
    "ParameterError",
    "Polytope",
    "RobustInvariantSetInfo",
    "Sandwich",
    "SolverError",
    "Tolerance",
    "UnboundedSetError",
    "affine_map",
    "assert_polytopes_equal",
    "certify_invariance",
    "chebyshev_center",
    "contains",
    "convex_hull",
    "equals",
    "inclusion_margin",
    "intersection",
    "issubset",
    "max_control_invariant",
    "max_positive_invariant",
    "max_robust_positive_invariant",
    "min_robust_invariant_outer",
    "minkowski_sum",
    "mpi_sandwich",
    "n_step_controllable_set",
    "one_step_controllable_set",
    "pontryagin_difference",
    "pre_set",
    "preimage",
    "project",
    "robust_pre_set",
    "slice_set",
    "steady_state_projector",
    "support",
    "volume",
]

from .sliding import (  # noqa: E402
    SlidingDesign,
    SteadyStateSets,
    equivalent_constraint_set,
    invariant_sliding_domain,
    reduced_invariant_sliding_domain,
    relative_degrees,
    sliding_domain_projection,
    steady_state_sets,
    transmission_zeros,
)

__all__ += [
    "SlidingDesign",
    "SteadyStateSets",
    "equivalent_constraint_set",
    "invariant_sliding_domain",
    "reduced_invariant_sliding_domain",
    "relative_degrees",
    "sliding_domain_projection",
    "steady_state_sets",
    "transmission_zeros",
]

from .progress import ProgressBar, ProgressInfo  # noqa: E402
from .sweeps import SweepResult, sweep  # noqa: E402

__all__ += ["ProgressBar", "ProgressInfo", "SweepResult", "sweep"]

# python-control in and out, polytopes as cvxpy/CasADi/acados/JSON constraints (docs/interop.md);
# the optional packages are imported only by the functions that need them
from . import interop  # noqa: E402
from .interop import OptionalDependencyError  # noqa: E402

__all__ += ["OptionalDependencyError", "interop"]
