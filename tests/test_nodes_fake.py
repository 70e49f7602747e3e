"""FakeRobot honours the Robot protocol and the SKILLS contract, deterministically."""

from __future__ import annotations

import pytest
from fakes.robot import HOUSE, FakeRobot, near

from btcbr.core.robot import SKILLS, TICK_SECONDS, Robot, State

BRIEF_NAMES = {
    "room": {"kitchen", "living_room", "bedroom", "hallway"},
    "door": {"kitchen_door", "bedroom_door", "living_room_door"},
    "furniture": {"kitchen_table", "counter", "fridge", "sofa", "shelf", "coffee_table", "bed",
                  "desk", "wastebasket", "dock"},
    "object": {"coke_can", "cup", "tea", "book", "empty_can", "box"},
    "person": {"user", "guest"},
}


def finish(robot: FakeRobot, handle: int, limit: int = 1000):
    for _ in range(limit):
        status = robot.poll(handle)
        if status.state is not State.RUNNING:
            return status
        robot.advance()
    raise AssertionError("skill never finished")


def run(robot: FakeRobot, skill: str, **params):
    return finish(robot, robot.start(skill, **params))


def test_it_is_a_robot_and_implements_every_skill():
    assert isinstance(FakeRobot(), Robot)
    for name in SKILLS:
        assert callable(getattr(FakeRobot, f"_{name}", None)), name


def test_knowledge_has_the_house_of_the_brief():
    kb = FakeRobot().knowledge()
    for kind, names in BRIEF_NAMES.items():
        assert {n for n, info in kb.items() if info["kind"] == kind} == names
    coke = kb["coke_can"]
    assert (coke["type"], coke["container"], coke["state"], coke["shape"], coke["on"]) == (
        "coke", "can", "liquid", "cylinder", "kitchen_table")
    assert kb["bedroom_door"]["state"] == "closed" and kb["kitchen_door"]["state"] == "open"
    assert kb["user"]["room"] == "living_room" and kb["guest"]["room"] == "hallway"
    assert not any(info.get("type") == "glass" for info in kb.values())


def test_world_dict_adds_and_overrides():
    robot = FakeRobot(world={"vase": {"kind": "object", "type": "vase", "room": "living_room",
                                      "pos": near("coffee_table", dy=-1.0), "shape": "cylinder"},
                             "bedroom_door": {"state": "open"}})
    assert robot.knowledge()["vase"]["type"] == "vase"
    assert robot.knowledge()["bedroom_door"]["state"] == "open"
    assert HOUSE["bedroom_door"]["state"] == "closed"  # the table itself is not changed


def test_robot_starts_at_the_dock_and_time_advances_per_tick():
    robot = FakeRobot()
    assert robot.position == HOUSE["dock"]["pos"] and robot.time == 0.0
    for _ in range(3):
        robot.advance()
    assert robot.time == pytest.approx(3 * TICK_SECONDS)


def test_skills_take_ticks_and_outcomes_are_sticky():
    robot = FakeRobot()
    handle = robot.start("wait", seconds=0.5)
    assert robot.poll(handle).state is State.RUNNING
    status = finish(robot, handle)
    assert status.state is State.SUCCESS and robot.time == pytest.approx(0.5)
    robot.advance()
    assert robot.poll(handle) == status


def test_calls_log_and_bad_calls():
    robot = FakeRobot()
    run(robot, "turn", degrees=10)
    assert robot.calls == [("turn", {"degrees": 10})]
    assert run(robot, "fly").reason == "bad_parameter"
    assert run(robot, "turn", angle=3).reason == "bad_parameter"
    assert robot.poll(999).reason == "bad_parameter"


def test_scripted_failures_are_a_queue_per_skill():
    robot = FakeRobot(failures={"look": ["not_visible", None, "not_visible"]})
    outcomes = [run(robot, "look", target="coke", field="far") for _ in range(4)]
    assert [o.state for o in outcomes] == [State.FAILURE, State.SUCCESS, State.FAILURE,
                                           State.SUCCESS]
    assert "scripted" in outcomes[0].detail
    assert run(robot, "locate_kb", target="coke").state is State.SUCCESS  # other skills: normal


def test_plan_path_to_an_object_needs_it_located():
    robot = FakeRobot()
    assert run(robot, "plan_path", target="coke_can").reason == "unknown_location"
    assert run(robot, "plan_path", target="kitchen_table").state is State.SUCCESS
    assert run(robot, "locate_kb", target="coke").result["found"] == "coke_can"
    plan = run(robot, "plan_path", target="coke_can")
    assert plan.state is State.SUCCESS
    assert plan.result["path"][1] == HOUSE["kitchen_door"]["pos"]  # through the doorway
    assert run(robot, "plan_path", target="garden").reason == "unknown_target"


def test_holding_semantics():
    robot = FakeRobot(start=near("coke_can", dy=-0.6), located={"coke_can", "tea"})
    assert run(robot, "handover", person="user").reason == "not_holding"
    assert run(robot, "grasp", object="coke_can", grasp="cylinder").result == {"held": "coke_can"}
    assert run(robot, "grasp", object="coke_can", grasp="cylinder").reason == "holding"
    assert run(robot, "verify_grasp").result == {"held": "coke_can"}
    assert run(robot, "release").state is State.SUCCESS
    assert run(robot, "release").reason == "not_holding"
    assert run(robot, "throw", target="wastebasket").reason == "not_holding"


def test_held_object_travels_with_the_robot():
    robot = FakeRobot(start=near("coke_can", dy=-0.6), located={"coke_can"})
    run(robot, "grasp", object="coke_can", grasp="cylinder")
    run(robot, "go_toward", target="sofa")
    assert robot.pos("coke_can") == robot.position
    assert robot.visible("near").count("coke_can") == 0  # in the hand, not on view


def test_doors_open_and_close():
    robot = FakeRobot(start=near("bedroom_door", dy=0.6))  # the hallway side
    assert run(robot, "inspect", kind="door", target="bedroom_door").result["value"] == "closed"
    assert run(robot, "open_door", door="bedroom_door").state is State.SUCCESS
    assert run(robot, "inspect", kind="door", target="bedroom_door").result["value"] == "open"
    assert run(robot, "close_door", door="bedroom_door").state is State.SUCCESS
    assert robot.knowledge()["bedroom_door"]["state"] == "closed"
    assert run(robot, "open_door", door="living_room_door").reason == "out_of_reach"


def test_cancel_stops_a_motion_where_it_is():
    robot = FakeRobot()
    handle = robot.start("go_toward", target="sofa")
    for _ in range(4):
        robot.advance()
    pose = robot.pose
    robot.cancel(handle)
    robot.advance()
    assert robot.pose == pose and robot.poll(handle).state is State.FAILURE
    assert robot.cancelled == [(handle, "go_toward")]
    robot.cancel(handle)  # a second cancel is harmless
    assert robot.cancelled == [(handle, "go_toward")]


def test_deterministic():
    def episode():
        robot = FakeRobot(failures={"follow_path": ["path_blocked"]})
        run(robot, "locate_kb", target="coke")
        for _ in range(2):
            plan = run(robot, "plan_path", target="coke_can")
            run(robot, "follow_path", path=plan.result["path"], speed=0.4)
        return robot.pose, robot.time, robot.calls

    assert episode() == episode()
