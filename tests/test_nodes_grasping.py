"""Grasping leaves: grasp type and HELD through the blackboard, and the reasons they fail."""

from __future__ import annotations

import math
from collections import deque

import py_trees
import pytest
from fakes.rig import Rig
from fakes.robot import FakeRobot, near
from py_trees.common import Status

from btcbr.nodes import blackboard as keys

pytestmark = pytest.mark.usefixtures("clean_blackboard")

BB = py_trees.blackboard.Blackboard
NEAR_COKE = near("coke_can", dy=-0.6)
NEAR_USER = near("user", dx=-0.6)
FAR_FROM_COKE = near("coke_can", dx=1.5, dy=-1.5)  # same room, out of reach


def at_coke(**kwargs) -> tuple[FakeRobot, Rig]:
    robot = FakeRobot(start=NEAR_COKE, located={"coke_can"}, **kwargs)
    return robot, Rig(robot)


def test_grasp_type_goes_to_the_blackboard():
    robot, rig = at_coke()
    assert rig.run(rig.leaf("CalculateGraspType", object="coke")) is Status.SUCCESS
    assert BB.get(keys.GRASP_TYPE) == "cylinder"
    assert rig.run(rig.leaf("CalculateGraspType", "book")) is Status.SUCCESS
    assert BB.get(keys.GRASP_TYPE) == "box"
    assert rig.run(rig.leaf("CalculateGraspType", object="unicorn")) is Status.FAILURE
    assert rig.last().reason == "unknown_target"


def test_arm_planner_uses_the_grasp_type_and_writes_the_plan():
    robot, rig = at_coke()
    BB.set(keys.GRASP_TYPE, "pinch")
    assert rig.run(rig.leaf("InvokeArmMotionPlanner", object="coke")) is Status.SUCCESS
    assert robot.calls[-1] == ("arm_plan", {"object": "coke_can", "grasp": "pinch"})
    plan = BB.get(keys.ARM_PLAN)
    assert plan["object"] == "coke_can" and len(plan["joints"]) == 7


def test_arm_planner_without_grasp_type_uses_the_known_shape():
    robot, rig = at_coke()
    assert rig.run(rig.leaf("InvokeArmMotionPlanner", object="coke")) is Status.SUCCESS
    assert robot.calls[-1][1]["grasp"] == "cylinder"


def test_arm_planner_fails_when_not_located_or_out_of_reach():
    robot = FakeRobot(start=NEAR_COKE)
    rig = Rig(robot)
    assert rig.run(rig.leaf("InvokeArmMotionPlanner", object="coke")) is Status.FAILURE
    assert rig.last().reason == "unknown_location"
    robot = FakeRobot(start=FAR_FROM_COKE, located={"coke_can"})
    rig = Rig(robot)
    assert rig.run(rig.leaf("InvokeArmMotionPlanner", object="coke")) is Status.FAILURE
    assert rig.last().reason == "out_of_reach"


def test_preshape_takes_grasp_from_value_over_blackboard():
    robot, rig = at_coke()
    BB.set(keys.GRASP_TYPE, "cylinder")
    assert rig.run(rig.leaf("PreshapeGripper", object="coke")) is Status.SUCCESS
    assert robot.calls[-1] == ("preshape", {"grasp": "cylinder", "object": "coke_can"})
    assert rig.run(rig.leaf("PreshapeGripper", "pinch", object="coke")) is Status.SUCCESS
    assert robot.calls[-1][1]["grasp"] == "pinch"


def test_preshape_fails_when_the_object_was_not_seen():
    rig = Rig(FakeRobot(start=NEAR_COKE))
    assert rig.run(rig.leaf("PreshapeGripper", object="coke")) is Status.FAILURE
    assert rig.last().reason == "not_visible"


@pytest.mark.parametrize("action, grasp", [("GraspCylinder", "cylinder"), ("GraspBox", "box"),
                                           ("Grasp", "sphere")])
