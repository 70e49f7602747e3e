"""Tiny scripted leaves for the compiler's unit tests (the real leaves have their own tests)."""

from __future__ import annotations

from dataclasses import dataclass, field

import py_trees
from py_trees.common import Status

from btcbr import taxonomy
from btcbr.core.results import ActionResult
from btcbr.nodes.base import ActionNode
from btcbr.rtdl.model import AtomicAction, SubTask


class ScriptedLeaf(ActionNode):
    """Succeeds after `ticks` ticks, or fails with the next scripted reason for its step (and
    the obstacle its sensors name)."""

    def __init__(self, step: AtomicAction, subtask: SubTask, registry: ScriptedRegistry) -> None:
        super().__init__(step, subtask)
        self.registry = registry
        self.left = 0
        self.outcome = ""

    def start(self) -> None:
        self.registry.started.append((self.step.id, self.value))
        script = self.registry.failures.get(self.step.id, [])
        self.outcome = script.pop(0) if script else ""
        self.left = self.registry.ticks

    def poll(self) -> Status:
        self.left -= 1
        if self.left > 0:
            return Status.RUNNING
        if self.outcome:  # "reason", or "reason:cause:blocker" (the cause is diagnosed)
            reason, _, named = self.outcome.partition(":")
            self.result = {"blocker": named.partition(":")[2]} if named else {}
            return self.fail(reason, f"scripted {reason}")
        return Status.SUCCESS

    def cancel(self) -> None:
        if self.status is Status.RUNNING:  # py_trees also "stops" finished leaves
            self.registry.cancelled.append(self.step.id)


@dataclass
class ScriptedRegistry:
    """`create`/`names` like btcbr.nodes.registry; `failures[step] = [reason, ...]` per run."""

    ticks: int = 1
    failures: dict[str, list[str]] = field(default_factory=dict)
    started: list[tuple[str, str]] = field(default_factory=list)
    cancelled: list[str] = field(default_factory=list)

    def create(self, step: AtomicAction, subtask: SubTask) -> ActionNode:
        if step.name not in taxonomy.actions():
            raise KeyError(step.name)
        return ScriptedLeaf(step, subtask, self)

    def names(self) -> list[str]:
        return list(taxonomy.actions())

    @property
    def order(self) -> list[str]:
        return [s for s, _ in self.started]


def run(task, limit: int = 500, **setup) -> list[ActionResult]:
    """Tick to the end; the leaf results in order."""
    results: list[ActionResult] = []
    task.setup(emit=results.append, **setup)
    for _ in range(limit):
        task.tick()
        if task.status in (Status.SUCCESS, Status.FAILURE):
            break
    return results


def clear_blackboard() -> None:
    py_trees.blackboard.Blackboard.storage.clear()


def subtask(sid: str, name: str, *actions: str, target: str = "kitchen", obj: str = "coke",
            recoveries: tuple = ()) -> SubTask:
    """A sub-task with actions "sid.1", "sid.2" … named `actions` (optionally "Name=value")."""
    steps = []
    for i, spec in enumerate(actions, 1):
        action, _, value = spec.partition("=")
        steps.append(AtomicAction(f"{sid}.{i}", action, value))
    return SubTask(sid, name, target, obj, tuple(steps), tuple(recoveries))
