"""Sliding surfaces and the thesis' sliding-domain sets (chapters 3.3.1 and 4.2)."""

from .design import SlidingDesign, relative_degrees, transmission_zeros
from .domains import (
    SteadyStateSets,
    equivalent_constraint_set,
    invariant_sliding_domain,
    reduced_invariant_sliding_domain,
    sliding_domain_projection,
    steady_state_sets,
)

__all__ = [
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
