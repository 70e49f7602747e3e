"""Grasping leaves (Table 2, "Grasping"): arm planning, grasps, hand-over, place, doors, push/pull.

The grasp type flows through the blackboard: CalculateGraspType writes GRASP_TYPE; the arm
planner, PreshapeGripper and Grasp read it (a VALUE overrides it where the action takes a grasp;
GraspCylinder / GraspBox always use their own). HELD tracks what the gripper holds, so later
leaves (and the cognitive models) know without asking the robot.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from py_trees.common import Status

from btcbr import taxonomy
from btcbr.nodes import blackboard as keys
from btcbr.nodes.light import SUCCESS
from btcbr.nodes.skill import NotReady, SkillNode, number, required

GRASP_TYPES = ("cylinder", "box", "sphere", "pinch")
SHAPE_GRASP = {"cylinder": "cylinder", "box": "box", "sphere": "sphere"}  # else pinch
DEFAULT_ARM_POSE = "ready"
DEFAULT_MANNER = "normally"


class _GraspingNode(SkillNode):
    """Shared: the blackboard keys of grasping, and the grasp type for an object."""

    reads = (keys.GRASP_TYPE,)
    writes = (keys.HELD,)

    def object_name(self) -> str:
        """The object this leaf handles: its VALUE if that is an object, else SHOBJECT."""
        value = self.value if self.spec.param is taxonomy.ParamType.OBJECT else ""
        return self.resolve(required(value or self.subtask.object, "object (VALUE or SHOBJECT)"))

    def grasp_type(self, obj: str) -> str:
        """GRASP_TYPE from the blackboard, else the one the object's known shape calls for."""
        grasp = self.read(keys.GRASP_TYPE)
        if grasp:
            return str(grasp)
        shape = self.knowledge().get(obj, {}).get("shape", "")
        return SHAPE_GRASP.get(shape, "pinch")


class InvokeArmMotionPlanner(_GraspingNode):
    actions = ("InvokeArmMotionPlanner",)

    writes = (keys.ARM_PLAN,)

    def params(self) -> dict[str, Any]:
        obj = self.object_name()
        return {"object": obj, "grasp": self.grasp_type(obj)}

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        self.write(keys.ARM_PLAN, {**self.params_used, **result})
        return SUCCESS


class MoveArm(_GraspingNode):
    actions = ("MoveArm",)

    def params(self) -> dict[str, Any]:
        return {"pose": self.value or DEFAULT_ARM_POSE}


class CalculateGraspType(_GraspingNode):
    actions = ("CalculateGraspType",)

    writes = (keys.GRASP_TYPE,)  # read too, as every grasping leaf

    def params(self) -> dict[str, Any]:
        return {"object": self.object_name()}

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        grasp = result.get("grasp")
        if grasp not in GRASP_TYPES:
            return self.fail("bad_parameter", f"the robot proposed no usable grasp ({grasp})")
        self.write(keys.GRASP_TYPE, grasp)
        return SUCCESS


class PreshapeGripper(_GraspingNode):
    """Open the gripper for the grasp type (VALUE, else GRASP_TYPE) at the sub-task's object."""

    actions = ("PreshapeGripper",)

    def params(self) -> dict[str, Any]:
        obj = self.object_name()
        return {"grasp": self.value or self.grasp_type(obj), "object": obj}


class _Grasp(_GraspingNode):
    """Close the gripper on the object; HELD names it on success."""

    fixed_grasp = ""  # GraspCylinder / GraspBox: the grasp their name promises

    def params(self) -> dict[str, Any]:
        obj = self.object_name()
        return {"object": obj, "grasp": self.fixed_grasp or self.grasp_type(obj)}

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        self.write(keys.HELD, result.get("held") or self.params_used["object"])
        return SUCCESS


class Grasp(_Grasp):
    actions = ("Grasp",)


class GraspCylinder(_Grasp):
    actions = ("GraspCylinder",)
    fixed_grasp = "cylinder"


class GraspBox(_Grasp):
    actions = ("GraspBox",)
    fixed_grasp = "box"


class VerifyGrasp(_GraspingNode):
    actions = ("VerifyGrasp",)

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        held = result.get("held")
        self.write(keys.HELD, held)
        return SUCCESS if held else self.fail("not_holding")

    def failed(self, reason: str, result: Mapping[str, Any]) -> None:
        self.write(keys.HELD, None)


class _LetGo(_GraspingNode):
    """A leaf after which the gripper is empty (hand-over, place, release, throw)."""

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        self.write(keys.HELD, None)
        return SUCCESS

    def failed(self, reason: str, result: Mapping[str, Any]) -> None:
        if reason in ("not_holding", "missed", "slipped"):
            self.write(keys.HELD, None)


class HandOver(_LetGo):
    """Hand the held object to the sub-task's TARGET person, in the manner VALUE, else MANNER
    (decided by the user model), else normally."""

    actions = ("HandOver",)

    reads = (keys.MANNER,)

    def params(self) -> dict[str, Any]:
        person = required(self.subtask.target, "person to hand to (the sub-task's TARGET)")
        manner = self.value or self.read(keys.MANNER) or DEFAULT_MANNER
        return {"person": person, "manner": str(manner)}


class PlaceObject(_LetGo):
    actions = ("PlaceObject",)

    def params(self) -> dict[str, Any]:
        return {"target": self.resolve(required(self.value, "surface to place on"))}


class ReleaseObject(_LetGo):
    actions = ("ReleaseObject",)


class ThrowObject(_LetGo):
    actions = ("ThrowObject",)

    def params(self) -> dict[str, Any]:
        return {"target": self.resolve(required(self.value, "container to throw into"))}


class OpenDoor(SkillNode):
    actions = ("OpenDoor",)

    def params(self) -> dict[str, Any]:
        return {"door": required(self.value, "door")}

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        self.remember(self.params_used["door"], state="open")
        return SUCCESS


class CloseDoor(SkillNode):
    actions = ("CloseDoor",)

    def params(self) -> dict[str, Any]:
        return {"door": required(self.value, "door")}

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        self.remember(self.params_used["door"], state="closed")
        return SUCCESS


class _Move(SkillNode):
    """Push or pull the sub-task's object (SHOBJECT) by VALUE metres."""

    def params(self) -> dict[str, Any]:
        obj = self.resolve(required(self.subtask.object, "object (the sub-task's SHOBJECT)"))
        distance = number(self.value, "metres")
        if distance <= 0:
            raise NotReady("bad_parameter", f"VALUE '{self.value}' is not a positive distance")
        return {"object": obj, "distance": distance}


class PushObject(_Move):
    actions = ("PushObject",)


class PullObject(_Move):
    actions = ("PullObject",)
