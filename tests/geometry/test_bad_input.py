"""Bad input is refused with the documented exceptions; Polytope objects are immutable.

Reference: the contracts in :mod:`invsets.errors` (DimensionError for shapes
and mismatched spaces, NonFiniteError for NaN/inf) and the class docstring of
:class:`invsets.Polytope` (immutable, read-only arrays).
"""

from __future__ import annotations

import numpy as np
import pytest

import invsets
from invsets import DimensionError, InvsetsError, NonFiniteError, Polytope

B2 = Polytope.box([0, 0], [1, 1])
B3 = Polytope.box([0, 0, 0], [1, 1, 1])


@pytest.mark.parametrize(
    "make",
    [
        lambda: Polytope([1, 2], [1]),  # A not 2-D
        lambda: Polytope(np.zeros((2, 2, 2)), [1, 1]),
        lambda: Polytope([[1, 2]], [1, 2]),  # b too long
        lambda: Polytope([[1, 2], [3, 4]], [[1, 2], [3, 4]]),  # b 2-D
        lambda: Polytope([[1, 2]], [1], [[1, 2, 3]], [1]),  # Ae columns
        lambda: Polytope([[1, 2]], [1], [[1, 2]], None),  # Ae without be
        lambda: Polytope([[1, 2]], [1], None, [1]),  # be without Ae
        lambda: Polytope([[1, 2]], [1], [[1, 2]], [1, 2]),  # be length
        lambda: Polytope([["a", "b"]], [1]),  # not numeric
        lambda: Polytope([[1, 2], [3]], [1, 2]),  # ragged
        lambda: Polytope(np.zeros((1, 0)), [1]),  # n = 0
        lambda: Polytope([], []),  # no way to know n
        lambda: Polytope.from_vertices(np.zeros((2, 2, 2))),
        lambda: Polytope.from_vertices([[1, 2]], n=3),
        lambda: Polytope.from_vertices([]),  # n unknown
        lambda: Polytope.from_vertices([["a"]]),
        lambda: Polytope.from_vertices([[1, 2], [3]]),
        lambda: Polytope.box([0, 0], [1]),
        lambda: Polytope.box([], []),
        lambda: Polytope.box([[0, 0]], [[1, 1]]),
    ],
)
def test_wrong_shapes_raise_dimension_error(make):
    with pytest.raises(DimensionError):
        make()


@pytest.mark.parametrize(
    "make",
    [
        lambda: Polytope([[np.nan, 2]], [1]),
        lambda: Polytope([[1, 2]], [np.inf]),
        lambda: Polytope([[1, 2]], [-np.inf]),
        lambda: Polytope([[1, 2]], [1], [[np.nan, 2]], [1]),
        lambda: Polytope([[1, 2]], [1], [[1, 2]], [np.inf]),
        lambda: Polytope.from_vertices([[np.nan, 1]]),
        lambda: Polytope.from_vertices([[np.inf, 1], [0, 0]]),
        lambda: Polytope.box([0, np.nan], [1, 1]),
        lambda: Polytope.box([0, -np.inf], [1, 1]),
    ],
)
def test_non_finite_input_raises_non_finite_error(make):
    with pytest.raises(NonFiniteError):
        make()


@pytest.mark.parametrize(
    "call",
    [
        lambda: B2 & B3,
        lambda: invsets.intersection(B2, B2, B3),
        lambda: B2.issubset(B3),
        lambda: invsets.issubset(B3, B2),
        lambda: B2.equals(B3),
        lambda: B2 + B3,
        lambda: B2 - B3,
        lambda: B2.convex_hull(B3),
        lambda: invsets.inclusion_margin(B2, B3),
        lambda: B2.contains([1, 2, 3]),
        lambda: B2.contains([[1, 2, 3]]),
        lambda: B2.contains(np.zeros((2, 2, 2))),
        lambda: B2.contains(1.0),
        lambda: [1, 2, 3] in B2,
        lambda: B2.support([1, 2, 3]),
        lambda: B2.affine_map(np.eye(3)),
        lambda: B2.affine_map(np.zeros((2, 2, 2))),
        lambda: B2.affine_map(np.eye(2), [1, 2, 3]),
        lambda: B2.preimage(np.eye(3)),
        lambda: B2.translate([1, 2, 3]),
        lambda: B2.slice([2], [0]),
        lambda: B2.slice([0, 0], [0, 0]),
        lambda: B2.slice([0, 1], [0, 0]),  # fixing every coordinate
        lambda: B2.slice([0], [0, 1]),
        lambda: B2.project([0, 0]),
        lambda: B2.project([-1]),
    ],
)
def test_mismatched_dimensions_raise_dimension_error(call):
    with pytest.raises(DimensionError):
        call()


