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
from btcbr.nodes.light import Light
from btcbr.rtdl.model import AtomicAction, SubTask

_READ, _WRITE = 1, 2  # what a leaf declared for a key (`use_key`)


def _no_emit(result: ActionResult) -> None:
    return None


class ActionNode(Light):
    """Common machinery; subclasses implement `start()` and `poll()` (both non-blocking)."""

    #: taxonomy name(s) this class implements; set by subclasses
    actions: tuple[str, ...] = ()

    def __init__(self, step: AtomicAction, subtask: SubTask) -> None:
        super().__init__(name=f"{step.id} {step.name}")
        self.step = step
        self.subtask = subtask
        self.spec = taxonomy.action(step.name)
        self.robot: Robot | None = None
        self.dialogue: Dialogue | None = None
        self.emit: Callable[[ActionResult], None] = _no_emit
        self.namespace = keys.NAMESPACE  # the run's, once `setup(namespace=...)` gives it
        self._keys: dict[str, int] = {}  # default key name -> the _READ | _WRITE it declared
        self._registered: set[str] = set()  # keys its client has, in `namespace`
        self._bb: py_trees.blackboard.Client | None = None  # attached on first use
        self.use_key(keys.param_key(step.id))
        self.reason = ""
        self.detail = ""
        self.result: Mapping[str, Any] = {}

    # -- wiring ---------------------------------------------------------------------------
    def setup(self, **kwargs: Any) -> None:
        self.robot = kwargs.get("robot", self.robot)
        self.dialogue = kwargs.get("dialogue", self.dialogue)
        self.emit = kwargs.get("emit", self.emit)
        namespace = kwargs.get("namespace", self.namespace)
        if namespace != self.namespace:  # the run's own part of the blackboard
            if self._bb is not None:
                for key in self._registered:
                    self._bb.unregister_key(keys.scoped(key, self.namespace))
            self._registered = set()
            self.namespace = namespace

    @property
    def bb(self) -> py_trees.blackboard.Client:
        """The leaf's blackboard client with every key it declared registered (for whoever
        inspects it, e.g. the BT.CPP ports)."""
        for key in self._keys:
            if key not in self._registered:
                self._register(key)
        return self._client()

    def _client(self) -> py_trees.blackboard.Client:
        """The client, attached when the leaf first reads or writes: most leaves of a tree are
        recovery steps that never run, and a client costs more than the rest of a leaf."""
        if self._bb is None:
            self._bb = self.attach_blackboard_client(name=self.name)
        return self._bb

    def use_key(self, key: str, write: bool = False) -> None:
        """Declare a blackboard key (a name of `btcbr.nodes.blackboard`) this leaf reads (or
        writes); the client registers it when the leaf first uses it. A key declared for
        reading and then for writing is registered for both."""
        declared = self._keys.get(key, 0)
        self._keys[key] = declared | (_WRITE if write else 0 if declared & _WRITE else _READ)
        if key in self._registered:
            self._register(key)

    def _key(self, key: str) -> str:
        """`key` in the run's namespace, registered with the client on its first use (a key
        no `use_key` declared stays unregistered: py_trees refuses it)."""
        if key not in self._registered and key in self._keys:
            self._register(key)
        return keys.scoped(key, self.namespace)

    def _register(self, key: str) -> None:
        client, name, declared = self._client(), keys.scoped(key, self.namespace), self._keys[key]
        if declared & _READ:
            client.register_key(name, access=Access.READ)
        if declared & _WRITE:
            client.register_key(name, access=Access.WRITE)
        self._registered.add(key)

    def read(self, key: str, default: Any = None) -> Any:
        """The value of `key` in the run's namespace, else `default` (said without the client
        when nothing is there: most reads look for a run-time override nobody set)."""
        if keys.scoped(key, self.namespace) not in py_trees.blackboard.Blackboard.storage:
            return default
        try:
            return self._client().get(self._key(key))
        except KeyError:
            return default

    def write(self, key: str, value: Any) -> None:
        self._client().set(self._key(key), value, overwrite=True)

    # -- parameters -----------------------------------------------------------------------
    @property
    def value(self) -> str:
        """The parameter now: run-time override, else RTDL VALUE, else the sub-task's default."""
        override = self.read(keys.param_key(self.step.id))
        value = str(override) if override is not None else self.step.value
        if not value and self.spec.param is taxonomy.ParamType.PLACE:
            value = self.subtask.target
        if not value and self.spec.param is taxonomy.ParamType.OBJECT:
            value = self.subtask.object
        return value

    # -- py_trees life cycle ----------------------------------------------------------------
    def initialise(self) -> None:
        self.reason, self.detail, self.result = "", "", {}
        self.start()

    def update(self) -> Status:
        status = self.poll()
        if status is Status.FAILURE and not self.reason:
            self.reason = "failed"
        return status

    def terminate(self, new_status: Status) -> None:
        if new_status is Status.INVALID:
            self.cancel()
            return
        self.feedback_message = self.detail or ""
        self.emit(ActionResult(
            self.step.id, self.step.name, self.value, self.subtask.id, self.subtask.name,
            State(new_status.value), self.reason, self.detail, dict(self.result)))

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
        return Status.FAILURE
