"""The type check: mypy over btcbr/ (configured in pyproject.toml) finds no error.

The cache under .mypy_cache keeps a re-run to a few seconds; a cold run checks every imported
package once (about half a minute)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_mypy_finds_no_error():
    done = subprocess.run([sys.executable, "-m", "mypy"], cwd=ROOT, capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_no_attribute_error_is_silenced():
    """Components name their collaborators, so no attribute is looked up blindly."""
    hits = [f"{path.relative_to(ROOT)}:{n}" for path in sorted((ROOT / "btcbr").rglob("*.py"))
            for n, line in enumerate(path.read_text().splitlines(), 1)
            if "ignore[attr-defined]" in line]
    assert not hits, "\n".join(hits)
