"""The action registry: taxonomy name -> leaf class, like a BehaviorTree.CPP factory.

The compiler asks `create(step, subtask)` for each RTDL atomic action; an unknown name raises
`KeyError` (the compiler turns it into a load-time error). Leaves register themselves by their
class-level `actions` tuple: the category modules in `MODULES` are scanned once, on first use, and
any other class joins with the `register` decorator — so a new action needs no compiler edit.

    from btcbr.nodes import registry
    leaf = registry.create(AtomicAction("3.2", "Navigation"), subtask)
    registry.names()            # every registered action name
    registry.get("Navigation")  # the class

    @registry.register
    class Sing(SkillNode):
        actions = ("Sing",)
"""

from __future__ import annotations

import importlib
import inspect
from functools import cache

from btcbr.nodes.base import ActionNode
from btcbr.rtdl.model import AtomicAction, SubTask

MODULES = ("btcbr.nodes.movement", "btcbr.nodes.grasping", "btcbr.nodes.interaction",
           "btcbr.nodes.vision")


class Registry:
    """Name -> ActionNode subclass; one class per name."""

    def __init__(self) -> None:
        self._classes: dict[str, type[ActionNode]] = {}
        self._names: frozenset[str] | None = None  # made on use, until the next `register`

    def register(self, cls: type[ActionNode]) -> type[ActionNode]:
        """Add `cls` under each name in `cls.actions` (usable as a class decorator)."""
        if not cls.actions:
            raise ValueError(f"{cls.__name__} declares no actions")
        for name in cls.actions:
            other = self._classes.get(name)
            if other is not None and other is not cls:
                raise ValueError(f"action {name} is implemented by both {other.__name__} "
                                 f"and {cls.__name__}")
            self._classes[name] = cls
        self._names = None
        return cls

    def scan(self, module_name: str) -> None:
        """Register every ActionNode subclass defined in the module that names its actions."""
        module = importlib.import_module(module_name)
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if (issubclass(cls, ActionNode) and cls.__module__ == module.__name__
                    and "actions" in vars(cls) and cls.actions):
                self.register(cls)

    def get(self, name: str) -> type[ActionNode]:
        try:
            return self._classes[name]
        except KeyError:
            raise KeyError(f"no leaf implements the action '{name}'") from None

    def names(self) -> frozenset[str]:
        """Every registered action name (one set until the next `register`: every compile
        asks)."""
        if self._names is None:
            self._names = frozenset(self._classes)
        return self._names

    def create(self, step: AtomicAction, subtask: SubTask) -> ActionNode:
        cls = self._classes.get(step.name)
        return (cls or self.get(step.name))(step, subtask)  # get: the KeyError that says why

    def __contains__(self, name: object) -> bool:
        return name in self._classes


@cache
def default() -> Registry:
    """The registry of the shipped leaves (built once)."""
    registry = Registry()
    for module_name in MODULES:
        registry.scan(module_name)
    return registry


def register(cls: type[ActionNode]) -> type[ActionNode]:
    """Class decorator: add a leaf class to the default registry."""
    return default().register(cls)


def get(name: str) -> type[ActionNode]:
    return default().get(name)


def names() -> frozenset[str]:
    return default().names()


def create(step: AtomicAction, subtask: SubTask) -> ActionNode:
    """The leaf for `step` (KeyError if no class implements its name)."""
    return default().create(step, subtask)
