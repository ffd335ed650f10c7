"""``python -m invsets compute SYSTEM`` -- the sets of the thesis for a user's own system.

The system file is TOML (``.toml``) or JSON (``.json``) with these keys::

    A = [[0.7, 0.5], [-0.8, 1.6]]      # n x n
    B = [[0.0], [0.7]]                 # n x m
    C = [[1.0, 0.0]]                   # m x n (square system)
    alphas = [[-0.6, 1.0]]             # one Schur polynomial per output, ascending powers, last 1
    # or instead of alphas:  poles = [[0.6]]
    # MIMO: one list per output, of its own length (d_i coefficients, d_i - 1 poles), e.g.
    #   alphas = [[-0.3, 1.0], [1.0]]  or  poles = [[0.3], []]   (docs/examples/mimo.toml)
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
    """``alphas`` or ``poles``: a list of lists of numbers, one list per output, each of its own
    length (ragged for MIMO systems whose outputs have different relative degrees, e.g.
    ``[[-0.3, 1.0], [1.0]]``; an empty list of poles for relative degree one); a flat list of
    numbers stands for one output.  Returns a list of lists of floats."""
    if not isinstance(value, list) or not value:
        raise FormatError(f"{where} must be a list of lists of numbers (one list per output), got {value!r}")
    if not any(isinstance(v, list) for v in value):  # flat: one output
        value = [value]
    out = []
    for i, v in enumerate(value):
        if not isinstance(v, list):
            raise FormatError(f"{where} must be a list of lists of numbers (one list per output); "
                              f"entry {i} is {v!r}, not a list")
        row = _numbers(v, f"{where}[{i}]")
        if row.ndim != 1:
            raise FormatError(f"{where}[{i}] must be a flat list of numbers, got {v!r}")
        out.append(row.tolist())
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


#: Colours and legend labels of ``sets.png`` (mathtext: the default fonts lack script capitals).
_STYLE = (
    ("X", "#e0e0e0", r"$\mathcal{X}$: state constraints"),
    ("S", "#35c7dc", r"$\mathcal{S} = \mathrm{proj}_x\,\mathcal{T}$ (4.11)"),
    ("Sbar", "#1f4fbf", r"$\bar{\mathcal{S}}$ (4.16)"),
    ("Xss", "#d62728", r"$\mathcal{X}^{ss}$: steady states (4.17)"),
)


def _figure(path, X, S, Sb, Xss) -> None:
    """``sets.png``: 𝒳 ⊃ 𝒮 ⊃ 𝒮̄ ⊃ 𝒳ˢˢ in the state space (n = 2 or 3), with axis labels and a legend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    n = X.n
    three = n == 3
    fig = plt.figure(figsize=(6.4, 5.6) if three else (6.0, 5.0))
    # 3-D: draw in the order given (X, S, Sbar, Xss last and on top) rather than by matplotlib's
    # depth sort, which buries the flat 𝒳ˢˢ inside 𝒮̄
    ax = fig.add_subplot(projection="3d", computed_zorder=False) if three else fig.add_subplot()
    sets = {"X": X, "S": S, "Sbar": Sb, "Xss": Xss}
    alpha = {"X": 0.1, "S": 0.25, "Sbar": 0.6, "Xss": 0.9} if three else dict.fromkeys(sets, 1.0)
    handles = []
    for name, colour, label in _STYLE:
        P = sets[name]
        if P.is_empty:
            continue
        if name == "Xss" and P.dim < 2:  # a point or a segment: drawn as a thick red line/marker
            P.plot(ax, facecolor=colour, edgecolor=colour, linewidth=2.5, zorder=5)
            handles.append(Line2D([], [], color=colour, linewidth=2.5, marker="o" if P.dim == 0 else None,
                                  label=label))
        else:
            P.plot(ax, facecolor=colour, alpha=alpha[name], edgecolor="black", linewidth=0.6)
            handles.append(Patch(facecolor=colour, edgecolor="black", linewidth=0.6, alpha=alpha[name],
                                 label=label))
    ax.set_xlabel("$x_1$")
    ax.set_ylabel("$x_2$")
    if three:
        from matplotlib.ticker import MaxNLocator

        ax.set_zlabel("$x_3$")
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(5))
    else:
        ax.set_aspect("equal", adjustable="box")
        ax.grid(True, linewidth=0.3, alpha=0.5)
    ax.set_title(r"Sliding domains: $\mathcal{X} \supset \mathcal{S} \supset \bar{\mathcal{S}}"
                 r" \supset \mathcal{X}^{ss}$")
    # below the axes, so that it never covers a corner of a set
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=9, frameon=False)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _blocked_output(out: Path) -> str | None:
    """Why ``out`` cannot become the output directory (a file on the path, no write permission),
    or None; checked without creating anything."""
    import os

    p = out
    while not p.exists():
        if p.parent == p:
            return None
        p = p.parent
    if not p.is_dir():
        return f"{p} is a file" if p == out else f"{p} is a file, not a directory"
    if p != out and not os.access(p, os.W_OK | os.X_OK):
        return f"no permission to create directories in {p}"
    return None


def compute_from_file(system, out, progress: bool = False) -> int:
    """Compute and save the sets for the system file ``system`` into ``out``; returns an exit code.

    ``progress=True`` shows a progress line per set on standard error
    (:class:`invsets.progress.ProgressBar`; ``python -m invsets compute`` does unless
    ``--quiet``).  The printout and the files do not depend on it.
    """
    import warnings

    from .progress import ProgressBar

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
    out = Path(out)
    blocked = _blocked_output(out)
    if blocked:  # before the computation: no work (and no progress lines) for a run that cannot save
        print(f"error: cannot create the output directory {out}: {blocked}", file=sys.stderr)
        return 2
    tol = opts.get("tol", 1e-6)
    max_iter = opts.get("max_iter", 500)
    lam = opts.get("contraction")
    lines = [f"system: {system}", repr(design), f"G = {design.G.tolist()}", f"H = {design.H.tolist()}"]

    def bar(label):
        return ProgressBar(label) if progress else None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", FiniteDeterminationWarning)
        try:
            T, tinf = invariant_sliding_domain(design, X, U, tol=tol, max_iter=max_iter, info=True,
                                               progress=bar("T (4.11)"))
            Sb, sinf = reduced_invariant_sliding_domain(design, X, U, tol=tol, max_iter=max_iter, info=True,
                                                        progress=bar("Sbar (4.16)"))
            S = sliding_domain_projection(T, design)
            Xss = steady_state_sets(design, X, U).X
            if lam is not None:
                ex = design.exact()
                Tc = invariant_sliding_domain(design, X, U, contraction=lam, exact=True, max_iter=max_iter,
                                              warn=False, progress=bar(f"T, λ={lam} (exact)"))
                Sc = reduced_invariant_sliding_domain(design, X, U, contraction=lam, exact=True,
                                                      max_iter=max_iter, warn=False,
                                                      progress=bar(f"Sbar, λ={lam} (exact)"))
                cT = certify_invariance(Tc, np.array(ex.A_eq, dtype=object))
                cS = certify_invariance(Sc, np.array(ex.Abar_eq, dtype=object))
        except InvsetsError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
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
        _figure(out / "sets.png", X, S, Sb, Xss)
        written.append("sets.png")
    print("\n".join(lines))
    print(f"wrote {', '.join(sorted(written))} to {out}/")
    return 0
