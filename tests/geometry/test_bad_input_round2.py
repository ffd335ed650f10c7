"""Bad input found by trying the kernel as a new user would (issue 14): each gets a correct result
where the mathematics allows one, else a clear project error; never a raw numpy error."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.optimize import linprog

from invsets import (
    AssumptionError,
    Polytope,
    SlidingDesign,
    invariant_sliding_domain,
    max_positive_invariant,
    reduced_invariant_sliding_domain,
)
from invsets.errors import FormatError
from invsets.geometry.lp import solve_lp


def test_mpi_of_the_whole_space_is_the_whole_space():
    # X = R^n is invariant under any A: O_inf = X, determined at once (no numpy ValueError)
    for A in (0.5 * np.eye(2), np.array([[1.0, 1.0], [0.0, 1.0]]), np.array([[2.0, 0.0], [0.0, -3.0]])):
        O, inf = max_positive_invariant(A, Polytope.full(2), info=True)
        assert O.n == 2 and O.n_facets == 0 and not O.is_empty and not O.is_bounded
        assert inf.converged and inf.reason == "finitely determined" and inf.determinedness_index == 0


def _double_integrator():
    A = np.array([[1.0, 1.0], [0.0, 1.0]])
    return SlidingDesign(A, [[0.0], [1.0]], [[1.0, 0.0]], [[-0.5, 1.0]])


@pytest.mark.parametrize("fn", [invariant_sliding_domain, reduced_invariant_sliding_domain])
@pytest.mark.parametrize("X", [Polytope([[1.0, 0.0]], [1.0]), Polytope.full(2)], ids=["halfplane", "full"])
def test_sliding_domains_refuse_unbounded_X_by_name(fn, X):
    with pytest.raises(AssumptionError, match="X is unbounded.*Polytope.box"):
        fn(_double_integrator(), X, Polytope.box([-1], [1]))


def test_sliding_domains_refuse_unbounded_U_by_name():
    X = Polytope.box([-1, -1], [1, 1])
    with pytest.raises(AssumptionError, match="U is unbounded"):
        invariant_sliding_domain(_double_integrator(), X, Polytope([[1.0]], [1.0]))


def test_mpi_of_an_unbounded_set_is_a_result_not_a_solver_error():
    # the equivalent constraint set of the double integrator with X = {x1 <= 1}: unbounded; the
    # iteration used to stop with "numerical failure" because HiGHS called an unbounded LP
    # infeasible.  The MPI set contains the origin and is invariant (checked by LPs of scipy).
    from invsets.sliding.domains import equivalent_constraint_set

    d = _double_integrator()
    W = equivalent_constraint_set(d, Polytope([[1.0, 0.0]], [1.0]), Polytope.box([-1], [1]))
    O = max_positive_invariant(d.A_eq, W, warn=False)
    assert not O.is_bounded and O.contains(np.zeros(3))
    M = O.minimal()
    for a, bi in zip(M.A, M.b):
        r = linprog(-(a @ d.A_eq), A_ub=M.A, b_ub=M.b, bounds=[(None, None)] * 3, method="highs",
                    options={"presolve": False})
        assert r.status == 0 and -r.fun <= bi + 1e-5


def test_an_unbounded_lp_is_not_called_infeasible():
    # the LP on which HiGHS's presolve answers "infeasible" (scipy 1.17): a strip in R^3
    G = np.array([[-0.30151134457776363, -0.9045340337332909, 0.30151134457776363],
                  [0.30151134457776363, 0.9045340337332909, -0.30151134457776363],
                  [1.0, 0.0, 0.0]])
    g = np.array([0.6030226891555273, 0.6030226891555273, 1.0])
    c = -np.array([0.7071067811865475, 0.7071067811865475, 0.0])
    for backend in ("daqp", "cdd", "highs"):
        assert solve_lp(c, G, g, backend=backend).status == "unbounded"


DOC = {"format": "invsets.polytope", "version": 1, "n": 2, "representation": "H",
       "A": [[1, 0], [0, 1]], "b": [1, 1], "Ae": [], "be": []}


@pytest.mark.parametrize(("change", "match"), [
    ({"A": [["1", "0"], [0, 1]]}, r"A\[0\]\[0\] must be a number, got '1'"),
    ({"A": [[True, 0], [0, 1]]}, r"A\[0\]\[0\] must be a number, got True"),
    ({"b": [1, None]}, r"b\[1\] must be a number"),
    ({"n": True}, "'n' must be a positive integer"),
    ({"n": "2"}, "'n' must be a positive integer"),
    ({"representation": "V", "vertices": [[0, 0], [1, "x"]]}, r"vertices\[1\]\[1\] must be a number"),
])
def test_load_refuses_non_numbers(tmp_path, change, match):
    f = tmp_path / "p.json"
    f.write_text(json.dumps({**DOC, **change}))
    with pytest.raises(FormatError, match=match):
        Polytope.load(f)


def test_load_refuses_duplicate_keys_and_non_finite_numbers(tmp_path):
    f = tmp_path / "p.json"
    text = json.dumps(DOC)
    f.write_text(text.replace('"n": 2', '"n": 2, "n": 3'))
    with pytest.raises(FormatError, match="duplicate key.*'n'"):
        Polytope.load(f)
    f.write_text(text.replace('"b": [1, 1]', '"b": [NaN, 1]'))
    with pytest.raises(FormatError, match="NaN is not a JSON number"):
        Polytope.load(f)
    f.write_text(text)
    assert Polytope.load(f).equals(Polytope(DOC["A"], DOC["b"]))
