"""Vision leaves: PERCEPTION and OBJECTS on the blackboard, inspections, introspection."""

from __future__ import annotations

import py_trees
import pytest
from fakes.rig import Rig
from fakes.robot import FakeRobot, near
from py_trees.common import Status

from btcbr.core.robot import Capabilities
from btcbr.nodes import blackboard as keys

pytestmark = pytest.mark.usefixtures("clean_blackboard")

BB = py_trees.blackboard.Blackboard
NEAR_COKE = near("coke_can", dy=-0.6)


def test_far_look_from_the_hallway_finds_the_coke_and_records_it():
    robot = FakeRobot()
    rig = Rig(robot)
    leaf = rig.leaf("FindLocationFromVision", "far", target="kitchen", object="coke")
    assert rig.run(leaf) is Status.SUCCESS
    assert robot.calls == [("look", {"target": "coke", "field": "far"})]
    perception = BB.get(keys.PERCEPTION)
    assert perception["found"] == "coke_can" and perception["container"] == "can"
    entry = BB.get(keys.OBJECTS)["coke_can"]
    assert entry["type"] == "coke" and entry["how"] == "vision_far"
    assert entry["pose"][:2] == robot.pos("coke_can")


def test_near_look_needs_the_robot_close():
    rig = Rig(FakeRobot())
    assert rig.run(rig.leaf("FindLocationFromVision", "near", object="coke")) is Status.FAILURE
    assert rig.last().reason == "not_visible"
    assert not BB.exists(keys.PERCEPTION)
    rig = Rig(FakeRobot(start=NEAR_COKE))
    assert rig.run(rig.leaf("FindLocationFromVision", "near", object="coke")) is Status.SUCCESS
    assert BB.get(keys.OBJECTS)["coke_can"]["how"] == "vision_near"


def test_nothing_is_seen_through_a_closed_door():
    rig = Rig(FakeRobot(start="hallway"))
    leaf = rig.leaf("FindLocationFromVision", "far", object="bed")
    assert rig.run(leaf) is Status.FAILURE and rig.last().reason == "not_visible"


def test_scripted_not_visible_then_visible():
    robot = FakeRobot(failures={"look": ["not_visible", None]})
    rig = Rig(robot)
    leaf = rig.leaf("FindLocationFromVision", "far", object="coke")
    assert rig.run(leaf) is Status.FAILURE and rig.last().reason == "not_visible"
    assert rig.run(leaf) is Status.SUCCESS


def test_find_location_from_vision_needs_an_object_and_a_field():
    rig = Rig(FakeRobot())
    assert rig.run(rig.leaf("FindLocationFromVision", "middle", object="coke")) is Status.FAILURE
    assert rig.last().reason == "bad_parameter"
    assert rig.run(rig.leaf("FindLocationFromVision", "far")) is Status.FAILURE
    assert rig.last().reason == "bad_parameter" and "SHOBJECT" in rig.last().detail


def test_knowledge_base_lookup():
    robot = FakeRobot()
    rig = Rig(robot)
    assert rig.run(rig.leaf("FindLocationFromKB", object="tea")) is Status.SUCCESS
    entry = BB.get(keys.OBJECTS)["tea"]
    assert entry["room"] == "kitchen" and entry["how"] == "kb" and entry["container"] == "cup"
    assert rig.run(rig.leaf("FindLocationFromKB", "unicorn")) is Status.FAILURE
    assert rig.last().reason == "unknown_target"


def test_find_person_and_recognize_object():
    robot = FakeRobot()
    rig = Rig(robot)
    assert rig.run(rig.leaf("FindPerson", target="user")) is Status.SUCCESS
    assert BB.get(keys.PERCEPTION)["found"] == "user"
    assert robot.calls[-1] == ("look", {"target": "user", "field": "far"})
    robot = FakeRobot(start=NEAR_COKE)
    rig = Rig(robot)
    assert rig.run(rig.leaf("RecognizeObject", "coke")) is Status.SUCCESS
    assert rig.last().result["type"] == "coke" and rig.last().result["container"] == "can"
    assert rig.run(rig.leaf("RecognizeObject", "book")) is Status.FAILURE
    assert rig.last().reason == "not_visible"


