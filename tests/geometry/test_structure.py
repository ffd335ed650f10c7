"""Structure of the geometry kernel (issue 14), read from the sources with ``ast`` and ``re``.

* No import circle inside ``invsets/geometry``: among the module-level imports none at all; and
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


def _imports(path: Path, lazy: bool):
    """Sibling modules of invsets/geometry imported by ``path`` (module level only unless lazy)."""
    tree = ast.parse(path.read_text())
    nodes = ast.walk(tree) if lazy else tree.body
    out = set()
    for node in nodes:
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            if node.module:
                out.add(node.module.split(".")[0])
            else:
                out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith(
                "invsets.geometry."):
            out.add(node.module.split(".")[2])
    return out & {p.stem for p in GEOM.glob("*.py")}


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
    graph = {p.stem: _imports(p, lazy=False) - {p.stem} for p in GEOM.glob("*.py") if p.stem != "__init__"}
    assert _cycle(graph) is None, _cycle(graph)


def test_kernel_has_no_import_circle_even_inside_functions():
    graph = {p.stem: (_imports(p, lazy=True) - {p.stem}) & KERNEL for p in GEOM.glob("*.py") if p.stem in KERNEL}
    assert set(graph) == KERNEL
    assert _cycle(graph) is None, _cycle(graph)
    # and the kernel does not reach up to the Polytope class
    for name, deps in graph.items():
        assert "polytope" not in _imports(GEOM / f"{name}.py", lazy=True), name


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
