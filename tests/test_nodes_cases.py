"""The shipped cases, compiled by the real compiler, run to SUCCESS on FakeRobot with the real
leaves; a scripted failure takes the case's recovery edge; the same run twice is identical."""

from __future__ import annotations

from pathlib import Path

import py_trees
import pytest
from fakes.robot import FakeRobot
from py_trees.common import Status

from btcbr.compile import compile_case
from btcbr.dialogue import Channel
from btcbr.nodes import blackboard as keys
from btcbr.rtdl.io import load

pytestmark = pytest.mark.usefixtures("clean_blackboard")

CASES_DIR = Path(__file__).parent.parent / "btcbr" / "cases"
CASES = {case.id: case for case in (load(p) for p in sorted(CASES_DIR.glob("*.xml")))}
SOUNDS = {"doorbell": "hallway", "knock": "kitchen_door", "call": "living_room"}


def run_case(case_id: str, **robot_kwargs):
    py_trees.blackboard.Blackboard.clear()
    robot = FakeRobot(sounds=SOUNDS, **robot_kwargs)
    results = []
    task = compile_case(CASES[case_id], resolve=CASES.__getitem__)
    py_trees.blackboard.Blackboard.set(keys.COMMAND, "please do it")
    py_trees.blackboard.Blackboard.set(keys.USER_PROFILE, {"id": "user", "manner": "politely"})
    task.setup(robot=robot, dialogue=Channel(["yes"] * 5), emit=results.append)
    for _ in range(5000):
        task.tick()
        robot.advance()
        if task.status not in (Status.INVALID, Status.RUNNING):
            break
    return task, robot, results


@pytest.mark.parametrize("case_id", sorted(CASES))
def test_shipped_case_succeeds_on_the_fake_robot(case_id):
    task, robot, results = run_case(case_id)
    failed = [(r.step_id, r.action, r.reason, r.detail) for r in results if r.status == "FAILURE"]
    assert task.status is Status.SUCCESS, failed
    assert results and all(r.action for r in results)


def test_fetch_case_ends_with_the_coke_at_the_user_handed_politely():
    task, robot, results = run_case("bring-glass-of-coke")
    assert task.status is Status.SUCCESS
    assert robot.world["coke_can"]["on"] == "user" and robot.held is None
    assert ("handover", {"person": "user", "manner": "politely"}) in robot.calls


def test_scripted_near_field_miss_is_recovered_by_the_retry_edge():
    task, robot, results = run_case("bring-glass-of-coke",
                                    failures={"look": [None, "not_visible"]})
    assert task.status is Status.SUCCESS
    near = [r for r in results if r.step_id == "3.3"]
    assert [r.status for r in near] == ["FAILURE", "SUCCESS"]
    assert [r.step_id for r in results].count("3.1") == 2  # re-planned from 3.1


def test_same_script_same_run():
    runs = [run_case("bring-glass-of-coke", failures={"grasp": ["slipped"]}) for _ in range(2)]
    (t1, r1, e1), (t2, r2, e2) = runs
    assert r1.calls == r2.calls and r1.pose == r2.pose and r1.time == r2.time
    assert [(e.step_id, e.status, e.reason) for e in e1] == \
           [(e.step_id, e.status, e.reason) for e in e2]


def test_a_guide_that_starts_over_greets_the_guest_once():
    """The guest stops following (person_absent at 4.3): the case's own edge (STEP 4, REASON
    person_absent, RETRYFROM 2) starts over from finding the guest, so 4.1 GreetPerson runs
    again — and says nothing the second and third time (the guest was greeted in this run)."""
    task, robot, results = run_case("guide-guest-to-kitchen",
                                    failures={"guide": ["person_absent"] * 2})
    assert task.status is Status.SUCCESS
    assert robot.room_of(robot.pos("guest")) == "kitchen"  # the goal holds
    greets = [r for r in results if r.action == "GreetPerson"]
    assert [r.step_id for r in greets] == ["4.1"] * 3  # the case's retry ran it again
    assert [r.result["said"] for r in greets] == ["Hello, guest!", "", ""]
