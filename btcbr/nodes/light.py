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
from collections.abc import Iterable, Iterator
from functools import cached_property

from py_trees import behaviour, blackboard, common, logging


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

    @cached_property
    def id(self) -> uuid.UUID:  # type: ignore[override]
        return uuid.uuid4()

    @cached_property
    def logger(self) -> logging.Logger:  # type: ignore[override]
        return logging.Logger(self.name)

    @cached_property
    def iterator(self) -> Iterator[behaviour.Behaviour]:  # type: ignore[override]
        return self.tick()

    @cached_property
    def blackboards(self) -> list[blackboard.Client]:  # type: ignore[override]
        return []

    def adopt(self, children: Iterable[behaviour.Behaviour]) -> None:
        """Make `children` this node's, in order, as py_trees' `add_child` does for each."""
        for child in children:
            if child.parent is not None:
                raise RuntimeError(f"behaviour '{child.name}' already has parent "
                                   f"'{child.parent.name}'")
            child.parent = self
            self.children.append(child)
