"""Polytopes exported as constraints (issue 16): cvxpy, CasADi, acados, dict/JSON.

The exported constraints are checked against :meth:`Polytope.contains` on 1000 random points per
set (seeded; the seed is printed) with the real packages evaluating them (cvxpy's constraint
``value()``, a CasADi ``Function`` mapped over the points), and against
:meth:`Polytope.support` by optimising over them with the packages' solvers (Clarabel through
cvxpy, IPOPT through CasADi).  acados is not installed here: its dict is checked by the shapes
its documentation gives (``C_e`` ``(ng_e, nx)``, ``lg_e``/``ug_e`` ``(ng_e,)``) and by the set
its rows describe.
"""

from __future__ import annotations

import json
import sys
import warnings

import numpy as np
import pytest

cp = pytest.importorskip("cvxpy")
casadi = pytest.importorskip("casadi")

from invsets import EmptySetError, Polytope, examples, reduced_invariant_sliding_domain  # noqa: E402
from invsets.errors import ArgumentTypeError, DimensionError, FormatError  # noqa: E402
from invsets.interop import (  # noqa: E402
    ACADOS_INFTY,
    OptionalDependencyError,
    casadi_bounds,
    casadi_function,
    from_dict,
    from_json,
    to_acados,
    to_casadi,
    to_cvxpy,
    to_dict,
    to_json,
)
from invsets.interop._optional import require  # noqa: E402

SEED = 20261217


def _sbar():
    ex = examples.siso()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return reduced_invariant_sliding_domain(ex.design, ex.X, ex.U)


SETS = {
    "box": lambda: Polytope.box([-1, -2], [1, 2]),
    "triangle": lambda: Polytope([[1, 0], [0, 1], [-1, -1]], [1, 1, 0]),
    "Sbar (SISO 4.4.1)": _sbar,
    "3-D simplex": lambda: Polytope.from_vertices([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]),
    "halfplane wedge (unbounded)": lambda: Polytope([[-1, 0], [0, -1]], [0.5, 0.5]),
    "flat segment": lambda: Polytope.from_vertices([[0, 0], [1, 1]]),
    "flat square in R^3": lambda: Polytope([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], [1, 1, 1, 1],
                                           [[0, 0, 1]], [0.5]),
}


def _points(P, rng, k=1000):
    """Points around P: in a box 1.25x its extent (unbounded sets: [-3, 3]^n); for a flat set on
    its affine hull (else none would be inside)."""
    n = P.n
    M = P.minimal()
    if M.is_bounded:
        V = M.vertices
        c, h = V.mean(axis=0), np.ptp(V, axis=0) / 2 + 0.1
    else:
        c, h = np.zeros(n), np.full(n, 3.0)
    X = c + rng.uniform(-1.25, 1.25, size=(k, n)) * h
    if M.Ae.shape[0]:  # project onto the affine hull {Ae x = be} (orthonormal rows)
        Ae, be = M.Ae, M.be
        X = X - (X @ Ae.T - be) @ Ae
    return X


@pytest.mark.parametrize("name", list(SETS))
def test_cvxpy_and_casadi_feasible_sets_match_contains(name):
    P = SETS[name]()
    rng = np.random.default_rng(SEED)
    print(f"seed {SEED}")
    pts = _points(P, rng)
    inside = P.contains(pts)
    assert 30 < inside.sum() < 970, "the sample must have points inside and outside"
    # cvxpy: constraint objects evaluated at each point by cvxpy itself
    x = cp.Parameter(P.n)
    cons = to_cvxpy(P, x)
    ok_cvx = np.empty(len(pts), dtype=bool)
    for i, p in enumerate(pts):
        x.value = p
        ok_cvx[i] = all(bool(c.value(tolerance=1e-9)) for c in cons)
    np.testing.assert_array_equal(ok_cvx, inside)
    # CasADi: the Function mapped over all points, g <= 0 and h = 0
    f = casadi_function(P)
    g, h = f.map(len(pts))(pts.T)
    g, h = np.asarray(g.full()), np.asarray(h.full())
    ok_ca = np.all(g <= 1e-9, axis=0) & np.all(np.abs(h) <= 1e-9, axis=0)
    np.testing.assert_array_equal(ok_ca, inside)


@pytest.mark.parametrize("name", ["triangle", "Sbar (SISO 4.4.1)", "3-D simplex", "flat segment"])
def test_solvers_over_the_exports_reach_the_support_function(name):
    P = SETS[name]()
    rng = np.random.default_rng(SEED + 1)
    dirs = rng.normal(size=(3, P.n))
    xv = cp.Variable(P.n)
    opti = casadi.Opti()
    xo = opti.variable(P.n)
    opti.subject_to(to_casadi(P, xo))
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": 1e-10})
    for d in dirs:
        h = P.support(d)
        prob = cp.Problem(cp.Maximize(d @ xv), to_cvxpy(P, xv))
        prob.solve(solver=cp.CLARABEL)
        assert prob.status == "optimal"
        assert prob.value == pytest.approx(h, abs=1e-6)
        opti.minimize(-casadi.dot(casadi.DM(d), xo))
        sol = opti.solve()
        assert float(d @ sol.value(xo)) == pytest.approx(h, abs=1e-6)


