"""`Light`: a py_trees `Behaviour` that costs less to build (the nodes of a compiled case).

A compiled case has some forty nodes and a first tick touches a handful: `Behaviour.__init__`'s
`uuid.uuid4()` (a system call for 16 random bytes), its `Logger`, tick generator and list of
blackboard clients were most of what building a node cost, and what a discarded tree left for
the garbage collector. A `Light` node has what `Behaviour.__init__` gives, but `id`,
`logger`, `iterator`, `blackboards` and `qualified_name` are made when first used (a real
`uuid4` then), the attributes every new node has alike are class defaults, and a composite
takes its children with `adopt` (py_trees' `add_child` reads each child's id). Mixed in
*after* a py_trees class (`class Step(composites.Sequence, Light)`), it takes the place of
`Behaviour.__init__` under Composite's, Decorator's and Selector's own `__init__`s; the
composites below set their py_trees attributes themselves.

Ticking: py_trees' `tick` and `stop` format a debug line on every call (`f"{self.status}->
{new_status}"` and the like), whether anything logs or not, and a leaf's tick lists `Status`
to check what `update` returned. `Light` and the composites below (`Sequence`, `Selector`,
`Retry`: py_trees' own, subclassed) do what py_trees 2.6 does there, in the same order, without
those lines; py_trees' debug log (`py_trees.logging.level = DEBUG`) does not show these nodes.
"""

from __future__ import annotations

import copy
import itertools
import uuid
from collections import abc
from collections.abc import Callable, Iterator, Mapping
from typing import Any, Generic, TypeVar

from py_trees import behaviour, blackboard, common, composites, decorators, logging
from py_trees.common import Status

from btcbr.nodes import blackboard as keys

T = TypeVar("T")
_STATUSES = tuple(Status)
#: The statuses as module constants: `Status.RUNNING` is a lookup through the Enum metaclass's
#: attribute hook (some 0.1 µs on Python 3.11), and a tick compares statuses dozens of times.
INVALID, RUNNING, SUCCESS, FAILURE = Status.INVALID, Status.RUNNING, Status.SUCCESS, Status.FAILURE
_NOT_A_BLACKBOX = common.BlackBoxLevel.NOT_A_BLACKBOX


class OnFirstUse(Generic[T]):
    """`functools.cached_property` without its lock (Python 3.11 takes an `RLock` on every
    first read; a tree is built and ticked in one thread): the value is made on the first
    read and kept in the instance's `__dict__`, where later reads find it."""

    def __init__(self, make: Callable[[Any], T]) -> None:
        self.make = make
        self.name = make.__name__

    def __get__(self, instance: Any, owner: type | None = None) -> T:
        if instance is None:
            return self  # type: ignore[return-value]
        value = self.make(instance)
        setattr(instance, self.name, value)  # (not through `__dict__`: that would make one)
        return value


class Light(behaviour.Behaviour):
    """`Behaviour` whose id, logger, tick generator and client list are made on first use, and
    whose status, parent, feedback message and black-box level start as class defaults (what
    `Behaviour.__init__` sets; a node keeps its own once they change)."""

    status = INVALID
    _ticks: Iterator[behaviour.Behaviour] | None = None  # `iterator`'s
    parent: behaviour.Behaviour | None = None
    feedback_message = ""
    blackbox_level = _NOT_A_BLACKBOX

    def __init__(self, name: str) -> None:
        if not isinstance(name, str):
            raise TypeError(f"a behaviour name should be a string, but you passed in {type(name)}")
        self.name = name
        self.children = []

    @OnFirstUse
    def qualified_name(self) -> str:
        return f"{self.__class__.__qualname__}/{self.name}"

    @OnFirstUse
    def id(self) -> uuid.UUID:
        return uuid.uuid4()

    @OnFirstUse
    def logger(self) -> logging.Logger:
        return logging.Logger(self.name)

    @property
    def iterator(self) -> Iterator[behaviour.Behaviour]:
        """The generator py_trees' `tick_once` runs: made on first use, anew after a stop."""
        if self._ticks is None:
            self._ticks = self.tick()
        return self._ticks

    @iterator.setter
    def iterator(self, ticks: Iterator[behaviour.Behaviour]) -> None:
        self._ticks = ticks

    @OnFirstUse
    def blackboards(self) -> list[blackboard.Client]:
        return []

    def tick(self) -> Iterator[behaviour.Behaviour]:
        """`Behaviour.tick`: initialise unless running, update, stop when done; yield self."""
        if self.status is not RUNNING:
            self.initialise()
        self._conclude()
        yield self

    def _conclude(self) -> None:
        """The end of a tick: `update`'s status (INVALID if it is none), stopping when done."""
        new_status = self.update()
        if new_status not in _STATUSES:
            self.logger.error(f"A behaviour returned an invalid status, setting to INVALID "
                              f"[{new_status}][{self.name}]")
            new_status = INVALID
        if new_status is not RUNNING:
            self.stop(new_status)
        self.status = new_status

    def stop(self, new_status: Status) -> None:
        """`Behaviour.stop`: terminate, take the status; the next tick starts afresh."""
        self.terminate(new_status)
        self.status = new_status
        self._ticks = None  # a fresh generator on first use, as py_trees'

    def adopt(self, children: abc.Sequence[behaviour.Behaviour]) -> None:
        """Make `children` this node's, in order, as py_trees' `add_child` does for each."""
        for child in children:
            if child.parent is not None:
                raise RuntimeError(f"behaviour '{child.name}' already has parent "
                                   f"'{child.parent.name}'")
            child.parent = self
        self.children += children


def _ignore(result: Any) -> None:
    return None


