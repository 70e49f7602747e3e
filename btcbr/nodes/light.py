"""`Light`: a py_trees `Behaviour` that costs less to build (the nodes of a compiled case).

A compiled case has some forty nodes and a first tick touches a handful: `Behaviour.__init__`'s
`uuid.uuid4()` (a system call for 16 random bytes), its `Logger`, tick generator and list of
blackboard clients were most of what building a node cost, and what a discarded tree left for
the garbage collector. `Light.__init__` sets what `Behaviour.__init__` sets, but `id`,
`logger`, `iterator` and `blackboards` are made when first used (a real `uuid4` then), and
a composite takes its children with `adopt` (py_trees' `add_child` reads each child's id).
Mixed in *after* a py_trees class (`class Step(composites.Sequence, Light)`), it takes the
place of `Behaviour.__init__` under Composite's, Decorator's and Selector's own `__init__`s.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable, Iterable, Iterator
from typing import Any, Generic, TypeVar

from py_trees import behaviour, blackboard, common, logging

T = TypeVar("T")


class _OnFirstUse(Generic[T]):
    """`functools.cached_property` without its lock (Python 3.11 takes an `RLock` on every
    first read; a tree is built and ticked in one thread): the value is made on the first
    read and kept in the instance's `__dict__`, where later reads find it."""

    def __init__(self, make: Callable[[Any], T]) -> None:
        self.make = make
        self.name = make.__name__

    def __get__(self, instance: Any, owner: type | None = None) -> T:
        if instance is None:
            return self  # type: ignore[return-value]
        value = instance.__dict__[self.name] = self.make(instance)
        return value


class Light(behaviour.Behaviour):
    """`Behaviour` whose id, logger, tick generator and client list are made on first use."""

    def __init__(self, name: str) -> None:
        if not isinstance(name, str):
            raise TypeError(f"a behaviour name should be a string, but you passed in {type(name)}")
        self.name = name
        self.qualified_name = f"{self.__class__.__qualname__}/{name}"
        self.status = common.Status.INVALID
        self.parent = None
        self.children = []
        self.feedback_message = ""
        self.blackbox_level = common.BlackBoxLevel.NOT_A_BLACKBOX

    @_OnFirstUse
    def id(self) -> uuid.UUID:
        return uuid.uuid4()

    @_OnFirstUse
    def logger(self) -> logging.Logger:
        return logging.Logger(self.name)

    @_OnFirstUse
    def iterator(self) -> Iterator[behaviour.Behaviour]:
        return self.tick()

    @_OnFirstUse
    def blackboards(self) -> list[blackboard.Client]:
        return []

    def adopt(self, children: Iterable[behaviour.Behaviour]) -> None:
        """Make `children` this node's, in order, as py_trees' `add_child` does for each."""
        for child in children:
            if child.parent is not None:
                raise RuntimeError(f"behaviour '{child.name}' already has parent "
                                   f"'{child.parent.name}'")
            child.parent = self
            self.children.append(child)
