"""Tables 6.1/6.2 scorer against hand-computed statistics, the thesis' identities, the tuning
harness's determinism, and a short closed loop of both controllers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from applications.engine import scenario as S
from applications.engine import scoring, tuning
from invsets.errors import DimensionError, NonFiniteError, ParameterError


def test_statistics_by_hand():
    # e = [1, -2, 3]: mean |e| = 6/3 = 2; signed mean 2/3, deviations 1/3, -8/3, 7/3,
    # variance (1 + 64 + 49) / 9 / 3 = 114/27, std = sqrt(114/27) = 2.0548047; sum |e| = 6
    st = scoring.statistics([1.0, -2.0, 3.0], absolute=True)
    assert st.average == pytest.approx(2.0, rel=1e-15)
    assert st.std == pytest.approx(math.sqrt(114 / 27), rel=1e-14)
    assert st.std == pytest.approx(2.0548047, abs=1e-7)
    assert st.cumulative == 6.0 and st.samples == 3
    # solver rows are signed: [10, 20, 30, 40] -> mean 25, std sqrt(125) = 11.18034, sum 100
    st = scoring.statistics([10, 20, 30, 40], absolute=False)
    assert (st.average, st.cumulative) == (25.0, 100.0)
    assert st.std == pytest.approx(math.sqrt(125.0), rel=1e-14)
    with pytest.raises(DimensionError):
        scoring.statistics([], absolute=True)
    with pytest.raises(NonFiniteError):
        scoring.statistics([1.0, np.nan], absolute=True)


def test_thesis_tables_have_1876_samples():
    # [D] applications.md 2.3: cumulative / average = 1876 in every row (rounding of the printed
    # averages aside; the RHSC AFR average 0.0008 is truncated from 0.000857)
    for tab in (scoring.THESIS_6_1, scoring.THESIS_6_2):
        for key, (avg, _, cum) in tab.items():
            if key == ("air-fuel ratio", "RHSC"):
                assert cum / 1876 == pytest.approx(0.000857, rel=1e-3)
                continue
            # the printed average is rounded to its last digit: avg +- half a unit of it
            half = 0.5 * 10.0 ** -len(repr(avg).split(".")[1])
            assert cum / (avg + half) <= S.STEPS + 0.5 and cum / (avg - half) >= S.STEPS - 0.5, key
    assert S.STEPS * 0.016 == pytest.approx(30.0, abs=0.02)


def test_claim_ratios_of_the_thesis():
    t1 = {k: scoring.Stat(a, s, c, 1876) for k, (a, s, c) in scoring.THESIS_6_1.items()}
    t2 = {k: scoring.Stat(a, s, c, 1876) for k, (a, s, c) in scoring.THESIS_6_2.items()}
    rows = scoring.claims(t1, t2)
    ratios = [r[2] for r in rows]
    # applications.md 2.3: omega 0.266, AFR 0.0134, T_exh 0.611; iterations 1 - 0.32093,
    # CPU 1 - 0.33333 (from the rounded means)
    assert ratios[:3] == pytest.approx([143.46 / 538.57, 1.6074 / 120.32, 12583 / 20583])
    assert ratios[0] == pytest.approx(0.266, abs=1e-3)
    assert ratios[3] == pytest.approx(1 - 0.32093, abs=1e-5)
    assert ratios[4] == pytest.approx(1 - 0.33333, abs=1e-5)
    assert all(r[3] for r in rows)


def test_thesis_table_layout():
    t1 = {k: scoring.Stat(a, s, c, 1876) for k, (a, s, c) in scoring.THESIS_6_1.items()}
    t2 = {k: scoring.Stat(a, s, c, 1876) for k, (a, s, c) in scoring.THESIS_6_2.items()}
    text = scoring.format_tables(t1, t2)
    lines = text.splitlines()
    assert lines[0].startswith("Table 6.1") and any(s.startswith("Table 6.2") for s in lines)
    row = next(s for s in lines if s.startswith("engine speed") and "MPC" in s)
    assert row.split()[3:] == ["0.2871", "0.2871", "2.317", "2.317", "538.6", "538.6"]


@pytest.fixture(scope="module")
def short_runs():
    params = {"RHSC": tuning.HAND["RHSC"], "MPC": tuning.HAND["MPC"]}
    return S.run_both(params, steps=12, workers=1)


def test_short_closed_loops_keep_the_bounds(short_runs):
    for name, r in short_runs.items():
        vb, vr = r.bound_violations()
        assert vb <= 1e-9 and vr <= 1e-9, name
        assert r.steps == 12 and r.x.shape == (13, 4)
        # the errors the scorer uses, recomputed from the stored states
        e = r.errors()
        np.testing.assert_allclose(e["engine speed"], r.x[:-1, 1] - (125 + 25 * np.exp(-r.t / 4)))
        afr = 0.0254 * r.x[:-1, 0] * r.x[:-1, 1] * np.array(
            [S.M.eta_vol(a, w) for a, w in r.x[:-1, :2]]) / r.x[:-1, 2]
        np.testing.assert_allclose(e["air-fuel ratio"], afr - (14.7 + 0.8 * np.exp(-r.t / 5)))
        # the reference applied at step k: mdot_f^des = mdot_ao(x(k)) / AFR^des(t_k)
        np.testing.assert_allclose(r.r[:, 1], afr * r.x[:-1, 2] / (14.7 + 0.8 * np.exp(-r.t / 5)))
    t1 = scoring.table_6_1(short_runs)
    t2 = scoring.table_6_2(short_runs)
    for st in list(t1.values()) + list(t2.values()):
        assert st.cumulative == pytest.approx(st.samples * st.average, rel=1e-12)


def test_tuning_is_deterministic_for_a_seed():
    ref = {"engine speed": 100.0, "air-fuel ratio": 10.0, "exhaust temperature": 1000.0}
    a = tuning.tune("RHSC", seed=3, population=5, maxiter=0, steps=3, ref=ref)
    b = tuning.tune("RHSC", seed=3, population=5, maxiter=0, steps=3, ref=ref)
    assert a["evaluations"] == b["evaluations"] == 5
    assert [e["z"] for e in a["log"]] == [e["z"] for e in b["log"]]
    assert [e["J"] for e in a["log"]] == [e["J"] for e in b["log"]]
    assert a["params"] == b["params"]
    # the first candidate is the hand tuning, the others lie in the documented box
    assert a["log"][0]["z"] == pytest.approx([0.95, 0.0, 5.0, math.log10(0.05)])
    for e in a["log"]:
        assert all(lo <= z <= hi for z, (lo, hi) in zip(e["z"], tuning.BOUNDS["RHSC"]))


def test_actuator_projects_onto_bounds_and_rate_bounds():
    import dataclasses

    real = S.make_rhsc(0.9, [1.0, 1e5, 0.05]).step(list(S.X0), S.reference_window(0, S.X0),
                                                   u_prev=list(S.U_PREV))

    class Fake:
        n, m, p = 4, 3, 3
        output = staticmethod(S.M.h)

        def step(self, x, r=None, *, u_prev=None, previous=None):
            return dataclasses.replace(real, u=np.array([1.0, -1.0, 100.0]))

    act = S.Actuator(Fake())
    # by hand: u_ai = min(u_u 0.0063, 0.001 + 0.012) = 0.0063; u_fc = max(u_l 0, 0.001 - 0.04099)
    # = 0; Delta = min(40, 0 + 5) = 5 (rate bound active)
    res = act.step(S.X0, u_prev=[0.001, 0.001, 0.0])
    np.testing.assert_allclose(res.u, [0.0063, 0.0, 5.0], rtol=0, atol=1e-15)
    assert act.projections == [pytest.approx(95.0)]
    # the solver's own first input needs at most a projection of SLSQP's tolerance's size
    ok = S.Actuator(type("Ok", (Fake,), {"step": lambda self, x, r=None, **k: real})())
    out = ok.step(S.X0, u_prev=list(S.U_PREV))
    assert ok.projections[-1] <= 1e-5
    assert (out is real) == (ok.projections[-1] == 0.0)


def _fake_run(name, solve_times, u=None):
    steps = len(solve_times)
    z = np.zeros((steps, 3))
    return S.Run(name, np.zeros((steps + 1, 4)), z if u is None else u, z, z, np.ones(steps),
                 np.array(solve_times, dtype=float), ["ok"] * steps, np.zeros(steps, dtype=bool),
                 float(sum(solve_times)), {}, None)


def test_run_both_repeats_alone_in_alternating_order_with_per_step_medians(monkeypatch):
    calls = []
    times = {"MPC": [[3.0, 1.0], [2.0, 5.0], [1.0, 4.0]], "RHSC": [[9.0, 2.0], [1.0, 3.0], [2.0, 1.0]]}

    def fake(job, progress=None):
        name = job[0]
        k = sum(1 for c in calls if c == name)
        calls.append(name)
        return _fake_run(name, times[name][k])

    monkeypatch.setattr(S, "_run_one", fake)
    runs = S.run_both({"MPC": {}, "RHSC": {}}, steps=2, repeats=3)
    assert calls == ["MPC", "RHSC", "RHSC", "MPC", "MPC", "RHSC"]  # each alone, order alternating
    np.testing.assert_array_equal(runs["MPC"].solve_times, [2.0, 4.0])  # per-step medians
    np.testing.assert_array_equal(runs["RHSC"].solve_times, [2.0, 2.0])
    assert runs["MPC"].wall_time == 5.0 and runs["RHSC"].wall_time == 4.0  # medians of 4, 7, 5 and 11, 4, 3


def test_run_both_refuses_repetitions_that_differ(monkeypatch):
    n = {"k": 0}

    def fake(job, progress=None):
        n["k"] += 1
        return _fake_run(job[0], [1.0, 1.0], u=np.full((2, 3), float(n["k"])))

    monkeypatch.setattr(S, "_run_one", fake)
    with pytest.raises(RuntimeError, match="not deterministic"):
        S.run_both({"MPC": {}, "RHSC": {}}, steps=2, repeats=2)


@pytest.mark.parametrize("repeats", [0, -1])
def test_run_both_refuses_fewer_than_one_repetition(monkeypatch, repeats):
    monkeypatch.setattr(S, "_run_one", lambda job, progress=None: pytest.fail("no loop may run"))
    with pytest.raises(ParameterError, match="repeats must be at least 1"):
        S.run_both({"MPC": {}, "RHSC": {}}, steps=2, repeats=repeats)


def test_repeated_closed_loops_are_the_same_closed_loop(short_runs):
    params = {"RHSC": tuning.HAND["RHSC"], "MPC": tuning.HAND["MPC"]}
    again = S.run_both(params, steps=12, repeats=2)
    for name in ("MPC", "RHSC"):
        np.testing.assert_array_equal(again[name].u, short_runs[name].u)
        np.testing.assert_array_equal(again[name].iterations, short_runs[name].iterations)
