"""Generate ``docs/api.md``, the API reference, from the numpydoc docstrings of :mod:`invsets`.

Usage, from the repository root::

    .venv/bin/python docs/build_api.py           # (re)write docs/api.md
    .venv/bin/python docs/build_api.py --check   # exit 1 if docs/api.md is out of date

What is documented:

1. every name in ``invsets.__all__`` (classes with their public members -- for
   :class:`invsets.Polytope` also its operators --, functions, constants, exceptions);
2. every module of the package (``pkgutil.walk_packages``, except ``__main__``): its
   docstring and the names of its ``__all__`` not already documented in part 1.

Signatures come from :func:`inspect.signature`, text from :func:`inspect.getdoc`.  The
numpydoc sections become Markdown; doctest examples become fenced ``python`` blocks *without*
prompts (outputs as ``#`` comments), so pytest's ``--doctest-glob='*.md'`` finds no example in
``api.md`` -- the examples are already run from the modules themselves.  The output is
deterministic (no dates, no addresses), which is what ``--check`` relies on.  Standard library
only.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import inspect
import pkgutil
import re
import sys
from functools import cached_property
from pathlib import Path

HERE = Path(__file__).resolve().parent
OUT = HERE / "api.md"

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


# -- document builders --------------------------------------------------------------------
def _anchor(qualname: str) -> str:
    return qualname.replace(".", "-").lower()


class Builder:
    def __init__(self):
        self.lines: list[str] = []
        self.documented: dict[int, str] = {}  # id(obj) -> qualified name already documented
        self.anchors: dict[str, str] = {}  # qualified name (or alias) -> anchor, for cross-links

    def w(self, *lines):
        self.lines.extend(lines)

    def heading(self, level, qualname):
        self.anchors[qualname] = _anchor(qualname)
        self.w(f'<a id="{_anchor(qualname)}"></a>', "", f"{'#' * level} `{qualname}`", "")

    def doc(self, obj):
        self.w(*render_doc(inspect.getdoc(obj)), "")

    # a function
    def function(self, qualname, fn, level=3):
        self.documented[id(fn)] = qualname
        self.heading(level, qualname)
        self.w("```text", f"{qualname.rsplit('.', 1)[-1]}{signature(fn)}", "```", "")
        self.doc(fn)

    # a constant
    def constant(self, qualname, value, level=3):
        self.documented[id(value)] = qualname
        self.heading(level, qualname)
        r = _default(value)
        self.w(f"Constant of type `{type(value).__name__}`:", "", "```text", f"{qualname.rsplit('.', 1)[-1]} = {r}", "```", "")

    # a class and its members
    def klass(self, qualname, cls, level=3):
        self.documented[id(cls)] = qualname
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
                self.w("Bases: " + ", ".join(f"`{b.__module__}.{b.__qualname__}`" for b in bases) + ".", "")
        self.doc(cls)
        if is_exc:
            return
        self.members(qualname, cls, level + 1)

    def members(self, qualname, cls, level):
        short = qualname.rsplit(".", 1)[-1]
        inst = "P" if short == "Polytope" else short[0].lower()
        props, methods, ops = [], [], []
        fields = getattr(cls, "__dataclass_fields__", None)
        for name, raw in vars(cls).items():
            if name.startswith("__") and name.endswith("__"):
                if name in OPERATORS:
                    ops.append((name, raw))
                continue
            if name.startswith("_"):
                continue
            if fields is not None and name in fields:
                continue
            if isinstance(raw, (property, cached_property)):
                props.append((name, raw))
            elif isinstance(raw, (classmethod, staticmethod)) or inspect.isfunction(raw):
                methods.append((name, raw))
        if fields:
            self.w(f"**Fields** of the dataclass `{short}`: " + ", ".join(f"`{f}`" for f in fields) + ".", "")
        if props:
            self.w(f"{'#' * level} Properties of `{short}`", "")
            for name, raw in props:
                kind = "cached property" if isinstance(raw, cached_property) else "property"
                fget = raw.func if isinstance(raw, cached_property) else raw.fget
                ret = ""
                try:
                    ann = inspect.signature(fget).return_annotation
                    ret = _annotation(ann)
                except (TypeError, ValueError):
                    pass
                self.w(f'<a id="{_anchor(qualname + "." + name)}"></a>', "")
                self.anchors[f"{qualname}.{name}"] = _anchor(f"{qualname}.{name}")
                head = f"- **`{inst}.{name}`**" + (f" : `{ret}`" if ret else "") + f" ({kind})"
                body = render_doc(inspect.getdoc(fget))
                self.w(head, "")
                self.w(*["  " + line if line else "" for line in body], "")
        if methods:
            self.w(f"{'#' * level} Methods of `{short}`", "")
            for name, raw in methods:
                qn = f"{qualname}.{name}"
                if isinstance(raw, classmethod):
                    fn, kind, drop = getattr(cls, name), "classmethod", False
                    call = f"{short}.{name}"
                elif isinstance(raw, staticmethod):
                    fn, kind, drop = raw.__func__, "staticmethod", False
                    call = f"{short}.{name}"
                else:
                    fn, kind, drop = raw, None, True
                    call = f"{inst}.{name}"
                self.w(f'<a id="{_anchor(qn)}"></a>', "")
                self.anchors[qn] = _anchor(qn)
                self.w(f"{'#' * (level + 1)} `{call}`" + (f" ({kind})" if kind else ""), "")
                self.w("```text", f"{call}{signature(fn, drop_first=drop)}", "```", "")
                self.doc(fn)
        if ops:
            self.w(f"{'#' * level} Operators of `{short}`", "")
            self.w("| expression | meaning |", "|---|---|")
            for name, raw in ops:
                expr, meaning = OPERATORS[name]
                doc = inspect.cleandoc(raw.__doc__) if getattr(raw, "__doc__", None) else None
                if doc:
                    meaning = _inline(doc.split("\n\n", 1)[0].replace("\n", " "))
                if meaning is None:
                    continue
                meaning = meaning.replace("|", "\\|")
                self.w(f"| `{expr}` | {meaning} |")
            self.w("")

    def entry(self, qualname, obj, level=3):
        if inspect.isclass(obj):
            self.klass(qualname, obj, level)
        elif callable(obj):
            self.function(qualname, obj, level)
        else:
            self.constant(qualname, obj, level)


def _kind(obj) -> int:
    if inspect.isclass(obj):
        return 3 if issubclass(obj, BaseException) else 0
    if callable(obj):
        return 1
    return 2


def build() -> str:
    import invsets

    b = Builder()
    b.w(
        "# invsets API reference",
        "",
        "<!-- Generated by docs/build_api.py from the docstrings; do not edit by hand. "
        "Regenerate with `.venv/bin/python docs/build_api.py`. -->",
        "",
        "Generated from the numpydoc docstrings by `docs/build_api.py` "
        "(`--check` tells whether this file is up to date).  The user guide is "
        "[`guide.md`](guide.md).  Examples are shown as plain code with their output as "
        "`#` comments; they are run as doctests from the modules themselves.",
        "",
    )
    names = list(dict.fromkeys(invsets.__all__))
    groups = {0: [], 1: [], 2: [], 3: []}
    for name in names:
        groups[_kind(getattr(invsets, name))].append(name)
    titles = {0: "Classes", 1: "Functions", 2: "Constants", 3: "Exceptions"}
    modules = _modules(invsets)
    # table of contents
    b.w("## Contents", "")
    b.w("- [Top-level package `invsets`](#top-level)")
    for k in (0, 1, 2, 3):
        if groups[k]:
            b.w(f"  - {titles[k]}: " + ", ".join(
                f"[`{n}`](#{_anchor('invsets.' + n)})" for n in sorted(groups[k], key=str.lower)))
    b.w("- [Modules](#modules)")
    for modname, _ in modules:
        b.w(f"  - [`{modname}`](#{_anchor(modname)})")
    b.w("")
    b.w('<a id="top-level"></a>', "", "## Top-level package `invsets`", "")
    b.w(*render_doc(inspect.getdoc(invsets)), "")
    for k in (0, 1, 2, 3):
        if not groups[k]:
            continue
        b.w(f"## {titles[k]}", "")
        for name in sorted(groups[k], key=str.lower):
            b.entry(f"invsets.{name}", getattr(invsets, name), level=3)
    b.w('<a id="modules"></a>', "", "## Modules", "")
    for modname, mod in modules:
        b.heading(3, modname)
        b.w(*render_doc(inspect.getdoc(mod)), "")
        public = list(dict.fromkeys(getattr(mod, "__all__", [])))
        seen = [(n, getattr(mod, n)) for n in public if id(getattr(mod, n)) in b.documented]
        new = [(n, getattr(mod, n)) for n in public if id(getattr(mod, n)) not in b.documented]
        for n, o in seen:
            b.anchors.setdefault(f"{modname}.{n}", _anchor(b.documented[id(o)]))
        if seen:
            b.w("Documented above: " + ", ".join(
                f"[`{n}`](#{_anchor(b.documented[id(o)])})" for n, o in seen) + ".", "")
        for n, o in new:
            b.entry(f"{modname}.{n}", o, level=4)
    # aliases: a class member is also reachable through the module that defines the class
    for qn in list(b.anchors):
        if qn.startswith("invsets.") and qn.count(".") == 2:
            top, cls_name, member = qn.split(".")
            obj = getattr(invsets, cls_name, None)
            if inspect.isclass(obj):
                b.anchors.setdefault(f"{obj.__module__}.{cls_name}.{member}", b.anchors[qn])
    text = _crosslink("\n".join(b.lines).rstrip() + "\n", b.anchors)
    text = re.sub(r"\n{3,}", "\n\n", text)
    bad = [ln for ln in text.splitlines() if ln.lstrip().startswith(">>>")]
    if bad:
        raise RuntimeError(f"generated api.md still contains doctest prompts: {bad[:3]}")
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


def _modules(pkg):
    mods = [(pkg.__name__, pkg)]
    for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
        if info.name.rsplit(".", 1)[-1].startswith("_"):
            continue
        mods.append((info.name, importlib.import_module(info.name)))
    mods = [m for m in mods if m[0] != pkg.__name__]
    return sorted(mods)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Generate docs/api.md from the invsets docstrings.")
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
