"""Movement leaves: what they ask of the robot, what they write, and why they fail."""

from __future__ import annotations

import math

import py_trees
import pytest
from fakes.rig import Rig
from fakes.robot import FakeRobot, near
from py_trees.common import Status

from btcbr.core.robot import Capabilities
from btcbr.nodes import blackboard as keys
from btcbr.nodes.movement import DEFAULT_SPEED

pytestmark = pytest.mark.usefixtures("clean_blackboard")

BB = py_trees.blackboard.Blackboard


def sequence(rig: Rig, *leaves):
    root = py_trees.composites.Sequence("seq", memory=True, children=list(leaves))
    rig.setup(root)
    return root


def test_planner_needs_the_object_found_first_then_writes_path_for_navigation():
    robot = FakeRobot()
    rig = Rig(robot)
    plan = rig.leaf("InvokePathPlanner", target="coke", object="coke", step_id="3.1")
    assert rig.run(plan) is Status.FAILURE
    assert rig.last().reason == "unknown_location"
    assert BB.get(keys.FAILURE) == {"step": "3.1", "action": "InvokePathPlanner",
                                    "reason": "unknown_location", "detail": rig.last().detail}

    find = rig.leaf("FindLocationFromKB", target="kitchen", object="coke", step_id="2.1")
    assert rig.run(find) is Status.SUCCESS
    assert rig.run(plan) is Status.SUCCESS
    assert robot.calls[-1] == ("plan_path", {"target": "coke_can"})  # the type, resolved
    assert BB.get(keys.PATH_TARGET) == "coke_can"
    path = BB.get(keys.PATH)
    assert path[0] == robot.position and path[-1] == rig.last().result["goal"]

    nav = rig.leaf("Navigation", target="coke", object="coke", step_id="3.2")
    assert rig.run(nav) is Status.SUCCESS
    assert robot.position == pytest.approx(path[-1])
    assert robot.room_of(robot.position) == "kitchen"
    assert BB.get(keys.PATH) is None  # a followed path is used up


def test_navigation_without_a_plan_fails_and_says_so():
    robot = FakeRobot()
    rig = Rig(robot)
    nav = rig.leaf("Navigation", target="kitchen")
    assert rig.run(nav) is Status.FAILURE
    assert rig.last().reason == "no_path"
    assert "InvokePathPlanner" in rig.last().detail
    assert robot.calls == []


def test_navigation_refuses_a_path_planned_for_another_target():
    robot = FakeRobot()
    rig = Rig(robot)
    assert rig.run(rig.leaf("InvokePathPlanner", "kitchen")) is Status.SUCCESS
    nav = rig.leaf("Navigation", target="living_room")
    assert rig.run(nav) is Status.FAILURE
    assert rig.last().reason == "no_path" and "kitchen" in rig.last().detail


@pytest.mark.parametrize("limit, speed", [(None, DEFAULT_SPEED), (0.2, 0.2), (2.0, DEFAULT_SPEED)])
def test_navigation_speed_respects_the_speed_limit(limit, speed):
    robot = FakeRobot()
    rig = Rig(robot)
    if limit is not None:
        BB.set(keys.SPEED_LIMIT, limit)
    root = sequence(rig, rig.leaf("InvokePathPlanner", "kitchen", step_id="1.1"),
                    rig.leaf("Navigation", "kitchen", step_id="1.2"))
    assert rig.run(root) is Status.SUCCESS
    assert robot.calls[-1][0] == "follow_path"
    assert robot.calls[-1][1]["speed"] == speed


def test_slower_navigation_takes_more_ticks():
    ticks = {}
    for limit in (None, 0.25):
        BB.clear()
        robot = FakeRobot()
        rig = Rig(robot)
        if limit:
            BB.set(keys.SPEED_LIMIT, limit)
        root = sequence(rig, rig.leaf("InvokePathPlanner", "kitchen", step_id="1.1"),
                        rig.leaf("Navigation", "kitchen", step_id="1.2"))
        assert rig.run(root) is Status.SUCCESS
        ticks[limit] = rig.ticks
    assert ticks[0.25] > 1.8 * ticks[None] - 10


def test_navigation_stops_at_a_closed_door():
    robot = FakeRobot(start="hallway")
    rig = Rig(robot)
    root = sequence(rig, rig.leaf("InvokePathPlanner", "bed", step_id="1.1"),
                    rig.leaf("Navigation", "bed", step_id="1.2"))
    assert rig.run(root) is Status.FAILURE
    assert rig.last().reason == "door_closed" and "bedroom_door" in rig.last().detail
    door = robot.world["bedroom_door"]["pos"]
    assert math.dist(robot.position, door) == pytest.approx(0.6)
    assert robot.room_of(robot.position) == "hallway"


def test_scripted_path_blocked_fails_navigation_with_that_reason():
    robot = FakeRobot(failures={"follow_path": ["path_blocked"]})
    rig = Rig(robot)
    root = sequence(rig, rig.leaf("InvokePathPlanner", "kitchen", step_id="1.1"),
                    rig.leaf("Navigation", "kitchen", step_id="1.2"))
    assert rig.run(root) is Status.FAILURE
    assert rig.last().reason == "path_blocked"


