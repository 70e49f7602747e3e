"""Vision leaves (Table 2, "Vision capability"): find, recognise, inspect, introspect.

Finding leaves write what they learn to OBJECTS (name -> type, container, pose, room, how), so
the path planner and the grasping leaves can turn a type the user said ("coke") into the world
name that was found ("coke_can"). Camera leaves also write PERCEPTION, the last look's result.
IntrospectCapabilities asks the robot what it is, not the world.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict
from typing import Any

from py_trees.common import Status

from btcbr import goals
from btcbr.nodes import blackboard as keys
from btcbr.nodes.light import SUCCESS
from btcbr.nodes.skill import Leaf, NotReady, SkillNode, required

FIELDS = ("far", "near")
MIN_BATTERY = 0.2  # below this the robot is not fit for a job
TWO_FINGER_GRASPS = ("cylinder", "box", "sphere", "pinch")
VISION_SENSORS = ("head_camera", "depth")


class _Look(SkillNode):
    """A camera look; subclasses pick the target and the field."""

    how = "vision"

    writes = (keys.PERCEPTION,)

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        found = result.get("found")
        if not found:
            return self.fail("not_visible", f"{self.params_used['target']} was not found")
        self.write(keys.PERCEPTION, dict(result))
        self.remember(str(found), type=result.get("type"), container=result.get("container"),
                      state=result.get("state"), pose=result.get("pose"),
                      how=f"{self.how}_{self.params_used['field']}")
        return SUCCESS


class FindLocationFromVision(_Look):
    """Look for the sub-task's SHOBJECT in the far or near field (VALUE, default far)."""

    actions = ("FindLocationFromVision",)

    def params(self) -> dict[str, Any]:
        field = self.value or "far"
        if field not in FIELDS:
            raise NotReady("bad_parameter", f"VALUE '{field}' is not far or near")
        target = required(self.subtask.object or self.subtask.target,
                          "object to look for (the sub-task's SHOBJECT)")
        return {"target": target, "field": field, **self.told(target)}

    def told(self, target: str) -> dict[str, str]:
        """`where`: the sub-task's TARGET room when it is not the room the knowledge base puts
        the object in (the user said it is there), so the camera looks there too."""
        kb = self.knowledge()
        room = self.subtask.target
        if kb.get(room, {}).get("kind") != "room" or not self.subtask.object:
            return {}
        name = self.resolve(target, kb)
        info = kb.get(name) or next((i for i in kb.values() if i.get("type") == target), {})
        return {"where": room} if info.get("kind") == "object" and info.get("room") != room \
            else {}


class FindPerson(_Look):
    actions = ("FindPerson",)

    def params(self) -> dict[str, Any]:
        """VALUE, else the sub-task's person (SHOBJECT in Find_person, else TARGET)."""
        return {"target": required(self.person(), "person to find"), "field": "far"}


class RecognizeObject(_Look):
    actions = ("RecognizeObject",)

    def params(self) -> dict[str, Any]:
        return {"target": required(self.value, "object to recognise"), "field": "near"}


class FindLocationFromKB(SkillNode):
    actions = ("FindLocationFromKB",)

    def params(self) -> dict[str, Any]:
        return {"target": required(self.value, "object to locate (VALUE or SHOBJECT)")}

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        found = result.get("found")
        if not found:
            return self.fail("unknown_target", f"the knowledge base has no {self.value}")
        info = self.knowledge().get(str(found), {})
        self.remember(str(found), type=info.get("type"), container=info.get("container"),
                      state=info.get("state"), pose=result.get("pose"), room=result.get("room"),
                      how="kb")
        return SUCCESS


class _Inspect(SkillNode):
    """A perception check of one `kind`; the skill reports a value (or fails with a reason)."""

    kind = ""

    def params(self) -> dict[str, Any]:
        return {"kind": self.kind, "target": self.resolve(required(self.value, "what to check"))}

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        self.remember(self.params_used["target"], **{self.kind: result.get("value")})
        return SUCCESS