@pytest.mark.parametrize(
    "call",
    [
        lambda: B2.contains([np.nan, 0]),
        lambda: B2.contains([[0, 0], [np.inf, 0]]),
        lambda: B2.support([np.nan, 1]),
        lambda: B2.support([np.inf, 1]),
        lambda: B2.affine_map([[np.nan, 0], [0, 1]]),
        lambda: B2.affine_map(np.eye(2), [1, np.nan]),
        lambda: B2.preimage([[np.inf, 0], [0, 1]]),
        lambda: B2.translate([1, np.nan]),
        lambda: B2.slice([0], [np.nan]),
        lambda: B2 * np.inf,
        lambda: B2.contains([0, 0], tol=np.nan),
        lambda: B2.contains([0, 0], tol=-1.0),
    ],
)
def test_non_finite_arguments_raise_non_finite_error(call):
    with pytest.raises(NonFiniteError), np.errstate(invalid="ignore"):
        call()


def test_error_hierarchy():
    # every error is an InvsetsError and the built-in a user expects
    for exc in (
        DimensionError,
        NonFiniteError,
        invsets.EmptySetError,
        invsets.UnboundedSetError,
        invsets.FormatError,
    ):
        assert issubclass(exc, InvsetsError) and issubclass(exc, ValueError)
    with pytest.raises(TypeError):
        B2.contains([0, 0], tol="loose")
    with pytest.raises(TypeError):
        B2.issubset("not a set")


@pytest.mark.parametrize("name", ["A", "b", "Ae", "be", "n", "vertices", "foo", "_H"])
def test_attributes_cannot_be_set_or_deleted(name):
    P = Polytope.box([0, 0], [1, 1])
    with pytest.raises(AttributeError):
        setattr(P, name, 1)
    with pytest.raises(AttributeError):
        delattr(P, name)


@pytest.mark.parametrize(
    "get",
    [
        lambda P: P.A,
        lambda P: P.b,
        lambda P: P.vertices,
        lambda P: P.minimal().A,
        lambda P: P.minimal().b,
        lambda P: P.generators()[0],
    ],
    ids=["A", "b", "vertices", "minimal.A", "minimal.b", "generators.V"],
)
def test_returned_arrays_are_read_only(get):
    P = Polytope.box([0, 0], [1, 1])
    arr = get(P)
    with pytest.raises(ValueError):
        arr[0] = 5.0
    with pytest.raises(ValueError):
        arr += 1.0
    assert np.array_equal(get(P), arr)  # and nothing changed


def test_empty_arrays_are_read_only_too():
    P = Polytope.box([0, 0], [1, 1])
    for arr in (P.Ae, P.be):
        assert arr.size == 0 and not arr.flags.writeable
    V, R, L = Polytope([[1, 0]], [1]).generators()
    for arr in (V, R, L):
        assert not arr.flags.writeable
    with pytest.raises(ValueError):
        R[0] = 1.0


def test_input_arrays_are_copied():
    A = np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]])
    b = np.ones(4)
    P = Polytope(A, b)
    A[0, 0], b[0] = 100.0, 100.0
    assert P.A[0, 0] == 1.0 and P.b[0] == 1.0
    assert P.contains([0.99, 0]) and not P.contains([1.5, 0])
    V = np.array([[0.0, 0], [1, 0], [0, 1]])
    Q = Polytope.from_vertices(V)
    V[1, 0] = 100.0
    assert Q.support([1, 0]) == pytest.approx(1.0)


def test_operations_leave_operands_unchanged():
    P = Polytope.box([0, 0], [2, 2])
    A0, b0 = P.A.copy(), P.b.copy()
    for op in (
        lambda: P & Polytope.box([1, 1], [3, 3]),
        lambda: P + P,
        lambda: P - 0.5 * P,
        lambda: P.affine_map([[1, 1]]),
        lambda: P.translate([1, 1]),
        lambda: P.minimal(),
        lambda: P.project([0]),
        lambda: P.slice([0], [1]),
    ):
        op()
        assert np.array_equal(P.A, A0) and np.array_equal(P.b, b0)


@pytest.mark.parametrize(
    "call",
    [
        lambda: B3.project([0.5]),
        lambda: B3.project([1, 1]),
        lambda: B3.project([True]),
        lambda: B3.project(["a"]),
        lambda: B3.project([]),
        lambda: B3.slice([2.5], [0.1]),
    ],
)
def test_coordinate_indices_are_checked_not_truncated(call):
    with pytest.raises(DimensionError, match="dims"):
        call()


def test_integer_valued_indices_of_any_type_are_accepted():
    assert B3.project([1.0]).equals(Polytope.box([0], [1]))
    assert B3.project(np.array([2, 0])).n == 2 and B3.slice([np.int64(1)], [0.5]).n == 2


@pytest.mark.parametrize(
    "call, what",
    [
        (lambda: B2.volume("exact"), "volume"),
        (lambda: B2.project([0], method="lift"), "project"),
        (lambda: invsets.geometry.lp.solve_lp([1.0], [[1.0]], [1.0], backend="gurobi"), "backend"),
    ],
)
def test_unknown_method_names_raise_parameter_error(call, what):
    with pytest.raises(invsets.ParameterError, match=what):
        call()


def test_polytope_at_matrix_says_what_to_write_instead():
    with pytest.raises(TypeError, match="M @ P"):
        B2 @ np.eye(2)
    assert (np.eye(2) @ B2).equals(B2)
