"""Default recovery in the PyBullet house: each policy fires once and the task still reaches its
goal, asserted from the world (who holds what, where the guest is, which door is open).

One house for the session (`pybullet_robot`), reset per run; a fresh copy of the seeded case
base per test (`fresh`). A run can be driven step by step to change the world mid-run (shut a
door after the robot has looked, step a person into the planned path).
"""

from __future__ import annotations

from collections.abc import Callable

import pytest

from btcbr.casebase import CaseBase
from btcbr.cognition import load_profiles
from btcbr.dialogue import Channel
from btcbr.manager import Manager
from btcbr.trace import Trace

COKE = ("Bring me a coke", "A can of coke is also OK")


@pytest.fixture
def serve(pybullet_robot, fresh):
    """Run one command in a reset house; `meanwhile(run)` is called after every tick."""
    profiles = load_profiles()
    bases: list[CaseBase] = []

    def run(command: str, *answers: str, faults: str = "", seed: int = 1,
            meanwhile: Callable | None = None, setup: Callable | None = None):
        pybullet_robot.reset(seed=seed, faults=faults)
        if setup is not None:
            setup(pybullet_robot)
        casebase = CaseBase.open(fresh)
        bases.append(casebase)
        trace = Trace()
        task = Manager(casebase, pybullet_robot, profiles).start(
            command, user="young-adult", dialogue=Channel(answers), trace=trace)
        while task.step():
            if meanwhile is not None:
                meanwhile(task)
        return task.outcome, trace.records

    yield run
    for casebase in bases:
        casebase.close()


def fired(records) -> list[tuple[str, str, str]]:
    """(step, policy, cause) of every default recovery in a trace."""
    return [(r["step"], r["policy"], r["cause"]) for r in records
            if r["kind"] == "recover" and "policy" in r]


def handed_to_user(robot, obj: str) -> bool:
    return robot.given.get(obj) == "user" and robot.held is None


@pytest.mark.parametrize(("fault", "expected"), [
    ("path_blocked=1x", ("3.2", "replan", "unknown")),  # issue 11's first reproduction
    ("navigation=1x", ("3.1", "plan_again", "unknown")),
    ("vision_far=4x", (("2.2", "look_again", "unseen"), ("2.2", "look_again", "unseen"),
                       ("2.2", "back_off", "unseen"), ("2.2", "relook", "unseen"))),
    ("arm_plan=1x", ("4.3", "reposition", "reach")),
    ("grasp=1x", ("4.5", "regrasp", "slip")),
    ("grasp=5x", (*[("4.5", "regrasp", "slip")] * 4, ("4.5", "regrasp_closer", "slip"))),
    ("handover=1x", ("6.2", "find_person", "absent")),
    ("listen=1x", ("1.1", "ask_again", "unheard")),
], ids=lambda v: v if isinstance(v, str) else v[1])
def test_one_fault_one_default_recovery_and_the_coke_is_in_the_users_hand(
        serve, pybullet_robot, fault, expected):
    outcome, records = serve(*COKE, faults=fault)
    assert outcome.status == "SUCCESS", outcome.reason
    expected = expected if isinstance(expected[0], tuple) else (expected,)  # in order
    assert fired(records)[:len(expected)] == list(expected)
    assert handed_to_user(pybullet_robot, "coke_can")
    assert outcome.retained == "bring-can-of-coke"  # the answer changed the case, not the detour


def test_a_path_fault_on_the_way_to_the_book_blames_no_door_and_teaches_no_detour(
        serve, pybullet_robot):
    """Issue 11: a seeded "fetch me my book" blamed the open living-room door and retained the
    detour as bring-book-2. Now the cause is what the robot saw (nothing), no door is opened,
    and nothing new is learned."""
    outcome, records = serve("fetch me my book", faults="navigation=1x,path_blocked=1x")
    assert outcome.status == "SUCCESS", outcome.reason
    assert {cause for _, _, cause in fired(records)} == {"unknown"}
    assert not [r for r in records if r["kind"] == "action" and r["name"] == "OpenDoor"]
    assert outcome.retained is None  # a detour is not a new case
    assert handed_to_user(pybullet_robot, "book")


