"""Helpers shared by the benchmark scripts (machine facts for the result tables).

The scripts remove their own folder from ``sys.path`` (``benchmarks/invsets.py`` would shadow
the package), so they load this file by path.
"""

from __future__ import annotations

import os
import platform
import subprocess
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path


def cpu_model() -> str:
    """The CPU's model name from ``/proc/cpuinfo`` (``platform.processor()`` or "unknown" elsewhere)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def git_commit(root) -> str:
    """Short hash of ``HEAD`` of the checkout at ``root``, or "unknown"."""
    try:
        return subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"



def machine(*packages) -> dict:
    """Machine facts and versions for a result table: ``nproc``, ``cpu``, ``platform``, ``python``
    and the version of each named distribution (e.g. ``"numpy"``, ``"pycddlib"``)."""
    info = {"nproc": os.cpu_count(), "cpu": cpu_model(), "platform": platform.platform(),
            "python": platform.python_version()}
    for name in packages:
        try:
            info[name] = version(name)
        except PackageNotFoundError:
            info[name] = "not installed"
    return info


def code_state(root, pkg) -> str:
    """Which code was measured: the commit of ``root``, and whether the imported package directory
    ``pkg`` equals ``invsets/`` at ``HEAD`` (compared file by file through git blob hashes, so a run
    on a clean export of the commit is recognised as such)."""

    def git(*args):
        return subprocess.run(["git", *args], cwd=root, capture_output=True, text=True, check=True).stdout

    pkg = Path(pkg).resolve()
    try:
        head = git("rev-parse", "--short", "HEAD").strip()
        tracked = {}
        for line in git("ls-tree", "-r", "HEAD", "--", "invsets").splitlines():
            meta, path = line.split("\t", 1)
            tracked[Path(path).relative_to("invsets").as_posix()] = meta.split()[2]
        local = {p.relative_to(pkg).as_posix(): p for p in pkg.rglob("*.py")}
        changed = sorted(k for k in set(tracked) | set(local) if k.endswith(".py") and (
            k not in local or k not in tracked
            or git("hash-object", str(local[k])).strip() != tracked[k]))
    except (OSError, subprocess.CalledProcessError, ValueError):
        return "unknown"
    where = "" if pkg == (Path(root) / "invsets").resolve() else f", imported from `{pkg}`"
    if changed:
        return f"`{head}` with local changes in invsets/ ({', '.join(changed)}){where}"
    return f"`{head}`, invsets/ identical to the commit{where}"
