"""Smoke tests of the real leaves on the real `btcbr.sim.PyBulletRobot`, one per category
(the session's `pybullet_robot` fixture from conftest).

One fetch episode (the exemplar case, compiled by the real compiler) is run once per module and
each category's test checks its own leaves in it; a few extra leaves run on a fresh reset.
"""

from __future__ import annotations

from pathlib import Path

import py_trees
import pytest
from fakes.rig import Rig
from py_trees.common import Status

from btcbr.compile import compile_case
from btcbr.dialogue import Channel
from btcbr.nodes import blackboard as keys
from btcbr.rtdl.io import load

pytestmark = pytest.mark.usefixtures("clean_blackboard")

EXEMPLAR = Path(__file__).parent.parent / "btcbr" / "cases" / "bring-glass-of-coke.xml"
BB = py_trees.blackboard.Blackboard


@pytest.fixture
def robot(pybullet_robot):
    """The session's PyBullet house, back at its start with no faults."""
    pybullet_robot.reset(seed=0, faults="")
    return pybullet_robot


def fetch(robot):
    """Run the exemplar fetch on `robot`: (status, every leaf's ActionResult, blackboard)."""
    BB.clear()
    results = []
    task = compile_case(load(EXEMPLAR))
    BB.set(keys.COMMAND, "bring me a coke")
    BB.set(keys.USER_PROFILE, {"id": "user", "manner": "politely"})
    task.setup(robot=robot, dialogue=Channel(), emit=results.append)
    for _ in range(6000):
        task.tick()
        robot.advance()
        if task.status not in (Status.INVALID, Status.RUNNING):
            break
    board = {k: v for k, v in BB.storage.items() if k.startswith(keys.NAMESPACE)}
    BB.clear()
    return task.status, results, board


@pytest.fixture(scope="module")
def episode(pybullet_robot):
    pybullet_robot.reset(seed=0, faults="")
    return fetch(pybullet_robot)


def succeeded(results, action):
    return [r for r in results if r.action == action and r.status == "SUCCESS"]


def test_movement_on_pybullet(episode):
    status, results, board = episode
    assert succeeded(results, "InvokePathPlanner") and succeeded(results, "Navigation")
    plan = succeeded(results, "InvokePathPlanner")[0]
    assert plan.result["target"] == "coke_can" and plan.result["length"] > 0


def test_vision_on_pybullet(episode):
    status, results, board = episode
    near = [r for r in succeeded(results, "FindLocationFromVision") if r.value == "near"]
    assert near and near[-1].result["found"] == "coke_can"
    assert board[keys.OBJECTS]["coke_can"]["type"] == "coke"


def test_grasping_on_pybullet(episode):
    status, results, board = episode
    failed = [(r.step_id, r.action, r.reason, r.detail) for r in results if r.status == "FAILURE"]
    assert status is Status.SUCCESS, failed
    assert succeeded(results, "GraspCylinder")[-1].result["held"] == "coke_can"
    handover = succeeded(results, "HandOver")[-1]
    assert handover.result["manner"] == "politely"
    assert board[keys.HELD] is None


def test_interaction_on_pybullet(robot):
    rig = Rig(robot, Channel())
    assert rig.run(rig.leaf("GreetPerson", "user")) is Status.SUCCESS
    assert rig.dialogue.log[-1].text == "Hello, user!"
    assert rig.run(rig.leaf("DetectSound", "doorbell"), max_ticks=1000) is Status.SUCCESS
    assert rig.last().result["event"] == "doorbell"


def test_closed_door_stops_navigation_on_pybullet(robot):
    rig = Rig(robot, Channel())
    root = py_trees.composites.Sequence("go", memory=True, children=[
        rig.leaf("InvokePathPlanner", "bed", step_id="1.1"),
        rig.leaf("Navigation", "bed", step_id="1.2")])
    rig.setup(root)
    assert rig.run(root, max_ticks=3000) is Status.FAILURE
    assert rig.last().reason in ("door_closed", "no_path")


def test_injected_near_miss_is_recovered_and_runs_are_repeatable(pybullet_robot):
    outcomes = []
    for _ in range(2):
        pybullet_robot.reset(seed=3, faults="vision_near=1x")
        status, results, board = fetch(pybullet_robot)
        assert status is Status.SUCCESS
        near = [r for r in results if r.step_id == "3.3"]
        assert [r.status for r in near] == ["FAILURE", "SUCCESS"]
        assert near[0].reason == "not_visible"
        outcomes.append([(r.step_id, r.status, r.reason, repr(r.result.get("pose")))
                         for r in results])
    pybullet_robot.reset(seed=0, faults="")
    assert outcomes[0] == outcomes[1]
