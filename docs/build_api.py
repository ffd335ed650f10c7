"""Generate ``docs/api.md``, the API reference, from the numpydoc docstrings of the packages.

Usage, from the repository root::

    .venv/bin/python docs/build_api.py           # (re)write docs/api.md
    .venv/bin/python docs/build_api.py --check   # exit 1 if docs/api.md is out of date

The packages are :data:`PACKAGES` -- ``invsets`` (the sets), ``rhsc_core`` (the controller
platform), ``rhsc_linear`` and ``rhsc_nonlinear`` (the controllers) -- in that order, the order
of their layering.  For each package, what is documented:

1. every name in its ``__all__`` (classes with their public members -- for
   :class:`invsets.Polytope` also its operators --, functions, constants, exceptions);
2. every module of the package (``pkgutil.walk_packages``, except private modules such as
   ``__main__`` or ``_controller``): its docstring and the names of its ``__all__`` not already
   documented.

An object is documented once, at its *home*: the first place it is public in the package that
defines it (``obj.__module__``; for constants, which have no module, the first place in a lower
package holding the same object under the same name, else the first place in the package
itself).  Everywhere else it is listed as "re-exported from" its home, with a link -- e.g.
``rhsc_linear.StepResult`` is ``rhsc_core.StepResult``.  Every name of a package's ``__all__``
gets a heading ``### `package.name``` under an HTML anchor ``<a id="package-name"></a>`` (dots
become dashes, lower case, a ``-2`` suffix for names that differ only in case; modules get
``module-...``, packages ``package-...``), which ``tests/test_docs_api.py`` checks; a module's
names documented elsewhere are listed with links.  Unqualified names in a docstring that are
public in its module or package are linked too.  Class members inherited from a private base
(``rhsc_linear._controller.RecedingHorizonController``) are documented with the class; members
of a documented base (``rhsc_core.Controller``) are linked.
Deprecated members (docstring starting with "Deprecated", or no docstring and a body that warns
of a deprecation) are listed briefly under "Deprecated members".

Signatures come from :func:`inspect.signature`, text from :func:`inspect.getdoc`.  The
numpydoc sections become Markdown; doctest examples become fenced ``python`` blocks *without*
prompts (outputs as ``#`` comments), so pytest's ``--doctest-glob='*.md'`` finds no example in
``api.md`` -- the examples are already run from the modules themselves.  The output is
deterministic (no dates, no addresses, sorted where the source order is not meaningful), which
is what ``--check`` relies on.  Standard library only.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import inspect
import pkgutil
import re
import sys
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
OUT = HERE / "api.md"

#: The documented packages, lowest layer first.
PACKAGES = ("invsets", "rhsc_core", "rhsc_linear", "rhsc_nonlinear")
#: Layer of each package: a package may import only from lower layers (the controllers are peers).
LAYER = {"invsets": 0, "rhsc_core": 1, "rhsc_linear": 2, "rhsc_nonlinear": 2}


PARAM_SECTIONS = {
    "Parameters", "Other Parameters", "Returns", "Yields", "Receives", "Raises", "Warns",
    "Attributes", "See Also",
}
ALL_SECTIONS = PARAM_SECTIONS | {"Examples", "Notes", "References", "Warnings", "Methods"}

# Operators of a class, with the expression they implement (used when the method has no docstring).
OPERATORS = {
    "__and__": ("P & Q", "intersection, same as `P.intersect(Q)`"),
    "__rmatmul__": ("M @ P", "image under the linear map `M`, same as `P.affine_map(M)`"),
    "__add__": ("P + Q, P + t", "Minkowski sum with a set `Q`, or translation by a vector `t`"),
    "__radd__": ("t + P", "same as `P + t`"),
    "__sub__": ("P - Q, P - t", "Pontryagin difference with a set `Q`, or translation by `-t`"),
    "__mul__": ("P * s", "scaling by the number `s`, same as `P.affine_map(s * I)`"),
    "__rmul__": ("s * P", "same as `P * s`"),
    "__contains__": ("x in P", "membership of one point, same as `P.contains(x)`"),
    "__eq__": ("P == Q", None),
}


# -- docstring -> Markdown ----------------------------------------------------------------
_ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|data|attr|exc|obj|const):`(~?)([^`]+)`")


def _inline(text: str) -> str:
    """RST inline markup to Markdown: roles and double back-quotes."""

    def role(m):
        target = m.group(2)
        if m.group(1) == "~":
            target = target.rsplit(".", 1)[-1]
        return f"`{target}`"

    text = _ROLE.sub(role, text)
    return re.sub(r"``(.+?)``", r"`\1`", text)


def _is_doctest(line: str) -> bool:
    return line.lstrip().startswith(">>>")


def _doctest_block(lines, i):
    """Consume a doctest example group starting at ``lines[i]``; return (markdown lines, next i)."""
    out = ["```python"]
    indent = len(lines[i]) - len(lines[i].lstrip())
    while i < len(lines) and lines[i].strip():
        s = lines[i][indent:] if lines[i][:indent].strip() == "" else lines[i].lstrip()
        if s.startswith(">>> ") or s == ">>>":
            out.append(s[4:])
        elif s.startswith("... ") or s == "...":
            out.append(s[4:])
        else:
            out.append("# " + s if s else "#")
        i += 1
    out.append("```")
    return out, i


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip())


def _free_text(lines):
    """Render prose: paragraphs, bullets, definition lists, literal blocks, doctests."""
    out = []
    i = 0
    prev = ""  # previous non-blank source line
    blank_before = True
    while i < len(lines):
        line = lines[i]
        if not line.strip():
            out.append("")
            blank_before = True
            i += 1
            continue
        if _is_doctest(line):
            block, i = _doctest_block(lines, i)
            if out and out[-1].strip():
                out.append("")
            out.extend(block)
            out.append("")
            prev, blank_before = "", True
            continue
        if _indent(line) > 0 and (prev.rstrip().endswith("::") or blank_before) and not _is_bullet(prev):
            # literal block (after ``::``) or block quote: fenced, verbatim
            if out and out[-1].endswith("::"):
                out[-1] = out[-1][:-1]
            elif out and not out[-1].strip() and len(out) > 1 and out[-2].endswith("::"):
                out[-2] = out[-2][:-1]
            base = _indent(line)
            block = []
            while i < len(lines) and (not lines[i].strip() or _indent(lines[i]) >= base):
                block.append(lines[i][base:] if lines[i].strip() else "")
                i += 1
            while block and not block[-1]:
                block.pop()
            if out and out[-1].strip():
                out.append("")
            fence = "```"
            out.append(fence + "text")
            out.extend(b.replace("``", "") for b in block)
            out.append(fence)
            out.append("")
            prev, blank_before = "", True
            continue
        if _indent(line) > 0 and not _is_bullet(prev) and out and out[-1].strip() and _indent(prev) == 0:
            # definition list: "term" followed directly by an indented description
            term = out.pop()
            desc = []
            while i < len(lines) and lines[i].strip() and _indent(lines[i]) > 0:
                desc.append(lines[i].strip())
                i += 1
            out.append(f"- {term.strip()}: " + _inline(" ".join(desc)))
            prev, blank_before = "", False
            continue
        out.append(_inline(line))
        prev, blank_before = line, False
        i += 1
    return out


def _is_bullet(line: str) -> bool:
    s = line.lstrip()
    return s.startswith(("* ", "- ")) or bool(re.match(r"\d+\. ", s))


def _param_section(title, lines):
    """``name : type`` entries with indented descriptions -> a Markdown list."""
    out = []
    i = 0
    while i < len(lines):
        line = lines[i]
        if not line.strip():
            i += 1
            continue
        if _is_doctest(line):
            block, i = _doctest_block(lines, i)
            out.extend([""] + block + [""])
            continue
        head = line.strip()
        i += 1
        desc = []
        while i < len(lines) and (not lines[i].strip() or _indent(lines[i]) > 0):
            if lines[i].strip():
                desc.append(lines[i].strip())
            elif i + 1 < len(lines) and _indent(lines[i + 1]) > 0:
                desc.append("\n\n  ")
            i += 1
        if " : " in head:
            name, typ = head.split(" : ", 1)
            item = f"- `{name.strip()}` : {_inline(typ.strip())}"
        elif title in ("Returns", "Yields", "Raises", "Warns", "Receives"):
            item = f"- {_inline(head)}" if "`" in head else f"- `{head}`"
        elif title == "See Also":
            item = f"- {_inline(head)}"
        else:
            item = f"- `{head}`"
        if desc:
            text = " ".join(desc).replace(" \n\n   ", "\n\n  ")
            item += " -- " + _inline(text)
        out.append(item)
    return out


def render_doc(doc: str | None) -> list[str]:
    """A numpydoc docstring as Markdown lines."""
    if not doc:
        return ["*(no docstring)*"]
    lines = doc.expandtabs().splitlines()
    # split into (title, lines) sections; the first one has title None
    sections, title, cur = [], None, []
    i = 0
    while i < len(lines):
        if (
            i + 1 < len(lines)
            and lines[i].strip() in ALL_SECTIONS
            and re.fullmatch(r"-{3,}", lines[i + 1].strip() or "x")
        ):
            sections.append((title, cur))
            title, cur = lines[i].strip(), []
            i += 2
            continue
        cur.append(lines[i])
        i += 1
    sections.append((title, cur))
    out = []
    for title, body in sections:
        while body and not body[0].strip():
            body = body[1:]
        while body and not body[-1].strip():
            body = body[:-1]
        if not body and title is None:
            continue
        if title is not None:
            out += ["", f"**{title}**", ""]
        if title in PARAM_SECTIONS:
            out += _param_section(title, body)
        else:
            out += _free_text(body)
    # collapse runs of blank lines
    clean = []
    for line in out:
        if line == "" and clean and clean[-1] == "":
            continue
        clean.append(line.rstrip())
    while clean and clean[0] == "":
        clean.pop(0)
    while clean and clean[-1] == "":
        clean.pop()
    return clean


# -- signatures ---------------------------------------------------------------------------
def _annotation(a) -> str:
    if a is inspect.Parameter.empty:
        return ""
    if isinstance(a, str):
        return a
    return inspect.formatannotation(a)


def _default(d) -> str:
    r = repr(d)
    return re.sub(r" at 0x[0-9a-fA-F]+", "", r)


def signature(obj, drop_first: bool = False) -> str:
    """``(a, b: int = 1, *, c=None) -> T`` without quotes around string annotations."""
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return "(...)"
    params = list(sig.parameters.values())
    if drop_first and params:
        params = params[1:]
    parts, star_done = [], False
    for k, p in enumerate(params):
        if p.kind is p.KEYWORD_ONLY and not star_done:
            if not any(q.kind is q.VAR_POSITIONAL for q in params[:k]):
                parts.append("*")
            star_done = True
        s = p.name
        if p.kind is p.VAR_POSITIONAL:
            s = "*" + s
            star_done = True
        elif p.kind is p.VAR_KEYWORD:
            s = "**" + s
        ann = _annotation(p.annotation)
        if ann:
            s += f": {ann}"
        if p.default is not inspect.Parameter.empty:
            s += f" = {_default(p.default)}" if ann else f"={_default(p.default)}"
        parts.append(s)
        if p.kind is p.POSITIONAL_ONLY and (k + 1 == len(params) or params[k + 1].kind is not p.POSITIONAL_ONLY):
            parts.append("/")
    text = "(" + ", ".join(parts) + ")"
    ret = _annotation(sig.return_annotation)
    if ret:
        text += f" -> {ret}"
    return text


# -- where each object is documented -------------------------------------------------------
def _anchor(qualname: str) -> str:
    return qualname.replace(".", "-").lower()


def _module_anchor(modname: str) -> str:
    # distinct from the anchors of names: rhsc_core.simulate is a function and a module
    return "module-" + _anchor(modname)


def _package_anchor(pkgname: str) -> str:
    return "package-" + _anchor(pkgname)


def _kind(obj) -> int:
    if inspect.isclass(obj):
        return 3 if issubclass(obj, BaseException) else 0
    if callable(obj):
        return 1
    return 2


KIND_TITLES = {0: "Classes", 1: "Functions", 2: "Constants", 3: "Exceptions"}


def _key(name: str, obj):
    """Identity of a public object: classes and functions by identity alone; a constant by
    identity and name (small ints and strings are shared by unrelated constants)."""
    return (id(obj),) if inspect.isclass(obj) or callable(obj) else (id(obj), name)


def _defining_package(obj) -> str | None:
    if not (inspect.isclass(obj) or callable(obj)):
        return None
    top = (getattr(obj, "__module__", None) or "").split(".", 1)[0]
    return top if top in LAYER else None


@dataclass
class Place:
    """One public name: ``qualname`` = ``where.name``; ``where`` is a package or a module."""

    pkg: str
    where: str
    name: str
    obj: object

    @property
    def qualname(self) -> str:
        return f"{self.where}.{self.name}"


def _modules(pkg):
    mods = []
    for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
        if any(part.startswith("_") for part in info.name.split(".")):
            continue
        mods.append((info.name, importlib.import_module(info.name)))
    return sorted(mods)


class Plan:
    """Every public name of every package, in document order, and the home of each object."""

    def __init__(self, packages=PACKAGES):
        self.packages = []  # (name, module, {kind: [Place]}, [(modname, module, [Place])])
        order: list[Place] = []
        for pname in packages:
            pkg = importlib.import_module(pname)
            groups = {0: [], 1: [], 2: [], 3: []}
            for name in dict.fromkeys(pkg.__all__):
                obj = getattr(pkg, name)
                groups[_kind(obj)].append(Place(pname, pname, name, obj))
            for k in groups:
                groups[k].sort(key=lambda p: p.name.lower())
            mods = []
            for modname, mod in _modules(pkg):
                names = dict.fromkeys(getattr(mod, "__all__", []))
                places = [Place(pname, modname, n, getattr(mod, n)) for n in names]
                mods.append((modname, mod, places))
            self.packages.append((pname, pkg, groups, mods))
            order += [p for k in (0, 1, 2, 3) for p in groups[k]]
            order += [p for _, _, places in mods for p in places]
        self.order = order
        self.by_qualname = {p.qualname: p for p in order}
        first: dict[tuple, Place] = {}
        for p in order:
            first.setdefault((p.pkg, _key(p.name, p.obj)), p)
        self._first = first
        self.home = {id(p): self._home(p) for p in order}

    def _home(self, p: Place) -> Place:
        key = _key(p.name, p.obj)
        defining = _defining_package(p.obj)
        if defining is not None and defining != p.pkg and (defining, key) in self._first:
            return self._first[(defining, key)]
        if defining is None:
            for q in self._first_packages_below(p.pkg):
                if (q, key) in self._first:
                    return self._first[(q, key)]
        return self._first[(p.pkg, key)]

    def _first_packages_below(self, pkg):
        return [q for q, *_ in self.packages if LAYER.get(q, 0) < LAYER.get(pkg, 0)]

    def home_of(self, p: Place) -> Place:
        return self.home[id(p)]

    def is_home(self, p: Place) -> bool:
        return self.home_of(p) is p

    def documented_classes(self) -> dict[int, str]:
        """id(class) -> qualified name where it is documented in full."""
        return {id(p.obj): p.qualname for p in self.order
                if inspect.isclass(p.obj) and self.is_home(p)}


# -- document builders --------------------------------------------------------------------
_BARE = re.compile(r"(?<![\[\w.])`([A-Za-z_]\w*)`(?!\])")
_DEPRECATED_CALL = re.compile(r"""_deprecated\(\s*["'][^"']*["']\s*,\s*["']([^"']+)["']""")


def _deprecation(fn, doc: str | None) -> str | None:
    """A short note when the member is deprecated, else ``None``."""
    if doc:
        if doc.lstrip().lower().startswith("deprecated"):
            return _inline(doc.split("\n\n", 1)[0].replace("\n", " ").strip())
        return None
    try:
        src = inspect.getsource(fn)
    except (OSError, TypeError):
        return None
    if "_deprecated(" not in src and "DeprecationWarning" not in src:
        return None
    m = _DEPRECATED_CALL.search(src)
    return f"Deprecated; use `{m.group(1)}`." if m else "Deprecated."


class Builder:
    def __init__(self, plan: Plan):
        self.plan = plan
        self.classes = plan.documented_classes()
        self.lines: list[str] = []
        self.anchors: dict[str, str] = {}  # qualified name (or alias) -> anchor, for cross-links
        self.members_of: dict[str, list[str]] = {}  # documented class -> its member names
        self.ids: dict[str, str] = {}  # qualified name -> its HTML id, unique
        self.context: tuple[str, ...] = ()  # where unqualified names in docstrings are looked up
        self.used: set[str] = set()

    def aid(self, qualname: str) -> str:
        """The HTML id of a documented name: ``_anchor(qualname)``, made unique by a suffix
        when two names differ only in case (``invsets.examples.Oscillator`` and ``.oscillator``);
        the first name asked for keeps the plain id."""
        if qualname not in self.ids:
            base = a = _anchor(qualname)
            k = 2
            while a in self.used:
                a, k = f"{base}-{k}", k + 1
            self.ids[qualname] = a
            self.used.add(a)
        return self.ids[qualname]

    def w(self, *lines):
        self.lines.extend(lines)

    def anchor(self, qualname, anchor=None):
        anchor = anchor or self.aid(qualname)
        self.anchors[qualname] = anchor
        self.w(f'<a id="{anchor}"></a>', "")

    def heading(self, level, qualname):
        self.anchor(qualname)
        self.w(f"{'#' * level} `{qualname}`", "")

    def rendered(self, doc: str | None) -> list[str]:
        """:func:`render_doc`, with the public names of the current module or package that a
        docstring mentions unqualified (``:class:`StepResult``` in ``rhsc_core``) linked."""
        out, fenced = [], False
        for line in render_doc(doc):
            if line.lstrip().startswith("```"):
                fenced = not fenced
            elif not fenced:
                line = _BARE.sub(self._bare_link, line)
            out.append(line)
        return out

    def _bare_link(self, m) -> str:
        for prefix in self.context:
            place = self.plan.by_qualname.get(f"{prefix}.{m.group(1)}")
            if place is not None:
                return f"[`{m.group(1)}`](#{self.aid(self.plan.home_of(place).qualname)})"
        return m.group(0)

    def doc(self, obj):
        self.w(*self.rendered(inspect.getdoc(obj)), "")

    # a function
    def function(self, qualname, fn, level=3):
        self.heading(level, qualname)
        self.w("```text", f"{qualname.rsplit('.', 1)[-1]}{signature(fn)}", "```", "")
        self.doc(fn)

    # a constant
    def constant(self, qualname, value, level=3):
        self.heading(level, qualname)
        if inspect.ismodule(value):  # a subpackage in __all__: no repr (it holds a local path)
            self.w(f"The module `{value.__name__}`, importable as an attribute of its package.", "")
            self.doc(value)
            return
        r = _default(value)
        self.w(f"Constant of type `{type(value).__name__}`:", "", "```text", f"{qualname.rsplit('.', 1)[-1]} = {r}", "```", "")

    # a class and its members
    def klass(self, qualname, cls, level=3):
        is_exc = issubclass(cls, BaseException)
        bases = [b for b in cls.__bases__ if b is not object]
        self.heading(level, qualname)
        short = qualname.rsplit(".", 1)[-1]
        if is_exc:
            names = ", ".join(f"`{b.__name__}`" for b in bases)
            self.w(f"Exception; bases: {names}.", "")
        else:
            sig = re.sub(r" -> None$", "", signature(cls))
            self.w("```text", f"class {short}{sig}", "```", "")
            if bases:
                self.w("Bases: " + ", ".join(self._base(b) for b in bases) + ".", "")
        self.doc(cls)
        if is_exc:
            return
        self.members(qualname, cls, level + 1)

    def _base(self, cls) -> str:
        name = self._public_name(cls)
        if id(cls) not in self.classes and any(part.startswith("_") for part in name.split(".")):
            return f"`{name}` (private: its public members are documented with this class)"
        return f"`{name}`"

    def _public_name(self, cls) -> str:
        return self.classes.get(id(cls), f"{cls.__module__}.{cls.__qualname__}")

    def _own_classes(self, cls):
        """``cls`` and its bases from these packages, split into the ones whose members are
        documented here (``cls`` and undocumented private bases) and the documented bases."""
        own, documented = [], []
        for c in cls.__mro__:
            if c is object or (c.__module__ or "").split(".", 1)[0] not in LAYER:
                continue
            if c is cls or id(c) not in self.classes:
                own.append(c)
            else:
                documented.append(c)
        return own, documented

    def members(self, qualname, cls, level):
        short = qualname.rsplit(".", 1)[-1]
        inst = "P" if short == "Polytope" else short[0].lower()
        props, methods, ops, deprecated = [], [], [], []
        fields = getattr(cls, "__dataclass_fields__", None)
        own, documented_bases = self._own_classes(cls)
        seen = set(fields or ())
        for c in own:
            for name, raw in vars(c).items():
                if name in seen:
                    continue
                if name.startswith("__") and name.endswith("__"):
                    if name in OPERATORS and c is cls:
                        ops.append((name, raw))
                    continue
                if name.startswith("_"):
                    continue
                if isinstance(raw, (property, cached_property)):
                    fget = raw.func if isinstance(raw, cached_property) else raw.fget
                    note = _deprecation(fget, inspect.getdoc(fget))
                    kind = "cached property" if isinstance(raw, cached_property) else "property"
                    (deprecated if note else props).append((name, raw, kind, note))
                elif isinstance(raw, (classmethod, staticmethod)) or inspect.isfunction(raw):
                    fn = raw.__func__ if isinstance(raw, (classmethod, staticmethod)) else raw
                    note = _deprecation(fn, inspect.getdoc(fn))
                    kind = "classmethod" if isinstance(raw, classmethod) else (
                        "staticmethod" if isinstance(raw, staticmethod) else "method")
                    (deprecated if note else methods).append((name, raw, kind, note))
                else:
                    continue
                seen.add(name)
        inherited = []
        for c in documented_bases:
            home = self.classes[id(c)]
            names = []
            for name, raw in vars(c).items():
                if name.startswith("_") or name in seen:
                    continue
                member = (property, cached_property, classmethod, staticmethod)
                if isinstance(raw, member) or inspect.isfunction(raw):
                    names.append(name)
                    seen.add(name)
            if names:
                inherited.append((home, names))
        self.members_of[qualname] = [n for n, *_ in props + methods + deprecated]
        if fields:
            self.w(f"**Fields** of the dataclass `{short}`: " + ", ".join(f"`{f}`" for f in fields) + ".", "")
        for home, names in inherited:
            self.w(f"Inherited from [`{home}`](#{self.aid(home)}): " + ", ".join(
                f"[`{n}`](#{self.aid(home + '.' + n)})" for n in names) + ".", "")
        if props:
            self.w(f"{'#' * level} Properties of `{short}`", "")
            for name, raw, kind, _ in props:
                fget = raw.func if isinstance(raw, cached_property) else raw.fget
                ret = ""
                try:
                    ann = inspect.signature(fget).return_annotation
                    ret = _annotation(ann)
                except (TypeError, ValueError):
                    pass
                self.anchor(f"{qualname}.{name}")
                head = f"- **`{inst}.{name}`**" + (f" : `{ret}`" if ret else "") + f" ({kind})"
                body = self.rendered(inspect.getdoc(fget))
                self.w(head, "")
                self.w(*["  " + line if line else "" for line in body], "")
        if methods:
            self.w(f"{'#' * level} Methods of `{short}`", "")
            for name, raw, kind, _ in methods:
                qn = f"{qualname}.{name}"
                if kind == "classmethod":
                    fn, drop, call = getattr(cls, name), False, f"{short}.{name}"
                elif kind == "staticmethod":
                    fn, drop, call = raw.__func__, False, f"{short}.{name}"
                else:
                    fn, drop, call = raw, True, f"{inst}.{name}"
                self.anchor(qn)
                tag = f" ({kind})" if kind != "method" else ""
                self.w(f"{'#' * (level + 1)} `{call}`" + tag, "")
                self.w("```text", f"{call}{signature(fn, drop_first=drop)}", "```", "")
                self.doc(fn)
        if deprecated:
            self.w(f"{'#' * level} Deprecated members of `{short}`", "")
            self.w("Kept for existing code; not for new code.", "")
            for name, raw, kind, note in deprecated:
                static = kind in ("classmethod", "staticmethod")
                call = f"{short}.{name}" if static else f"{inst}.{name}"
                self.anchor(f"{qualname}.{name}")
                self.w(f"- `{call}` ({kind}) -- {note}", "")
        rows = []
        for name, raw in ops:
            expr, meaning = OPERATORS[name]
            doc = inspect.cleandoc(raw.__doc__) if getattr(raw, "__doc__", None) else None
            if doc:
                meaning = _inline(doc.split("\n\n", 1)[0].replace("\n", " "))
            if meaning is None:
                continue
            meaning = meaning.replace("|", "\\|")
            rows.append(f"| `{expr}` | {meaning} |")
        if rows:
            self.w(f"{'#' * level} Operators of `{short}`", "")
            self.w("| expression | meaning |", "|---|---|", *rows, "")

    def entry(self, qualname, obj, level=3):
        if inspect.isclass(obj):
            self.klass(qualname, obj, level)
        elif callable(obj):
            self.function(qualname, obj, level)
        else:
            self.constant(qualname, obj, level)

    def _link(self, home: Place, name: str | None = None) -> str:
        text = f"[`{home.qualname}`](#{self.aid(home.qualname)})"
        return text + (f" (as `{name}`)" if name and name != home.name else "")

    # a package: its names, then its modules
    def package(self, pname, pkg, groups, mods):
        plan = self.plan
        self.anchors[pname] = _package_anchor(pname)
        self.w(f'<a id="{_package_anchor(pname)}"></a>', "", f"## Package `{pname}`", "")
        self.context = (pname,)
        self.w(*self.rendered(inspect.getdoc(pkg)), "")
        for k in (0, 1, 2, 3):
            here = [p for p in groups[k] if plan.is_home(p)]
            if not here:
                continue
            self.w(f"## {KIND_TITLES[k]} of `{pname}`", "")
            for p in here:
                home_module = getattr(p.obj, "__module__", None) or pname
                self.context = tuple(dict.fromkeys([home_module, pname]))
                self.entry(p.qualname, p.obj, level=3)
        elsewhere = [p for k in (0, 1, 2, 3) for p in groups[k] if not plan.is_home(p)]
        if elsewhere:
            self.w(f'<a id="{_package_anchor(pname)}-reexported"></a>', "",
                   f"## Names of `{pname}` re-exported from other packages", "")
            self.w(f"The same objects, documented at their home (`{elsewhere[0].qualname} is "
                   f"{plan.home_of(elsewhere[0]).qualname}`).", "")
            for p in sorted(elsewhere, key=lambda p: p.name.lower()):
                home = plan.home_of(p)
                self.heading(3, p.qualname)
                self.anchors[p.qualname] = self.aid(home.qualname)  # prose links go to the home
                self.w(f"Re-exported from {self._link(home)}.", "")
        self.w(f'<a id="{_package_anchor(pname)}-modules"></a>', "", f"## Modules of `{pname}`", "")
        for modname, mod, places in mods:
            self.w(f'<a id="{_module_anchor(modname)}"></a>', "", f"### `{modname}`", "")
            self.anchors.setdefault(modname, _module_anchor(modname))
            self.context = (modname, pname)
            self.w(*self.rendered(inspect.getdoc(mod)), "")
            above, reexported, new = [], [], []
            for p in places:
                home = plan.home_of(p)
                if home is p:
                    new.append(p)
                elif home.pkg == p.pkg:
                    above.append((p, home))
                else:
                    reexported.append((p, home))
            for p, home in above + reexported:
                self.anchors.setdefault(p.qualname, self.aid(home.qualname))
            if above:
                self.w("Documented above: " + ", ".join(
                    f"[`{p.name}`](#{self.aid(h.qualname)})" for p, h in above) + ".", "")
            if reexported:
                self.w("Re-exported from another package: " + ", ".join(
                    self._link(h, p.name) for p, h in reexported) + ".", "")
            for p in new:
                self.entry(p.qualname, p.obj, level=4)

    def aliases(self):
        """Every other name of a documented object (and of its members) links to its home."""
        plan = self.plan
        for p in plan.order:
            home = plan.home_of(p)
            self.anchors.setdefault(p.qualname, self.aid(home.qualname))
            if inspect.isclass(p.obj) or callable(p.obj):
                defined = f"{getattr(p.obj, '__module__', '')}.{getattr(p.obj, '__qualname__', '')}"
                self.anchors.setdefault(defined, self.aid(home.qualname))
                if inspect.isclass(p.obj):
                    for m in self.members_of.get(home.qualname, []):
                        target = self.aid(f"{home.qualname}.{m}")
                        self.anchors.setdefault(f"{p.qualname}.{m}", target)
                        self.anchors.setdefault(f"{defined}.{m}", target)


def _toc(b: Builder, plan: Plan):
    b.w("## Contents", "")
    for pname, pkg, groups, mods in plan.packages:
        b.w(f"- [Package `{pname}`](#{_package_anchor(pname)})")
        for k in (0, 1, 2, 3):
            here = [p for p in groups[k] if plan.is_home(p)]
            if here:
                b.w(f"  - {KIND_TITLES[k]}: " + ", ".join(
                    f"[`{p.name}`](#{b.aid(p.qualname)})" for p in here))
        elsewhere = sorted((p for k in (0, 1, 2, 3) for p in groups[k] if not plan.is_home(p)),
                           key=lambda p: p.name.lower())
        if elsewhere:
            b.w(f"  - [Re-exported](#{_package_anchor(pname)}-reexported): " + ", ".join(
                f"[`{p.name}`](#{b.aid(plan.home_of(p).qualname)})" for p in elsewhere))
        b.w(f"  - [Modules](#{_package_anchor(pname)}-modules): " + ", ".join(
            f"[`{m}`](#{_module_anchor(m)})" for m, _, _ in mods))
    b.w("")


def build() -> str:
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))  # document the working tree, not an installed copy
    plan = Plan()
    b = Builder(plan)
    b.w(
        "# API reference",
        "",
        "<!-- Generated by docs/build_api.py from the docstrings; do not edit by hand. "
        "Regenerate with `.venv/bin/python docs/build_api.py`. -->",
        "",
        "The public API of the four packages, lowest layer first: `invsets` (polytopes, "
        "invariant sets, the sliding-domain sets), `rhsc_core` (the controller platform: "
        "results, the status vocabulary, the closed loop, fallback, validators, terminal-set "
        "checks), `rhsc_linear` (chapter 4) and `rhsc_nonlinear` (chapter 3).  An object is "
        "documented once, where it is defined; the other packages list it as re-exported, with "
        "a link.  Generated from the numpydoc docstrings by `docs/build_api.py` (`--check` tells "
        "whether this file is up to date).  The user guide is [`guide.md`](guide.md); the map "
        "from the thesis to the code is [`equations.md`](equations.md).  Examples are shown as "
        "plain code with their output as `#` comments; they are run as doctests from the "
        "modules themselves.",
        "",
    )
    _toc(b, plan)
    for pname, pkg, groups, mods in plan.packages:
        b.package(pname, pkg, groups, mods)
    b.aliases()
    text = _crosslink("\n".join(b.lines).rstrip() + "\n", b.anchors)
    text = re.sub(r"\n{3,}", "\n\n", text)
    bad = [ln for ln in text.splitlines() if ln.lstrip().startswith(">>>")]
    if bad:
        raise RuntimeError(f"generated api.md still contains doctest prompts: {bad[:3]}")
    ids = re.findall(r'<a id="([^"]+)"></a>', text)
    dup = sorted({a for a in ids if ids.count(a) > 1})
    if dup:
        raise RuntimeError(f"generated api.md has duplicate anchors: {dup[:5]}")
    return text


def _crosslink(text: str, anchors: dict[str, str]) -> str:
    """Turn `qualified.name` into a link when that name is documented (prose only)."""
    out, fenced = [], False
    pat = re.compile(r"(?<!\[)`([A-Za-z_][\w.]*)`(?!\])")

    def link(m):
        a = anchors.get(m.group(1))
        return f"[`{m.group(1)}`](#{a})" if a else m.group(0)

    for line in text.splitlines():
        if line.startswith("```"):
            fenced = not fenced
            out.append(line)
            continue
        if fenced or line.startswith(("#", "<a id=")):
            out.append(line)
            continue
        out.append(pat.sub(link, line))
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description="Generate docs/api.md from the docstrings of " + ", ".join(PACKAGES) + ".")
    ap.add_argument("--check", action="store_true", help="exit 1 if docs/api.md is out of date")
    ap.add_argument("--out", default=str(OUT), help="output file (default docs/api.md)")
    args = ap.parse_args(argv)
    text = build()
    out = Path(args.out)
    if args.check:
        old = out.read_text(encoding="utf-8") if out.exists() else ""
        if old == text:
            print(f"{out}: up to date")
            return 0
        diff = list(difflib.unified_diff(old.splitlines(), text.splitlines(), str(out), "generated", lineterm=""))
        print("\n".join(diff[:60]))
        if len(diff) > 60:
            print(f"... ({len(diff) - 60} more diff lines)")
        print(f"{out} is out of date: run .venv/bin/python docs/build_api.py", file=sys.stderr)
        return 1
    out.write_text(text, encoding="utf-8")
    print(f"wrote {out} ({len(text.splitlines())} lines)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