def test_inspections_report_values():
    robot = FakeRobot(start=NEAR_COKE)
    rig = Rig(robot)
    assert rig.run(rig.leaf("CheckQuantityWater", object="coke")) is Status.SUCCESS
    assert rig.last().result["value"] == 0.9
    assert BB.get(keys.OBJECTS)["coke_can"]["liquid"] == 0.9
    assert rig.run(rig.leaf("CheckStability", object="coke")) is Status.SUCCESS
    assert rig.last().result["value"] == "stable"
    assert rig.run(rig.leaf("CheckQuantityWater", object="tea")) is Status.FAILURE
    assert rig.last().reason == "not_visible"


def test_check_door_state():
    rig = Rig(FakeRobot())
    assert rig.run(rig.leaf("CheckDoorState", target="bedroom_door")) is Status.SUCCESS
    assert rig.last().result["value"] == "closed"
    assert BB.get(keys.OBJECTS)["bedroom_door"]["state"] == "closed"
    assert rig.run(rig.leaf("CheckDoorState", "sofa")) is Status.FAILURE
    assert rig.last().reason == "unknown_target"


def test_detect_obstacle_looks_toward_the_planned_target():
    robot = FakeRobot(failures={"inspect": [None, "path_blocked"]})
    rig = Rig(robot)
    BB.set(keys.PATH_TARGET, "kitchen")
    assert rig.run(rig.leaf("DetectObstacle", target="user")) is Status.SUCCESS
    assert robot.calls[-1] == ("inspect", {"kind": "obstacle", "target": "kitchen"})
    assert rig.run(rig.leaf("DetectObstacle")) is Status.FAILURE
    assert rig.last().reason == "path_blocked"


def test_floor_clean_after_vacuuming():
    robot = FakeRobot(start="kitchen")
    rig = Rig(robot)
    leaf = rig.leaf("CheckFloorClean", "kitchen")
    assert rig.run(leaf) is Status.FAILURE and leaf.reason == "not_clean"  # not vacuumed yet
    assert rig.last().result["value"] == 0.0
    assert rig.run(rig.leaf("VacuumArea", "kitchen")) is Status.SUCCESS
    assert rig.run(rig.leaf("CheckFloorClean", "kitchen")) is Status.SUCCESS
    assert rig.last().result["value"] == 1.0


def test_introspection_writes_capabilities():
    robot = FakeRobot()
    rig = Rig(robot)
    assert rig.run(rig.leaf("IntrospectCapabilities")) is Status.SUCCESS
    assert BB.get(keys.CAPABILITIES)["grippers"] == 2
    assert rig.last().result["capability"] == "all"


@pytest.mark.parametrize("value, caps, word", [
    ("grippers", Capabilities(grippers=1), "grippers"),
    ("battery", Capabilities(battery=0.1), "battery"),
    ("sensors", Capabilities(sensors=("microphone",)), "head_camera"),
    ("arm", Capabilities(arms=0), "arm"),
    ("", Capabilities(battery=0.05), "battery"),
])
def test_introspection_fails_incapable(value, caps, word):
    rig = Rig(FakeRobot(capabilities=caps))
    BB.set(keys.GRASP_TYPE, "cylinder")
    assert rig.run(rig.leaf("IntrospectCapabilities", value, object="coke")) is Status.FAILURE
    assert rig.last().reason == "incapable" and word in rig.last().detail
    assert BB.exists(keys.CAPABILITIES)


def test_introspection_payload_against_the_object_mass():
    rig = Rig(FakeRobot(world={"coke_can": {"mass": 3.0}}))
    assert rig.run(rig.leaf("IntrospectCapabilities", "payload", object="coke")) is Status.FAILURE
    assert rig.last().reason == "incapable" and "3.0 kg" in rig.last().detail
    rig = Rig(FakeRobot())
    assert rig.run(rig.leaf("IntrospectCapabilities", "payload", object="coke")) is Status.SUCCESS
