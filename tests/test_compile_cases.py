"""Every shipped case compiles with the real registry and runs to SUCCESS on FakeRobot; the
compiled tree mirrors the (expanded) case one to one."""

from __future__ import annotations

import py_trees
import pytest
from fakes.robot import FakeRobot
from py_trees.common import Status

from btcbr.compile import compile_case
from btcbr.compile.outline import outline
from btcbr.compile.structure import SubTaskSequence
from btcbr.dialogue import Channel
from btcbr.nodes import blackboard as keys
from btcbr.nodes.base import ActionNode
from btcbr.paths import CASES_DIR
from btcbr.rtdl import load

pytestmark = pytest.mark.usefixtures("clean_blackboard")

LIBRARY = {c.id: c for c in (load(p) for p in sorted(CASES_DIR.glob("*.xml")))}
SOUNDS = {"doorbell": "hallway", "knock": "kitchen_door", "call": "living_room"}


@pytest.mark.parametrize("case_id", sorted(LIBRARY))
def test_shipped_case_compiles_and_runs_to_success(case_id):
    task = compile_case(LIBRARY[case_id], resolve=LIBRARY.__getitem__)
    case = task.case
    assert not any(st.case_ref for st in case.subtasks)  # CASEREFs expanded
    for st in case.subtasks:
        node = task.node_for(st.id)
        assert isinstance(node, SubTaskSequence) and node.name == f"{st.id} {st.name}"
        for a in st.actions:
            leaf = task.node_for(a.id)
            assert isinstance(leaf, ActionNode) and leaf.name == f"{a.id} {a.name}"
    robot = FakeRobot(sounds=SOUNDS)
    py_trees.blackboard.Blackboard.set(keys.COMMAND, "please do it")
    py_trees.blackboard.Blackboard.set(keys.USER_PROFILE, {"id": "user", "manner": "politely"})
    results = []
    task.setup(robot=robot, dialogue=Channel(["yes"] * 5), emit=results.append)
    for _ in range(5000):
        task.tick()
        robot.advance()
        if task.status not in (Status.INVALID, Status.RUNNING):
            break
    assert task.status is Status.SUCCESS, [(r.step_id, r.reason) for r in results
                                           if r.status == "FAILURE"]
    assert all(n.done for n in task.subtask_nodes)
    done = [r.step_id for r in results if r.status == "SUCCESS"]
    main_steps = [a.id for st in case.subtasks for a in st.actions]
    first = list(dict.fromkeys(s for s in done if s in main_steps))
    assert first == [s for s in main_steps if s in first]  # in case order
    assert {st.actions[-1].id for st in case.subtasks if st.actions} <= set(first)
    assert "✘" not in outline(task.tree.root).splitlines()[0]
    executed = task.executed_case()
    assert executed.subtasks == case.subtasks and executed.metadata.source is case.metadata.source
