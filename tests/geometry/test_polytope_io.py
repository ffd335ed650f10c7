"""save / load: exact round trips and rejection of malformed files.

Reference: the arrays the set was defined by (bit-for-bit equality with
``np.array_equal``) and the file format written down in
:mod:`invsets.geometry.io` (checked by reading the JSON independently).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from invsets import FormatError, Polytope
from invsets.geometry.io import to_dict

AWKWARD = [0.1, 1 / 3, math.pi, -0.0, 1e-300, 2.0**-1074, 123456789.123456789, -7.25e12]


def _h_sets():
    A = np.array([[1.0, 0.1], [-1 / 3, 0], [0, -1], [0.3, math.pi]])
    return {
        "plain": Polytope(A, [1.1, 0.2, 1 / 3, math.e]),
        "awkward": Polytope(np.array(AWKWARD).reshape(4, 2), [1.0, 2.0, 3.0, 4.0]),
        "flat": Polytope([[1, 0], [-1, 0]], [1, 1], [[0, 1]], [0.5]),
        "implicit-flat": Polytope([[1, 0], [-1, 0], [0, 1], [0, -1]], [1, 1, 0.7, -0.7]),
        "empty": Polytope.empty(3),
        "empty-rows": Polytope([[1, 0], [-1, 0]], [0, -1]),
        "half-plane": Polytope([[1, 2]], [3]),
        "whole-space": Polytope.full(4),
        "equalities-only": Polytope(np.zeros((0, 3)), [], [[1, 2, 3]], [4]),
        "minimal": Polytope.box([0, 0], [1, 1]).minimal(),
    }


V_POINTS = {
    "triangle": [[0.1, 0.2], [1 / 3, 0.7], [-2, 5]],
    "awkward": np.array(AWKWARD).reshape(4, 2),
    "with-interior-point": [[0, 0], [1, 0], [0, 1], [0.2, 0.2]],
    "segment-R3": [[0, 0, 0], [1, 1, 1]],
    "point": [[math.pi, -math.e]],
}


@pytest.mark.parametrize("name", list(_h_sets()))
def test_h_round_trip_is_exact(name, tmp_path):
    P = _h_sets()[name]
    f = tmp_path / f"{name}.json"
    P.save(f)
    Q = Polytope.load(f)
    for a, b in zip((P.A, P.b, P.Ae, P.be), (Q.A, Q.b, Q.Ae, Q.be), strict=True):
        assert a.shape == b.shape
        assert np.array_equal(a, b)
        assert np.array_equal(np.signbit(a), np.signbit(b))  # even -0.0 survives
    assert Q.n == P.n
    assert Q.is_empty == P.is_empty and Q.dim == P.dim
    doc = json.loads(f.read_text(encoding="utf-8"))
    assert doc["format"] == "invsets.polytope" and doc["version"] == 1
    assert doc["representation"] == "H" and doc["n"] == P.n


@pytest.mark.parametrize("name", list(V_POINTS))
def test_v_round_trip_is_exact(name, tmp_path):
    X = np.asarray(V_POINTS[name], dtype=float)
    P = Polytope.from_vertices(X)
    f = tmp_path / f"{name}.json"
    P.save(f)
    doc = json.loads(f.read_text(encoding="utf-8"))
    assert doc["representation"] == "V" and doc["n"] == X.shape[1]
    # the file holds the defining points, in order, bit for bit
    assert np.array_equal(np.array(doc["vertices"], dtype=float), X)
    Q = Polytope.load(f)
    assert np.array_equal(Q.vertices, P.vertices)
    assert Q.equals(P)
    # and saving the loaded set writes the same file
    Q.save(tmp_path / "again.json")
    assert (tmp_path / "again.json").read_text(encoding="utf-8") == f.read_text(encoding="utf-8")


def test_empty_v_set_round_trip(tmp_path):
    P = Polytope.from_vertices(np.zeros((0, 2)))
    P.save(tmp_path / "e.json")
    Q = Polytope.load(tmp_path / "e.json")
    assert Q.is_empty and Q.n == 2 and Q.vertices.shape == (0, 2)


def _doc(**kw):
    d = {
        "format": "invsets.polytope",
        "version": 1,
        "n": 2,
        "representation": "H",
        "A": [[1, 0], [-1, 0]],
        "b": [1, 1],
        "Ae": [],
        "be": [],
    }
    d.update(kw)
    return json.dumps(d)


BAD = {
    "not-json": "{not json",
    "json-list": "[1, 2, 3]",
    "no-format": json.dumps({"n": 2}),
    "wrong-format": _doc(format="polytope"),
    "wrong-version": _doc(version=2),
    "no-representation": json.dumps({"format": "invsets.polytope", "version": 1, "n": 2}),
    "unknown-representation": _doc(representation="X"),
    "row-too-long": _doc(A=[[1, 2, 3]], b=[1]),
    "rows-of-wrong-length-that-would-reshape": _doc(A=[[1, 2, 3, 4]], b=[1, 2]),
    "b-wrong-length": _doc(b=[1, 2, 3]),
    "missing-b": json.dumps(
        {
            "format": "invsets.polytope",
            "version": 1,
            "n": 2,
            "representation": "H",
            "A": [[1, 0]],
            "Ae": [],
            "be": [],
        }
    ),
    "nan": _doc(A=[[float("nan"), 0], [-1, 0]]),
    "infinity": _doc(b=[float("inf"), 1]),
    "strings": _doc(A=[["a", "b"], [1, 0]]),
    "ragged": _doc(A=[[1, 0], [1]]),
    "bad-n": _doc(n="two"),
    "n-zero": json.dumps(
        {"format": "invsets.polytope", "version": 1, "n": 0, "representation": "V", "vertices": []}
    ),
    "vertices-wrong-length": json.dumps(
        {
            "format": "invsets.polytope",
            "version": 1,
            "n": 3,
            "representation": "V",
            "vertices": [[1, 2], [3, 4], [5, 6]],
        }
    ),
    "vertex-nan": json.dumps(
        {
            "format": "invsets.polytope",
            "version": 1,
            "n": 2,
            "representation": "V",
            "vertices": [[1, float("nan")]],
        }
    ),
    "empty-file": "",
}


@pytest.mark.parametrize("name", list(BAD))
def test_malformed_files_raise_format_error(name, tmp_path):
    f = tmp_path / "bad.json"
    f.write_text(BAD[name], encoding="utf-8")
    with pytest.raises(FormatError):
        Polytope.load(f)


def test_binary_file_raises_format_error(tmp_path):
    f = tmp_path / "bad.bin"
    f.write_bytes(b"\xff\xfe\x00\x81garbage")
    with pytest.raises(FormatError):
        Polytope.load(f)


def test_missing_file_is_an_os_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        Polytope.load(tmp_path / "does-not-exist.json")


@pytest.mark.parametrize(
    "drop, rep, expected",
    [
        (["b"], "H", r"missing key\(s\) 'b'; representation 'H' needs 'A' \(rows of A x <= b\), 'b'"),
        (["b", "Ae", "be"], "H", r"missing key\(s\) 'b', 'Ae', 'be'"),
        (["Ae"], "H", r"'Ae' \(rows of Ae x = be, \[\] for none\)"),
        (["vertices"], "V", r"missing key\(s\) 'vertices'; representation 'V' needs 'vertices'"),
        (["n"], "H", r"missing key\(s\) 'n'; every document needs 'n' \(the ambient dimension\)"),
        (["representation"], "H", r"missing key\(s\) 'representation'.*'H' or 'V'"),
    ],
)
def test_missing_field_is_named_with_what_the_format_expects(drop, rep, expected, tmp_path):
    # a file without "b" used to say only "malformed ...: 'Ae'" (the first KeyError)
    P = Polytope.box([0, 0], [1, 1]) if rep == "H" else Polytope.from_vertices([[0, 0], [1, 0], [0, 1]])
    doc = to_dict(P)
    for key in drop:
        del doc[key]
    f = tmp_path / "p.json"
    f.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(FormatError, match=expected):
        Polytope.load(f)


def test_unhashable_representation_is_a_format_error(tmp_path):
    f = tmp_path / "p.json"
    f.write_text(_doc(representation=["H"]), encoding="utf-8")
    with pytest.raises(FormatError, match="unknown representation"):
        Polytope.load(f)
