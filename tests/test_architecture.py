"""The layering rule of docs/architecture.md, checked by import-linter on every test run."""

from __future__ import annotations

import os
import pkgutil
import subprocess
import sys
from pathlib import Path

import btcbr

ROOT = Path(__file__).resolve().parent.parent
LAYERED = {"cli", "tui", "manager", "groot2", "cognition", "compile", "sim", "casebase", "nodes",
           "goals", "trace", "dialogue", "rtdl", "recovery", "taxonomy", "paths",
           "core"}


def test_the_import_contracts_hold():
    lint = Path(sys.executable).with_name("lint-imports")  # the test extra installs it
    done = subprocess.run([str(lint), "--no-cache"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_every_top_level_module_has_a_layer():
    names = {m.name for m in pkgutil.iter_modules(btcbr.__path__)}
    assert names == LAYERED, "add the new module to a layer in pyproject.toml"


HEAVY = ("pybullet", "xmlschema", "lxml", "py_trees", "numpy", "textual", "experta", "rapidfuzz",
         "psycopg", "rich", "pydot")


def test_light_commands_import_only_what_they_use(tmp_path):
    """`btcbr --help` and `btcbr actions` build the parser and read the taxonomy, `btcbr cases
    list` reads the store's rows: none of the heavy packages load (bench/startup.py measures
    the time this saves). The case base is seeded first, in its own process."""
    env = {**os.environ, "BTCBR_DB": str(tmp_path / "cases.db")}
    seed = subprocess.run([sys.executable, "-m", "btcbr.cli", "cases", "list"], cwd=ROOT,
                          env=env, capture_output=True, text=True)
    assert seed.returncode == 0, seed.stderr
    probe = ("import sys, contextlib, io\n"
             "from btcbr.cli import main\n"
             "for argv in (['--help'], ['actions'], ['cases', 'list']):\n"
             "    with contextlib.redirect_stdout(io.StringIO()):\n"
             "        try:\n"
             "            main(argv)\n"
             "        except SystemExit:\n"
             "            pass\n"
             f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))\n")
    done = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, env=env, capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
