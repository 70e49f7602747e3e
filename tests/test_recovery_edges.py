"""Every shipped case's own recovery edges and alternatives, driven once in PyBullet by the fault
that makes their step fail: the edge fires and the task's goal holds in the world afterwards.

An edge no injectable fault can reach (its step's skill has no fault: guiding, pushing, a guest
who wanders off) is listed in UNREACHABLE with why; the test fails when a shipped edge is in
neither list, so a new case's edges are driven too.
"""

from __future__ import annotations

import math

import pytest

from btcbr.casebase import CaseBase
from btcbr.cognition import load_profiles
from btcbr.dialogue import Channel
from btcbr.manager import Manager
from btcbr.paths import CASES_DIR
from btcbr.rtdl import load
from btcbr.rtdl.expand import expand
from btcbr.trace import Trace

#: the fault that fails an action (a look by its field)
FAULT_OF = {"FindLocationFromVision far": "vision_far", "FindLocationFromVision near":
            "vision_near", "FindPerson": "vision_far", "PreshapeGripper": "preshape",
            "InvokeArmMotionPlanner": "arm_plan", "InvokePathPlanner": "navigation",
            "Navigation": "path_blocked", "Grasp": "grasp", "GraspCylinder": "grasp",
            "GraspBox": "grasp", "HandOver": "handover", "OpenDoor": "door",
            "ThrowObject": "throw", "DetectSound": "listen", "GetVoiceCommandFromUser": "listen"}
#: a case-level edge's REASON -> the fault that produces it
FAULT_FOR_REASON = {"slipped": "grasp", "missed": "throw", "not_visible": "vision_far"}


def _in(room, person="guest"):
    return lambda r: r.world.room_at(*r.people_at[person]) == room


def _given(obj):
    return lambda r: r.given.get(obj) == "user"


def _door(name, is_open):
    return lambda r: (r.door_open[name] >= 0.5) == is_open


def _thrown(r):
    (x, y, z), _ = r.body_pose(r.scene.objects["empty_can"])
    x0, y0, x1, y1 = r.furniture("wastebasket").rect
    return x0 < x < x1 and y0 < y < y1 and z < r.furniture("wastebasket").top


def _facing(r, person):
    px, py = r.people_at[person]
    x, y, yaw = r.pose
    return abs(math.remainder(math.atan2(py - y, px - x) - yaw, math.tau)) < math.radians(10)


def _moved(r, obj):
    (x, y, _), _ = r.body_pose(r.scene.objects[obj])
    home = next(o for o in r.world.objects if o.name == obj).at
    return abs(x - home[0]) + abs(y - home[1]) > 0.15


def _door_open(r) -> None:
    r.house.pose_door("bedroom_door", 1.0)


def _off_the_dock(r) -> None:
    """The middle of a room the dock is not in: the robot starts on its dock."""
    dock = next(f for f in r.world.furniture if f.kind == "dock")
    away = next(room for room in r.world.rooms if r.world.room_at(*dock.center) != room.name)
    x0, y0, x1, y1 = away.rect
    grid = r.planner.grid()
    r.set_base(*grid.center(*grid.nearest_free((x0 + x1) / 2, (y0 + y1) / 2, 2.0)), 0.0)


#: case -> what the world must be first, where the house starts with its goal holding (a goal
#: that holds before the robot acts is nothing to do)
SETUP = {"close-bedroom-door": _door_open, "go-to-dock": _off_the_dock}

#: case -> (command, answers, goal in the world)
CASES = {
    "bring-glass-of-coke": ("Bring me a coke", ("A can of coke is also OK",),
                            _given("coke_can")),
    "bring-cup": ("bring me a cup", (), _given("cup")),
    "bring-cup-of-tea": ("bring me a cup of tea", (), _given("tea")),
    "bring-book": ("bring me a book", (), _given("book")),
    "throw-can": ("throw the can away", (), _thrown),
    "guide-guest-to-kitchen": ("take the guest to the kitchen", (), _in("kitchen")),
    "guide-guest-to-living-room": ("take the guest to the living room", (), _in("living_room")),
    "open-bedroom-door": ("open the bedroom door", (), _door("bedroom_door", True)),
    "close-bedroom-door": ("close the bedroom door", (), _door("bedroom_door", False)),
    "push-box": ("push the box", (), lambda r: _moved(r, "box")),
    "pull-box": ("pull the box", (), lambda r: _moved(r, "box")),
    "wait-for-command": ("wait for my command", (), lambda r: _facing(r, "user")),
    "go-to-dock": ("go to your dock", (), lambda r: r.docked()),
    "go-to-room": ("go to the kitchen", (), lambda r: r.world_state().base_room == "kitchen"),
}

