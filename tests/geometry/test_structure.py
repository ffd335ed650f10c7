"""Structure of the geometry kernel (issue 14), read from the sources with ``ast`` and ``re``.

* No import circle inside ``invsets/geometry`` (a subpackage such as ``lp/`` counts as one unit,
  and its own modules have no circle either): among the module-level imports none at all; and
  the kernel below :mod:`~invsets.geometry.polytope` (LPs, Chebyshev ball, Qhull, cddlib,
  redundancy removal, DAQP's minrep, the support oracle) has none even counting the imports
  made inside functions.  (``polytope.py`` and the operation modules delegate to each other
  inside methods by design: methods delegate to the module-level functions that carry the
  contract.)
* No module outside ``polytope.py`` reads a Polytope's private attributes (``._canonical``,
  ``._hrep``, ``._H``, ``._Vin``) or its ``__dict__``: they use the protected accessors
  ``_canon()``, ``_h()``, ``_given()``, ``_cached_gens()``, ``_memo()``.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
GEOM = ROOT / "invsets" / "geometry"
KERNEL = {"lp", "chebyshev", "qhull", "cddwrap", "redundancy", "minrep", "support_oracle"}


def _units():
    """The sibling units of invsets/geometry: a module ``name.py`` or a package ``name/``."""
    mods = {p.stem: [p] for p in GEOM.glob("*.py") if p.stem != "__init__"}
    pkgs = {p.parent.name: sorted(p.parent.glob("*.py")) for p in GEOM.glob("*/__init__.py")}
    return {**mods, **pkgs}


def _imports(path: Path, lazy: bool, depth: int = 1):
    """Sibling units of invsets/geometry imported by ``path`` (module level only unless lazy);
    ``depth`` is the relative level that names invsets/geometry (2 inside a subpackage)."""
    tree = ast.parse(path.read_text())
    nodes = ast.walk(tree) if lazy else tree.body
    out = set()
    for node in nodes:
        if isinstance(node, ast.ImportFrom) and node.level == depth:
            if node.module:
                out.add(node.module.split(".")[0])
            else:
                out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith(
                "invsets.geometry."):
            out.add(node.module.split(".")[2])
    return out & set(_units())


def _unit_imports(name: str, lazy: bool):
    """Sibling units imported by a module, or by any module of a package."""
    files = _units()[name]
    if files[0].parent == GEOM:
        return _imports(files[0], lazy)
    return set().union(*(_imports(f, lazy, depth=2) for f in files))


def _package_graph(pkg: str, lazy: bool):
    """Imports among the modules of the subpackage ``pkg`` (``from .x import``, ``from . import x``)."""
    names = {f.stem for f in (GEOM / pkg).glob("*.py")}
    graph = {}
    for f in (GEOM / pkg).glob("*.py"):
        tree = ast.parse(f.read_text())
        deps = set()
        for node in (ast.walk(tree) if lazy else tree.body):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                deps |= {node.module.split(".")[0]} if node.module else {a.name for a in node.names}
        graph[f.stem] = (deps & names) - {f.stem}
    # the package's __init__ only gathers its modules' names: it is the one allowed to import them all
    return graph


def _cycle(graph):
    """A cycle of ``graph`` (dict node -> set of nodes) as a list, or None."""
    state = {}

    def visit(u, path):
        state[u] = 1
        for v in sorted(graph.get(u, ())):
            if state.get(v) == 1:
                return path[path.index(v):] + [v]
            if v not in state:
                c = visit(v, path + [v])
                if c:
                    return c
        state[u] = 2
        return None

    for u in sorted(graph):
        if u not in state:
            c = visit(u, [u])
            if c:
                return c
    return None


def test_cycle_finder_finds_a_planted_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_circle_at_module_level():
    graph = {u: _unit_imports(u, lazy=False) - {u} for u in _units()}
    assert _cycle(graph) is None, _cycle(graph)


def test_kernel_has_no_import_circle_even_inside_functions():
    graph = {u: (_unit_imports(u, lazy=True) - {u}) & KERNEL for u in _units() if u in KERNEL}
    assert set(graph) == KERNEL
    assert _cycle(graph) is None, _cycle(graph)
    # and the kernel does not reach up to the Polytope class
    for name in graph:
        assert "polytope" not in _unit_imports(name, lazy=True), name


def test_the_lp_package_has_one_module_per_job_and_no_circle_inside():
    assert (GEOM / "lp" / "__init__.py").is_file()
    graph = _package_graph("lp", lazy=True)
    assert {"_choice", "_certify", "_counting", "_quiet", "_result"} <= set(graph)
    assert {"_daqp_backend", "_cdd_backend", "_highs_backend"} <= set(graph)
    inner = {k: v for k, v in graph.items() if k != "__init__"}
    assert _cycle(inner) is None, _cycle(inner)
    # the back ends do not know of each other, nor of the choice between them
    for b in ("_daqp_backend", "_cdd_backend", "_highs_backend"):
        assert not graph[b] & {"_daqp_backend", "_cdd_backend", "_highs_backend", "_choice"}, b


def test_the_import_reader_sees_into_a_package(tmp_path):
    # the subpackage's ``from .. import x`` (level 2) names a sibling of the package
    f = tmp_path / "m.py"
    f.write_text("from ..chebyshev import chebyshev_ball\nfrom .. import qhull\nfrom ._x import y\n")
    assert _imports(f, lazy=False, depth=2) == {"chebyshev", "qhull"}


_PRIVATE = re.compile(r"\.(_canonical|_hrep|_H|_Vin)\b(?!\w)")
# objects of other classes that have a ``_H`` of their own or manage their own __dict__
_OWN_DICT = ("self.__dict__", "new.__dict__", "state = self.__dict__")


def _python_sources():
    for top in ("invsets", "rhsc_linear", "rhsc_nonlinear", "applications", "thesis", "figures"):
        d = ROOT / top
        if d.is_dir():
            yield from d.rglob("*.py")


@pytest.mark.parametrize("path", sorted(p for p in _python_sources() if p != GEOM / "polytope.py"),
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_no_module_reads_polytope_internals(path):
    bad = []
    for k, line in enumerate(path.read_text().splitlines(), 1):
        code = line.split("#", 1)[0]
        if _PRIVATE.search(code) and "self._H" not in code:
            bad.append(f"{k}: {line.strip()}")
        if "__dict__" in code and not any(s in code for s in _OWN_DICT):
            bad.append(f"{k}: {line.strip()}")
    assert not bad, "\n".join(bad)
