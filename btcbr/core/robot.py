"""The Robot protocol: the seam between the behaviour-tree leaves and whatever moves.

Leaves start a skill, poll it every tick and cancel it when preempted; they never import pybullet.
`btcbr.sim.PyBulletRobot` implements this protocol in a physics house; the tests' `FakeRobot`
is a kinematic stand-in for fast unit tests. `SKILLS` is the contract both honour.

Time: the manager owns the clock. After each tree tick it calls `robot.advance()`, which moves the
world on by one control period (`TICK_SECONDS` of simulated time). A skill makes progress only in
`advance()`; `start` and `poll` never block.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from btcbr.core.status import State

TICK_SECONDS = 0.1  # one tree tick = 0.1 s of simulated time (PyBullet: 24 steps of 1/240 s)


@dataclass(frozen=True)
class SkillStatus:
    """What `poll` returns. On FAILURE `reason` is one of `REASONS`, `detail` says it for people."""

    state: State
    reason: str = ""
    detail: str = ""
    result: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def running(cls) -> SkillStatus:
        return cls(State.RUNNING)

    @classmethod
    def success(cls, **result: Any) -> SkillStatus:
        return cls(State.SUCCESS, result=result)

    @classmethod
    def failure(cls, reason: str, detail: str = "") -> SkillStatus:
        assert reason in REASONS, reason
        return cls(State.FAILURE, reason=reason, detail=detail or REASONS[reason])


@dataclass(frozen=True)
class Capabilities:
    """What the robot is (Fig. 7 step 12 introspects this)."""

    grippers: int = 2  # fingers of the one hand: the paper's "two grippers"
    arms: int = 1
    payload_kg: float = 1.0
    reach_m: float = 0.85
    lowest_top_m: float = 0.0  # a thing on the floor whose top is lower: below the hand's reach
    highest_m: float = 0.0  # the highest the hand takes or sets down a thing's middle (0: any)
    sensors: tuple[str, ...] = ("head_camera", "depth", "microphone", "finger_contact", "lidar")
    base: str = "wheeled"
    battery: float = 1.0  # 0..1


@dataclass(frozen=True)
class WorldState:
    """What holds in the world now, as the robot can tell: the evidence goal conditions are
    checked on (btcbr/goals.py). Each field says which sense gives it on a real robot."""

    held: str | None = None  # the object in the gripper (finger contact)
    in_hand: Mapping[str, str] = field(default_factory=dict)  # object -> person who took it
    #   (force: the hand-over lets go only when the person pulls)
    inside: Mapping[str, str] = field(default_factory=dict)  # object -> open-top container it
    #   lies in (vision)
    on: Mapping[str, str] = field(default_factory=dict)  # object -> furniture it rests on, on its
    #   top (vision)
    doors: Mapping[str, str] = field(default_factory=dict)  # door -> "open" | "closed" (vision)
    coverage: Mapping[str, float] = field(default_factory=dict)  # room -> vacuumed fraction of
    #   the floor the base can reach in it, 0..1 (vision: what CheckFloorClean reports)
    rooms: Mapping[str, str] = field(default_factory=dict)  # object or person -> room it is in
    positions: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    #   object or person -> where it is now, x, y, z in m (vision)
    heard: tuple[str, ...] = ()  # the sounds heard so far, oldest first (sound)
    docked: bool = False  # on its dock, charging (the dock's charging contacts)
    base: tuple[float, float] | None = None  # where the robot's base is, x, y in m (odometry)
    base_room: str = ""  # the room the base is in (odometry on the house's map)


@dataclass(frozen=True)
class SkillSpec:
    """A skill's parameters (name → meaning), its result keys and its failure reasons."""

    name: str
    params: Mapping[str, str]
    result: tuple[str, ...]
    reasons: tuple[str, ...]
    doc: str


# Failure reasons (machine-readable, shared by every implementation) → default detail.
REASONS: dict[str, str] = {
    "unknown_target": "no such place, object or person in this world",
    "unknown_location": "the object's location is not known yet: find it first",
    "no_path": "no collision-free path to the target",
    "path_blocked": "an obstacle blocks the way",
    "door_closed": "a closed door is in the way",
    "not_visible": "the object is not in view",
    "out_of_reach": "the target is out of the arm's reach",
    "nothing_in_reach": "there is nothing to grasp between the fingers",
    "slipped": "the object slipped out of the gripper",
    "not_holding": "the robot is not holding anything",
    "holding": "the gripper is already holding something",
    "person_absent": "the person is not where expected",
    "missed": "the object did not land in the container",
    "blocked": "the object would not move",
    "not_heard": "no such sound was heard",
    "low_battery": "the battery is too low for this",
    "incapable": "the robot lacks the capability for this",
    "bad_parameter": "the skill was given a parameter it cannot use",
    "timeout": "the skill took too long",
}

