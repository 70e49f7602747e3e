"""The layering rule of docs/architecture.md, checked by import-linter on every test run."""

from __future__ import annotations

import pkgutil
import subprocess
import sys
from pathlib import Path

import btcbr

ROOT = Path(__file__).resolve().parent.parent
LAYERED = {"cli", "tui", "manager", "cognition", "compile", "sim", "casebase", "nodes", "trace",
           "dialogue", "rtdl", "taxonomy", "paths", "core"}
SHIMS = {"errors"}  # moved to btcbr.core; kept while in-flight branches still import them


def test_the_import_contracts_hold():
    lint = Path(sys.executable).with_name("lint-imports")  # the test extra installs it
    done = subprocess.run([str(lint), "--no-cache"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_every_top_level_module_has_a_layer():
    names = {m.name for m in pkgutil.iter_modules(btcbr.__path__)}
    assert names - SHIMS == LAYERED, "add the new module to a layer in pyproject.toml"