def test_grasps_pass_their_grasp_type_and_set_held(action, grasp):
    robot, rig = at_coke()
    BB.set(keys.GRASP_TYPE, "sphere")
    assert rig.run(rig.leaf(action, object="coke")) is Status.SUCCESS
    assert robot.calls[-1] == ("grasp", {"object": "coke_can", "grasp": grasp})
    assert BB.get(keys.HELD) == "coke_can" and robot.held == "coke_can"


def test_grasp_fails_when_already_holding():
    robot, rig = at_coke()
    robot.held = "cup"
    assert rig.run(rig.leaf("GraspCylinder", object="coke")) is Status.FAILURE
    assert rig.last().reason == "holding"


def test_grasp_fails_out_of_reach_and_with_nothing_seen():
    robot = FakeRobot(start=FAR_FROM_COKE, located={"coke_can"})
    rig = Rig(robot)
    assert rig.run(rig.leaf("GraspCylinder", object="coke")) is Status.FAILURE
    assert rig.last().reason == "out_of_reach"
    rig = Rig(FakeRobot(start=NEAR_COKE))
    assert rig.run(rig.leaf("GraspCylinder", object="coke")) is Status.FAILURE
    assert rig.last().reason == "nothing_in_reach"


def test_scripted_slip_fails_grasp_and_holds_nothing():
    robot, rig = at_coke(failures={"grasp": ["slipped", None]})
    leaf = rig.leaf("GraspCylinder", object="coke")
    assert rig.run(leaf) is Status.FAILURE
    assert rig.last().reason == "slipped" and robot.held is None
    assert not BB.exists(keys.HELD)
    assert rig.run(leaf) is Status.SUCCESS  # the queue's None: the retry works
    assert robot.held == "coke_can"


def test_verify_grasp():
    robot, rig = at_coke()
    assert rig.run(rig.leaf("VerifyGrasp")) is Status.FAILURE
    assert rig.last().reason == "not_holding"
    robot.held = "coke_can"
    assert rig.run(rig.leaf("VerifyGrasp")) is Status.SUCCESS
    assert BB.get(keys.HELD) == "coke_can"
    robot.failures["verify_grasp"] = deque(["slipped"])
    assert rig.run(rig.leaf("VerifyGrasp")) is Status.FAILURE
    assert rig.last().reason == "slipped" and BB.get(keys.HELD) is None


@pytest.mark.parametrize("value, board, manner", [("", None, "normally"),
                                                  ("", "politely", "politely"),
                                                  ("normally", "politely", "normally")])
def test_handover_manner_value_over_manner_key_over_default(value, board, manner):
    robot = FakeRobot(start=NEAR_USER)
    robot.held = "coke_can"
    rig = Rig(robot)
    if board:
        BB.set(keys.MANNER, board)
    assert rig.run(rig.leaf("HandOver", value, target="user", object="coke")) is Status.SUCCESS
    assert robot.calls[-1] == ("handover", {"person": "user", "manner": manner})
    assert robot.held is None and BB.get(keys.HELD) is None
    assert robot.world["coke_can"]["on"] == "user"


def test_politely_takes_longer_than_normally():
    ticks = {}
    for manner in ("normally", "politely"):
        robot = FakeRobot(start=NEAR_USER)
        robot.held = "coke_can"
        rig = Rig(robot)
        assert rig.run(rig.leaf("HandOver", manner, target="user")) is Status.SUCCESS
        ticks[manner] = rig.ticks
    assert ticks["politely"] > ticks["normally"]


