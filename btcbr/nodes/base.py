"""The base of every atomic-action leaf: non-blocking, parameterised by RTDL, observable.

A leaf is built from its RTDL step and sub-task: `Leaf(step, subtask)`; its name is
"3.2 Navigation" so traces and pictures match the case. The runtime reaches it through
`tree.setup(robot=..., dialogue=..., emit=...)`:

- `robot`: a `btcbr.core.robot.Robot`;
- `dialogue`: a `btcbr.dialogue.Dialogue`;
- `emit`: a callable that receives an `ActionResult` each time the leaf finishes (SUCCESS or
  FAILURE); the manager turns these into trace records and run-time adaptation facts.

Parameters: `self.value` is the run-time override on the blackboard (`param_key(step.id)`), if
any, else the RTDL VALUE; so the cognitive models change parameters without tree surgery, and the
next `initialise` sees the change.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import py_trees
from py_trees.common import Access, Status

from btcbr import taxonomy
from btcbr.core.results import ActionResult
from btcbr.core.robot import Robot
from btcbr.core.status import State
from btcbr.dialogue import Dialogue
from btcbr.nodes import blackboard as keys
from btcbr.nodes.light import FAILURE, INVALID, SUCCESS, Light, OnFirstUse, Wired
from btcbr.rtdl.model import AtomicAction, SubTask

_READ, _WRITE = 1, 2  # what a leaf declared for a key
_PLACE, _OBJECT = taxonomy.ParamType.PLACE, taxonomy.ParamType.OBJECT  # read once (an Enum hook)
_STATE = {s: State(s.value) for s in (SUCCESS, FAILURE)}  # how a leaf ends, as a result's state
# (a table: an Enum call costs)


class ActionNode(Wired, Light):
    """Common machinery; subclasses implement `start()` and `poll()` (both non-blocking)."""

    #: taxonomy name(s) this class implements; set by subclasses
    actions: tuple[str, ...] = ()
    #: blackboard keys (names of `btcbr.nodes.blackboard`) the class reads and writes, beside
    #: its step's run-time VALUE (`param_key`); a subclass adds its own to its bases'
    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()
    _declared: dict[str, int] = {}  # every key of the class -> _READ | _WRITE
    children = ()  # type: ignore[assignment]  # a leaf's (none: no list of its own to make)
    _bb: py_trees.blackboard.Client | None = None  # made when someone inspects it
    _bb_namespace = keys.NAMESPACE  # where its keys are registered
    reason = ""
    detail = ""
    result: Mapping[str, Any] = {}  # what the last run found (a fresh one each start)

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Collect the class's `reads` and `writes` with its bases' (once per class: the same
        for all its leaves)."""
        super().__init_subclass__(**kwargs)
        declared: dict[str, int] = {}
        for klass in reversed(cls.__mro__):
            for key in vars(klass).get("reads", ()):
                declared[key] = declared.get(key, 0) | _READ
            for key in vars(klass).get("writes", ()):
                declared[key] = declared.get(key, 0) | _WRITE
        cls._declared = declared

    def __init__(self, step: AtomicAction, subtask: SubTask) -> None:
        self.name = f"{step.id} {step.name}"  # `Light.__init__`'s (a str: no check needed)
        self.step = step
        self.subtask = subtask
        self.spec = taxonomy.actions()[step.name]  # (`taxonomy.action`, a call less)

    @OnFirstUse
    def _keys(self) -> dict[str, int]:
        """Default key name -> the _READ | _WRITE it declared (made when first asked: most
        leaves of a tree never run)."""
        return {keys.param_key(self.step.id): _READ, **self._declared}

    # -- wiring: what the setup gave (`Wired`: robot, dialogue, emit, the run's namespace) ---
    # (until a setup wires the leaf, none: its first run says why it fails)
    @property
    def robot(self) -> Robot | None:
        return self.wiring.robot

    @property
    def dialogue(self) -> Dialogue | None:
        return self.wiring.dialogue

    @property
    def emit(self) -> Callable[[ActionResult], None]:
        return self.wiring.emit

    @property
    def namespace(self) -> str:
        """The run's namespace of the blackboard, once `setup(namespace=...)` gives it."""
        return self.wiring.namespace

    @property
    def board(self) -> keys.Scope:
        """Where the leaf reads and writes: the run's part of the blackboard (the tree's
        `board`, one `Scope` that all its leaves share)."""
        return self.wiring.board

    @property
    def bb(self) -> py_trees.blackboard.Client:
        """A blackboard client of the leaf with every key it declared registered in the run's
        namespace, for whoever inspects what the leaf reads and writes (the BT.CPP ports). The
        leaf itself reads and writes through the run's `board`, checking its declared keys: a
        client per leaf costs more than the rest of the leaf, and most leaves of a tree are
        recovery steps that never run."""
        if self._bb is None:
            self._bb = self.attach_blackboard_client(name=self.name)
            self._register_all()
        elif self._bb_namespace != self.namespace:  # set up in another namespace since
            for key in self._keys:
                self._bb.unregister_key(keys.scoped(key, self._bb_namespace))
            self._register_all()
        return self._bb

    def _register_all(self) -> None:
        assert self._bb is not None
        self._bb_namespace = self.namespace
        for key, declared in self._keys.items():
            name = keys.scoped(key, self.namespace)
            if declared & _READ:
                self._bb.register_key(name, access=Access.READ)
            if declared & _WRITE:
                self._bb.register_key(name, access=Access.WRITE)

    def use_key(self, key: str, write: bool = False) -> None:
        """Declare one more blackboard key this leaf reads (or writes), beside its class's
        `reads` and `writes`. A key declared for reading and then for writing is both."""
        if self._bb is not None:
            self.bb  # noqa: B018 - its keys registered where the run is now, before this one
        declared = self._keys.get(key, 0)
        self._keys[key] = (declared | _WRITE) if write else (declared or _READ)
        if self._bb is not None:
            self._register_all()

    def read(self, key: str, default: Any = None) -> Any:
        """The value of a declared `key` in the run's namespace, else `default`."""
        if key not in self._keys:
            raise AttributeError(f"{self.name} has not declared the blackboard key {key}")
        return self.board.get(key, default)

    def write(self, key: str, value: Any) -> None:
        if not self._keys.get(key, 0) & _WRITE:
            raise AttributeError(f"{self.name} has not declared it writes {key}")
        self.board.set(key, value)

    # -- parameters -----------------------------------------------------------------------
    @property
    def value(self) -> str:
        """The parameter now: run-time override, else RTDL VALUE, else the sub-task's default."""
        override = self.board.get(keys.param_key(self.step.id))  # (a key of its own: declared)
        value = str(override) if override is not None else self.step.value
        if not value and self.spec.param is _PLACE:
            value = self.subtask.target
        if not value and self.spec.param is _OBJECT:
            value = self.subtask.object
        return value

    # -- py_trees life cycle ----------------------------------------------------------------
    def initialise(self) -> None:
        self.reason, self.detail, self.result = "", "", {}
        self.start()

    def update(self) -> Status:
        status = self.poll()
        if status is FAILURE and not self.reason:
            self.reason = "failed"
        return status

    def terminate(self, new_status: Status) -> None:
        if new_status is INVALID:
            self.cancel()
            return
        self.feedback_message = self.detail or ""
        self.emit(ActionResult(
            self.step.id, self.step.name, self.value, self.subtask.id, self.subtask.name,
            _STATE[new_status], self.reason, self.detail, dict(self.result)))

    # -- for subclasses ---------------------------------------------------------------------
    def start(self) -> None:
        """Begin the work (start a skill, post a question). Must not block."""
        raise NotImplementedError

    def poll(self) -> Status:
        """RUNNING while the work goes on; on FAILURE set `self.reason` and `self.detail`."""
        raise NotImplementedError

    def cancel(self) -> None:
        """Preempted: stop the work."""

    def fail(self, reason: str, detail: str = "") -> Status:
        self.reason, self.detail = reason, detail
        return FAILURE
