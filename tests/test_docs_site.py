"""The Sphinx site (docs/conf.py, docs/site/) builds with warnings as errors and covers the packages.

The build runs on a copy of ``docs/`` in a temporary directory, so that autosummary's stub pages
and the build output never land in the working tree, with ``-W --keep-going -j 1`` through
:func:`sphinx.cmd.build.build_main` and without network access (the configuration uses no
intersphinx).  References come from outside the configuration: the module list is what
the files of the four packages on disk, the guide list is the Markdown files of ``docs/``, and
the object ids checked on the pages are the names the packages export.
"""

from __future__ import annotations

import importlib
import inspect
import re
import shutil
from pathlib import Path

import pytest

pytest.importorskip("sphinx")
pytest.importorskip("numpydoc")
pytest.importorskip("myst_parser")

from sphinx.cmd.build import build_main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PACKAGES = ("invsets", "rhsc_core", "rhsc_linear", "rhsc_nonlinear")
# myst-parser 5 still reads an attribute Sphinx 9 deprecates; not ours to fix
pytestmark = pytest.mark.filterwarnings("ignore:.*Check CHANGES for Sphinx API modifications")


def _public_modules(package: str) -> list[str]:
    """Every module of ``package`` without a private component, from the files on disk."""
    names = []
    for path in sorted((ROOT / package).rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if not any(part.startswith("_") for part in parts):
            names.append(".".join(parts))
    return names


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """Build the site once; return ``(html_dir, warnings_text)``."""
    base = tmp_path_factory.mktemp("docs_site")
    src = base / "docs"
    # a copy of docs/ beside a link to figures/ (the guides embed ../figures/*.png) and to
    # benchmarks/ (their tables become downloads): relative paths resolve as in the repository
    shutil.copytree(DOCS, src, ignore=shutil.ignore_patterns("_build", "generated", "__pycache__"))
    for name in ("figures", "benchmarks"):
        (base / name).symlink_to(ROOT / name, target_is_directory=True)
    out, warnings = base / "html", base / "warnings.txt"
    status = build_main(["-b", "html", "-W", "--keep-going", "-j", "1", "-q",
                         "-w", str(warnings), str(src), str(out)])
    text = warnings.read_text(encoding="utf-8") if warnings.exists() else ""
    assert status == 0, f"sphinx-build -W failed (status {status}):\n{text[-6000:]}"
    return out, text


def test_build_passes_with_warnings_as_errors(site):
    out, warnings = site
    assert warnings.strip() == ""
    assert (out / "site" / "index.html").is_file()  # the root document: the table of contents
    assert (out / "index.html").is_file()  # docs/index.md, the overview


@pytest.mark.parametrize("package", PACKAGES)
def test_every_public_module_has_an_api_page(site, package):
    out, _ = site
    pages = out / "site" / "generated"
    missing = [m for m in _public_modules(package) if not (pages / f"{m}.html").is_file()]
    assert not missing, f"modules without an API page: {missing}"


@pytest.mark.parametrize("package", PACKAGES)
def test_every_exported_class_and_function_is_documented(site, package):
    """Each class and function of ``package.__all__`` has its autodoc anchor on the page of the
    module that defines it (or of the package, for names defined in a private module)."""
    out, _ = site
    pkg = importlib.import_module(package)
    missing = []
    for name in pkg.__all__:
        obj = getattr(pkg, name)
        if not (inspect.isclass(obj) or inspect.isfunction(obj)):
            continue
        # a private module (invsets.interop._optional) has no page: its public parent has
        home = obj.__module__.split(".")
        while any(part.startswith("_") for part in home):
            home.pop()
        home = ".".join(home)
        page = out / "site" / "generated" / f"{home}.html"
        anchor = f'id="{home}.{obj.__qualname__}"'
        if not page.is_file() or anchor not in page.read_text(encoding="utf-8"):
            missing.append(f"{package}.{name} ({obj.__module__})")
    assert not missing, f"exported names without API documentation: {missing}"


def test_numpydoc_renders_the_sections(site):
    out, _ = site
    html = (out / "site" / "generated" / "invsets.geometry.plotting.html").read_text(encoding="utf-8")
    # numpydoc turns "Parameters" / "Returns" into field lists with the parameter names
    for text in ("Parameters", "Returns", "return_artist"):
        assert text in html
    assert 'id="invsets.geometry.plotting.plot"' in html


def test_every_guide_is_a_page(site):
    out, _ = site
    guides = sorted(p.stem for p in DOCS.glob("*.md") if p.name != "api.md")
    assert "guide" in guides
    missing = [g for g in guides if not (out / f"{g}.html").is_file()]
    assert not missing, f"guides without a page: {missing}"
    guide = (out / "guide.html").read_text(encoding="utf-8")
    assert "1. Installation" in guide and "Quick start" in guide
    # the guides' links to docs/api.md lead to the site's API reference instead
    assert 'href="site/api.html"' in guide
