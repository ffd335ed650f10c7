"""``python -m invsets compute SYSTEM`` -- the sets of the thesis for a user's own system.

The system file is TOML (``.toml``) or JSON (``.json``) with these keys::

    A = [[0.7, 0.5], [-0.8, 1.6]]      # n x n
    B = [[0.0], [0.7]]                 # n x m
    C = [[1.0, 0.0]]                   # m x n (square system)
    alphas = [[-0.6, 1.0]]             # one Schur polynomial per output, ascending powers, last 1
    # or instead of alphas:  poles = [[0.6]]
    [X]                                # state constraints: a box ...
    lo = [-1.0, -1.0]
    hi = [1.0, 1.0]
    [U]                                # ... or a polytope given by A, b
    A = [[1.0], [-1.0]]
    b = [1.0, 1.0]
    [options]                          # all optional
    tol = 1e-6                         # a number >= 0
    contraction = 0.99                 # in (0, 1): also compute the λ-contractive sets (exactly certified)
    max_iter = 500                     # an integer >= 1

Outputs in the output directory: ``T.json``, ``S.json``, ``Sbar.json``, ``Xss.json``
(and ``T_contractive.json``, ``Sbar_contractive.json`` with ``contraction``), each
written by :meth:`invsets.Polytope.save`, a ``summary.txt`` with counts and
diagnostics, and ``sets.png`` (𝒮 and 𝒮̄ for n = 2 or 3).

Any error in the file -- a missing key, an option of the wrong type or outside its allowed
values, an unknown option, a system that violates the assumptions of chapter 4 -- is reported
by :func:`compute_from_file` as one line ``error: ...`` on standard error, with exit status 2.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from . import _validate as check
from .errors import FormatError, InvsetsError
from .geometry.polytope import Polytope

__all__ = ["compute_from_file", "load_system"]


def _polytope(spec, name, n=None):
    if not isinstance(spec, dict):
        raise FormatError(f"[{name}] must be a table with lo/hi or A/b")
    if "lo" in spec and "hi" in spec:
        return Polytope.box(spec["lo"], spec["hi"])
    if "A" in spec and "b" in spec:
        return Polytope(spec["A"], spec["b"])
    raise FormatError(f"[{name}] needs either lo and hi (a box) or A and b (A x <= b)")


#: The keys allowed under ``[options]``: their checks (``invsets._validate``) and hints.
OPTIONS = {
    "tol": (check.nonneg_float, {"hint": " (default 1e-6)"}),
    "contraction": (check.open_unit, {"hint": " (e.g. 0.99)"}),
    "max_iter": (check.positive_int, {}),
}


def _options(raw, path) -> dict:
    """The ``[options]`` table, each value checked (ParameterError) and unknown keys refused."""
    if not isinstance(raw, dict):
        raise FormatError(f"{path}: [options] must be a table (tol, contraction, max_iter), got {raw!r}")
    unknown = sorted(set(raw) - set(OPTIONS))
    if unknown:
        raise FormatError(
            f"{path}: unknown option(s) {', '.join(map(repr, unknown))} under [options]; "
            f"the known ones are {', '.join(OPTIONS)}"
        )
    out = {}
    for key, value in raw.items():
        fn, kw = OPTIONS[key]
        out[key] = fn(value, f"[options] {key}", func=str(path), **kw)
    return out


def load_system(path):
    """Read a system file; returns ``(design, X, U, options)``.

    ``options`` holds the entries of ``[options]`` that the file gives, checked: ``tol`` a
    number ``>= 0``, ``contraction`` a number in (0, 1), ``max_iter`` an integer ``>= 1``
    (:class:`~invsets.errors.ParameterError` otherwise; an unknown key is a
    :class:`~invsets.errors.FormatError`).
    """
    from .sliding.design import SlidingDesign

    path = Path(path)
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
        if path.suffix == ".toml":
            import tomllib

            data = tomllib.loads(text)
        else:
            data = json.loads(text)
    except Exception as exc:  # noqa: BLE001 - report any parse error as a format error
        raise FormatError(f"{path}: cannot parse ({exc})") from exc
    if not isinstance(data, dict):
        raise FormatError(f"{path}: the file must hold a table (a JSON object) of keys A, B, C, X, U, ...")
    for key in ("A", "B", "C", "X", "U"):
        if key not in data:
            raise FormatError(f"{path}: missing key {key!r} (see `python -m invsets compute --help`)")
    options = _options(data.get("options", {}), path)
    if "alphas" in data:
        design = SlidingDesign(data["A"], data["B"], data["C"], data["alphas"])
    elif "poles" in data:
        design = SlidingDesign.from_poles(data["A"], data["B"], data["C"], data["poles"])
    else:
        raise FormatError(f"{path}: give 'alphas' (Schur polynomial coefficients) or 'poles'")
    return design, _polytope(data["X"], "X"), _polytope(data["U"], "U"), options


def compute_from_file(system, out) -> int:
    """Compute and save the sets for the system file ``system`` into ``out``; returns an exit code."""
    import warnings

    from .invariance.certificate import certify_invariance
    from .invariance.mpi import FiniteDeterminationWarning
    from .sliding.domains import (
        invariant_sliding_domain,
        reduced_invariant_sliding_domain,
        sliding_domain_projection,
        steady_state_sets,
    )

    try:
        design, X, U, opts = load_system(system)
    except (InvsetsError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    tol = opts.get("tol", 1e-6)
    max_iter = opts.get("max_iter", 500)
    lam = opts.get("contraction")
    lines = [f"system: {system}", repr(design), f"G = {design.G.tolist()}", f"H = {design.H.tolist()}"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", FiniteDeterminationWarning)
        try:
            T, tinf = invariant_sliding_domain(design, X, U, tol=tol, max_iter=max_iter, info=True)
            Sb, sinf = reduced_invariant_sliding_domain(design, X, U, tol=tol, max_iter=max_iter, info=True)
            S = sliding_domain_projection(T, design)
            Xss = steady_state_sets(design, X, U).X
            if lam is not None:
                ex = design.exact()
                Tc = invariant_sliding_domain(design, X, U, contraction=lam, exact=True, max_iter=max_iter,
                                              warn=False)
                Sc = reduced_invariant_sliding_domain(design, X, U, contraction=lam, exact=True,
                                                      max_iter=max_iter, warn=False)
                cT = certify_invariance(Tc, np.array(ex.A_eq, dtype=object))
                cS = certify_invariance(Sc, np.array(ex.Abar_eq, dtype=object))
        except InvsetsError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = {"T": T, "S": S, "Sbar": Sb, "Xss": Xss}
    for name, P in results.items():
        P.save(out / f"{name}.json")
        lines.append(f"{name}: n={P.n} dim={P.dim} inequalities={P.n_facets} equalities={P.n_equalities}"
                     + (f" vertices={P.n_vertices}" if P.is_bounded else " (unbounded)"))
    lines.append(f"T: {tinf.reason} after {tinf.iterations} steps, last-step violation {tinf.max_violation:.2e}")
    lines.append(f"Sbar: {sinf.reason} after {sinf.iterations} steps, last-step violation {sinf.max_violation:.2e}")
    for w in caught:
        lines.append(f"warning: {w.message}")
    if lam is not None:
        Tc.save(out / "T_contractive.json")
        Sc.save(out / "Sbar_contractive.json")
        lines.append(f"T (λ={lam}): {Tc.n_facets} inequalities, exactly invariant: {cT.invariant}")
        lines.append(f"Sbar (λ={lam}): {Sc.n_facets} inequalities, exactly invariant: {cS.invariant}")
    (out / "summary.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
    if design.n in (2, 3):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(5.5, 5))
        ax = fig.add_subplot(projection="3d" if design.n == 3 else None)
        X.plot(ax, facecolor="#e0e0e0", alpha=0.3 if design.n == 3 else 1.0)
        S.plot(ax, facecolor="#35c7dc", alpha=0.5 if design.n == 3 else 1.0, label="S")
        Sb.plot(ax, facecolor="#1f4fbf", alpha=0.8, label="Sbar")
        ax.set_title("S = proj_x T (cyan) and Sbar (blue)")
        fig.savefig(out / "sets.png", dpi=120)
        plt.close(fig)
    print("\n".join(lines))
    print(f"wrote {', '.join(sorted(p.name for p in out.iterdir()))} to {out}/")
    return 0
