"""𝒮̄ of the thesis' SISO example as the terminal set of a CasADi/IPOPT MPC (docs/tutorial_casadi_mpc.md).

Run from the repository root::

    .venv/bin/python docs/examples/casadi_mpc.py

It builds the plant as a python-control ``StateSpace``, computes the reduced invariant sliding
domain 𝒮̄ (4.16) with invsets, puts it into a ``casadi.Opti`` MPC as the terminal constraint
(:func:`invsets.interop.to_casadi`), runs the closed loop on the nominal plant and checks
recursive feasibility: every step solved, the terminal state inside 𝒮̄, the constraints met, and
the candidate of the feasibility proof (the shifted plan completed by ``u = K̄ x``, eq. 4.13)
feasible at every step.  :func:`run` returns the record; the script prints a summary.
"""

from __future__ import annotations

import warnings

import casadi
import control
import numpy as np

from invsets import Polytope, SlidingDesign, reduced_invariant_sliding_domain
from invsets.interop import to_casadi

A = np.array([[0.7, 0.5], [-0.8, 1.6]])  # (4.29)
B = np.array([[0.0], [0.7]])
C = np.array([[1.0, 0.0]])


def build(N: int = 5, rho: float = 0.6, Ts: float = 0.1, weight_u: float = 0.1):
    """The plant, 𝒮̄ and the Opti problem (built once; x0 and r are parameters)."""
    plant = control.ss(A, B, C, 0, Ts)
    design = SlidingDesign(plant, [[-rho, 1.0]])
    X, U = Polytope.box([-1, -1], [1, 1]), Polytope.box([-1], [1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the tolerance-stop note of 𝒮̄ (invariant up to ~1e-6)
        Sbar = reduced_invariant_sliding_domain(design, X, U)

    opti = casadi.Opti()
    x = opti.variable(2, N + 1)
    u = opti.variable(1, N)
    x0 = opti.parameter(2)
    r = opti.parameter(1)
    xs, us = design.N @ casadi.vertcat(r), design.M @ casadi.vertcat(r)  # steady state (4.18)
    opti.subject_to(x[:, 0] == x0)
    cost = 0
    for k in range(N):
        opti.subject_to(x[:, k + 1] == casadi.DM(A) @ x[:, k] + casadi.DM(B) @ u[:, k])
        opti.subject_to(to_casadi(X, x[:, k + 1]))
        opti.subject_to(to_casadi(U, u[:, k]))
        cost += casadi.sumsqr(casadi.DM(C) @ x[:, k] - r) + weight_u * casadi.sumsqr(u[:, k] - us)
    cost += casadi.sumsqr(x[:, N] - xs)
    opti.subject_to(to_casadi(Sbar, x[:, N]))  # the terminal constraint x_N ∈ 𝒮̄
    opti.minimize(cost)
    # bound_relax_factor 0: IPOPT would otherwise relax every bound by 1e-8 (|u| = 1 + 1e-8)
    opti.solver("ipopt", {"print_time": False},
                {"print_level": 0, "sb": "yes", "tol": 1e-10, "bound_relax_factor": 0.0})
    return dict(plant=plant, design=design, X=X, U=U, Sbar=Sbar, opti=opti, x=x, u=u, x0=x0, r=r, N=N)


def run(x_init=(0.5, -0.5), references=(0.5,) * 15 + (-0.5,) * 15, problem=None, **kw):
    """Closed loop on the nominal plant; returns the record of every step.

    ``problem`` is a :func:`build` result to reuse (else one is built with ``kw``).  A step
    whose problem IPOPT does not solve is recorded with its status and ends the loop.
    """
    p = build(**kw) if problem is None else problem
    opti, x, u, design, Sbar, X, U = (p[k] for k in ("opti", "x", "u", "design", "Sbar", "X", "U"))
    xk = np.array(x_init, dtype=float)
    rec = dict(x=[xk], u=[], status=[], terminal=[], candidate_ok=[], plans=[])
    prev = None
    for rk in references:
        if prev is not None:  # the candidate of the proof: shifted plan + u = K̄ x_N (4.13)
            Xp, Up = prev
            uN = design.Kbar @ Xp[:, -1]
            Xc = np.column_stack([Xp[:, 1:], A @ Xp[:, -1] + B @ uN])
            Uc = np.concatenate([Up[1:], uN])
            rec["candidate_ok"].append(bool(
                np.allclose(Xc[:, 0], xk) and X.contains(Xc[:, 1:].T).all()
                and U.contains(Uc[:, None]).all() and Sbar.contains(Xc[:, -1], tol=1e-5)))
        opti.set_value(p["x0"], xk)
        opti.set_value(p["r"], rk)
        try:
            sol = opti.solve()
            status = sol.stats()["return_status"]
            Xs, Us = np.asarray(sol.value(x)).reshape(2, -1), np.atleast_1d(sol.value(u)).ravel()
        except RuntimeError:  # IPOPT failed: a status, recorded, and the loop stops
            rec["status"].append(opti.stats()["return_status"])
            break
        rec["status"].append(status)
        rec["terminal"].append(Xs[:, -1])
        rec["plans"].append((Xs, Us))
        opti.set_initial(x, Xs)
        opti.set_initial(u, Us)
        prev = (Xs, Us)
        rec["u"].append(Us[0])
        xk = A @ xk + B[:, 0] * Us[0]  # the nominal plant
        rec["x"].append(xk)
    rec["x"] = np.array(rec["x"])
    rec["u"] = np.array(rec["u"])
    rec["terminal"] = np.array(rec["terminal"])
    rec["y"] = rec["x"][:, 0]
    rec["Sbar"], rec["design"], rec["X"], rec["U"] = Sbar, design, X, U
    return rec


def recursively_feasible(rec, steps: int) -> bool:
    """Every step solved, every terminal state in 𝒮̄, states in 𝒳 and inputs in 𝒰."""
    return (len(rec["status"]) == steps and all(s == "Solve_Succeeded" for s in rec["status"])
            and bool(rec["Sbar"].contains(rec["terminal"]).all())
            and bool(rec["X"].contains(rec["x"]).all()) and bool(rec["U"].contains(rec["u"][:, None]).all())
            and all(rec["candidate_ok"]))


def terminal_active(rec, atol: float = 1e-6) -> int:
    """How many steps ended with the terminal constraint active (some facet of 𝒮̄ tight)."""
    S = rec["Sbar"].minimal()
    return int(np.sum(np.max(rec["terminal"] @ S.A.T - S.b, axis=1) > -atol))


def main():
    p = build()
    S = p["Sbar"]
    print(f"𝒮̄: {S.n_facets} facets, {S.n_vertices} vertices")
    for r in (0.5, 1.2):
        refs = (r,) * 15 + (-r,) * 15
        rec = run(references=refs, problem=p)
        print(f"r = ±{r}: steps solved {sum(s == 'Solve_Succeeded' for s in rec['status'])}/{len(refs)}, "
              f"recursively feasible {recursively_feasible(rec, len(refs))}, terminal constraint active "
              f"at {terminal_active(rec)} steps, y(15) = {rec['y'][15]:.4f}, y(30) = {rec['y'][30]:.4f}")
    rec = run(x_init=(-0.9, 0.9), references=(0.5,), problem=p)
    print(f"from x0 = (-0.9, 0.9): IPOPT status {rec['status'][0]!r} (x0 is not 5-step controllable to 𝒮̄)")


if __name__ == "__main__":
    main()
