"""Every third-party package the product imports is declared in pyproject.toml.

A package that is only installed because something else pulls it in (rich via textual) works on
this machine and breaks on the day the other one drops it; the wheel's metadata must say it.
"""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from importlib.metadata import packages_distributions
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def imported_top_levels(package: Path) -> dict[str, str]:
    """Top-level module name -> one file importing it, for every import in `package` (also the
    ones inside functions: the lazy imports are imports too)."""
    found: dict[str, str] = {}
    for path in sorted(package.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                found.setdefault(name.split(".")[0], str(path.relative_to(ROOT)))
    return found


def normalise(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def declared(extra: str | None = None) -> set[str]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    specs = project["dependencies"] if extra is None else project["optional-dependencies"][extra]
    return {normalise(re.match(r"[A-Za-z0-9_.-]+", spec).group()) for spec in specs}


def undeclared(package: Path, allowed: set[str]) -> dict[str, str]:
    dists = packages_distributions()
    local = {p.stem for p in package.iterdir()} | {"btcbr", "tests"}
    missing = {}
    for module, where in imported_top_levels(package).items():
        if module in sys.stdlib_module_names or module in local:
            continue
        owners = {normalise(d) for d in dists.get(module, [module])}
        if not owners & allowed:
            missing[module] = where
    return missing


def test_the_product_declares_every_package_it_imports():
    assert undeclared(ROOT / "btcbr", declared()) == {}


def test_the_tests_and_benchmarks_declare_every_package_they_import():
    assert undeclared(ROOT / "tests", declared() | declared("test")) == {}
    assert undeclared(ROOT / "bench", declared() | declared("bench") | declared("test")) == {}
