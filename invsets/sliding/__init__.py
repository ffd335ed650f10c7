"""Sliding surfaces and the thesis' sliding-domain sets (chapters 3.3.1 and 4.2)."""

from .design import ExactDesign, SlidingDesign, relative_degrees, transmission_zeros
from .domains import (
    SteadyStateSets,
    equivalent_constraint_set,
    invariant_sliding_domain,
    reduced_invariant_sliding_domain,
    sliding_domain_projection,
    steady_state_sets,
)
from .nonlinear import convex_inner_approximation, sliding_surface_set

__all__ = [
    "ExactDesign",
    "convex_inner_approximation",
    "sliding_surface_set",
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