#: (case, edge STEP) -> why no injected fault reaches it
UNREACHABLE = {
    ("guide-guest-to-kitchen", "4.3"): "GuidePerson path_blocked: the guide skill has no fault",
    ("guide-guest-to-kitchen", "4"): "person_absent while guiding: no fault makes a guest leave",
    ("guide-guest-to-living-room", "4.3"): "as guide-guest-to-kitchen",
    ("guide-guest-to-living-room", "4"): "as guide-guest-to-kitchen",
    ("push-box", "4.3"): "PushObject blocked: pushing has no fault",
    ("pull-box", "4.3"): "PullObject blocked: pulling has no fault",
    ("close-bedroom-door", "3.3"): "CloseDoor: the door fault breaks opening only",
    ("wait-for-command", "1.2"): "the user calls once (t = 12 s): a missed call is not repeated",
}


def _fault(a) -> str | None:
    return FAULT_OF.get(f"{a.name} {a.value or 'far'}") or FAULT_OF.get(a.name)


def _edges():
    """(case id, edge STEP, fault spec) for every edge of every shipped case: the fault fails
    the attempt of its skill that is the edge's step (`name=@N`), counted in case order."""
    out = []
    library = {c.id: c for c in (load(p) for p in sorted(CASES_DIR.glob("*.xml")))}
    for case in (expand(c, library.__getitem__) for c in library.values()):
        order = [a for st in case.subtasks for a in st.actions]
        subtasks = {st.id: st for st in case.subtasks}
        edges = [*case.recoveries, *(r for st in case.subtasks for r in st.recoveries)]
        for r in edges:
            target = next((a for a in order if a.id == r.step), None)
            if target is None and r.step in subtasks:
                want = FAULT_FOR_REASON.get(r.reason or "")
                target = next((a for a in subtasks[r.step].actions
                               if _fault(a) and (want is None or _fault(a) == want)), None)
            fault = _fault(target) if target is not None else None
            if fault is None:
                out.append((case.id, r.step, None))
                continue
            nth = 1 + sum(1 for a in order[:order.index(target)] if _fault(a) == fault)
            out.append((case.id, r.step, f"{fault}=@{nth}"))
    return out


EDGES = _edges()
DRIVEN = sorted({(c, s, f) for c, s, f in EDGES
                 if c in CASES and (c, s) not in UNREACHABLE and f})


#: edges that are driven and found not to work in this house yet (strict: when one starts to
#: work, the test says so and it moves out of this list)
BROKEN: dict[tuple[str, str], str] = {
    # (none now: throw-can's step 6, a missed throw that leaves the can on the floor at the
    # robot's feet, works since the base comes nearer to a low thing and the hand lower)
}

#: shipped cases not driven here, and why
NOT_DRIVEN = {
    "fetch-book": "driven inside bring-book, whose sub-task 2 is this case (CASEREF)",
    "vacuum-bedroom": "vacuuming a room takes minutes of simulated time: too slow for a test",
    "vacuum-living-room": "as vacuum-bedroom",
}


def test_every_shipped_edge_is_driven_or_says_why_not():
    left = [(c, s, f) for c, s, f in EDGES if (c, s) not in UNREACHABLE
            and c not in NOT_DRIVEN and (c not in CASES or not f)]
    assert not left, left


@pytest.mark.parametrize(("case_id", "step", "fault"), [
    pytest.param(c, s, f, id=f"{c}:{s}:{f}", marks=[pytest.mark.xfail(
        strict=True, reason=BROKEN[c, s])] if (c, s) in BROKEN else []) for c, s, f in DRIVEN])
def test_the_edge_fires_and_the_goal_holds(pybullet_robot, fresh, case_id, step, fault):
    command, answers, goal = CASES[case_id]
    pybullet_robot.reset(seed=1, faults=fault)
    SETUP.get(case_id, lambda r: None)(pybullet_robot)
    trace = Trace()
    with CaseBase.open(fresh) as casebase:
        outcome = Manager(casebase, pybullet_robot, load_profiles()).run(
            command, user="young-adult", dialogue=Channel(answers), trace=trace)
    assert sum(pybullet_robot.faults.fired.values()) == 1, "the fault did not fire"
    assert outcome.status == "SUCCESS", outcome.reason
    assert trace.of_kind("retrieve")[0]["case"] == case_id
    assert any(step in (r.get("from_step"), r.get("step")) and "policy" not in r
               for r in trace.of_kind("recover")), "the case's own edge did not fire"
    assert goal(pybullet_robot)