class CheckQuantityWater(_Inspect):
    actions = ("CheckQuantityWater",)
    kind = "liquid"


class CheckStability(_Inspect):
    actions = ("CheckStability",)
    kind = "stability"


class CheckDoorState(_Inspect):
    actions = ("CheckDoorState",)
    kind = "door"

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        self.remember(self.params_used["target"], state=result.get("value"))
        return SUCCESS


class CheckFloorClean(_Inspect):
    """Fail `not_clean` while the room's vacuumed share is below the run's goal (COVERAGE_GOAL,
    put there by the manager from the case; else goals.toml's default), so a case's recovery
    edge can vacuum again."""

    actions = ("CheckFloorClean",)
    kind = "floor"

    reads = (keys.COVERAGE_GOAL,)

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        super().succeeded(result)
        need = self.read(keys.COVERAGE_GOAL)
        need = goals.coverage_threshold() if need is None else float(need)
        got = float(result.get("value") or 0.0)
        if got < need:
            return self.fail("not_clean", f"{got:.0%} of {self.params_used['target']} vacuumed, "
                                          f"the goal is {need:.0%}")
        return SUCCESS


class DetectObstacle(_Inspect):
    """Check the way ahead (toward the planned path's target, else the sub-task's TARGET)."""

    actions = ("DetectObstacle",)
    kind = "obstacle"

    reads = (keys.PATH_TARGET,)

    def params(self) -> dict[str, Any]:
        target = self.read(keys.PATH_TARGET) or self.resolve(self.subtask.target)
        return {"kind": self.kind, "target": target or ""}

    def succeeded(self, result: Mapping[str, Any]) -> Status:
        return SUCCESS


class IntrospectCapabilities(Leaf):
    """Read `robot.capabilities()` into CAPABILITIES; fail `incapable` if the one asked for
    (VALUE: grippers | payload | sensors | battery | arm; empty = all) does not fit the job."""

    actions = ("IntrospectCapabilities",)

    reads = (keys.GRASP_TYPE,)
    writes = (keys.CAPABILITIES,)

    def start(self) -> None:
        pass

    def poll(self) -> Status:
        if self.robot is None:
            return self.fail("no_robot")
        caps = self.robot.capabilities()
        self.write(keys.CAPABILITIES, asdict(caps))
        self.result = {"capability": self.value or "all", **asdict(caps)}
        asked = [self.value] if self.value else ["grippers", "payload", "sensors", "battery",
                                                 "arm"]
        for capability in asked:
            problem = self.problem(capability, caps)
            if problem:
                return self.fail("incapable", problem)
        return SUCCESS

    def problem(self, capability: str, caps: Any) -> str:
        """Why the robot is not capable of this sub-task in `capability`, or ''."""
        obj = self.resolve(self.subtask.object)
        if capability == "grippers":
            grasp = self.read(keys.GRASP_TYPE)
            need = 2 if grasp in TWO_FINGER_GRASPS or grasp is None else 1
            if caps.grippers < need:
                return f"a {grasp or 'two-finger'} grasp needs {need} grippers, " \
                       f"the robot has {caps.grippers}"
        elif capability == "payload":
            mass = self.knowledge().get(obj, {}).get("mass")
            if mass is not None and float(mass) > caps.payload_kg:
                return f"{obj} weighs {mass} kg, the arm carries {caps.payload_kg} kg"
        elif capability == "sensors":
            missing = [s for s in VISION_SENSORS if s not in caps.sensors]
            if missing:
                return f"missing sensors: {', '.join(missing)}"
        elif capability == "battery":
            if caps.battery < MIN_BATTERY:
                return f"battery at {caps.battery:.0%}, below {MIN_BATTERY:.0%}"
        elif capability == "arm":
            if caps.arms < 1:
                return "the robot has no arm"
        else:
            return f"unknown capability '{capability}'"
        return ""
