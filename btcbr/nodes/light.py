"""`Light`: a py_trees `Behaviour` that costs less to build (the nodes of a compiled case).

A compiled case has some forty nodes and a first tick touches a handful: `Behaviour.__init__`'s
`uuid.uuid4()` (a system call for 16 random bytes), its `Logger` and its tick generator were
most of what building a node cost. `Light.__init__` sets what `Behaviour.__init__` sets, but
`id` is a UUID from a per-process counter (unique in the process, as py_trees needs: ids are
compared and used as keys), and `logger` and `iterator` are made when first used. Mixed in
*after* a py_trees class (`class Step(composites.Sequence, Light)`), it takes the place of
`Behaviour.__init__` under Composite's, Decorator's and Selector's own `__init__`s.
"""

from __future__ import annotations

import itertools
import uuid
from collections.abc import Iterator
from functools import cached_property

from py_trees import behaviour, common, logging

#: one random base per process, then a counter: unique ids without a system call per node
_IDS = itertools.count(uuid.uuid4().int & ~0xFFFFFFFFFFFF)


class Light(behaviour.Behaviour):
    """`Behaviour` with a counter id and a logger and tick generator made on first use."""

    def __init__(self, name: str) -> None:
        if not isinstance(name, str):
            raise TypeError(f"a behaviour name should be a string, but you passed in {type(name)}")
        self.id = uuid.UUID(int=next(_IDS))
        self.name = name
        self.blackboards = []
        self.qualified_name = f"{self.__class__.__qualname__}/{name}"
        self.status = common.Status.INVALID
        self.parent = None
        self.children = []
        self.feedback_message = ""
        self.blackbox_level = common.BlackBoxLevel.NOT_A_BLACKBOX

    @cached_property
    def logger(self) -> logging.Logger:  # type: ignore[override]
        return logging.Logger(self.name)

    @cached_property
    def iterator(self) -> Iterator[behaviour.Behaviour]:  # type: ignore[override]
        return self.tick()
