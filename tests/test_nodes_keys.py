"""A leaf's blackboard keys: declared per class (`reads`, `writes`, with its bases'), read and
written through the run's one `Scope`, refused when undeclared; the client shown to whoever
inspects the leaf (`bb`: the BT.CPP ports) has exactly the declared keys, in the run's
namespace."""

from __future__ import annotations

import py_trees
import pytest
from fakes.robot import FakeRobot
from py_trees.common import Status

from btcbr.compile import compile_case
from btcbr.dialogue import Channel
from btcbr.nodes import blackboard as keys
from btcbr.nodes import registry
from btcbr.nodes.base import ActionNode
from btcbr.rtdl.model import AtomicAction, Case, SubTask

pytestmark = pytest.mark.usefixtures("clean_blackboard")

ST = SubTask("3", "Grasp_object", target="kitchen", object="coke_can")


def leaf(name: str) -> ActionNode:
    return registry.create(AtomicAction("3.1", name, ""), ST)


def test_a_class_declares_its_keys_with_its_bases():
    nav = leaf("Navigation").bb
    assert {keys.PATH, keys.PATH_TARGET, keys.SPEED_LIMIT, keys.param_key("3.1")} <= nav.read
    assert nav.write == {keys.PATH, keys.PATH_TARGET, keys.FAILURE, keys.OBJECTS}
    grasp = leaf("CalculateGraspType").bb  # reads GRASP_TYPE as all grasping leaves, writes it
    assert keys.GRASP_TYPE in grasp.read and {keys.GRASP_TYPE, keys.HELD} <= grasp.write
    assert keys.FAILURE not in leaf("ConsultUserProfile").bb.read  # written only


def test_the_inspected_client_follows_the_run_namespace():
    node = leaf("InvokePathPlanner")
    assert keys.PATH in node.bb.write
    node.setup(namespace="/run/7")
    assert node.bb.write == {keys.scoped(k, "/run/7") for k in
                             (keys.PATH, keys.PATH_TARGET, keys.FAILURE, keys.OBJECTS)}


def test_undeclared_keys_are_refused():
    node = leaf("MoveArm")
    with pytest.raises(AttributeError, match="writes"):
        node.write(keys.PATH, [(0.0, 0.0)])
    with pytest.raises(AttributeError, match="declared"):
        node.read(keys.PATH)
    node.use_key(keys.PATH, write=True)
    node.write(keys.PATH, [(0.0, 0.0)])
    assert node.read(keys.PATH) == [(0.0, 0.0)] and keys.PATH in node.bb.write


def test_a_run_s_leaves_share_its_scope_and_write_in_its_namespace():
    case = Case("c", "Bring", object="coke_can", subtasks=(
        SubTask("1", "Get_command", actions=(AtomicAction("1.1", "GetVoiceCommandFromUser"),)),
        SubTask("2", "Find_object", object="coke_can",
                actions=(AtomicAction("2.1", "FindLocationFromKB"),)),
    ))
    task, robot = compile_case(case), FakeRobot()
    task.setup(robot=robot, dialogue=Channel(["bring me a coke"]), emit=lambda r: None,
               namespace="/run/42")
    for _ in range(200):
        task.tick()
        robot.advance()
        if task.status not in (Status.INVALID, Status.RUNNING):
            break
    assert task.status is Status.SUCCESS
    leaves = [n for n in task.tree.root.iterate() if isinstance(n, ActionNode)]
    assert len({id(n.board) for n in leaves}) == 1
    storage = py_trees.blackboard.Blackboard.storage
    assert storage["/run/42/command"] == "bring me a coke"
    assert "coke_can" in storage["/run/42/objects"]
    assert keys.COMMAND not in storage and keys.OBJECTS not in storage
    assert not any(n.blackboards for n in leaves)  # no client of their own
    assert not py_trees.blackboard.Blackboard.clients  # nor the run's Scope: it writes in place