class Wiring:
    """What a setup gave the nodes of a compiled case: `robot=`, `dialogue=`, `emit=` and
    `namespace=` of the run's blackboard with its `board` (a `Scope` of it, made when none is
    given), and all it gave (`given`). The `Wired` nodes of one tree share one: the
    tree's setup takes its arguments once (`take`) instead of wiring some forty nodes one by
    one, and a node built into the tree later shares it as well."""

    def __init__(self) -> None:
        self.given: Mapping[str, Any] = {}
        self.robot: Any = None
        self.dialogue: Any = None
        self.emit: Callable[[Any], None] = _ignore
        self.namespace = keys.NAMESPACE
        self.board = keys.Scope()

    def take(self, kwargs: Mapping[str, Any]) -> None:
        """Take a setup's arguments (what they do not name stays as it was); a `board` of
        another namespace than the one named is not taken."""
        self.given = {**self.given, **kwargs} if self.given else kwargs  # (never changed)
        get = kwargs.get
        self.robot = get("robot", self.robot)
        self.dialogue = get("dialogue", self.dialogue)
        self.emit = get("emit", self.emit)
        namespace = get("namespace", self.namespace)
        board = get("board")
        if board is not None and board.namespace == namespace:
            self.board = board
        elif namespace != self.namespace:
            self.board = keys.Scope(namespace)
        self.namespace = namespace

    def joined(self, kwargs: Mapping[str, Any]) -> Wiring:
        """A copy of this wiring that has taken `kwargs` as well (this one stays as it is)."""
        other = copy.copy(self)
        other.take(kwargs)
        return other


UNWIRED = Wiring()  # what a node has before any setup (never changed: `Wired.wire` copies)


class Wired:
    """A node whose setup arguments are a `Wiring`, mixed in first. The compiler gives the
    nodes of a tree their tree's (`wiring`), which the tree's setup fills once; a node set up
    on its own (`setup`, `wire`) takes a copy of its own with the arguments added."""

    wiring: Wiring = UNWIRED

    def setup(self, **kwargs: Any) -> None:
        self.wire(kwargs)

    def wire(self, kwargs: Mapping[str, Any]) -> None:
        self.wiring = self.wiring.joined(kwargs)


class _Composite:
    """What the light `Sequence` and `Selector` share (first in their bases): py_trees'
    `__init__`, children adopted, and `Composite.stop` as above."""

    current_child: behaviour.Behaviour | None = None
    memory = True
    _ticks: Iterator[behaviour.Behaviour] | None

    def __init__(self: Any, name: str, memory: bool = True,
                 children: abc.Sequence[behaviour.Behaviour] = ()) -> None:
        if not isinstance(name, str):
            raise TypeError(f"a behaviour name should be a string, but you passed in {type(name)}")
        self.name = name
        self.children: list[behaviour.Behaviour] = []
        if not memory:  # (the class's current_child and memory otherwise: None and True)
            self.memory = memory
        self.adopt(children)

    def stop(self: Any, new_status: Status = INVALID) -> None:
        """`Composite.stop`: INVALID stops the children that ran and forgets the current one."""
        if new_status is INVALID:
            self.current_child = None
            for child in self.children:
                if child.status is not INVALID:
                    child.stop(new_status)
        self.terminate(new_status)
        self.status = new_status
        self._ticks = None


class Sequence(_Composite, composites.Sequence, Light):
    """py_trees' `Sequence` (memory or not), ticked and stopped as above."""

    def tick(self) -> Iterator[behaviour.Behaviour]:
        index = 0
        children = self.children
        if self.status is not RUNNING:
            self.current_child = children[0] if children else None
            for child in children:
                if child.status is not INVALID:
                    child.stop(INVALID)
            self.initialise()
        elif self.memory and self.current_child is not None:
            index = children.index(self.current_child)
        else:
            self.current_child = children[0] if children else None
        if not children:
            self.current_child = None
            self.stop(SUCCESS)
            yield self
            return
        for child in itertools.islice(children, index, None):
            for node in child.tick():
                yield node
                if node is child and node.status is not SUCCESS:
                    if not self.memory:  # the rest of the sequence stops
                        for later in itertools.islice(children, index + 1, None):
                            if later.status is not INVALID:
                                later.stop(INVALID)
                    if node.status is not RUNNING:
                        self.stop(node.status)
                    else:
                        self.status = node.status
                    yield self
                    return
            if index + 1 < len(children):
                index += 1
                self.current_child = children[index]
        self.stop(SUCCESS)
        yield self


class Selector(_Composite, composites.Selector, Light):
    """py_trees' `Selector`, stopped as above (the compiled selectors tick their own way)."""


class Retry(decorators.Retry, Light):
    """py_trees' `Retry`, ticked and stopped as above."""

    def __init__(self, name: str, child: behaviour.Behaviour, num_failures: int) -> None:
        """`Retry.__init__` (`Decorator.__init__`'s check of the child included)."""
        if not isinstance(child, behaviour.Behaviour):
            raise TypeError("A decorator's child must be an instance of "
                            "py_trees.behaviours.Behaviour")
        Light.__init__(self, name)
        self.children.append(child)
        self.decorated = child
        child.parent = self
        self.failures = 0
        self.num_failures = num_failures

    def tick(self) -> Iterator[behaviour.Behaviour]:
        if self.status is not RUNNING:
            self.initialise()
        yield from self.decorated.tick()
        self._conclude()
        yield self

    def stop(self, new_status: Status) -> None:
        """`Decorator.stop`: a running child stops too."""
        self.terminate(new_status)
        if new_status is INVALID:
            self.decorated.stop(new_status)
        if self.decorated.status is RUNNING:
            self.decorated.stop(INVALID)
        self.status = new_status