def test_handover_fails_without_object_or_person_in_reach():
    robot = FakeRobot(start=NEAR_USER)
    rig = Rig(robot)
    assert rig.run(rig.leaf("HandOver", target="user")) is Status.FAILURE
    assert rig.last().reason == "not_holding"
    robot = FakeRobot()
    robot.held = "coke_can"
    rig = Rig(robot)
    assert rig.run(rig.leaf("HandOver", target="user")) is Status.FAILURE
    assert rig.last().reason == "out_of_reach"
    assert rig.run(rig.leaf("HandOver")) is Status.FAILURE
    assert rig.last().reason == "bad_parameter" and "TARGET" in rig.last().detail


def test_place_release_throw_empty_the_gripper():
    robot, rig = at_coke()
    robot.held = "coke_can"
    assert rig.run(rig.leaf("PlaceObject", "kitchen_table")) is Status.SUCCESS
    assert robot.world["coke_can"]["on"] == "kitchen_table" and robot.held is None
    assert rig.run(rig.leaf("ReleaseObject")) is Status.FAILURE
    assert rig.last().reason == "not_holding"
    robot.held = "coke_can"
    assert rig.run(rig.leaf("ReleaseObject")) is Status.SUCCESS
    assert robot.world["coke_can"]["on"] == "floor"


def test_throw_needs_a_container_and_a_miss_empties_the_hand():
    robot = FakeRobot(start=near("wastebasket", dx=0.5), failures={"throw": [None, "missed"]})
    robot.held = "empty_can"
    rig = Rig(robot)
    BB.set(keys.HELD, "empty_can")
    assert rig.run(rig.leaf("ThrowObject", "kitchen_table")) is Status.FAILURE
    assert rig.last().reason in ("bad_parameter", "out_of_reach")
    assert rig.run(rig.leaf("ThrowObject", "wastebasket")) is Status.FAILURE
    assert rig.last().reason == "missed" and BB.get(keys.HELD) is None


def test_open_door_then_the_bedroom_is_reachable():
    robot = FakeRobot(start=near("bedroom_door", dy=0.6))  # the hallway side
    rig = Rig(robot)
    nav = py_trees.composites.Sequence("go", memory=True, children=[
        rig.leaf("InvokePathPlanner", "bed", step_id="1.1"),
        rig.leaf("Navigation", "bed", step_id="1.2")])
    rig.setup(nav)
    assert rig.run(nav) is Status.FAILURE and rig.last().reason == "door_closed"
    assert rig.run(rig.leaf("OpenDoor", "bedroom_door")) is Status.SUCCESS
    assert robot.world["bedroom_door"]["state"] == "open"
    assert BB.get(keys.OBJECTS)["bedroom_door"]["state"] == "open"
    assert rig.run(nav) is Status.SUCCESS
    assert robot.room_of(robot.position) == "bedroom"
    assert rig.run(rig.leaf("CloseDoor", "bedroom_door")) is Status.FAILURE
    assert rig.last().reason == "out_of_reach"


def test_door_leaves_fail_for_non_doors():
    rig = Rig(FakeRobot())
    assert rig.run(rig.leaf("OpenDoor", "sofa")) is Status.FAILURE
    assert rig.last().reason == "unknown_target"


@pytest.mark.parametrize("action, sign", [("PushObject", 1), ("PullObject", -1)])
def test_push_and_pull_move_the_box(action, sign):
    robot = FakeRobot(start=near("box", dx=-0.5))
    rig = Rig(robot)
    before = math.dist(robot.position, robot.pos("box"))
    assert rig.run(rig.leaf(action, "0.3", object="box")) is Status.SUCCESS
    after = math.dist(robot.position, robot.pos("box"))
    assert after - before == pytest.approx(sign * 0.3)


def test_push_fails_for_things_that_do_not_slide_or_without_an_object():
    robot = FakeRobot(start=near("book", dx=-0.6))
    rig = Rig(robot)
    assert rig.run(rig.leaf("PushObject", "0.3", object="book")) is Status.FAILURE
    assert rig.last().reason == "blocked"
    assert rig.run(rig.leaf("PushObject", "0.3")) is Status.FAILURE
    assert rig.last().reason == "bad_parameter"