def test_go_toward_an_unknown_place_fails():
    rig = Rig(FakeRobot())
    assert rig.run(rig.leaf("GoToward", "garage")) is Status.FAILURE
    assert rig.last().reason == "unknown_target"


def test_go_toward_stops_short_of_the_target():
    robot = FakeRobot()
    rig = Rig(robot)
    assert rig.run(rig.leaf("GoToward", "guest")) is Status.SUCCESS
    assert math.dist(robot.position, robot.pos("guest")) == pytest.approx(0.6)


def test_go_between_needs_two_names():
    robot = FakeRobot()
    rig = Rig(robot)
    assert rig.run(rig.leaf("GoBetween", "kitchen_table")) is Status.FAILURE
    assert rig.last().reason == "bad_parameter" and robot.calls == []
    assert rig.run(rig.leaf("GoBetween", "kitchen_table|counter")) is Status.SUCCESS
    table, counter = near("kitchen_table"), near("counter")
    midway = ((table[0] + counter[0]) / 2, (table[1] + counter[1]) / 2)
    assert robot.position == pytest.approx(midway)


@pytest.mark.parametrize("action, offset", [("GoForward", (0.5, 0.0)), ("GoBackward", (-0.5, 0.0)),
                                            ("GoLeft", (0.0, 0.5)), ("GoRight", (0.0, -0.5))])
def test_relative_moves_go_the_right_way(action, offset):
    robot = FakeRobot(start=(0.0, 0.0))
    rig = Rig(robot)
    assert rig.run(rig.leaf(action, "0.5")) is Status.SUCCESS
    assert robot.position == pytest.approx(offset, abs=1e-6)
    assert robot.pose[2] == 0.0  # sideways moves keep the heading


def test_relative_move_with_a_bad_distance_fails_before_moving():
    robot = FakeRobot()
    rig = Rig(robot)
    assert rig.run(rig.leaf("GoForward", "far")) is Status.FAILURE
    assert rig.last().reason == "bad_parameter" and robot.calls == []


def test_turn_and_face():
    robot = FakeRobot(start=(0.0, 0.0))
    rig = Rig(robot)
    assert rig.run(rig.leaf("Turn", "90")) is Status.SUCCESS
    assert robot.pose[2] == pytest.approx(90.0)
    assert rig.run(rig.leaf("FaceToward", "kitchen_door")) is Status.SUCCESS
    door = near("kitchen_door")
    assert robot.pose[2] == pytest.approx(math.degrees(math.atan2(door[1], door[0])), abs=1e-3)
    assert rig.run(rig.leaf("FaceToward", "unicorn")) is Status.FAILURE
    assert rig.last().reason == "unknown_target"


def test_wait_takes_its_seconds_of_simulated_time():
    robot = FakeRobot()
    rig = Rig(robot)
    assert rig.run(rig.leaf("Wait", "1.0")) is Status.SUCCESS
    assert robot.time == pytest.approx(1.1)  # 10 ticks of waiting, seen on the 11th


def test_stop_halts_a_running_motion():
    robot = FakeRobot()
    rig = Rig(robot)
    handle = robot.start("go_toward", target="sofa")
    robot.advance()
    assert rig.run(rig.leaf("Stop")) is Status.SUCCESS
    assert robot.poll(handle).state.value == "FAILURE"
    pose = robot.pose
    robot.advance()
    assert robot.pose == pose


def test_dock_charges():
    robot = FakeRobot(start="hallway", capabilities=Capabilities(battery=0.3))
    rig = Rig(robot)
    assert robot.capabilities().battery == 0.3
    assert rig.run(rig.leaf("Dock")) is Status.SUCCESS
    assert robot.capabilities().battery == 1.0
    assert robot.position == robot.pos("dock")


def test_guide_person_brings_the_person_along():
    robot = FakeRobot(start=near("guest", dy=-0.5))
    rig = Rig(robot)
    leaf = rig.leaf("GuidePerson", target="kitchen", object="guest")
    assert rig.run(leaf) is Status.SUCCESS
    assert robot.room_of(robot.pos("guest")) == "kitchen"
    assert robot.calls[-1] == ("guide", {"person": "guest", "target": "kitchen"})


def test_guide_person_fails_without_the_person():
    robot = FakeRobot()  # at the dock, 6 m from the guest
    rig = Rig(robot)
    assert rig.run(rig.leaf("GuidePerson", target="kitchen", object="guest")) is Status.FAILURE
    assert rig.last().reason == "person_absent"
    assert rig.run(rig.leaf("GuidePerson", target="kitchen")) is Status.FAILURE
    assert rig.last().reason == "bad_parameter" and "SHOBJECT" in rig.last().detail


def test_vacuum_unknown_room_fails_and_known_room_is_covered():
    robot = FakeRobot()
    rig = Rig(robot)
    assert rig.run(rig.leaf("VacuumArea", "garage")) is Status.FAILURE
    assert rig.last().reason == "unknown_target"
    assert rig.run(rig.leaf("VacuumArea", "kitchen")) is Status.SUCCESS
    assert rig.last().result["coverage"] == 1.0 and "kitchen" in robot.vacuumed