def test_a_shut_door_between_the_robot_and_the_coke_is_opened_to_look(serve, pybullet_robot,
                                                                      fresh):
    """The far look cannot see into a room shut off by a door: the camera's failure names the
    door, the robot opens it and looks again; a shut door is learned for next time."""
    outcome, records = serve(*COKE, setup=lambda robot: robot.pose_door("kitchen_door", 0.0))
    assert outcome.status == "SUCCESS", outcome.reason
    assert fired(records)[0] == ("2.2", "open_door_to_look", "door")
    assert pybullet_robot.door_open["kitchen_door"] == 1.0
    assert handed_to_user(pybullet_robot, "coke_can")
    with CaseBase.open(fresh) as casebase:
        learned = casebase.get(outcome.retained)
    (find,) = [st for st in learned.subtasks if st.name == "Find_object"]
    assert [(a.name, a.value) for a in find.actions][:4] == [
        ("FindLocationFromKB", ""), ("InvokePathPlanner", "kitchen_door"),
        ("Navigation", "kitchen_door"), ("OpenDoor", "kitchen_door")]


def test_a_box_on_the_only_side_of_the_table_is_pulled_aside(serve, pybullet_robot):
    """The only side of the coffee table the can is reachable from is blocked by a box on the
    floor: the planner's map names the box, the robot steps beside it, pulls it aside, plans
    again and throws the can away."""
    from btcbr.sim.pb import p

    blocking = (7.4, 6.25)

    def box_in_the_way(robot):
        p.resetBasePositionAndOrientation(robot.scene.objects["box"], (*blocking, 0.2),
                                          (0, 0, 0, 1), physicsClientId=robot.client)

    outcome, records = serve("throw the can away", setup=box_in_the_way)
    assert outcome.status == "SUCCESS", outcome.reason
    moved = [r for r in records if r["kind"] == "recover" and r.get("policy", "").startswith(
        "move_blocker")]
    assert moved and (moved[0]["step"], moved[0]["cause"], moved[0]["subject"]) == (
        "3.1", "obstacle", "box")
    (x, y, _), _ = pybullet_robot.body_pose(pybullet_robot.scene.objects["box"])
    assert abs(x - blocking[0]) + abs(y - blocking[1]) > 0.4  # it was moved out of the way
    (cx, cy, cz), _ = pybullet_robot.body_pose(pybullet_robot.scene.objects["empty_can"])
    x0, y0, x1, y1 = pybullet_robot.furniture("wastebasket").rect
    assert x0 < cx < x1 and y0 < cy < y1
    assert outcome.retained is None  # moving a box is a detour, not a new case


def test_not_where_the_knowledge_base_says_the_robot_asks_and_looks_where_told(
        serve, pybullet_robot):
    """The cup is not on the counter, where the knowledge base and the case put it, but on the
    living-room coffee table: the robot searches the kitchen (the case's alternative, then its
    default recoveries), asks where the cup is, and looks in the room the user names."""
    from btcbr.sim.pb import p

    def cup_elsewhere(robot):
        p.resetBasePositionAndOrientation(robot.scene.objects["cup"], (7.3, 6.9, 0.5),
                                          (0, 0, 0, 1), physicsClientId=robot.client)

    outcome, records = serve("bring me a cup", "in the living room", setup=cup_elsewhere)
    assert outcome.status == "SUCCESS", outcome.reason
    asked = [r["change"] for r in records if r["kind"] == "adapt"
             and str(r["change"]).startswith("ask") and "Where is it?" in str(r["change"])]
    assert len(asked) == 1
    assert {"relook", "step_back"} <= {policy for _, policy, _ in fired(records)}  # searched
    assert handed_to_user(pybullet_robot, "cup")


def test_a_base_against_a_table_backs_away_from_it_but_drives_no_further_in(pybullet_robot):
    """A base that turned against the kitchen table (2 cm into it) is stopped by the table when
    it drives on, not when it backs away: before, every move was blocked and each look's step
    back failed."""
    import math

    robot = pybullet_robot
    robot.reset(seed=0)
    robot.set_base(2.4, 6.39, math.pi / 2)  # its front edge 2 cm past the table's near side
    assert robot.base.clearance()[0] == "kitchen_table"
    ahead = robot.run("drive", direction="forward", distance=0.1)
    assert (ahead.reason, ahead.result) == ("path_blocked", {"blocker": "kitchen_table"})
    back = robot.run("drive", direction="backward", distance=0.5)
    assert back.state.name == "SUCCESS", back.detail
    assert robot.pose[1] < 5.9 and robot.base.clearance() is None

