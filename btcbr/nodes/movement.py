"""Movement leaves (Table 2, "Movement"): plan, drive, turn, wait, dock, guide, vacuum.

Each is a `SkillNode`: a robot skill plus the mapping from VALUE / sub-task to its parameters.
Navigation is the one with a precondition: it follows the path the last `InvokePathPlanner` put
on the blackboard for the same target, at `min(DEFAULT_SPEED, SPEED_LIMIT)`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from py_trees.common import Status

from btcbr.nodes import blackboard as keys
from btcbr.nodes.light import SUCCESS
from btcbr.nodes.skill import NotReady, SkillNode, number, required

DEFAULT_SPEED = 0.5  # m/s: the base's cruising speed when no speed limit is set


class GoToward(SkillNode):
    actions = ("GoToward",)

    def params(self) -> dict[str, Any]:
        return {"target": self.resolve(required(self.value, "place to go toward"))}


class InvokePathPlanner(SkillNode):
    """Plan a path to the place; PATH and PATH_TARGET tell Navigation what to follow."""

    actions = ("InvokePathPlanner",)

    writes = (keys.PATH, keys.PATH_TARGET)

    def params(self) -> dict[str, Any]:
        return {"target": self.resolve(required(self.value, "place to plan a path to"))}

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        path = [tuple(p) for p in result.get("path", ())]
        if not path:
            return self.fail("no_path", f"the planner returned no path to {self.value}")
        self.write(keys.PATH, path)
        self.write(keys.PATH_TARGET, self.params_used["target"])
        return SUCCESS


class Navigation(SkillNode):
    """Follow the planned path to the same target; the path is used up once followed."""

    actions = ("Navigation",)

    reads = (keys.PATH, keys.PATH_TARGET, keys.SPEED_LIMIT)
    writes = (keys.PATH, keys.PATH_TARGET)  # used up once followed

    def params(self) -> dict[str, Any]:
        target = self.resolve(self.value)
        path = self.read(keys.PATH)
        planned_for = self.read(keys.PATH_TARGET)
        if not path:
            raise NotReady("no_path", f"no planned path to {target or 'the target'}: "
                                      "run InvokePathPlanner first")
        if target and planned_for != target:
            raise NotReady("no_path", f"the planned path leads to {planned_for}, not {target}: "
                                      "run InvokePathPlanner for it first")
        speed = DEFAULT_SPEED
        limit = self.read(keys.SPEED_LIMIT)
        if limit is not None:
            speed = min(speed, float(limit))
        return {"path": [tuple(p) for p in path], "speed": speed}

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        self.write(keys.PATH, None)
        self.write(keys.PATH_TARGET, None)
        return SUCCESS


class GoBetween(SkillNode):
    """VALUE "a|b": drive to the midpoint of two places."""

    actions = ("GoBetween",)

    def params(self) -> dict[str, Any]:
        parts = [p.strip() for p in self.value.split("|")]
        if len(parts) != 2 or not all(parts):
            raise NotReady("bad_parameter", f"VALUE '{self.value}' is not 'a|b'")
        return {"a": self.resolve(parts[0]), "b": self.resolve(parts[1])}


class _Drive(SkillNode):
    """Relative base motion by VALUE metres in the class's direction."""

    direction = ""

    def params(self) -> dict[str, Any]:
        distance = number(self.value, "metres")
        if distance <= 0:
            raise NotReady("bad_parameter", f"VALUE '{self.value}' is not a positive distance")
        return {"direction": self.direction, "distance": distance}


class GoRight(_Drive):
    actions = ("GoRight",)
    direction = "right"


class GoLeft(_Drive):
    actions = ("GoLeft",)
    direction = "left"


class GoForward(_Drive):
    actions = ("GoForward",)
    direction = "forward"


class GoBackward(_Drive):
    actions = ("GoBackward",)
    direction = "backward"


class Turn(SkillNode):
    actions = ("Turn",)

    def params(self) -> dict[str, Any]:
        return {"degrees": number(self.value, "degrees")}


class FaceToward(SkillNode):
    actions = ("FaceToward",)

    def params(self) -> dict[str, Any]:
        return {"target": self.resolve(required(self.value, "place to face"))}


class Stop(SkillNode):
    actions = ("Stop",)


class Wait(SkillNode):
    actions = ("Wait",)

    def params(self) -> dict[str, Any]:
        seconds = number(self.value or "1", "seconds")
        if seconds < 0:
            raise NotReady("bad_parameter", f"VALUE '{self.value}' is negative (seconds)")
        return {"seconds": seconds}


class GoAlong(SkillNode):
    actions = ("GoAlong",)

    def params(self) -> dict[str, Any]:
        return {"target": self.resolve(required(self.value, "wall or furniture to drive along"))}


class Dock(SkillNode):
    actions = ("Dock",)


class GuidePerson(SkillNode):
    """Lead the sub-task's person (SHOBJECT) to the place (VALUE, default the TARGET)."""

    actions = ("GuidePerson",)

    def params(self) -> dict[str, Any]:
        person = required(self.subtask.object, "person to guide (the sub-task's SHOBJECT)")
        return {"person": person, "target": self.resolve(required(self.value, "place"))}


class VacuumArea(SkillNode):
    actions = ("VacuumArea",)

    def params(self) -> dict[str, Any]:
        return {"room": required(self.value, "room to vacuum")}
