"""QP assembly and the persistent Clarabel solver (rhsc_linear/qp.py) on hand-solved problems."""

import numpy as np
import pytest

from rhsc_linear import SolverSettings
from rhsc_linear.qp import ClarabelQP, QPAssembler


def _projection_qp():
    # min (z1 - 1)^2 + (z2 - p)^2  s.t.  z1 + z2 <= 1,  z1 - z2 == q   (parameters p, q)
    qa = QPAssembler([("a", 1), ("b", 1)], 2)
    qa.add_squares([("a", [[1.0]])], e=[1.0])
    qa.add_squares([("b", [[1.0]])], E=[[1.0, 0.0]])
    qa.add_rows("ineq", [("a", [[1.0]]), ("b", [[1.0]])], e=[1.0])
    qa.add_rows("eq", [("a", [[1.0]]), ("b", [[-1.0]])], E=[[0.0, 1.0]])
    return qa.build()


def test_assembled_data():
    qp = _projection_qp()
    assert (qp.n_eq, qp.n_ineq) == (1, 1)
    assert qp.P.toarray().tolist() == [[2.0, 0.0], [0.0, 2.0]]  # ½ zᵀPz = z1² + z2²
    assert qp.q([3.0, 0.0]).tolist() == [-2.0, -6.0]  # -2 * (1, p)
    assert qp.A.toarray().tolist() == [[1.0, -1.0], [1.0, 1.0]]  # equality row first
    assert qp.b([3.0, 0.5]).tolist() == [0.5, 1.0]
    assert qp.size.variables == 2 and qp.size.constraints == 2


@pytest.mark.parametrize(
    "p, q, expected",
    [
        # hand solutions (KKT): z1 - z2 = q; if the unconstrained point (with the equality) has z1 +
        # z2 > 1,
        # the inequality is active.
        (1.0, 0.0, (0.5, 0.5)),  # (1, 1) projected on the line z1 = z2 with z1 + z2 <= 1
        (-1.0, 0.0, (0.0, 0.0)),  # min (z-1)^2 + (z+1)^2 on z1 = z2 = z: z = 0, z1 + z2 = 0 <= 1
        (-1.0, 2.0, (1.0, -1.0)),  # the unconstrained minimiser (1, -1) satisfies both
    ],
)
def test_persistent_solver_updates_q_and_b(p, q, expected):
    solver = ClarabelQP(_projection_qp(), SolverSettings())
    for _ in range(2):  # repeated solves with updated data give the same answer
        z, status, iters, stime, wall = solver.solve(np.array([p, q]))
        assert status == "Solved"
        np.testing.assert_allclose(z, expected, atol=1e-7)
        assert iters >= 1 and stime > 0 and wall > 0


def test_max_iter_one_does_not_solve():
    z, status, iters, *_ = ClarabelQP(_projection_qp(), SolverSettings(max_iter=1)).solve(
        np.array([1.0, 0.0])
    )
    assert (z, status, iters) == (None, "MaxIterations", 1)


def test_infeasible_is_a_status():
    qa = QPAssembler([("a", 1)], 1)
    qa.add_squares([("a", [[1.0]])])
    qa.add_rows("ineq", [("a", [[1.0]])], e=[-1.0])  # a <= -1
    qa.add_rows("ineq", [("a", [[-1.0]])], e=[-1.0])  # a >= 1
    z, status, *_ = ClarabelQP(qa.build(), SolverSettings()).solve(np.zeros(1))
    assert z is None and status == "PrimalInfeasible"
