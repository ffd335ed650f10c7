"""docs/equations.md maps the thesis to the code: every dotted path in it must import and every
test it names must exist, so that renaming a function (or a test) without the page fails."""

from __future__ import annotations

import ast
import importlib
import re
from functools import lru_cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "equations.md"
HEADER = ["Thesis", "What it is", "Code", "Checked by"]
#: Top-level packages a dotted path may start with.
PACKAGES = ("invsets", "rhsc_core", "rhsc_linear", "rhsc_nonlinear", "thesis", "figures")
DOTTED = re.compile(r"`((?:%s)(?:\.[A-Za-z_]\w*)+)`" % "|".join(PACKAGES))
TEST_REF = re.compile(r"`(tests/[\w/]+\.py)::(\w+)`")
FILE_REF = re.compile(r"`((?:tests|docs)/[\w/.-]+\.(?:py|md))`")


def _cells(line: str) -> list[str]:
    # split on | that is not inside back-quotes (`|x| <= 1` is one cell)
    cells, cur, code = [], "", False
    for ch in line.strip().strip("|"):
        if ch == "`":
            code = not code
        if ch == "|" and not code:
            cells.append(cur.strip())
            cur = ""
        else:
            cur += ch
    cells.append(cur.strip())
    return cells


def rows() -> list[list[str]]:
    """The body rows of every table of the page whose header is :data:`HEADER`."""
    out, in_table = [], False
    for line in PAGE.read_text(encoding="utf-8").splitlines():
        if not line.startswith("|"):
            in_table = False
            continue
        cells = _cells(line)
        if cells == HEADER:
            in_table = True
            continue
        if in_table and not set("".join(cells)) <= set("-: "):
            out.append(cells)
    return out


def resolve(path: str):
    """The object a dotted path names: modules imported as needed, then attribute lookup."""
    parts = path.split(".")
    obj = importlib.import_module(parts[0])
    for i, name in enumerate(parts[1:], start=1):
        try:
            obj = getattr(obj, name)
        except AttributeError:
            obj = importlib.import_module(".".join(parts[: i + 1]))  # a submodule not yet imported
    return obj


@lru_cache(maxsize=None)
def _functions(file: str) -> frozenset[str]:
    tree = ast.parse((ROOT / file).read_text(encoding="utf-8"))
    kinds = (ast.FunctionDef, ast.AsyncFunctionDef)
    return frozenset(n.name for n in ast.walk(tree) if isinstance(n, kinds))


def test_the_page_has_its_tables():
    body = rows()
    assert len(body) >= 60, len(body)
    assert all(len(r) == len(HEADER) for r in body), [r for r in body if len(r) != len(HEADER)]
    # each row names the code that implements it
    no_code = [r[0] for r in body if not DOTTED.search(r[2])]
    assert not no_code, no_code
    # the items the page promises to cover
    refs = " ".join(r[0] for r in body)
    for item in ["alg. 1", "alg. 2", "alg. 3", "alg. 4", "(4.11)", "(4.16)", "(4.17)", "(4.18)",
                 "(4.22)", "(4.23)", "(4.28)", "(2.27)", "(2.33)", "(3.22)", "(3.25)", "(3.42)",
                 "(3.45)", "(3.33)", "(3.14), (3.34)", "def. 2.1", "def. 2.2", "thm. 4.1"]:
        assert item in refs, item


PATHS = sorted(set(DOTTED.findall(PAGE.read_text(encoding="utf-8"))))


@pytest.mark.parametrize("path", PATHS)
def test_every_dotted_path_imports(path):
    try:
        resolve(path)
    except (AttributeError, ImportError) as exc:  # pragma: no cover - the failure message
        pytest.fail(f"docs/equations.md names {path}, which does not exist: {exc}")


TESTS = sorted(set(TEST_REF.findall(PAGE.read_text(encoding="utf-8"))))


@pytest.mark.parametrize(("file", "name"), TESTS)
def test_every_named_test_exists(file, name):
    assert (ROOT / file).is_file(), f"docs/equations.md names {file}, which does not exist"
    assert name in _functions(file), f"docs/equations.md names {file}::{name}, which does not exist"


def test_every_named_file_exists():
    text = PAGE.read_text(encoding="utf-8")
    missing = [f for f in FILE_REF.findall(text) if not (ROOT / f).is_file()]
    assert not missing, missing


def test_checked_by_cells_name_tests_or_say_none():
    for ref, _, _, checked in rows():
        assert checked == "—" or TEST_REF.search(checked) or FILE_REF.search(checked), ref


def test_the_page_is_linked_from_the_index():
    assert "(equations.md)" in (ROOT / "docs" / "index.md").read_text(encoding="utf-8")
