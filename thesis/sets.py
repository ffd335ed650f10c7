"""Rows of the main job's thesis-vs-computed table for the set computations (chapters 3-4).

:func:`thesis_rows` computes every set of sections 3.5, 4.4.1 and 4.4.2, compares
with the published numbers and writes figures 3.5, 4.1, 4.2 and 4.5 with the
figure modules :mod:`figures.fig_3_5`, :mod:`figures.fig_4_1`, :mod:`figures.fig_4_2`
and :mod:`figures.fig_4_5`.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from figures import fig_3_5, fig_4_1, fig_4_2, fig_4_5
from invsets.examples import mimo, oscillator, oscillator_sets, siso
from invsets.geometry.predicates import inclusion_margin
from invsets.invariance.certificate import certify_invariance, mpi_sandwich
from invsets.sliding.domains import (
    _exact_constraints,
    _exact_rows,
    invariant_sliding_domain,
    reduced_invariant_sliding_domain,
    sliding_domain_projection,
    steady_state_sets,
)

from .report import Row

__all__ = ["thesis_rows", "FIGURES"]

FIGURES = (fig_3_5, fig_4_1, fig_4_2, fig_4_5)  # each has make(outdir)
TOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7)


def _fmt(M) -> str:
    M = np.atleast_2d(np.round(np.asarray(M, dtype=float), 10)) + 0.0
    rows = ["[" + " ".join(f"{v:g}" for v in r) + "]" for r in M]
    return rows[0] if len(rows) == 1 else "[" + " ".join(rows) + "]"


def _chain(sets, names, tol=1e-5) -> tuple[str, bool]:
    """Check a strict inclusion chain.  Tolerance-stopped sets are accurate to about their
    stopping tolerance (1e-6), so inclusions are checked up to ``tol`` and the worst margin is shown."""
    margins = [inclusion_margin(inner, outer) for outer, inner in zip(sets, sets[1:])]
    ok = all(m >= -tol for m in margins)
    strict = all(inclusion_margin(outer, inner) < -tol for outer, inner in zip(sets, sets[1:]))
    worst = min(margins)
    txt = " ⊃ ".join(names) if ok and strict else "inclusion fails"
    return (f"{txt} (worst margin {worst:+.1e})" if worst < 0 else txt), ok and strict


def _xeq_area(osc) -> float:
    """Area of 𝒳ᵉᵠ by quadrature over x1 of the x2-interval length (u_eq is decreasing in x2)."""
    from scipy.integrate import quad
    from scipy.optimize import brentq

    def length(x1):
        lo, hi = -1.0, 1.0
        top = hi if osc.u_eq([x1, hi]) >= 0 else (
            lo if osc.u_eq([x1, lo]) < 0 else brentq(lambda t: osc.u_eq([x1, t]), lo, hi, xtol=1e-14))
        return max(0.0, top - lo)

    return quad(length, -1.0, 1.0, limit=200, epsabs=1e-10)[0]


def thesis_rows(figdir: Path | str | None = None) -> list[Row]:
    """Compute the thesis' sets, return the comparison rows and (if ``figdir``) write the figures."""
    rows: list[Row] = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # ---- 4.4.1 SISO
        ex = siso()
        d = ex.design
        rows.append(Row("4.4.1 G (4.34)", "[0.1 0.5]", _fmt(d.G), np.allclose(d.G, [[0.1, 0.5]])))
        rows.append(Row("4.4.1 H (4.34)", "0.4", _fmt(d.H), np.allclose(d.H, [[0.4]])))
        T = invariant_sliding_domain(d, ex.X, ex.U, warn=False)
        Sb = reduced_invariant_sliding_domain(d, ex.X, ex.U, warn=False)
        rows.append(Row("4.4.1 𝒯 ⊂ R^3: inequalities / vertices", "12 / 20",
                        f"{T.n_facets} / {T.n_vertices}", (T.n_facets, T.n_vertices) == (12, 20)))
        rows.append(Row("4.4.1 𝒮̄ ⊂ R^2: inequalities / vertices", "6 / 6",
                        f"{Sb.n_facets} / {Sb.n_vertices}", (Sb.n_facets, Sb.n_vertices) == (6, 6)))
        counts = set()
        for tol in TOLS:
            Tt = invariant_sliding_domain(d, ex.X, ex.U, tol=tol, warn=False)
            St = reduced_invariant_sliding_domain(d, ex.X, ex.U, tol=tol, warn=False)
            counts.add((Tt.n_facets, Tt.n_vertices, St.n_facets, St.n_vertices))
        rows.append(Row("4.4.1 counts for tol = 1e-3 … 1e-7", "12/20, 6/6",
                        ", ".join(f"{a}/{b}, {c}/{e}" for a, b, c, e in sorted(counts)),
                        counts == {(12, 20, 6, 6)}))
        S = sliding_domain_projection(T, d)
        txt, ok = _chain([ex.X, S, Sb], ["𝒳", "𝒮", "𝒮̄"])
        rows.append(Row("4.4.1 inclusions (fig. 4.2)", "𝒳 ⊃ 𝒮 ⊃ 𝒮̄", txt, ok))
        # exact certificates: tolerance set vs λ-contractive exact set
        c_tol = certify_invariance(T, d.A_eq)
        rows.append(Row("4.4.1 𝒯 (tol 1e-6) invariant, float worst violation", "(not in thesis)",
                        f"{c_tol.max_violation:.1e}", c_tol.max_violation < 1e-5))
        exd = d.exact()
        T99 = invariant_sliding_domain(d, ex.X, ex.U, contraction=0.99, exact=True, warn=False)
        c99 = certify_invariance(T99, np.array(exd.A_eq, dtype=object))
        rows.append(Row("4.4.1 𝒯 with λ = 0.99 (exact): certified invariant", "(not in thesis)",
                        f"{c99.invariant}, {T99.n_facets} ineq.", c99.invariant))
        Fx, fx = _exact_rows(ex.X)
        Fu, fu = _exact_rows(ex.U)
        Xeq = ex.X & ex.U.preimage(d.Kbar)
        sw = mpi_sandwich(np.array(exd.Abar_eq, dtype=object), Xeq, contraction=0.99,
                          constraints_exact=_exact_constraints(Fx, fx, Fu, fu, exd.Kbar))
        rows.append(Row("4.4.1 𝒮̄ sandwich: exact inner (λ=0.99) vs outer, Hausdorff", "(not in thesis)",
                        f"{sw.hausdorff:.3g}, inner certified {sw.inner_certificate.invariant}",
                        sw.inner_certificate.invariant and sw.inner.issubset(sw.outer)))
        # ---- 4.4.2 MIMO
        ex = mimo()
        d = ex.design
        rows.append(Row("4.4.2 G (4.41)", "[[-0.3 1 0] [0 0 1]]", _fmt(d.G),
                        np.allclose(d.G, [[-0.3, 1, 0], [0, 0, 1]])))
        rows.append(Row("4.4.2 H (4.41)", "[[0.7 0] [0 1]]", _fmt(d.H), np.allclose(d.H, np.diag([0.7, 1]))))
        T = invariant_sliding_domain(d, ex.X, ex.U, warn=False)
        Sb = reduced_invariant_sliding_domain(d, ex.X, ex.U, warn=False)
        rows.append(Row("4.4.2 𝒮̄ constraints", "8", str(Sb.n_facets), Sb.n_facets == 8))
        rows.append(Row("4.4.2 𝒯 constraints", "16", str(T.n_facets), T.n_facets == 16))
        counts = set()
        for tol in TOLS:
            counts.add((invariant_sliding_domain(d, ex.X, ex.U, tol=tol, warn=False).n_facets,
                        reduced_invariant_sliding_domain(d, ex.X, ex.U, tol=tol, warn=False).n_facets))
        rows.append(Row("4.4.2 counts for tol = 1e-3 … 1e-7", "16, 8",
                        ", ".join(f"{a}, {b}" for a, b in sorted(counts)), counts == {(16, 8)}))
        S = sliding_domain_projection(T, d)
        Xss = steady_state_sets(d, ex.X, ex.U).X
        txt, ok = _chain([ex.X, S, Sb, Xss], ["𝒳", "𝒮", "𝒮̄", "𝒳ˢˢ"])
        rows.append(Row("4.4.2 inclusions (fig. 4.5)", "𝒳 ⊃ 𝒮 ⊃ 𝒮̄ ⊃ 𝒳ˢˢ", txt, ok))
        # ---- 3.5 oscillator
        osc = oscillator()
        sets = oscillator_sets()
        grid = np.linspace(-1, 1, 201)
        pts = np.array([[a, b] for a in grid for b in grid])
        inner = sets["Xeq_inner"].contains(pts)
        sound = all(osc.in_Xeq(p) for p in pts[inner])
        exact_area = _xeq_area(osc)
        rows.append(Row("3.5 inner polytope of 𝒳ᵉᵠ ⊆ 𝒳ᵉᵠ (201² grid)", "—",
                        f"{'sound' if sound else 'UNSOUND'}, area {sets['Xeq_inner'].volume():.4f} of exact "
                        f"{exact_area:.4f}", sound and sets["Xeq_inner"].volume() <= exact_area))
        txt, ok = _chain([sets["X"], sets["Xeq_inner"], sets["S"], sets["Sbar"]], ["𝒳", "𝒳ᵉᵠ", "𝒮", "𝒮̄"])
        rows.append(Row("3.5 inclusions (fig. 3.5)", "𝒳 ⊃ 𝒳ᵉᵠ ⊃ 𝒮 ⊃ 𝒮̄", txt, ok))
        c_osc = certify_invariance(sets["S"], osc.A_eq, osc.c_eq)
        rows.append(Row("3.5 𝒮 invariant under (3.60), float worst violation", "(not in thesis)",
                        f"{c_osc.max_violation:.1e}", c_osc.max_violation <= 1e-9))
    if figdir is not None:
        figdir = Path(figdir)
        for fig in FIGURES:
            fig.make(figdir)
    return rows
