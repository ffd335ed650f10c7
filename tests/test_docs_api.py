"""docs/api.md is generated from the docstrings: it must be up to date with the code and
document every public name of the four packages."""

from __future__ import annotations

import ast
import importlib
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
API = ROOT / "docs" / "api.md"
PACKAGES = ("invsets", "rhsc_core", "rhsc_linear", "rhsc_nonlinear")
REGENERATE = "run .venv/bin/python docs/build_api.py"


def _text() -> str:
    return API.read_text(encoding="utf-8")


def _headings(text: str) -> dict[str, str]:
    """Qualified name of every ``#... `name``` heading -> the HTML id just above it."""
    lines = text.splitlines()
    out = {}
    for i, line in enumerate(lines):
        m = re.fullmatch(r"#{2,6} `([\w.]+)`", line)
        if m:
            a = re.fullmatch(r'<a id="([^"]+)"></a>', lines[i - 2]) if i >= 2 else None
            out[m.group(1)] = a.group(1) if a else ""
    return out


def test_api_reference_is_up_to_date():
    res = subprocess.run([sys.executable, str(ROOT / "docs" / "build_api.py"), "--check"],
                         capture_output=True, text=True, cwd=ROOT)
    assert res.returncode == 0, f"docs/api.md is stale: {REGENERATE}\n" + res.stdout[-2000:]


def test_generator_covers_the_four_packages():
    tree = ast.parse((ROOT / "docs" / "build_api.py").read_text(encoding="utf-8"))
    values = [ast.literal_eval(node.value) for node in tree.body if isinstance(node, ast.Assign)
              and any(getattr(t, "id", None) == "PACKAGES" for t in node.targets)]
    assert values == [PACKAGES]


@pytest.mark.parametrize("package", PACKAGES)
def test_every_public_name_has_a_heading_and_anchor(package):
    pkg = importlib.import_module(package)
    heads = _headings(_text())
    assert package in _text() and f'<a id="package-{package}"></a>' in _text()
    missing = [n for n in pkg.__all__ if f"{package}.{n}" not in heads]
    assert not missing, (
        f"{package}.__all__ names missing from docs/api.md ({REGENERATE}): {missing}")
    no_anchor = [n for n in pkg.__all__ if not heads[f"{package}.{n}"]]
    assert not no_anchor, f"headings without an anchor: {no_anchor}"


@pytest.mark.parametrize("package", PACKAGES)
def test_every_public_module_has_a_heading(package):
    pkg = importlib.import_module(package)
    heads = _headings(_text())
    mods = [info.name for info in pkgutil.walk_packages(pkg.__path__, package + ".")
            if not any(part.startswith("_") for part in info.name.split("."))]
    missing = [m for m in mods if heads.get(m) != "module-" + m.replace(".", "-").lower()]
    assert not missing, f"modules missing from docs/api.md ({REGENERATE}): {missing}"


def test_reexports_point_to_their_home():
    text = _text()
    import rhsc_core
    import rhsc_linear
    import rhsc_nonlinear

    assert rhsc_linear.StepResult is rhsc_core.StepResult
    for qual, home in [("rhsc_linear.StepResult", "rhsc_core.StepResult"),
                       ("rhsc_linear.simulate", "rhsc_core.simulate"),
                       ("rhsc_nonlinear.SimulationResult", "rhsc_core.ClosedLoopResult")]:
        section = text.split(f"### `{qual}`", 1)[1].split("\n#", 1)[0]
        anchor = home.replace(".", "-").lower()
        assert f"Re-exported from [`{home}`](#{anchor})" in section
    # the home is documented once, in full
    assert text.count("### `rhsc_core.StepResult`\n") == 1
    assert "#### `rhsc_linear.result.StepResult`" not in text


def test_anchors_unique_links_resolve_no_doctests():
    text = _text()
    ids = re.findall(r'<a id="([^"]+)"></a>', text)
    assert len(ids) == len(set(ids)), sorted({a for a in ids if ids.count(a) > 1})
    broken = sorted({a for a in re.findall(r"\]\(#([^)]+)\)", text) if a not in set(ids)})
    assert not broken, broken
    # examples are shown without prompts, so pytest's --doctest-glob finds none in api.md
    assert not [ln for ln in text.splitlines() if ln.lstrip().startswith(">>>")]
