"""Polyhedral geometry: the :class:`Polytope` value object and its operations."""

from .operations import (
    affine_map,
    convex_hull,
    intersection,
    minkowski_sum,
    pontryagin_difference,
    preimage,
    slice_set,
)
from .polytope import Polytope
from .predicates import chebyshev_center, contains, equals, inclusion_margin, issubset, support
from .projection import project
from .volume import volume

__all__ = [
    "Polytope",
    "affine_map",
    "chebyshev_center",
    "contains",
    "convex_hull",
    "equals",
    "inclusion_margin",
    "intersection",
    "issubset",
    "minkowski_sum",
    "pontryagin_difference",
    "preimage",
    "project",
    "slice_set",
    "support",
    "volume",
]
