"""Explicit (4.23), (4.22), (2.27) (rhsc_linear/explicit.py) against the online controllers.

Independent routes: the online QP (DAQP active set on the condensed QP at tight tolerance, and
Clarabel's interior point on the sparse QP at 1e-11), closed loops of the online controller, a
C compiler for the exported evaluator.
"""

import ctypes
import shutil
import subprocess

import numpy as np
import pytest

from rhsc_linear import TrackingMPC, TrackingRHSC, simulate
from rhsc_linear.explicit import explicit


@pytest.fixture(scope="module")
def siso5(siso, siso_reduced):
    ctrl = TrackingRHSC(siso.design, siso.X, siso.U, 5, terminal_set=siso_reduced.terminal_set)
    return ctrl, explicit(ctrl)


def _states_of_S(S, k, rng):
    lo = np.array([-S.support(-e) for e in np.eye(S.n)])
    hi = np.array([S.support(e) for e in np.eye(S.n)])
    out = []
    while len(out) < k:
        x = rng.uniform(lo, hi)
        if S.contains(x):
            out.append(x)
    return out


def test_partition_complete_and_validated(siso5):
    ctrl, e = siso5
    assert e.status == "complete" and e.n_regions > 10
    rep = e.validate(1500, seed=2)
    assert rep["uncovered"] == 0 and rep["spurious"] == 0
    assert rep["feasible"] > 1000 and rep["max_abs_du"] < 1e-8


def test_fifty_closed_loops_equal_the_online_controller(siso, siso5, piecewise):
    """Done-when of issue 15: explicit (4.23), SISO, N = 5 gives the online controller's inputs
    (1e-8) along 50 closed loops from random states of 𝒮̄ with piecewise references."""
    ctrl, e = siso5
    online = ctrl.with_settings(backend="daqp", tol_feas=1e-10)
    r = piecewise((0.5, 8), (-0.5, 8), (0.0, 6), (1.5, 6))  # 1.5: not a feasible steady output
    rng = np.random.default_rng(50)
    worst = 0.0
    for x0 in _states_of_S(ctrl.terminal_set, 50, rng):
        a = simulate(online, (siso.A, siso.B), x0, r)
        b = simulate(e, (siso.A, siso.B), x0, r)
        assert a.all_optimal and b.all_optimal
        worst = max(worst, float(np.abs(a.u - b.u).max()), float(np.abs(a.x - b.x).max()))
    assert worst < 1e-8
    # and against Clarabel at tight tolerances on one loop (an interior-point route)
    tight = ctrl.with_settings(tol_gap_abs=1e-11, tol_gap_rel=1e-11, tol_feas=1e-11)
    x0 = _states_of_S(ctrl.terminal_set, 1, rng)[0]
    a = simulate(tight, (siso.A, siso.B), x0, r)
    b = simulate(e, (siso.A, siso.B), x0, r)
    np.testing.assert_allclose(b.u, a.u, atol=1e-8)


def test_step_result_matches_online(siso5):
    ctrl, e = siso5
    x, r = np.array([0.4, -0.2]), np.array([0.3])
    a, b = ctrl.with_settings(tol_gap_abs=1e-11, tol_gap_rel=1e-11, tol_feas=1e-11).step(x, r), e.step(x, r)
    assert b.optimal and b.solver_status.startswith("explicit region")
    for name in ("u", "x_pred", "u_pred", "y_pred", "s_pred", "r_tilde"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), atol=1e-8)
    assert b.cost == pytest.approx(a.cost, abs=1e-8)
    # outside Θ (a state outside 𝒳): the online controller answers, with its status
    far = e.step([9.9, -9.9], 0.0)
    assert far.solver_status == ctrl.step([9.9, -9.9], 0.0).solver_status


