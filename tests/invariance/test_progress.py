"""The ``progress=`` option of the iterative set functions (invsets.progress).

References from outside the code under test: the iteration counts of each call's own info record
(``iterations``, ``facets_per_iteration``), the thesis' SISO counts (𝒯 12 facets, 𝒮̄ 6), and
results computed without progress (a progress report must not change any number).
"""

import io

import numpy as np
import pytest

from invsets import (
    Polytope,
    max_control_invariant,
    max_positive_invariant,
    max_robust_positive_invariant,
    min_robust_invariant_outer,
    n_step_controllable_set,
)
from invsets.errors import ArgumentTypeError
from invsets.examples import siso
from invsets.progress import ProgressBar, ProgressInfo
from invsets.sliding.domains import invariant_sliding_domain, reduced_invariant_sliding_domain

A2 = np.array([[0.5, 1.0], [0.0, 0.5]])
BOX = Polytope.box([-1, -1], [1, 1])
DI_A, DI_B = np.array([[1.0, 1.0], [0.0, 1.0]]), np.array([[0.0], [1.0]])


def _same(P, Q):
    np.testing.assert_array_equal(P.A, Q.A)
    np.testing.assert_array_equal(P.b, Q.b)


def _check_reports(recs, task, iterations, history=None):
    steps, final = recs[:-1], recs[-1]
    assert all(isinstance(r, ProgressInfo) for r in recs)
    assert {r.task for r in recs} == {task}
    assert [r.iteration for r in steps] == list(range(1, len(steps) + 1))
    assert not any(r.done for r in steps) and final.done and final.reason
    assert final.iteration == iterations
    elapsed = [r.elapsed for r in recs]
    assert elapsed == sorted(elapsed) and elapsed[0] >= 0
    if history is not None:  # rows reported after each step = the info record's facet history
        assert [r.rows for r in steps] == list(history)
    with pytest.raises(AttributeError):  # immutable record
        final.iteration = 0


def test_mpi_siso_T_callable_reports_every_step_and_changes_nothing():
    ex = siso()
    recs = []
    T0, i0 = invariant_sliding_domain(ex.design, ex.X, ex.U, info=True, warn=False)
    T1, i1 = invariant_sliding_domain(ex.design, ex.X, ex.U, info=True, warn=False, progress=recs.append)
    _same(T0, T1)
    assert i0 == i1 and T1.n_facets == 12  # thesis 4.4.1: 𝒯 has 12 inequalities
    _check_reports(recs, "max_positive_invariant", i1.iterations, i1.facets_per_iteration)
    assert recs[-1].reason == i1.reason and recs[-1].rows == 12
    pend = [r.pending for r in recs[:-1]]
    assert pend[-1] == 0 and all(p >= 0 for p in pend)  # the pruned iteration stops with no candidate


def test_mpi_exact_contractive_reports_steps():
    ex = siso()
    recs = []
    S, inf = reduced_invariant_sliding_domain(ex.design, ex.X, ex.U, contraction=0.95, exact=True, info=True,
                                              progress=recs.append)
    _check_reports(recs, "max_positive_invariant", inf.iterations, inf.facets_per_iteration)
    assert recs[-1].reason == "finitely determined"


def test_silent_by_default_and_bar_on_stderr(capsys):
    max_positive_invariant(A2, BOX)
    max_control_invariant(DI_A, DI_B, Polytope.box([-5, -5], [5, 5]), Polytope.box([-1], [1]))
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""
    max_positive_invariant(A2, BOX, progress=True)
    out = capsys.readouterr()
    assert out.out == "" and "max_positive_invariant" in out.err and "finitely determined" in out.err


def test_text_line_without_tqdm():
    buf = io.StringIO()
    bar = ProgressBar("O_inf", file=buf, use_tqdm=False, min_interval=0.0)
    O, inf = max_positive_invariant(A2, BOX, info=True, progress=bar)
    text = buf.getvalue()
    assert text.endswith("\n") and text.count("\n") == 1  # rewritten in place, one final newline
    last = text.rstrip("\n").split("\r")[-1]
    assert last.startswith(f"O_inf: step {inf.iterations}, {O.n_facets} rows") and "finitely determined" in last
    max_positive_invariant(A2, BOX, progress=bar)  # the same object serves the next call
    assert buf.getvalue().count("\n") == 2


def test_tqdm_bar_to_a_stream():
    pytest.importorskip("tqdm")
    buf = io.StringIO()
    _, inf = max_positive_invariant(A2, BOX, info=True, progress=ProgressBar("O", file=buf, use_tqdm=True))
    assert f"O: {inf.iterations} steps" in buf.getvalue()


def test_n_step_and_control_invariant():
    U, X = Polytope.box([-1], [1]), Polytope.box([-5, -5], [5, 5])
    recs = []
    K0 = n_step_controllable_set(DI_A, DI_B, BOX, X, U, 3)
    K1 = n_step_controllable_set(DI_A, DI_B, BOX, X, U, 3, progress=recs.append)
    assert K0.equals(K1)
    _check_reports(recs, "n_step_controllable_set", 3)
    assert {r.total for r in recs} == {3}
    recs = []
    C0, c0 = max_control_invariant(DI_A, DI_B, X, U, info=True)
    C1, c1 = max_control_invariant(DI_A, DI_B, X, U, info=True, progress=recs.append)
    _same(C0, C1)
    assert c0 == c1
    _check_reports(recs, "max_control_invariant", c1.iterations)


def test_robust_sets():
    W = Polytope.box([-0.05, -0.05], [0.05, 0.05])
    recs = []
    O0, i0 = max_robust_positive_invariant(A2, BOX, W, info=True)
    O1, i1 = max_robust_positive_invariant(A2, BOX, W, info=True, progress=recs.append)
    _same(O0, O1)
    assert i0 == i1
    _check_reports(recs, "max_robust_positive_invariant", i1.iterations, i1.facets_per_iteration)
    recs = []
    F0, f0 = min_robust_invariant_outer(A2, W, info=True)
    F1, f1 = min_robust_invariant_outer(A2, W, info=True, progress=recs.append)
    assert F0.equals(F1) and f0 == f1
    _check_reports(recs, "min_robust_invariant_outer", f1.s)
    assert [r.rows for r in recs[:-1]] == list(range(1, f1.s + 1))  # terms of the partial sum


def test_exception_in_iteration_closes_bar_and_bad_progress_refused():
    buf = io.StringIO()

    def boom(info):
        raise KeyboardInterrupt  # a user's cancellation propagates

    with pytest.raises(KeyboardInterrupt):
        max_positive_invariant(A2, BOX, progress=boom)
    with pytest.raises(ArgumentTypeError, match="progress must be"):
        max_positive_invariant(A2, BOX, progress="yes")
    bar = ProgressBar(file=buf, use_tqdm=False)
    max_positive_invariant(A2, BOX, progress=bar)
    assert buf.getvalue().endswith("\n")


def test_sandwich_passes_progress_to_both_iterations():
    from invsets import mpi_sandwich

    ex = siso()
    recs = []
    sw = mpi_sandwich(ex.design.Abar_eq, ex.X, progress=recs.append, exact_inner=False)
    finals = [r for r in recs if r.done]
    assert len(finals) == 2  # outer (tolerance stop), then inner (λ-contractive, finitely determined)
    assert finals[0].iteration == sw.outer_info.iterations and finals[1].iteration == sw.inner_info.iterations
    assert finals[1].reason == "finitely determined"