def test_cvxpy_unbounded_direction_and_whole_space():
    P = SETS["halfplane wedge (unbounded)"]()
    x = cp.Variable(2)
    prob = cp.Problem(cp.Maximize(x[0]), to_cvxpy(P, x))
    prob.solve(solver=cp.CLARABEL)
    assert prob.status in ("unbounded", "unbounded_inaccurate")
    assert to_cvxpy(Polytope.full(3), cp.Variable(3)) == []
    f = casadi_function(Polytope.full(2))
    assert f.size_out(0) == (0, 1) and f.size_out(1) == (0, 1)


def test_flat_sets_export_equalities():
    S = SETS["flat segment"]()
    cons = to_cvxpy(S, cp.Variable(2))
    assert [type(c).__name__ for c in cons] == ["Inequality", "Equality"]
    f = casadi_function(S)
    assert f.size_out(0)[0] == 2 and f.size_out(1)[0] == 1  # two end facets, one equality
    g, lbg, ubg = casadi_bounds(S, casadi.SX.sym("x", 2))
    assert g.shape == (3, 1) and np.isinf(lbg[:2]).all() and lbg[2] == ubg[2]


def test_cvxpy_column_vectors_and_margin():
    B = Polytope.box([-1, -1], [1, 1])
    x = cp.Variable((2, 1))
    prob = cp.Problem(cp.Maximize(x[0, 0] + x[1, 0]), to_cvxpy(B, x, margin=0.1))
    prob.solve(solver=cp.CLARABEL)
    assert prob.value == pytest.approx(1.8, abs=1e-7)  # the box [-0.9, 0.9]^2
    with pytest.raises(DimensionError, match="shape"):
        to_cvxpy(B, cp.Variable(3))


def test_casadi_bounds_in_nlpsol():
    P = SETS["Sbar (SISO 4.4.1)"]()
    x = casadi.SX.sym("x", 2)
    g, lbg, ubg = casadi_bounds(P, x)
    d = np.array([0.3, -1.0])
    nlp = {"x": x, "f": -casadi.dot(casadi.DM(d), x), "g": g}
    solver = casadi.nlpsol("s", "ipopt", nlp, {"print_time": False, "ipopt": {"print_level": 0, "sb": "yes"}})
    res = solver(x0=[0, 0], lbg=lbg, ubg=ubg)
    assert solver.stats()["success"]
    assert float(-res["f"]) == pytest.approx(P.support(d), abs=1e-6)


def test_empty_sets_are_refused_by_constraint_exports_and_kept_by_to_dict():
    E = Polytope([[1, 0], [-1, 0]], [0, -1])  # x1 <= 0 and x1 >= 1
    for call in (lambda: to_cvxpy(E, cp.Variable(2)), lambda: to_casadi(E, casadi.SX.sym("x", 2)),
                 lambda: casadi_function(E), lambda: to_acados(E)):
        with pytest.raises(EmptySetError, match="empty"):
            call()
    assert from_json(to_json(E)).is_empty
    with pytest.raises(ArgumentTypeError):
        to_cvxpy([[1, 0]], cp.Variable(2))


# -- acados ---------------------------------------------------------------------------------------


def _acados_set(d, n, key="_e"):
    C, lg, ug = d["C" + key], d["lg" + key], d["ug" + key]
    A, b = [], []
    for c, lo, hi in zip(C, lg, ug):
        if hi < ACADOS_INFTY:
            A.append(c)
            b.append(hi)
        if lo > -ACADOS_INFTY:
            A.append(-c)
            b.append(-lo)
    return Polytope(np.array(A).reshape(-1, n), np.array(b))


@pytest.mark.parametrize("name", list(SETS))
def test_acados_dict_has_the_documented_shapes_and_describes_the_set(name):
    P = SETS[name]()
    for merge in (True, False):
        d = to_acados(P, merge_antiparallel=merge)
        assert set(d) == {"C_e", "lg_e", "ug_e"}
        ng = d["C_e"].shape[0]
        assert d["C_e"].shape == (ng, P.n) and d["lg_e"].shape == (ng,) and d["ug_e"].shape == (ng,)
        assert all(v.dtype == np.float64 for v in d.values())
        assert np.all(d["lg_e"] <= d["ug_e"])
        assert _acados_set(d, P.n).equals(P)
    stage = to_acados(P, terminal=False, nu=1)
    assert set(stage) == {"C", "D", "lg", "ug"} and stage["D"].shape == (stage["C"].shape[0], 1)
    assert not stage["D"].any()
    assert _acados_set(stage, P.n, key="").equals(P)


