"""A plain, documented file format for :class:`Polytope`.

A file is UTF-8 JSON with these keys::

    {
      "format": "invsets.polytope",
      "version": 1,
      "n": 2,                          # ambient dimension
      "representation": "H" | "V",     # which one the set was defined by
      "A": [[...], ...], "b": [...],   # H: inequalities A x <= b, one row each
      "Ae": [[...], ...], "be": [...], # H: equalities Ae x = be (may be empty)
      "vertices": [[...], ...]         # V: points, one per row
    }

Numbers are written with Python's shortest round-tripping ``repr``, so
:func:`load` reproduces the stored arrays bit for bit.  A set is stored in the
representation it was defined by.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import FormatError
from .polytope import Polytope

__all__ = ["save", "load", "to_dict", "from_dict"]

FORMAT = "invsets.polytope"
VERSION = 1


def to_dict(P: Polytope) -> dict:
    """The JSON-ready dictionary described in the module docstring."""
    out = {"format": FORMAT, "version": VERSION, "n": P.n}
    kind, data = P._given()
    if kind == "H":
        A, b, Ae, be = data
        out.update(representation="H", A=A.tolist(), b=b.tolist(), Ae=Ae.tolist(), be=be.tolist())
    else:
        out.update(representation="V", vertices=data.tolist())
    return out


def from_dict(data: dict) -> Polytope:
    """Inverse of :func:`to_dict`; raises :class:`~invsets.errors.FormatError` on bad input."""
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise FormatError(f"not an {FORMAT} document (missing or wrong 'format' key)")
    if data.get("version") != VERSION:
        raise FormatError(f"unsupported {FORMAT} version {data.get('version')!r}; this reader knows {VERSION}")
    _require(data, _COMMON, "every document")
    rep = data["representation"]
    if isinstance(rep, str) and rep in _FIELDS:
        _require(data, _FIELDS[rep], f"representation {rep!r}")
    n = data["n"]
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise FormatError(f"malformed {FORMAT} document: 'n' must be a positive integer, got {n!r}")
    try:
        if rep == "H":
            A, Ae = _rows(data["A"], n, "A"), _rows(data["Ae"], n, "Ae")
            return Polytope(A, _numbers(data["b"], "b"), Ae, _numbers(data["be"], "be"))
        if rep == "V":
            return Polytope.from_vertices(_rows(data["vertices"], n, "vertices"), n=n)
    except (KeyError, TypeError, ValueError) as exc:
        raise FormatError(f"malformed {FORMAT} document: {exc}") from exc
    raise FormatError(f"unknown representation {rep!r}; expected 'H' or 'V'")


# the keys a document needs, with what they hold (for the error messages)
_COMMON = {"n": "the ambient dimension", "representation": "'H' or 'V'"}
_FIELDS = {
    "H": {"A": "rows of A x <= b", "b": "right-hand sides of A x <= b",
          "Ae": "rows of Ae x = be, [] for none", "be": "right-hand sides of Ae x = be, [] for none"},
    "V": {"vertices": "points, one per row"},
}


def _require(data: dict, fields: dict, who: str) -> None:
    """FormatError naming the keys of ``fields`` missing from ``data`` and what each should hold."""
    missing = [k for k in fields if k not in data]
    if missing:
        need = ", ".join(f"{k!r} ({what})" for k, what in fields.items())
        raise FormatError(
            f"malformed {FORMAT} document: missing key(s) {', '.join(map(repr, missing))}; "
            f"{who} needs {need} (format: invsets.geometry.io)"
        )


def _numbers(value, name: str) -> np.ndarray:
    """A (nested) list of JSON numbers as a float array: strings, booleans, null and non-finite
    values are refused (numpy would turn "1" and true into 1.0 without a word)."""
    def walk(v, where):
        if isinstance(v, list):
            for i, x in enumerate(v):
                walk(x, f"{where}[{i}]")
        elif isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"{where} must be a number, got {v!r}")
        elif not np.isfinite(v):
            raise ValueError(f"{where} must be finite, got {v!r}")

    walk(value, name)
    return np.array(value, dtype=float)


def _rows(value, n: int, name: str) -> np.ndarray:
    """A list of rows of length ``n`` (``[]`` for none); anything else is a malformed document."""
    M = _numbers(value, name)
    if M.size == 0 and n >= 1:
        return M.reshape(0, n)
    if M.ndim != 2 or M.shape[1] != n:
        raise ValueError(f"{name!r} must be a list of rows of length n = {n}, got shape {M.shape}")
    return M


def save(P: Polytope, path) -> None:
    """Write ``P`` to ``path`` as JSON (see the module docstring)."""
    Path(path).write_text(json.dumps(to_dict(P), indent=1) + "\n", encoding="utf-8")


def load(path) -> Polytope:
    """Read a :class:`Polytope` written by :func:`save`."""
    def unique_keys(pairs):
        keys = [k for k, _ in pairs]
        dup = sorted({k for k in keys if keys.count(k) > 1})
        if dup:
            raise FormatError(f"{path}: duplicate key(s) {', '.join(map(repr, dup))}; "
                              "a document holds each key once")
        return dict(pairs)

    def no_constant(name):
        raise FormatError(f"{path}: {name} is not a JSON number (the format holds finite numbers)")

    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"), object_pairs_hook=unique_keys,
                          parse_constant=no_constant)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise FormatError(f"{path}: not valid UTF-8 JSON ({exc})") from exc
    return from_dict(data)
