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

_COUNT_VERTICES_UP_TO = 4  # summary lines count vertices of sets up to this dimension (higher: thousands)


def _numbers(value, where):
    """``value`` (a number or nested lists of numbers) as a float array; strings and booleans,
    which numpy would convert, are refused."""
    def ok(v):
        if isinstance(v, list):
            return all(ok(w) for w in v)
        return isinstance(v, (int, float)) and not isinstance(v, bool)

    if not ok(value):
        raise FormatError(f"{where} must hold numbers only (lists of lists for matrices), got {value!r}")
    try:
        return np.asarray(value, dtype=float)
    except ValueError as exc:  # ragged lists
        raise FormatError(f"{where}: {exc}") from None


def _polytope(spec, name, n=None):
    if not isinstance(spec, dict):
        raise FormatError(f"[{name}] must be a table with lo/hi or A/b")
    keys = set(spec)
    if keys == {"lo", "hi"}:
        return Polytope.box(_numbers(spec["lo"], f"[{name}] lo"), _numbers(spec["hi"], f"[{name}] hi"))
    if keys == {"A", "b"}:
        return Polytope(_numbers(spec["A"], f"[{name}] A"), _numbers(spec["b"], f"[{name}] b"))
    raise FormatError(f"[{name}] needs exactly lo and hi (a box) or exactly A and b (A x <= b); "
                      f"got the keys {sorted(keys)}")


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


def _alist(value, where):
    """``alphas`` or ``poles``: a list of lists of numbers (a flat list for one output)."""
    if not isinstance(value, list) or not value:
        raise FormatError(f"{where} must be a list of lists of numbers (one list per output), got {value!r}")
    _numbers(value, where)
    return value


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
        if path.suffix.lower() == ".toml":
            import tomllib

            data = tomllib.loads(text)
        elif path.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            raise ValueError(f"unknown file type {path.suffix!r}: name the file *.toml or *.json")
    except Exception as exc:  # noqa: BLE001 - report any parse error as a format error
        raise FormatError(f"{path}: cannot parse ({exc})") from exc
    if not isinstance(data, dict):
        raise FormatError(f"{path}: the file must hold a table (a JSON object) of keys A, B, C, X, U, ...")
    unknown = sorted(set(data) - {"A", "B", "C", "alphas", "poles", "X", "U", "options"})
    if unknown:
        raise FormatError(f"{path}: unknown key(s) {', '.join(map(repr, unknown))}; the keys are A, B, C, "
                          "alphas or poles, X, U and the table [options] (options go under [options])")
    if "alphas" in data and "poles" in data:
        raise FormatError(f"{path}: give either 'alphas' or 'poles', not both")
    for key in ("A", "B", "C", "X", "U"):
        if key not in data:
            raise FormatError(f"{path}: missing key {key!r} (see `python -m invsets compute --help`)")
    options = _options(data.get("options", {}), path)
    try:
        A, B, C = (_numbers(data[k], k) for k in ("A", "B", "C"))
        X, U = _polytope(data["X"], "X"), _polytope(data["U"], "U")
        if "alphas" in data:
            alphas = _alist(data["alphas"], "alphas")
        elif "poles" in data:
            poles = _alist(data["poles"], "poles")
        else:
            raise FormatError("give 'alphas' (Schur polynomial coefficients) or 'poles'")
    except FormatError as exc:
        raise FormatError(f"{path}: {exc}") from None
    if "alphas" in data:
        design = SlidingDesign(A, B, C, alphas)
    else:
        design = SlidingDesign.from_poles(A, B, C, poles)
    return design, X, U, options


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
    except (ValueError, TypeError) as exc:  # a value that slipped past the checks above
        print(f"error: {system}: {exc}", file=sys.stderr)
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
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"error: cannot create the output directory {out}: {exc}", file=sys.stderr)
        return 2
    written = []
    results = {"T": T, "S": S, "Sbar": Sb, "Xss": Xss}
    for name, P in results.items():
        P.save(out / f"{name}.json")
        written.append(f"{name}.json")
        if not P.is_bounded:
            verts = " (unbounded)"
        elif P.dim <= _COUNT_VERTICES_UP_TO:
            verts = f" vertices={P.n_vertices}"
        else:  # thousands of vertices from 5-D on: not worth an enumeration for a summary line
            verts = f" (vertices not counted above {_COUNT_VERTICES_UP_TO} dimensions)"
        lines.append(f"{name}: n={P.n} dim={P.dim} inequalities={P.n_facets} equalities={P.n_equalities}"
                     + verts)
    lines.append(f"T: {tinf.reason} after {tinf.iterations} steps, last-step violation {tinf.max_violation:.2e}")
    lines.append(f"Sbar: {sinf.reason} after {sinf.iterations} steps, last-step violation {sinf.max_violation:.2e}")
    for w in caught:
        lines.append(f"warning: {w.message}")
    if lam is not None:
        Tc.save(out / "T_contractive.json")
        Sc.save(out / "Sbar_contractive.json")
        written += ["T_contractive.json", "Sbar_contractive.json"]
        lines.append(f"T (λ={lam}): {Tc.n_facets} inequalities, exactly invariant: {cT.invariant}")
        lines.append(f"Sbar (λ={lam}): {Sc.n_facets} inequalities, exactly invariant: {cS.invariant}")
    (out / "summary.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
    written.append("summary.txt")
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
        written.append("sets.png")
    print("\n".join(lines))
    print(f"wrote {', '.join(sorted(written))} to {out}/")
    return 0
