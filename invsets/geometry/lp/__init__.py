"""One internal facade for the many small linear programs of the geometry code.

Redundancy removal, emptiness, containment, support functions and the
Chebyshev centre all reduce to LPs with a handful of variables.  Their cost is
dominated by per-call overhead, so the back end matters:

* ``"daqp"`` (default): DAQP, a dual active-set solver for small dense problems (MIT licence,
  a dependency): 30-90 us per LP of 12-100 rows in 2-8 variables from Python, certificate
  included, against 140-1700 us for the cddlib/highspy path (1.2x at 2 variables, 4x at 6,
  15x at 8; one process, load average ~5, 2026-12-17).  Only an optimum
  certified from both sides (:func:`_certified`, with DAQP's multipliers as the dual
  certificate) is accepted; anything else -- an infeasibility or unboundedness verdict, cycling,
  the iteration limit, a certificate that fails -- goes on to cddlib, as below.
* ``"cdd"``: cddlib's criss-cross simplex through pycddlib, about 10-100 us of solver time
  for these sizes.  Its answer is checked (an optimum is certified from both
  sides, :func:`_lp_certified`) and any failure -- an exception such as "LP cycling", an undecided
  status, an infeasible "optimum", an infeasibility or unboundedness claim --
  is re-solved with HiGHS, so a fast answer is never a wrong one.
* ``"highs"``: scipy's HiGHS, about 2-5 ms per call on this machine class.

LPs that DAQP does not settle go to cddlib, or, when they are large (see :func:`_use_highspy`),
to HiGHS through ``highspy``,
at feasibility tolerances of 1e-10.  :func:`max_linear` / :func:`max_linear_dual`,
the support-function LPs of redundancy removal and of the invariant-set
iterations, certify every optimum from both sides to 1e-9 (:func:`_certified`);
a cddlib basis that misses the certificate by a small negative dual is finished
by a few primal simplex pivots (:func:`_polish`), then highspy, then scipy's
HiGHS decide.  :func:`solve_lp` certifies the optima of cddlib and highspy the
same way (with the equality rows' multipliers free); scipy's HiGHS, the last
resort, is taken as it answers.

cddlib runs its criss-cross method (its default dual simplex corrupts the heap on
some LPs, see ``_CDD_SOLVER``).  On degenerate LPs in 7 or more variables the
criss-cross method can stall; cddlib then writes "max number ... of pivots
performed by the criss-cross method" to the C standard error and gives up, and
the LP is re-solved by HiGHS: the answer is HiGHS's, the cost the wasted pivots
(see ``benchmarks/results/invsets.md`` for n >= 7).  That line says nothing the
fallback does not handle, so file descriptor 2 points to ``/dev/null`` for the
duration of each float cddlib LP (``_cdd_backend._cdd_solve``, under a microsecond per
call).  Caveat: another thread writing to file descriptor 2 at that moment
loses its output.

Layout (one module per job): ``_choice`` picks the back end (:func:`solve_lp`,
:func:`max_linear`, :func:`max_linear_dual`, :func:`max_linear_many`); ``_daqp_backend``, ``_cdd_backend`` and
``_highs_backend`` (highspy and scipy) run them; ``_certify`` holds the certificates and the
simplex polish; ``_quiet`` the file-descriptor redirection; ``_counting`` the counters; ``_result``
:class:`LPResult`.  This package re-exports every name other modules use.

All problems are ``minimize c @ x`` subject to ``A_ub @ x <= b_ub`` and
``A_eq @ x = b_eq`` with free variables.  :func:`count_lps` counts calls, which
the benchmarks report.
"""

from __future__ import annotations

from . import _cdd_backend, _certify, _choice, _counting, _daqp_backend, _highs_backend, _quiet, _result
from ._cdd_backend import _CDD_MAX_ROWS, _CDD_SOLVER, _CDD_STATUS, _cdd_basis, _cdd_dual, _cdd_solve, _solve_cdd
from ._certify import _CERT_TOL, _certified, _feasible, _lp_certified, _polish
from ._choice import (
    RowLPs,
    _DEFAULT_BACKEND,
    _HIGHSPY_MIN_ROWS,
    _scipy_max,
    _use_highspy,
    max_linear,
    max_linear_dual,
    max_linear_many,
    solve_lp,
    warm_highspy_preferred,
)
from ._counting import _COUNTERS, _tick, count_lps
from ._daqp_backend import _DAQP_MAX_ROWS, _daqp, _daqp_lp, _daqp_max, _daqp_max_many, _solve_daqp
from ._highs_backend import (
    _HIGHSPY_TOL,
    _highspy_add_cols,
    _highspy_dual_model,
    _highspy_once,
    _highspy_solve,
    _hs,
    _new_highs,
    _solve_highs,
    _solve_highspy,
)
from ._result import BACKENDS, LPResult

__all__ = ["LPResult", "solve_lp", "max_linear", "max_linear_dual", "max_linear_many", "count_lps", "BACKENDS"]

# the public objects are documented and pickled under the package's name, where they lived before
for _obj in (LPResult, solve_lp, max_linear, max_linear_dual, max_linear_many, count_lps, warm_highspy_preferred):
    _obj.__module__ = __name__
del _obj