SKILLS: dict[str, SkillSpec] = {s.name: s for s in (
    SkillSpec("plan_path", {"target": "world name"}, ("path", "length", "goal"),
              ("unknown_target", "unknown_location", "no_path"),
              "A* to a standing pose near the target; does not move"),
    SkillSpec("follow_path", {"path": "list of (x, y)", "speed": "m/s"}, ("pose",),
              ("no_path", "path_blocked", "door_closed"),
              "drive along a planned path, checking clearance"),
    SkillSpec("go_toward", {"target": "world name"}, ("pose",),
              ("unknown_target", "path_blocked"), "drive straight toward the target"),
    SkillSpec("go_between", {"a": "world name", "b": "world name"}, ("pose",),
              ("unknown_target", "path_blocked"), "drive to the midpoint of a and b"),
    SkillSpec("drive", {"direction": "forward|backward|left|right", "distance": "m"}, ("pose",),
              ("path_blocked",), "relative base motion"),
    SkillSpec("turn", {"degrees": "deg, + is counter-clockwise"}, ("pose",), (), "rotate"),
    SkillSpec("face", {"target": "world name"}, ("pose",), ("unknown_target",),
              "rotate to face the target"),
    SkillSpec("stop", {}, ("pose",), (), "stop the base"),
    SkillSpec("wait", {"seconds": "s"}, (), (), "do nothing for a while"),
    SkillSpec("go_along", {"target": "world name"}, ("pose",),
              ("unknown_target", "path_blocked"), "drive along furniture or a wall"),
    SkillSpec("dock", {}, ("battery",), ("no_path",), "drive onto the dock and charge"),
    SkillSpec("guide", {"person": "world name", "target": "world name"}, ("pose",),
              ("unknown_target", "person_absent", "no_path", "path_blocked", "door_closed"),
              "lead a person to a place; the person follows"),
    SkillSpec("vacuum", {"room": "room name"}, ("coverage",),
              ("unknown_target", "no_path", "path_blocked"),
              "coverage path over the room's reachable floor"),
    SkillSpec("arm_plan", {"object": "world name", "grasp": "grasp type"},
              ("joints", "grasp_pose"), ("unknown_location", "out_of_reach"),
              "IK to pre-grasp and grasp poses of the object"),
    SkillSpec("move_arm", {"pose": "stow|ready|carry|present"}, (), (), "named arm pose"),
    SkillSpec("grasp_type", {"object": "world name"}, ("grasp",),
              ("unknown_target",), "cylinder/box/sphere/pinch from the object's shape"),
    SkillSpec("preshape", {"grasp": "grasp type", "object": "world name"}, ("width",),
              ("out_of_reach", "not_visible", "holding"),
              "open the fingers and move to the pre-grasp pose, watching"),
    SkillSpec("grasp", {"object": "world name", "grasp": "grasp type"}, ("held",),
              ("nothing_in_reach", "slipped", "out_of_reach", "holding"),
              "close the fingers; fixed constraint once both touch"),
    SkillSpec("verify_grasp", {}, ("held",), ("not_holding", "slipped"),
              "check both fingers still touch the held object"),
    SkillSpec("handover", {"person": "world name", "manner": "normally|politely"}, (),
              ("not_holding", "person_absent", "out_of_reach"),
              "present the held object to the person and let go when taken"),
    SkillSpec("place", {"target": "world name"}, ("pose",),
              ("not_holding", "out_of_reach", "missed"), "put the held object on a surface"),
    SkillSpec("release", {}, (), ("not_holding",), "open the fingers"),
    SkillSpec("throw", {"target": "container name"}, ("landed",),
              ("not_holding", "out_of_reach", "missed"), "release over a container"),
    SkillSpec("open_door", {"door": "door name"}, (), ("unknown_target", "out_of_reach"),
              "swing a door open"),
    SkillSpec("close_door", {"door": "door name"}, (), ("unknown_target", "out_of_reach"),
              "swing a door shut"),
    SkillSpec("push", {"object": "world name", "distance": "m"}, ("moved",),
              ("unknown_target", "out_of_reach", "blocked"), "push an object away"),
    SkillSpec("pull", {"object": "world name", "distance": "m"}, ("moved",),
              ("unknown_target", "out_of_reach", "blocked"), "pull an object closer"),
    SkillSpec("look", {"target": "world name or type", "field": "far|near"},
              ("found", "type", "container", "state", "pose", "visible"),
              ("not_visible",), "camera + segmentation + depth detection"),
    SkillSpec("locate_kb", {"target": "world name or type"}, ("found", "pose", "room"),
              ("unknown_target",), "where the world's knowledge base says it is"),
    SkillSpec("inspect", {"kind": "liquid|stability|door|obstacle|floor",
                          "target": "world name"}, ("value",),
              ("unknown_target", "not_visible", "path_blocked"),
              "a perception check that reports a value"),
    SkillSpec("listen", {"sound": "doorbell|knock|call|voice|any"}, ("event", "direction"),
              ("not_heard",), "wait for a sound event"),
)}


@runtime_checkable
class Robot(Protocol):
    """What the leaves may ask of a robot. Handles are small ints, unique per robot."""

    def start(self, skill: str, **params: Any) -> int:
        """Begin a skill (a name in SKILLS). Never blocks; bad params show up as FAILURE."""

    def poll(self, handle: int) -> SkillStatus:
        """The skill's state now. SUCCESS/FAILURE are sticky."""

    def cancel(self, handle: int) -> None:
        """Stop a running skill; leaves the robot safe (base stopped, arm where it is)."""

    def capabilities(self) -> Capabilities: ...

    def knowledge(self) -> Mapping[str, Mapping[str, Any]]:
        """The world's knowledge base: every known name -> {kind, type, room, shape, state,
        container, ...}. "All objects are already known to the robot" (paper, III.A); where they
        are *now* is for perception to find."""

    def world_state(self) -> WorldState:
        """What holds now (held, handed over, doors, coverage, rooms, positions, sounds heard):
        the state the goal conditions are checked on. Never blocks, changes nothing."""

    def advance(self) -> None:
        """Move the world on by one tick (TICK_SECONDS)."""

    @property
    def time(self) -> float:
        """Simulated seconds since the start."""
