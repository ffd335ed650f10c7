"""The oscillator of section 3.5: equivalent control and dynamics against the model, the inner
approximation of 𝒳ᵉᵠ checked on a dense sample, and the inclusion chain of figure 3.5."""

from __future__ import annotations

import numpy as np
import pytest

from invsets import EmptySetError, Polytope, certify_invariance, inclusion_margin
from invsets.examples import oscillator, oscillator_sets
from invsets.sliding import convex_inner_approximation, sliding_surface_set


@pytest.fixture(scope="module")
def sets():
    return oscillator_sets()


def test_equivalent_control_zeroes_the_next_sliding_variable():
    osc = oscillator()
    rng = np.random.default_rng(2)
    print("seed 2")
    for x in rng.uniform(-1, 1, size=(50, 2)):
        u = osc.u_eq(x)
        x1 = osc.f(x, u)
        assert abs(osc.psi(x1)) < 1e-12  # (3.14): s_{k+1} = 0
        # (3.60): the closed loop under (3.59) is the affine map A_eq x + c_eq
        np.testing.assert_allclose(x1, osc.A_eq @ x + osc.c_eq, atol=1e-12)


def test_equivalent_dynamics_eigenvalues_are_zero_and_rho():
    osc = oscillator()
    np.testing.assert_allclose(sorted(np.linalg.eigvals(osc.A_eq).real), [0.0, osc.rho], atol=1e-12)


def test_inner_approximation_is_sound_on_a_dense_sample(sets):
    osc = oscillator()
    g = np.linspace(-1, 1, 301)
    pts = np.array([[a, b] for a in g for b in g])
    inside = sets["Xeq_inner"].contains(pts)
    assert all(osc.in_Xeq(p) for p in pts[inside])
    # and it is close: the exact area of 𝒳ᵉᵠ = {x in box : x2 <= (3.2 - 4 x1 + 3.2 x1 e^-x1) / 1.75}
    # by quadrature of the clipped curve (independent of the ray construction)
    from scipy.integrate import quad

    top = lambda t: min(1.0, (3.2 - 4 * t + 3.2 * t * np.exp(-t)) / 1.75)  # noqa: E731
    exact = quad(lambda t: max(0.0, top(t) + 1.0), -1, 1, limit=200, points=[-0.64])[0]
    assert 0.999 * exact < sets["Xeq_inner"].volume() <= exact


def test_inclusion_chain_of_figure_3_5(sets):
    chain = [sets["X"], sets["Xeq_inner"], sets["S"], sets["Sbar"]]
    for outer, inner in zip(chain, chain[1:]):
        assert inclusion_margin(inner, outer) >= -1e-12
        assert not outer.issubset(inner)
    assert sets["Sbar"].dim == 1
    osc = oscillator()
    assert sets["S"].contains(osc.equilibrium) and sets["Sbar"].contains(osc.equilibrium)


def test_S_is_invariant_for_the_nonlinear_closed_loop(sets):
    osc = oscillator()
    S = sets["S"]
    assert certify_invariance(S, osc.A_eq, osc.c_eq).max_violation <= 1e-12
    for v in S.vertices:
        x = v
        for _ in range(20):
            u = osc.u_eq(x)
            assert 0.0 - 1e-9 <= u <= 5.0 + 1e-9
            x = osc.f(x, u)
            assert S.contains(x, tol=1e-9)
    # 𝒮̄ lies on the sliding line Ψ = 0 (3.55)
    for v in sets["Sbar"].vertices:
        assert abs(osc.psi(v)) < 1e-9


def test_convex_inner_approximation_of_a_disc():
    disc = lambda x: float(x @ x) <= 1.0  # noqa: E731
    P = convex_inner_approximation(disc, Polytope.box([-2, -2], [2, 2]), [0.0, 0.0], n_directions=64)
    assert all(disc(v) for v in P.vertices)
    # inscribed 64-gon: area 32 sin(2π/64) (hand formula), within bisection accuracy
    assert abs(P.volume() - 32 * np.sin(2 * np.pi / 64)) < 1e-9
    with pytest.raises(EmptySetError):
        convex_inner_approximation(disc, Polytope.box([-2, -2], [2, 2]), [1.5, 0.0])


def test_sliding_surface_set_is_a_segment():
    S = Polytope.box([-1, -1], [1, 1])
    seg = sliding_surface_set(S, [1.0, 1.0], 0.0)
    assert seg.dim == 1 and seg.n_vertices == 2
    assert sorted(map(tuple, np.round(seg.vertices, 12))) == [(-1.0, 1.0), (1.0, -1.0)]
