"""invsets.parametric: multiparametric quadratic programs (mpQP) on the toolkit's :class:`Polytope`.

The problem::

    min_z  ½ zᵀ H z + (F θ + f)ᵀ z    s.t.  G z <= w + E θ,    θ ∈ Θ            (mpQP)

for every parameter ``θ`` of a polytope ``Θ`` at once: the optimiser is a continuous piecewise
affine function ``z*(θ)`` over *critical regions* (polytopes on which the optimal active set is
constant), e.g. Bemporad, Morari, Dua & Pistikopoulos, *Automatica* 38 (2002).

* :class:`MPQP` -- the problem data (checked) and an online solve for one ``θ`` (DAQP);
* :func:`solve_mpqp` -- the partition (:class:`MPQPSolution` of :class:`CriticalRegion`);
* :meth:`MPQPSolution.locate`, :meth:`MPQPSolution.evaluate` -- point location and the law.

This package is geometry-level: it knows nothing of controllers
(:mod:`rhsc_linear.explicit` builds explicit controllers on it).
"""

from .mpqp import (
    MPQP,
    MPQP_STATUSES,
    CriticalRegion,
    MPQPSolution,
    solve_mpqp,
)

__all__ = ["MPQP", "MPQP_STATUSES", "CriticalRegion", "MPQPSolution", "solve_mpqp"]
