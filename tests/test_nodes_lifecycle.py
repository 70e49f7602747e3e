"""Every leaf's life cycle against FakeRobot: succeeds in a scene that allows it, stays RUNNING
across ticks, cancels on preemption, sees a blackboard override on its next initialise, emits
one ActionResult per finish. The per-category files test what each leaf writes and why it fails.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import py_trees
import pytest
from fakes.rig import Rig
from fakes.robot import FakeRobot, near
from py_trees.common import Status

from btcbr import taxonomy
from btcbr.core.robot import SKILLS, Capabilities
from btcbr.dialogue import Channel
from btcbr.nodes import blackboard as keys

pytestmark = pytest.mark.usefixtures("clean_blackboard")

NEAR_COKE = near("coke_can", dy=-0.6)
NEAR_USER = near("user", dx=-0.6)


@dataclass
class Scene:
    value: str = ""
    target: str = ""
    object: str = ""
    robot: dict[str, Any] = field(default_factory=dict)  # FakeRobot kwargs
    board: dict[str, Any] = field(default_factory=dict)  # blackboard before the run
    held: str | None = None
    answers: tuple[str, ...] = ()  # scripted dialogue
    instant: bool = False  # done on its first tick (nothing to wait for)
    # (VALUE to put on the blackboard for the second run, result key, what it must then be)
    override: tuple[str, str, Any] | None = None
    prep: Callable[[FakeRobot], None] | None = None
    wired: bool = True  # set up with a robot and a dialogue


COKE = {"start": NEAR_COKE, "located": {"coke_can"}}
SCENES: dict[str, Scene] = {
    # movement
    "GoToward": Scene("kitchen_table", override=("counter", "target", "counter")),
    "InvokePathPlanner": Scene("kitchen", override=("bedroom", "target", "bedroom")),
    "Navigation": Scene(
        target="hallway",
        board={keys.PATH: [near("dock"), near("dock", dx=1.0)], keys.PATH_TARGET: "hallway"},
    ),
    "GoBetween": Scene("kitchen_table|counter", override=("sofa|shelf", "b", "shelf")),
    "GoRight": Scene("0.5", override=("0.7", "distance", 0.7)),
    "GoLeft": Scene("0.5", override=("0.7", "distance", 0.7)),
    "GoForward": Scene("0.5", override=("0.7", "distance", 0.7)),
    "GoBackward": Scene("0.5", override=("0.7", "distance", 0.7)),
    "Turn": Scene("90", override=("-45", "degrees", -45.0)),
    "FaceToward": Scene("user", override=("guest", "target", "guest")),
    "Stop": Scene(),
    "Wait": Scene("0.5", override=("0.3", "seconds", 0.3)),
    "GoAlong": Scene("sofa", override=("shelf", "target", "shelf")),
    "Dock": Scene(robot={"start": "hallway"}),
    "GuidePerson": Scene(
        target="kitchen",
        object="guest",
        robot={"start": near("guest", dy=-0.5)},
        override=("hallway", "target", "hallway"),
    ),
    "VacuumArea": Scene("kitchen", robot={"start": "kitchen"}),
    # grasping
    "InvokeArmMotionPlanner": Scene(
        target="coke",
        object="coke",
        robot=COKE,
        override=("cup", "object", "cup"),
        prep=lambda r: r.located.add("cup"),
    ),
    "MoveArm": Scene("carry", override=("present", "pose", "present")),
    "CalculateGraspType": Scene(object="coke", override=("book", "grasp", "box")),
    "PreshapeGripper": Scene(object="coke", robot=COKE, override=("pinch", "grasp", "pinch")),
    "Grasp": Scene(object="coke", robot=COKE),
    "GraspCylinder": Scene(object="coke", robot=COKE),
    "GraspBox": Scene(object="book", robot={"start": near("book", dx=-0.6), "located": {"book"}}),
    "VerifyGrasp": Scene(held="coke_can"),
    "HandOver": Scene(
        target="user",
        object="coke",
        robot={"start": NEAR_USER},
        held="coke_can",
        override=("politely", "manner", "politely"),
    ),
    "PlaceObject": Scene("kitchen_table", robot={"start": NEAR_COKE}, held="coke_can"),
    "ReleaseObject": Scene(held="coke_can"),
    "ThrowObject": Scene("wastebasket", robot={"start": near("wastebasket", dx=0.5)},
                         held="empty_can"),
    "OpenDoor": Scene("bedroom_door", robot={"start": near("bedroom_door", dy=0.6)}),
    "CloseDoor": Scene("kitchen_door", robot={"start": near("kitchen_door", dy=-0.4)}),
    "PushObject": Scene(
        "0.5", object="box", robot={"start": near("box", dx=-0.5)},
        override=("0.3", "distance", 0.3),
    ),
    "PullObject": Scene(
        "0.5", object="box", robot={"start": near("box", dx=-0.5)},
        override=("0.3", "distance", 0.3),
    ),
    # interaction
    "GetVoiceCommandFromUser": Scene(board={keys.COMMAND: "bring me a coke"}, instant=True),
    "GetTextCommandFromUser": Scene(answers=("bring me a coke",)),
    "PromptToUserVoice": Scene(
        "Hello there", instant=True, override=("Goodbye", "said", "Goodbye")
    ),
    "PromptToUserText": Scene("Hello there", instant=True, override=("Goodbye", "said", "Goodbye")),
    "AskUser": Scene(
        "Which drink? [coke|tea]",
        answers=("coke", "tea"),
        override=("Which room?", "question", "Which room?"),
    ),
    "GetConfirmationFromUser": Scene(
        "Is a can OK?", answers=("yes", "no"), override=("Shall I go?", "question", "Shall I go?")
    ),
    "GetDemonstrationFromUser": Scene(
        "Show me how",
        answers=("first go", "then grasp"),
        override=("Show me again", "question", "Show me again"),
    ),
    "GreetPerson": Scene("guest", instant=True, override=("user", "person", "user")),
    "ConsultUserProfile": Scene(
        "user", board={keys.USER_PROFILE: {"id": "user", "age": 80}}, instant=True
    ),
    "DetectSound": Scene(
        "doorbell",
        robot={"sounds": {"doorbell": "hallway", "knock": "kitchen_door"}},
        override=("knock", "event", "knock"),
    ),
    # vision
    "FindLocationFromVision": Scene(
        "far", object="coke", override=("near", "field", "near"), robot={"start": NEAR_COKE}
    ),
    "FindLocationFromKB": Scene(object="coke", override=("book", "found", "book")),
    "FindPerson": Scene("user", override=("guest", "found", "guest")),
    "RecognizeObject": Scene(
        "coke", robot={"start": NEAR_COKE}, override=("coke_can", "target", "coke_can")
    ),
    "CheckQuantityWater": Scene(object="coke", robot={"start": NEAR_COKE}),
    "CheckStability": Scene(object="coke", robot={"start": NEAR_COKE}),
    "CheckDoorState": Scene("bedroom_door", override=("kitchen_door", "value", "open")),
    "DetectObstacle": Scene(target="kitchen"),
    "CheckFloorClean": Scene("kitchen", override=("bedroom", "target", "bedroom"),
                             prep=lambda robot: robot.vacuumed.update({"kitchen", "bedroom"})),
    "IntrospectCapabilities": Scene(
        "grippers", instant=True, override=("battery", "capability", "battery")
    ),
}


def build(action: str, live: bool = False, scene: Scene | None = None):
    scene = scene or SCENES[action]
    robot = FakeRobot(**scene.robot)
    robot.held = scene.held
    if scene.prep:
        scene.prep(robot)
    for key, value in scene.board.items():
        py_trees.blackboard.Blackboard.set(key, value)
    dialogue = Channel(live=True) if live else Channel(scene.answers)
    rig = Rig(robot, dialogue)
    leaf = rig.leaf(action, scene.value, target=scene.target, object=scene.object, step_id="2.1")
    if not scene.wired:
        leaf.setup(robot=None, dialogue=None)
    return rig, robot, leaf, scene


def test_every_taxonomy_action_has_a_scene():
    assert set(SCENES) == set(taxonomy.actions()) == set(FAILS)


def _failing(**kwargs: Any) -> dict[str, Any]:
    return {"failures": kwargs}


FAR = {"start": near("coke_can", dx=1.5, dy=-1.5), "located": {"coke_can"}}
#: a scene each leaf cannot succeed in, and the reason it must give
FAILS: dict[str, tuple[Scene, str]] = {
    "GoToward": (Scene("garage"), "unknown_target"),
    "InvokePathPlanner": (Scene(target="coke", object="coke"), "unknown_location"),
    "Navigation": (Scene(target="kitchen"), "no_path"),
    "GoBetween": (Scene("kitchen_table"), "bad_parameter"),
    "GoRight": (Scene("0.5", robot=_failing(drive=["path_blocked"])), "path_blocked"),
    "GoLeft": (Scene("0.5", robot=_failing(drive=["path_blocked"])), "path_blocked"),
    "GoForward": (Scene("0.5", robot=_failing(drive=["path_blocked"])), "path_blocked"),
    "GoBackward": (Scene("a bit"), "bad_parameter"),
    "Turn": (Scene("left"), "bad_parameter"),
    "FaceToward": (Scene("unicorn"), "unknown_target"),
    "Stop": (Scene(wired=False), "no_robot"),
    "Wait": (Scene("-1"), "bad_parameter"),
    "GoAlong": (Scene("unicorn"), "unknown_target"),
    "Dock": (Scene(robot=_failing(dock=["no_path"])), "no_path"),
    "GuidePerson": (Scene(target="kitchen", object="guest"), "person_absent"),
    "VacuumArea": (Scene("garage"), "unknown_target"),
    "InvokeArmMotionPlanner": (Scene(object="coke", robot={"start": NEAR_COKE}),
                               "unknown_location"),
    "MoveArm": (Scene("dance"), "bad_parameter"),
    "CalculateGraspType": (Scene(object="unicorn"), "unknown_target"),
    "PreshapeGripper": (Scene(object="coke", robot={"start": NEAR_COKE}), "not_visible"),
    "Grasp": (Scene(object="coke", robot=COKE, held="cup"), "holding"),
    "GraspCylinder": (Scene(object="coke", robot=FAR), "out_of_reach"),
    "GraspBox": (Scene(object="book", robot={"start": near("book", dx=-0.6)}), "nothing_in_reach"),
    "VerifyGrasp": (Scene(), "not_holding"),
    "HandOver": (Scene(target="user", robot={"start": NEAR_USER}), "not_holding"),
    "PlaceObject": (Scene("kitchen_table", robot={"start": NEAR_COKE}), "not_holding"),
    "ReleaseObject": (Scene(), "not_holding"),
    "ThrowObject": (Scene("wastebasket", robot={"start": near("wastebasket", dx=0.5)}),
                    "not_holding"),
    "OpenDoor": (Scene("bedroom_door", robot={"start": "hallway"}), "out_of_reach"),
    "CloseDoor": (Scene("sofa"), "unknown_target"),
    "PushObject": (Scene("0.5", object="book", robot={"start": near("book", dx=-0.6)}), "blocked"),
    "PullObject": (Scene("0.5", object="box"), "out_of_reach"),
    "GetVoiceCommandFromUser": (Scene(), "no_answer"),
    "GetTextCommandFromUser": (Scene(), "no_answer"),
    "PromptToUserVoice": (Scene(""), "bad_parameter"),
    "PromptToUserText": (Scene("Hello", wired=False), "no_dialogue"),
    "AskUser": (Scene("Which drink? [coke|tea]"), "no_answer"),
    "GetConfirmationFromUser": (Scene("Is a can OK?"), "no_answer"),
    "GetDemonstrationFromUser": (Scene("Show me how"), "no_answer"),
    "GreetPerson": (Scene("sofa"), "unknown_target"),
    "ConsultUserProfile": (Scene("user"), "no_profile"),
    "DetectSound": (Scene("doorbell"), "not_heard"),
    "FindLocationFromVision": (Scene("near", object="coke"), "not_visible"),
    "FindLocationFromKB": (Scene("unicorn"), "unknown_target"),
    "FindPerson": (Scene("user", robot={"start": "bedroom"}), "not_visible"),
    "RecognizeObject": (Scene("coke"), "not_visible"),
    "CheckQuantityWater": (Scene(object="coke"), "not_visible"),
    "CheckStability": (Scene(object="unicorn"), "unknown_target"),
    "CheckDoorState": (Scene("sofa"), "unknown_target"),
    "DetectObstacle": (Scene(target="kitchen", robot=_failing(inspect=["path_blocked"])),
                       "path_blocked"),
    "CheckFloorClean": (Scene("garage"), "unknown_target"),
    "IntrospectCapabilities": (Scene("grippers", robot={"capabilities": Capabilities(grippers=1)}),
                               "incapable"),
}


@pytest.mark.parametrize("action", sorted(FAILS))
def test_leaf_fails_with_a_clear_reason(action):
    scene, reason = FAILS[action]
    rig, robot, leaf, _ = build(action, scene=scene)
    assert rig.run(leaf) is Status.FAILURE
    result = rig.last()
    assert (result.status, result.reason) == ("FAILURE", reason), result.detail
    assert result.detail and result.detail != reason  # said for people, too
    assert len(rig.results) == 1
    assert py_trees.blackboard.Blackboard.get(keys.FAILURE) == {
        "step": "2.1", "action": action, "reason": reason, "detail": result.detail}


@pytest.mark.parametrize("action", sorted(SCENES))
def test_leaf_succeeds_and_emits_one_result(action):
    rig, robot, leaf, scene = build(action)
    status = rig.run(leaf)
    assert status is Status.SUCCESS, (leaf.reason, leaf.detail)
    assert len(rig.results) == 1
    result = rig.last()
    assert (result.step_id, result.action, result.status) == ("2.1", action, "SUCCESS")
    assert result.subtask_id == "2" and result.value == leaf.value
    skill = taxonomy.action(action).skill
    if skill in ("dialogue", "introspect", "profile"):
        assert robot.calls == []
    else:
        assert [c[0] for c in robot.calls] == [skill]
        done = robot.poll(1)  # the skill's own result carries every key SKILLS promises
        assert set(SKILLS[skill].result) <= set(done.result)


@pytest.mark.parametrize("action", sorted(a for a, s in SCENES.items() if not s.instant))
def test_leaf_stays_running_across_ticks(action):
    rig, robot, leaf, scene = build(action, live=True)
    py_trees.blackboard.Blackboard.unset(keys.COMMAND)
    assert rig.tick(leaf) is Status.RUNNING
    assert rig.results == []
    assert leaf.feedback_message  # the dashboard shows what it waits for
    if robot.calls:
        assert len(robot.calls) == 1  # started once, polled since, not restarted
    status = rig.run(leaf, max_ticks=5)
    if not robot.calls:  # a question: RUNNING until someone answers
        assert status is Status.RUNNING
        rig.dialogue.post("an answer")
        assert rig.tick(leaf) is Status.SUCCESS


class Guard(py_trees.behaviour.Behaviour):
    """A higher-priority branch that starts failing and succeeds once `fire` is set."""

    def __init__(self) -> None:
        super().__init__("guard")
        self.fire = False

    def update(self) -> Status:
        return Status.SUCCESS if self.fire else Status.FAILURE


@pytest.mark.parametrize("action", sorted(a for a, s in SCENES.items() if not s.instant))
def test_leaf_cancels_when_preempted(action):
    rig, robot, leaf, scene = build(action, live=True)
    py_trees.blackboard.Blackboard.unset(keys.COMMAND)
    guard = Guard()
    root = py_trees.composites.Selector("root", memory=False, children=[guard, leaf])
    rig.setup(root)
    assert rig.tick(root) is Status.RUNNING and leaf.status is Status.RUNNING
    guard.fire = True
    assert rig.tick(root) is Status.SUCCESS
    assert leaf.status is Status.INVALID
    assert rig.results == []  # preemption is not a finish
    if robot.calls:
        assert robot.cancelled == [(1, robot.calls[0][0])]
        pose = robot.pose
        for _ in range(5):
            robot.advance()
        assert robot.pose == pose  # a cancelled motion does not go on


@pytest.mark.parametrize("action", sorted(a for a, s in SCENES.items() if s.override))
def test_leaf_sees_an_override_on_its_next_initialise(action):
    rig, robot, leaf, scene = build(action)
    value, key, expected = scene.override
    rig.run(leaf)
    first = rig.last()
    assert first.result.get(key) != expected
    py_trees.blackboard.Blackboard.set(keys.param_key("2.1"), value)
    rig.run(leaf)
    second = rig.last()
    assert len(rig.results) == 2
    assert second.value == value
    assert second.result.get(key) == expected
