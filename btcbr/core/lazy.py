"""Package attributes that load on first use (PEP 562), so `btcbr --help` does not start
PyBullet, xmlschema or numpy: `import btcbr.sim.faults` runs only `btcbr/sim/__init__.py`."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def exports(package: str, names: Mapping[str, tuple[str, ...]]
            ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """`__getattr__` and `__dir__` for `package`, whose `names[module]` live in
    `package.module`. Each name is imported once, on first access."""
    where = {name: module for module, group in names.items() for name in group}

    def __getattr__(name: str) -> Any:
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{where[name]}"), name)
        setattr(importlib.import_module(package), name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(importlib.import_module(package))) | set(where))

    return __getattr__, __dir__
