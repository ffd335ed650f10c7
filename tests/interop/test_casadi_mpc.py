"""The tutorial's CasADi/IPOPT MPC with 𝒮̄ as terminal set (docs/examples/casadi_mpc.py).

Checked from outside the script: recursive feasibility over two closed loops (every step solved
by IPOPT, terminal states in 𝒮̄, states in 𝒳, inputs in 𝒰, the proof's candidate feasible), the
feasible set of the MPC against invsets' 5-step controllable set K_5(𝒮̄) (the MPC's constraints
say exactly x0 ∈ K_5(𝒮̄)), and the first input against the same QP solved by Clarabel through
the cvxpy export.
"""

from __future__ import annotations

import importlib.util
import warnings
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("casadi")
pytest.importorskip("control")

import cvxpy as cp  # noqa: E402

from invsets import n_step_controllable_set  # noqa: E402
from invsets.interop import to_cvxpy  # noqa: E402

SCRIPT = Path(__file__).resolve().parents[2] / "docs" / "examples" / "casadi_mpc.py"


@pytest.fixture(scope="module")
def mod():
    spec = importlib.util.spec_from_file_location("casadi_mpc_example", SCRIPT)
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


@pytest.fixture(scope="module")
def problem(mod):
    return mod.build()


@pytest.mark.parametrize("r", [0.5, 1.2])
def test_closed_loop_is_recursively_feasible(mod, problem, r):
    refs = (r,) * 15 + (-r,) * 15
    rec = mod.run(references=refs, problem=problem)
    assert rec["status"] == ["Solve_Succeeded"] * 30
    S = problem["Sbar"]
    assert S.contains(rec["terminal"]).all()
    assert problem["X"].contains(rec["x"]).all() and problem["U"].contains(rec["u"][:, None]).all()
    assert len(rec["candidate_ok"]) == 29 and all(rec["candidate_ok"])
    assert mod.recursively_feasible(rec, 30)
    if r == 0.5:  # a reachable reference: y settles at it (N r = [r, 0.6 r] is in 𝒮̄)
        assert rec["y"][15] == pytest.approx(0.5, abs=1e-3)
        assert rec["y"][30] == pytest.approx(-0.5, abs=1e-3)
    else:  # beyond 𝒳: the output goes to the bound, with the terminal constraint active throughout
        assert mod.terminal_active(rec) == 30
        assert rec["y"][15] == pytest.approx(1.0, abs=1e-4)


def test_feasible_set_of_the_mpc_is_the_5_step_controllable_set(mod, problem):
    d = problem["design"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        K5 = n_step_controllable_set(d.A, d.B, problem["Sbar"], problem["X"], problem["U"], 5)
    rng = np.random.default_rng(7)
    print("seed 7")
    pts = rng.uniform(-1, 1, size=(12, 2))
    pts = np.vstack([pts, [[-0.9, 0.9], [0.9, 0.8], [0.5, -0.5]]])
    inside = K5.contains(pts)
    margin = np.max(pts @ K5.minimal().A.T - K5.minimal().b, axis=1)
    keep = np.abs(margin) > 1e-3  # skip points too near the boundary for a solver verdict
    assert inside[keep].any() and (~inside[keep]).any()
    for p, want in zip(pts[keep], inside[keep]):
        rec = mod.run(x_init=p, references=(0.5,), problem=problem)
        assert (rec["status"][0] == "Solve_Succeeded") == bool(want), (p, rec["status"])


def test_first_input_matches_the_cvxpy_route(mod, problem):
    x0, r, N, wu = np.array([0.5, -0.5]), 0.5, problem["N"], 0.1
    rec = mod.run(x_init=x0, references=(r,), problem=problem)
    d = problem["design"]
    A, B, C = (np.asarray(M) for M in (d.A, d.B, d.C))
    xs, us = (d.N @ [r]), (d.M @ [r])
    x, u = cp.Variable((2, N + 1)), cp.Variable((1, N))
    x0p = cp.Parameter(2, value=x0)  # the exported constraints keep the problem DPP
    cons = [x[:, 0] == x0p]
    cost = 0
    for k in range(N):
        cons += [x[:, k + 1] == A @ x[:, k] + B @ u[:, k]]
        cons += to_cvxpy(problem["X"], x[:, k + 1]) + to_cvxpy(problem["U"], u[:, k])
        cost += cp.sum_squares(C @ x[:, k] - r) + wu * cp.sum_squares(u[:, k] - us)
    cost += cp.sum_squares(x[:, N] - xs)
    cons += to_cvxpy(problem["Sbar"], x[:, N])
    prob = cp.Problem(cp.Minimize(cost), cons)
    assert prob.is_dpp()
    prob.solve(solver=cp.CLARABEL)
    assert prob.status == "optimal"
    assert rec["u"][0] == pytest.approx(float(u.value[0, 0]), abs=1e-6)
