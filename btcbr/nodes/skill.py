"""`SkillNode`: the shared shape of most leaves — start one robot skill, poll it, record results.

A leaf that drives a robot skill only declares which skill (the taxonomy's `skill` column by
default), how its VALUE and sub-task become the skill's parameters (`params`), and what it writes
to the blackboard when the skill succeeds (`succeeded`). Everything else lives here once:

- `initialise` computes the parameters and calls `robot.start`; a leaf that cannot even begin
  (no planned path, no person to hand to, a VALUE that is not a number) raises `NotReady` from
  `params`, and the leaf fails on its first `update` with that reason — it never reaches SUCCESS
  without the skill having succeeded;
- `update` polls the handle: RUNNING across ticks, the skill's reason on FAILURE;
- `terminate(INVALID)` (preemption) cancels the running skill;
- every failure is also written to the `FAILURE` key so the manager and the cognitive models see
  the last one without parsing events.

Leaf-level failure reasons extend the robot's `REASONS` with the few only leaves produce.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from py_trees.common import Status

from btcbr.core.robot import REASONS, State
from btcbr.nodes import blackboard as keys
from btcbr.nodes.base import ActionNode
from btcbr.nodes.light import FAILURE, RUNNING, SUCCESS, OnFirstUse

#: Reasons a leaf may fail with on top of the robot's skill reasons.
LEAF_REASONS: dict[str, str] = {
    **REASONS,
    "no_answer": "nobody will answer the question",
    "no_profile": "there is no user profile on the blackboard",
    "no_robot": "the leaf was not set up with a robot",
    "no_dialogue": "the leaf was not set up with a dialogue channel",
    "not_clean": "less of the floor is vacuumed than the task's goal",
}


class NotReady(Exception):
    """Raised by `params()` when the skill cannot be started; carries the failure reason."""

    def __init__(self, reason: str, detail: str = "") -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason
        self.detail = detail or LEAF_REASONS.get(reason, reason)


class Leaf(ActionNode):
    """An `ActionNode` that records its failures on the blackboard and resolves world names."""

    writes: tuple[str, ...] = (keys.FAILURE, keys.OBJECTS)

    def terminate(self, new_status: Status) -> None:
        if new_status is FAILURE:
            self.write(keys.FAILURE, {"step": self.step.id, "action": self.step.name,
                                      "reason": self.reason, "detail": self.detail})
        super().terminate(new_status)

    def fail(self, reason: str, detail: str = "") -> Status:
        return super().fail(reason, detail or LEAF_REASONS.get(reason, reason))

    # -- helpers for subclasses ---------------------------------------------------------------
    @property
    def given(self) -> str:
        """The VALUE as given (override, else RTDL), without the sub-task defaults of `value`."""
        override = self.read(keys.param_key(self.step.id))
        return str(override) if override is not None else self.step.value

    def person(self) -> str:
        """Whom a people leaf means: its VALUE, else SHOBJECT if that is a person, else TARGET."""
        if self.given:
            return self.given
        kb = self.knowledge()
        if self.subtask.object and kb.get(self.subtask.object, {}).get("kind") == "person":
            return self.subtask.object
        return self.subtask.target

    def knowledge(self) -> Mapping[str, Mapping[str, Any]]:
        return self.robot.knowledge() if self.robot is not None else {}

    def resolve(self, name: str, kb: Mapping[str, Mapping[str, Any]] | None = None) -> str:
        """A world name for `name`: itself if the world knows it, else the object found for that
        type (OBJECTS, then a unique knowledge-base match), else unchanged (the robot decides).
        `kb`: the robot's knowledge, when the caller has just asked for it."""
        if not name:
            return name
        kb = self.knowledge() if kb is None else kb
        if name in kb:
            return name
        objects = self.read(keys.OBJECTS) or {}
        for found, info in objects.items():
            if info.get("type") == name:
                return found
        matches = [n for n, info in kb.items() if info.get("type") == name]
        return matches[0] if len(matches) == 1 else name

    def remember(self, name: str, **info: Any) -> None:
        """Merge what was learnt about `name` into OBJECTS (a fresh dict, so readers see it)."""
        objects = dict(self.read(keys.OBJECTS) or {})
        entry = dict(objects.get(name, {}))
        entry.update({k: v for k, v in info.items() if v is not None})
        objects[name] = entry
        self.write(keys.OBJECTS, objects)


class SkillNode(Leaf):
    """A leaf that runs one robot skill. Subclasses override `params` and maybe `succeeded`."""

    #: the robot skill; empty = the taxonomy's `skill` for this action
    skill: str = ""
    # until the first start: these
    handle: int | None = None
    params_used: dict[str, Any] = {}
    _not_ready: NotReady | None = None

    @OnFirstUse
    def skill_name(self) -> str:
        """The skill it runs (made when first asked: most leaves of a tree never run)."""
        return self.skill or self.spec.skill

    # -- for subclasses -----------------------------------------------------------------------
    def params(self) -> dict[str, Any]:
        """The skill's parameters from `self.value`, the sub-task and the blackboard."""
        return {}

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        """The skill succeeded with `result`: write to the blackboard. May still fail the leaf."""
        return SUCCESS

    def failed(self, reason: str, result: Mapping[str, Any]) -> None:
        """The skill failed: undo blackboard beliefs it disproved (e.g. HELD after a slip)."""

    # -- ActionNode hooks ---------------------------------------------------------------------
    def start(self) -> None:
        self.handle, self._not_ready, self.params_used = None, None, {}
        if self.robot is None:
            self._not_ready = NotReady("no_robot")
            return
        try:
            self.params_used = self.params()
        except NotReady as exc:
            self._not_ready = exc
            return
        self.handle = self.robot.start(self.skill_name, **self.params_used)

    def poll(self) -> Status:
        if self._not_ready is not None:
            return self.fail(self._not_ready.reason, self._not_ready.detail)
        assert self.robot is not None and self.handle is not None
        status = self.robot.poll(self.handle)
        if status.state is State.RUNNING:
            self.feedback_message = f"{self.skill_name} running"
            return RUNNING
        self.handle = None
        self.result = {**self.params_used, **status.result}
        if status.state is State.SUCCESS:
            return self.succeeded(status.result)
        self.failed(status.reason, status.result)
        return self.fail(status.reason, status.detail)

    def cancel(self) -> None:
        if self.handle is not None and self.robot is not None:
            self.robot.cancel(self.handle)
        self.handle = None


def number(value: str, what: str) -> float:
    """VALUE as a number, or NotReady(bad_parameter) saying what was expected."""
    try:
        return float(value)
    except ValueError:
        raise NotReady("bad_parameter", f"VALUE '{value}' is not a number ({what})") from None


def required(value: str, what: str) -> str:
    """VALUE (or the sub-task default) that must not be empty."""
    if not value:
        raise NotReady("bad_parameter", f"no {what}: give a VALUE or fill the sub-task")
    return value
