"""Shared fixture catalogue of the test suite: small sets whose properties are known by hand.

Every set comes with the facts the tests compare against, each derived
outside the code under test (the derivation is given next to the value):

=================  ====  ===  ======  ========  ==============================
set                 n    dim  facets  vertices  volume (in R^n)
=================  ====  ===  ======  ========  ==============================
unit box [0,1]^2    2    2    4       4         1
triangle            2    2    3       3         1/2   (legs 1, 1)
hexagon (r = 1)     2    2    6       6         3*sqrt(3)/2
segment in R^2      2    1    2       2         0     (1 equality)
triangle in R^3     3    2    3       3         0     (1 equality)
single point        2    0    0       1         0     (2 equalities)
empty set           2    -1   0       0         0
half-plane          2    2    1       --        inf   (unbounded)
d-simplex           d    d    d+1     d+1       1/d!
cube [-1,1]^d       d    d    2d      2^d       2^d
cross-polytope      d    d    2^d     2d        2^d/d!
=================  ====  ===  ======  ========  ==============================

The d-dimensional families are factory fixtures (``simplex(d)``,
``cube(d)``, ``cross_polytope(d)``), each available in an H- and a
V-representation (``rep="H"`` / ``rep="V"``), so every count is checked on
both routes through cddlib.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import pytest

from invsets import Polytope


@dataclass(frozen=True)
class Known:
    """A set and its hand-derived facts (``None`` where a fact does not apply)."""

    name: str
    P: Polytope
    n: int
    dim: int
    n_facets: int
    n_equalities: int
    n_vertices: int | None
    volume: float


# --- d-dimensional families ------------------------------------------------------------------
def make_simplex(d: int, rep: str = "V") -> Polytope:
    """conv{0, e_1, ..., e_d} = {x >= 0, sum x <= 1}."""
    if rep == "V":
        return Polytope.from_vertices(np.vstack([np.zeros(d), np.eye(d)]))
    return Polytope(np.vstack([-np.eye(d), np.ones((1, d))]), np.concatenate([np.zeros(d), [1.0]]))


def make_cube(d: int, rep: str = "H") -> Polytope:
    """[-1, 1]^d; the V-form lists the 2^d sign vectors."""
    if rep == "H":
        return Polytope.box(-np.ones(d), np.ones(d))
    return Polytope.from_vertices(np.array(list(itertools.product([-1.0, 1.0], repeat=d))))


def make_cross_polytope(d: int, rep: str = "V") -> Polytope:
    """conv{+-e_i} = {x : s @ x <= 1 for every sign vector s} (the l1 unit ball)."""
    if rep == "V":
        return Polytope.from_vertices(np.vstack([np.eye(d), -np.eye(d)]))
    S = np.array(list(itertools.product([-1.0, 1.0], repeat=d)))
    return Polytope(S, np.ones(S.shape[0]))


def make_hexagon(r: float = 1.0, rep: str = "V", phase: float = 0.0) -> Polytope:
    """Regular hexagon with circumradius r; H-form: 6 rows at distance r*sqrt(3)/2 (the apothem)."""
    if rep == "V":
        t = phase + np.arange(6) * np.pi / 3
        return Polytope.from_vertices(r * np.c_[np.cos(t), np.sin(t)])
    t = phase + np.pi / 6 + np.arange(6) * np.pi / 3  # normals point at the edge midpoints
    return Polytope(np.c_[np.cos(t), np.sin(t)], np.full(6, r * math.sqrt(3) / 2))


def simplex_facts(d):
    return dict(n_facets=d + 1, n_vertices=d + 1, volume=1 / math.factorial(d))


def cube_facts(d):
    return dict(n_facets=2 * d, n_vertices=2**d, volume=2.0**d)


def cross_facts(d):
    return dict(n_facets=2**d, n_vertices=2 * d, volume=2.0**d / math.factorial(d))


@pytest.fixture
def simplex():
    return make_simplex


@pytest.fixture
def cube():
    return make_cube


@pytest.fixture
def cross_polytope():
    return make_cross_polytope


@pytest.fixture
def hexagon():
    return make_hexagon


# --- named small sets ------------------------------------------------------------------------
@pytest.fixture
def unit_box():
    return Polytope.box([0, 0], [1, 1])


@pytest.fixture
def triangle():
    # {x >= 0, y >= 0, x + y <= 1}, vertices (0,0), (1,0), (0,1)
    return Polytope([[-1, 0], [0, -1], [1, 1]], [0, 0, 1])


@pytest.fixture
def segment_r2():
    # the segment from (0,0) to (1,1): on the line x = y, 0 <= x <= 1
    return Polytope.from_vertices([[0, 0], [1, 1]])


@pytest.fixture
def triangle_r3():
    # the triangle (0,0,1), (1,0,1), (0,1,1) in the plane z = 1
    return Polytope.from_vertices([[0, 0, 1], [1, 0, 1], [0, 1, 1]])


@pytest.fixture
def single_point():
    return Polytope.from_vertices([[0.5, -2.0]])


@pytest.fixture
def empty_set():
    # x <= 0 and x >= 1: infeasible, written as ordinary inequalities (not Polytope.empty)
    return Polytope([[1, 0], [-1, 0]], [0, -1])


@pytest.fixture
def half_plane():
    # {x : x1 + x2 <= 1}
    return Polytope([[1, 1]], [1])


def known_sets() -> list[Known]:
    """The catalogue as data (for parametrised tests)."""
    s3 = math.sqrt(3)
    out = [
        Known("unit box", Polytope.box([0, 0], [1, 1]), 2, 2, 4, 0, 4, 1.0),
        Known("triangle", Polytope([[-1, 0], [0, -1], [1, 1]], [0, 0, 1]), 2, 2, 3, 0, 3, 0.5),
        Known("hexagon V", make_hexagon(1.0, "V"), 2, 2, 6, 0, 6, 3 * s3 / 2),
        Known("hexagon H r=2", make_hexagon(2.0, "H"), 2, 2, 6, 0, 6, 3 * s3 / 2 * 4),
        Known("segment R2", Polytope.from_vertices([[0, 0], [1, 1]]), 2, 1, 2, 1, 2, 0.0),
        Known(
            "segment R2 H", Polytope([[1, 0], [-1, 0]], [1, 0], [[1, -1]], [0]), 2, 1, 2, 1, 2, 0.0
        ),
        Known(
            "triangle R3",
            Polytope.from_vertices([[0, 0, 1], [1, 0, 1], [0, 1, 1]]),
            3,
            2,
            3,
            1,
            3,
            0.0,
        ),
        Known("single point", Polytope.from_vertices([[0.5, -2.0]]), 2, 0, 0, 2, 1, 0.0),
        Known("point as box", Polytope.box([1, 2, 3], [1, 2, 3]), 3, 0, 0, 3, 1, 0.0),
        Known("empty (rows)", Polytope([[1, 0], [-1, 0]], [0, -1]), 2, -1, 0, 0, 0, 0.0),
        Known("empty()", Polytope.empty(3), 3, -1, 0, 0, 0, 0.0),
        Known("empty (no points)", Polytope.from_vertices(np.zeros((0, 2))), 2, -1, 0, 0, 0, 0.0),
        Known("half-plane", Polytope([[1, 1]], [1]), 2, 2, 1, 0, None, math.inf),
    ]
    for d in (2, 3, 4, 5):
        for rep in ("H", "V"):
            out.append(
                Known(
                    f"{d}-simplex {rep}",
                    make_simplex(d, rep),
                    d,
                    d,
                    **simplex_facts(d),
                    n_equalities=0,
                )
            )
            out.append(
                Known(f"{d}-cube {rep}", make_cube(d, rep), d, d, **cube_facts(d), n_equalities=0)
            )
            out.append(
                Known(
                    f"{d}-cross {rep}",
                    make_cross_polytope(d, rep),
                    d,
                    d,
                    **cross_facts(d),
                    n_equalities=0,
                )
            )
    return out


@pytest.fixture
def catalogue():
    return {k.name: k for k in known_sets()}