@pytest.mark.parametrize("kind", ["augmented", "mpc"])
def test_other_formulations(siso, siso_augmented, siso_mpc, kind):
    ctrl = (
        TrackingRHSC(siso.design, siso.X, siso.U, 3, "augmented",
                     terminal_set=siso_augmented.terminal_set)
        if kind == "augmented"
        else TrackingMPC(siso.A, siso.B, siso.C, siso.X, siso.U, 3, np.eye(2), np.eye(1), 100.0,
                         terminal_set=siso_mpc.terminal_set)
    )
    e = explicit(ctrl, time_limit=120)
    assert e.status == "complete"
    rep = e.validate(400, seed=3)
    assert rep["uncovered"] == 0 and rep["max_abs_du"] < 1e-7


def test_c_export_agrees(siso5, tmp_path):
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        pytest.skip("no C compiler (cc, gcc or clang) on PATH: the export cannot be compiled")
    ctrl, e = siso5
    h, c = e.export_c(tmp_path, "erhsc")
    lib = tmp_path / "liberhsc.so"
    subprocess.run([cc, "-O2", "-std=c99", "-Wall", "-Werror", "-shared", "-fPIC", "-o", str(lib),
                    str(c)], check=True, capture_output=True)
    so = ctypes.CDLL(str(lib))
    f = so.erhsc_evaluate
    f.restype = ctypes.c_int
    D = ctypes.POINTER(ctypes.c_double)
    f.argtypes = [D, D, D]
    rng = np.random.default_rng(9)
    n_in = 0
    for _ in range(2000):
        x, r = rng.uniform(-3, 3, 2), rng.uniform(-1.5, 1.5, 1)
        u = np.zeros(1)
        i = f(x.ctypes.data_as(D), r.ctypes.data_as(D), u.ctypes.data_as(D))
        th = e.parameter(x, r).copy()
        e._last = 10**9  # no shortcut: the same rule as the C code
        j = e.locate(th)
        assert i == j
        if i >= 0:
            n_in += 1
            assert abs(u[0] - (e._Ku[j] @ th + e._ku[j])[0]) <= 1e-12
    assert n_in > 200
    assert "ERHSC_NREGIONS" in h.read_text()


def test_plot_slice(siso5):
    import matplotlib

    matplotlib.use("Agg")
    ctrl, e = siso5
    ax = e.plot_slice()
    assert len(ax.patches) + len(ax.collections) > 5
    # the artists: one patch per region whose slice is full-dimensional, drawn on the axes
    import matplotlib.pyplot as plt

    _, ax2 = plt.subplots()
    arts = e.plot_slice(ax2, return_artists=True)
    assert len(arts) > 5 and set(arts) <= set(range(e.n_regions))
    assert all(a is not None and a.axes is ax2 for a in arts.values())
    # each patch is its region's slice: the centroid of its (convex) polygon, completed by the
    # fixed coordinates of the slice, is located in that region
    fixed = e.parameter(np.zeros(e.n), np.zeros(e.p)).copy()[2:]
    for i, patch in arts.items():
        xy = np.unique(np.asarray(patch.get_xy()), axis=0)
        assert e.locate(np.concatenate([xy.mean(axis=0), fixed])) == i
    plt.close("all")
    with pytest.raises(TypeError):
        explicit("not a controller")


def test_evaluate_survives_pickle_and_copy(siso5):
    """evaluate reads θ through views of one buffer [θ; 1]; a pickled or copied controller must
    rebuild them.  References: the original controller's evaluate and the online QP."""
    import copy
    import pickle

    ctrl, e = siso5
    # Clarabel at its default tolerances is up to ~3e-5 off the optimum on these states
    tight = ctrl.with_settings(tol_gap_abs=1e-11, tol_gap_rel=1e-11, tol_feas=1e-11)
    rng = np.random.default_rng(5)
    inside = 0
    for clone in (pickle.loads(pickle.dumps(e)), copy.deepcopy(e)):
        for _ in range(200):
            x, r = rng.uniform(-1, 1, 2), rng.uniform(-1.5, 1.5, 1)
            th = e.parameter(x, r).copy()
            j = e.solution.locate(th)
            if j >= 0:
                inside += 1
                np.testing.assert_allclose(clone.evaluate(x, r), e.evaluate(x, r), atol=1e-12)
                np.testing.assert_allclose(clone.evaluate(x, r), tight.step(x, r).u, atol=1e-7)
    assert inside > 200