def test_acados_rows_box_sbar_and_support_bounds():
    d = to_acados(Polytope.box([-1, -2], [1, 2]))
    assert d["C_e"].shape == (2, 2)  # antiparallel facets merged into two-sided rows
    np.testing.assert_allclose(np.abs(d["C_e"]), np.eye(2))
    S = SETS["Sbar (SISO 4.4.1)"]()
    assert to_acados(S)["C_e"].shape == (3, 2)  # 6 facets, symmetric set: 3 two-sided rows
    assert to_acados(S, merge_antiparallel=False)["C_e"].shape == (6, 2)
    T = SETS["triangle"]()
    inf_rows = to_acados(T)
    assert np.all(inf_rows["lg_e"] == -ACADOS_INFTY)  # no parallel facets: one-sided rows
    sup = to_acados(T, lower="support")
    for c, lo in zip(sup["C_e"], sup["lg_e"]):
        assert lo == pytest.approx(-T.support(-c), abs=1e-9)  # min of c x over the triangle
    W = to_acados(SETS["halfplane wedge (unbounded)"](), lower="support")
    assert np.all(W["lg_e"] == -ACADOS_INFTY)  # unbounded below along both rows
    F = to_acados(SETS["flat segment"]())
    assert np.sum(F["lg_e"] == F["ug_e"]) == 1  # the equality row
    Z = to_acados(Polytope.full(3))
    assert Z["C_e"].shape == (0, 3) and Z["lg_e"].shape == (0,)
    with pytest.raises(DimensionError, match="nu"):
        to_acados(T, terminal=False)


def test_acados_margin_tightens_both_sides():
    d = to_acados(Polytope.box([-1, -1], [1, 1]), margin=0.1)
    np.testing.assert_allclose(np.sort(np.abs(d["lg_e"])), [0.9, 0.9])
    np.testing.assert_allclose(np.abs(d["ug_e"]), [0.9, 0.9])


# -- dict / JSON ----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(SETS))
def test_dict_and_json_round_trip(name, tmp_path):
    P = SETS[name]()
    d = to_dict(P)
    json.dumps(d)  # plain JSON types only
    Q = from_dict(d)
    M = P.minimal()
    np.testing.assert_array_equal(Q.A, M.A)  # bit for bit
    np.testing.assert_array_equal(Q.be, M.be)
    assert Q.equals(P)
    assert from_json(to_json(P, indent=1)).equals(P)
    assert from_dict(to_dict(P, minimal=False)).equals(P)
    path = tmp_path / "set.json"
    path.write_text(to_json(P))
    assert Polytope.load(path).equals(P)


def test_from_json_refuses_garbage():
    with pytest.raises(FormatError):
        from_json("{not json")
    with pytest.raises(FormatError):
        from_json('{"format": "something else"}')
    with pytest.raises(ArgumentTypeError):
        from_json({"format": "invsets.polytope"})


# -- missing optional packages --------------------------------------------------------------------


def test_missing_casadi_gives_the_install_command(monkeypatch):
    monkeypatch.setitem(sys.modules, "casadi", None)  # `import casadi` now raises ImportError
    with pytest.raises(OptionalDependencyError, match=r"pip install invsets\[casadi\]"):
        casadi_function(Polytope.box([0], [1]))
    with pytest.raises(ImportError):
        to_casadi(Polytope.box([0], [1]), None)


def test_missing_control_gives_the_install_command(monkeypatch):
    from invsets.interop import to_statespace

    monkeypatch.setitem(sys.modules, "control", None)
    with pytest.raises(OptionalDependencyError, match=r"pip install invsets\[control\]"):
        to_statespace(np.eye(2))
    monkeypatch.setitem(sys.modules, "casadi", None)
    with pytest.raises(OptionalDependencyError, match=r"pip install invsets\[casadi\]"):
        require("casadi", "f")
    with pytest.raises(ValueError, match="unknown optional package"):
        require("no_such_package_xyz", "f")  # only literal imports (the layering check reads them)


def test_importing_invsets_loads_neither_casadi_nor_control():
    import subprocess

    code = ("import sys, invsets, invsets.interop, rhsc_linear; "
            "print(sorted(m for m in ('casadi', 'control', 'acados_template') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_a_margin_that_empties_the_set_is_refused():
    B = Polytope.box([-1, -1], [1, 1])
    assert to_acados(B, margin=0.99)["ug_e"].tolist() == pytest.approx([0.01, 0.01])
    with pytest.raises(EmptySetError, match="margin"):
        to_cvxpy(B, cp.Variable(2), margin=1.5)
