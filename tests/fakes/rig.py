"""`Rig`: run leaves (or a small tree of them) against a robot and a dialogue, tick by tick.

The manager is the real driver; the rig is the smallest driver that keeps the same rhythm —
tick the behaviour, then `robot.advance()` — for unit tests and for trying a leaf by hand:

    rig = Rig(FakeRobot())
    leaf = rig.leaf("FindLocationFromKB", target="kitchen", object="coke")
    assert rig.run(leaf) is Status.SUCCESS
    rig.results[-1].result["found"]   # "coke_can"
"""

from __future__ import annotations

from py_trees.behaviour import Behaviour
from py_trees.common import Status

from btcbr.core.results import ActionResult
from btcbr.core.robot import Robot
from btcbr.dialogue import Channel, Dialogue
from btcbr.nodes import registry
from btcbr.nodes.base import ActionNode
from btcbr.rtdl.model import AtomicAction, SubTask


class Rig:
    """Builds leaves from names, wires them to one robot and dialogue, and ticks them."""

    def __init__(self, robot: Robot, dialogue: Dialogue | None = None) -> None:
        self.robot = robot
        self.dialogue = dialogue if dialogue is not None else Channel()
        self.results: list[ActionResult] = []
        self.ticks = 0

    def leaf(self, action: str, value: str = "", *, target: str = "", object: str = "",
             step_id: str = "1.1", subtask: str = "Test") -> ActionNode:
        """The registered leaf for `action`, in a one-action sub-task, set up on this rig."""
        step = AtomicAction(step_id, action, value)
        sub = SubTask(step_id.split(".")[0], subtask, target, object, (step,))
        node = registry.create(step, sub)
        self.setup(node)
        return node

    def setup(self, root: Behaviour) -> None:
        for node in root.iterate():
            node.setup(robot=self.robot, dialogue=self.dialogue, emit=self.results.append)

    def tick(self, root: Behaviour) -> Status:
        """One tree tick, then one world tick."""
        root.tick_once()
        self.robot.advance()
        self.ticks += 1
        return root.status

    def run(self, root: Behaviour, max_ticks: int = 2000) -> Status:
        """Tick until `root` is no longer RUNNING (or `max_ticks`, leaving it RUNNING)."""
        for _ in range(max_ticks):
            if self.tick(root) is not Status.RUNNING:
                break
        return root.status

    def last(self) -> ActionResult:
        return self.results[-1]
