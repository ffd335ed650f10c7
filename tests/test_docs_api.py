"""docs/api.md is generated from the docstrings: it must be up to date with the code."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_api_reference_is_up_to_date():
    res = subprocess.run([sys.executable, str(ROOT / "docs" / "build_api.py"), "--check"],
                         capture_output=True, text=True, cwd=ROOT)
    assert res.returncode == 0, "docs/api.md is stale: run .venv/bin/python docs/build_api.py\n" + res.stdout[-2000:]
