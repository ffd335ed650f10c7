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
    if P._H is not None:
        A, b, Ae, be = P._H
        out.update(representation="H", A=A.tolist(), b=b.tolist(), Ae=Ae.tolist(), be=be.tolist())
    else:
        out.update(representation="V", vertices=P._Vin.tolist())
    return out


def from_dict(data: dict) -> Polytope:
    """Inverse of :func:`to_dict`; raises :class:`~invsets.errors.FormatError` on bad input."""
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise FormatError(f"not an {FORMAT} document (missing or wrong 'format' key)")
    if data.get("version") != VERSION:
        raise FormatError(f"unsupported {FORMAT} version {data.get('version')!r}; this reader knows {VERSION}")
    try:
        n = int(data["n"])
        rep = data["representation"]
        if rep == "H":
            A = np.array(data["A"], dtype=float).reshape(-1, n)
            Ae = np.array(data["Ae"], dtype=float).reshape(-1, n)
            return Polytope(A, np.array(data["b"], dtype=float), Ae, np.array(data["be"], dtype=float))
        if rep == "V":
            V = np.array(data["vertices"], dtype=float).reshape(-1, n)
            return Polytope.from_vertices(V, n=n)
    except (KeyError, TypeError, ValueError) as exc:
        raise FormatError(f"malformed {FORMAT} document: {exc}") from exc
    raise FormatError(f"unknown representation {rep!r}; expected 'H' or 'V'")


def save(P: Polytope, path) -> None:
    """Write ``P`` to ``path`` as JSON (see the module docstring)."""
    Path(path).write_text(json.dumps(to_dict(P), indent=1) + "\n", encoding="utf-8")


def load(path) -> Polytope:
    """Read a :class:`Polytope` written by :func:`save`."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise FormatError(f"{path}: not valid JSON ({exc})") from exc
    return from_dict(data)
