"""Goal conditions end to end in PyBullet: a run is a success only when its goal holds in the
world, and only such a run is retained (issue 10, "Knowing it is done", and CASEREF).

Every test asserts the world after the run (what the user holds, where the guest is, what lies
in the wastebasket), not only the outcome. One house for the session (conftest), reset per run.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

from btcbr.casebase import CaseBase
from btcbr.cli import main
from btcbr.cognition import load_profiles
from btcbr.dialogue import Channel
from btcbr.manager import Manager
from btcbr.paths import CASES_DIR
from btcbr.rtdl.io import dump
from btcbr.trace import Trace


@pytest.fixture(scope="module")
def profiles():
    return load_profiles()


def seeded_with(tmp_path: Path, **cases: str) -> Path:
    """A case base holding only `cases` (file name -> RTDL text): retrieval has no other pick."""
    seed = tmp_path / "seed"
    seed.mkdir()
    for name, text in cases.items():
        (seed / f"{name}.xml").write_text(text, encoding="utf-8")
    db = tmp_path / "only.db"
    CaseBase.open(db, seed_dir=seed).close()
    return db


def shipped(name: str) -> str:
    return (CASES_DIR / f"{name}.xml").read_text(encoding="utf-8")


@pytest.fixture
def serve(pybullet_robot, profiles, fresh):
    """serve(command, *answers, db=...) -> (outcome, records, world state after, case base)."""
    opened: list[CaseBase] = []

    def run(command, *answers, db=fresh, user="young-adult", faults=""):
        casebase = CaseBase.open(db)
        opened.append(casebase)
        pybullet_robot.reset(seed=1, faults=faults)
        trace = Trace()
        outcome = Manager(casebase, pybullet_robot, profiles).run(
            command, user=user, dialogue=Channel(answers), trace=trace)
        return outcome, trace.records, pybullet_robot.world_state(), casebase

    yield run
    for casebase in opened:
        casebase.close()


def kinds(records, kind):
    return [r for r in records if r["kind"] == kind]


def stored(records):
    return [r for r in kinds(records, "retain") if r["result"] == "stored"]


def test_a_drink_from_the_multi_level_book_case_is_the_drink(serve, tmp_path):
    """Issue example: "bring me a drink" retrieved bring-book, whose fetch-book sub-case was
    never retargeted, and the book was handed over as a success. The retarget now reaches the
    sub-case's steps, and the case retained is the one that ran (the drink, no book)."""
    db = seeded_with(tmp_path, **{"bring-book": shipped("bring-book"),
                                  "fetch-book": shipped("fetch-book")})
    outcome, records, world, casebase = serve("bring me a drink", "yes", db=db)
    assert kinds(records, "retrieve")[0]["case"] == "bring-book"
    assert outcome.status == "SUCCESS", outcome.reason
    assert world.in_hand == {"coke_can": "user"}  # the drink, and the book still on the shelf
    assert world.rooms["book"] == "living_room" and "book" not in world.in_hand
    assert kinds(records, "verify")[-1]["holds"] is True
    retained = casebase.get(outcome.retained)
    assert retained.object == "coke" and not any(st.case_ref for st in retained.subtasks)
    assert all("book" not in (st.target, st.object) for st in retained.subtasks)
    # the next "Bring me a coke" on this case base brings a coke too
    outcome, records, world, _ = serve("Bring me a coke", "yes", db=db)
    assert outcome.status == "SUCCESS", outcome.reason
    assert world.in_hand == {"coke_can": "user"}


def test_bring_me_a_drink_never_succeeds_with_another_object(serve):
    outcome, records, world, _ = serve("bring me a drink", "yes")
    if outcome.status == "SUCCESS":
        assert world.in_hand == {"coke_can": "user"}
    else:
        assert not stored(records)
        assert all(r["status"] != "SUCCESS" for r in kinds(records, "done"))


def test_throwing_the_coke_can_is_done_only_when_it_lies_in_the_wastebasket(serve):
    """Issue example: the throw command retrieved a bring case and handed the can over."""
    outcome, records, world, _ = serve("throw the coke can in the trash", "yes")
    if outcome.status == "SUCCESS":
        assert world.inside.get("coke_can") == "wastebasket"
    else:
        assert "coke_can" not in world.inside and not stored(records)
        if kinds(records, "verify"):  # the tree ran to its end: the check said why not
            assert kinds(records, "verify")[-1]["holds"] is False


def misguided(tmp_path: Path) -> Path:
    """A case base whose only case is guide-guest-to-kitchen with a Guide_person that leads to
    the hallway: every step of it succeeds, and the guest never reaches the kitchen."""
    text = shipped("guide-guest-to-kitchen")
    assert text.count("<TARGET>kitchen</TARGET>") == 1
    text = text.replace("<TARGET>kitchen</TARGET>", "<TARGET>hallway</TARGET>")
    return seeded_with(tmp_path, **{"guide-guest-to-kitchen": text})


def test_a_tree_that_succeeds_without_the_goal_is_a_failure_and_is_not_learnt(serve, tmp_path):
    db = misguided(tmp_path)
    outcome, records, world, casebase = serve("take the guest to the kitchen", db=db)
    assert world.rooms["guest"] == "hallway"  # the steps ran, the guest is not in the kitchen
    assert all(r["status"] == "SUCCESS" for r in kinds(records, "action"))
    assert outcome.status == "FAILURE"
    assert outcome.reason == ("guest is in the hallway, but the command asked for guest in the "
                              "kitchen")
    verify = kinds(records, "verify")[-1]
    assert (verify["holds"], verify["check"], verify["category"]) == (False, "in_room", "guide")
    assert not kinds(records, "retain") and outcome.retained is None
    assert casebase.ids() == ["guide-guest-to-kitchen"]
    assert records[-1]["kind"] == "done" and records[-1]["status"] == "FAILURE"


def test_the_cli_exits_1_with_what_was_done_and_what_was_asked(tmp_path, capsys):
    db = misguided(tmp_path)
    code = main(["run", "take the guest to the kitchen", "--db", str(db), "--seed", "1"])
    captured = capsys.readouterr()
    assert code == 1
    assert "goal does NOT hold" in captured.out
    assert captured.err.strip() == ("btcbr: failed — guest is in the hallway, but the command "
                                    "asked for guest in the kitchen")


def test_check_floor_clean_fails_below_the_coverage_the_case_states(serve, tmp_path):
    coverage = '<CONSTRAINT NAME="coverage">0.99</CONSTRAINT>'
    strict = shipped("vacuum-bedroom").replace("<TIME>10:00</TIME>",
                                               f"<TIME>10:00</TIME>\n    {coverage}")
    db = seeded_with(tmp_path, **{"vacuum-bedroom": strict})
    outcome, records, world, _ = serve("vacuum the bedroom", db=db)
    checks = [r for r in kinds(records, "action") if r["name"] == "CheckFloorClean"]
    assert checks and all(r["status"] == "FAILURE" and r["reason"] == "not_clean" for r in checks)
    assert len(checks) >= 2  # the case's recovery edge vacuumed again, then gave up
    assert 0 < world.coverage["bedroom"] < 0.99
    assert outcome.status == "FAILURE" and not kinds(records, "retain")


def test_a_detour_a_fault_caused_is_not_part_of_the_retained_solution(serve, seeded, tmp_path):
    """A path planner that fails once (an injected fault): the cause is read from the world
    (nothing is named, so no door is blamed), the default recovery plans again and the coke is
    brought. The detour is not learnt: the retained case is the one a fault-free run retains."""
    outcome, records, world, casebase = serve("Bring me a coke", "yes", faults="navigation=1x")
    assert outcome.status == "SUCCESS", outcome.reason
    assert world.in_hand == {"coke_can": "user"}
    assert [(r["policy"], r["cause"]) for r in kinds(records, "recover") if r.get("policy")] \
        == [("plan_again", "unknown")]  # the detour
    assert not any(r["name"] == "OpenDoor" for r in kinds(records, "action"))
    faulted = casebase.get(outcome.retained)
    assert not any(a.name == "OpenDoor" for _, a in faulted.steps())
    shutil.copy(seeded, tmp_path / "clean.db")
    outcome, _, _, other = serve("Bring me a coke", "yes", db=tmp_path / "clean.db")
    clean = other.get(outcome.retained)
    assert (faulted.subtasks, faulted.recoveries) == (clean.subtasks, clean.recoveries)


def test_a_door_that_really_was_closed_stays_in_the_retained_case(serve):
    outcome, records, world, casebase = serve("take the guest to the bedroom")
    assert outcome.status == "SUCCESS", outcome.reason
    assert world.rooms["guest"] == "bedroom" and world.doors["bedroom_door"] == "open"
    learnt = casebase.get(outcome.retained)
    assert any(a.name == "OpenDoor" for _, a in learnt.steps())


def test_a_thing_brought_to_a_room_is_put_down_there_and_the_case_learnt_still_hands_over(
        serve, tmp_path):
    """'Take the book to the kitchen' once handed the book to the user and called it done. It
    goes on the kitchen's table now; the case learnt from it, retrieved for 'bring me the book',
    hands the book over again."""
    outcome, records, world, casebase = serve("take the book to the kitchen")
    assert outcome.status == "SUCCESS", outcome.reason
    assert world.rooms["book"] == "kitchen" and "book" not in world.in_hand
    assert world.held is None and world.on["book"] == "kitchen_table"
    verify = kinds(records, "verify")[-1]
    assert (verify["holds"], verify["check"]) == (True, "placed")
    assert outcome.retained == "bring-book-to-kitchen-table"
    learnt = casebase.get(outcome.retained)
    assert [st.name for st in learnt.subtasks][-1] == "Place_object"
    only = seeded_with(tmp_path, learnt=dump(learnt).decode())  # retrieval's one pick
    outcome, records, world, _ = serve("bring me the book", db=only)
    assert outcome.status == "SUCCESS", outcome.reason
    assert kinds(records, "retrieve")[0]["case"] == learnt.id
    assert world.in_hand == {"book": "user"} and world.rooms["book"] != "kitchen"


def test_a_thing_put_on_a_high_counter_rests_on_its_top(serve):
    """The arm cannot rise 10 cm over the counter with the book: it comes down from lower."""
    outcome, _, world, _ = serve("put the book on the counter")
    assert outcome.status == "SUCCESS", outcome.reason
    assert world.on["book"] == "counter" and world.rooms["book"] == "kitchen"
    assert world.positions["book"][2] > 0.9  # its centre above the counter's top (0.9 m)


def test_a_thing_put_on_a_kind_of_furniture_is_done_on_the_one_chosen(serve):
    """'put the book on the table' in a house of three tables: the models choose one and the
    book on it is the goal (it was put there and the run failed: 'book on the table')."""
    outcome, records, world, _ = serve("put the book on the table")
    assert outcome.status == "SUCCESS", outcome.reason
    table = world.on["book"]
    assert table in {"kitchen_table", "coffee_table", "desk"} and "book" not in world.in_hand
    assert kinds(records, "verify")[-1]["holds"] is True


@pytest.mark.parametrize("command, said", [
    ("put the book on the shelf", "The book is already on the shelf."),
    ("close the bedroom door", "The bedroom door is already closed."),
    ("take the guest to the hallway", "The guest is already in the hallway."),
    ("go to the dock", "I am already on my dock."),
])
def test_what_already_holds_is_said_and_nothing_is_done_or_learnt(serve, command, said):
    """A goal that is a state the world is in before the robot acts: it says so, moves
    nothing, and learns no case from it."""
    outcome, records, world, casebase = serve(command)
    assert (outcome.status, outcome.reason, outcome.retained) == ("SUCCESS", said, None)
    assert not kinds(records, "action") and said in [r["text"] for r in kinds(records, "say")]
    assert world.on.get("book") == "shelf" and world.doors["bedroom_door"] == "closed"
    assert world.rooms["guest"] == "hallway" and world.docked


def test_closing_a_door_that_stands_open_closes_it(pybullet_robot, profiles, fresh):
    pybullet_robot.reset(seed=1)
    pybullet_robot.house.pose_door("bedroom_door", 1.0)
    assert pybullet_robot.world_state().doors["bedroom_door"] == "open"
    with CaseBase.open(fresh) as casebase:
        trace = Trace()
        outcome = Manager(casebase, pybullet_robot, profiles).run(
            "close the bedroom door", user="young-adult", dialogue=Channel([]), trace=trace)
    assert outcome.status == "SUCCESS", outcome.reason
    assert kinds(trace.records, "retrieve")[0]["case"] == "close-bedroom-door"
    assert pybullet_robot.world_state().doors["bedroom_door"] == "closed"


def test_one_robot_serves_commands_one_after_another(pybullet_robot, profiles, fresh):
    """The house as the last command left it: the book in the user's hand is theirs already
    ('bring me the book' again took it from them and handed it back: a failure), and is taken
    from their hand to be put on the desk (it stayed 'in their hand' on the desk); the models
    know where the robot left it, not where the house file put it; 'it' is the thing the user
    holds (it asked which of the cases' things)."""
    pybullet_robot.reset(seed=1)
    with CaseBase.open(fresh) as casebase:
        manager = Manager(casebase, pybullet_robot, profiles)

        def serve_next(command):
            trace = Trace()
            outcome = manager.run(command, user="young-adult", dialogue=Channel([]), trace=trace)
            return outcome, trace.records, pybullet_robot.world_state()

        outcome, _, world = serve_next("bring me the book")
        assert outcome.status == "SUCCESS" and world.in_hand == {"book": "user"}
        outcome, records, world = serve_next("bring me the book")
        assert (outcome.status, outcome.reason) == ("SUCCESS", "You already have the book.")
        assert not kinds(records, "action") and world.in_hand == {"book": "user"}
        outcome, _, _ = serve_next("where is the book?")  # (the house file said: the shelf)
        assert outcome.reason == "a question, answered: You have the book."
        outcome, _, world = serve_next("put it on the desk")  # (it: what the user holds)
        assert outcome.status == "SUCCESS", outcome.reason
        assert world.on.get("book") == "desk" and world.in_hand == {} and world.held is None
        outcome, _, _ = serve_next("where is the book?")
        assert outcome.reason == "a question, answered: The book is on the desk in the bedroom."
        outcome, _, world = serve_next("put the book back")  # (where the house keeps it)
        assert outcome.status == "SUCCESS" and world.on.get("book") == "shelf", outcome.reason
        outcome, _, world = serve_next("throw the book in the wastebasket")
        assert outcome.status == "SUCCESS" and world.inside.get("book") == "wastebasket"
        outcome, _, _ = serve_next("where is the book?")
        assert outcome.reason == "a question, answered: The book is in the wastebasket in the " \
            "kitchen."
        outcome, records, _ = serve_next("bring me the book")  # (it looked on the desk, asked)
        assert outcome.status == "FAILURE" and "lies in the wastebasket" in outcome.reason
        assert not kinds(records, "action")
        outcome, records, _ = serve_next("throw the book away")  # (not "cannot reach into")
        assert outcome.reason == "The book is already in the wastebasket."
        assert not kinds(records, "action")


def test_a_room_shut_in_by_furniture_is_said_in_the_failure(profiles, fresh, tmp_path):
    """A house whose desk stands in front of the bathroom door: the failure says so (it said
    'no way to bathroom', and the planner's 'no collision-free path' was all the trace had)."""
    from btcbr.sim import PyBulletRobot

    text = (Path(__file__).parent / "data" / "apartment.toml").read_text(encoding="utf-8")
    desk = 'name = "office_desk"\nkind = "table"\ncenter = [2.6, 5.0]\nsize = [0.6, 1.4, 0.75]'
    phone = 'on = "office_desk"\nat = [2.6, 5.2]'
    assert desk in text and phone in text
    house = tmp_path / "blocked.toml"
    house.write_text(text.replace(desk, desk.replace("[2.6, 5.0]", "[1.5, 6.6]").replace(
        "[0.6, 1.4, 0.75]", "[1.4, 0.6, 0.75]")).replace(phone, phone.replace(
            "[2.6, 5.2]", "[1.8, 6.6]")), encoding="utf-8")
    robot = PyBulletRobot(house, seed=1)
    try:
        with CaseBase.open(fresh) as casebase:
            outcome = Manager(casebase, robot, profiles).run(
                "take mia to the bathroom", user="young-adult", dialogue=Channel([]),
                trace=Trace())
        assert outcome.status == "FAILURE"
        assert "no way into the bathroom: the office_desk in front of the bathroom_door" in \
            outcome.reason, outcome.reason
        assert robot.world.room_at(*robot.people_at["mia"]) != "bathroom"
    finally:
        robot.close()


def test_a_thing_put_down_is_picked_up_again_from_where_it_was_put(fresh, tmp_path):
    """The remote put on the tv stand was out of the wrist's reach from there one way round
    (3.3 cm), and the base had nowhere better to stand: 'bring me the remote' failed."""
    from btcbr.cognition.profiles import load_profiles as profiles_in
    from btcbr.sim import PyBulletRobot

    users = tmp_path / "users.toml"
    users.write_text('[users.dad]\nname = "Dad"\nage = 45\nlanguage = "en"\n', encoding="utf-8")
    robot = PyBulletRobot(Path(__file__).parent / "data" / "apartment.toml", seed=1)
    try:
        with CaseBase.open(fresh) as casebase:
            manager = Manager(casebase, robot, profiles_in(users))
            for command in ("bring me the remote", "put the remote on the tv stand",
                            "bring me the remote"):
                outcome = manager.run(command, user="dad", dialogue=Channel([]), trace=Trace())
                assert outcome.status == "SUCCESS", (command, outcome.reason)
        assert robot.world_state().in_hand == {"remote": "dad"}
    finally:
        robot.close()


def test_a_spot_the_arm_could_not_reach_from_is_no_goal_of_the_next_way(pybullet_robot):
    """The reposition policy planned the spot the arm had just failed from, five times."""
    robot = pybullet_robot
    robot.reset(seed=1)
    kind, name = robot.resolve("book")
    xy = robot.true_xyz(name)[:2]
    robot.beliefs.remember(name, robot.true_xyz(name), "seen")
    first, _ = robot.plan(kind, name, xy)
    robot.planner.unreachable_from(name, first[-1])
    second, _ = robot.plan(kind, name, xy)
    assert second is not None and math.dist(first[-1], second[-1]) > 0.12
    robot.reset(seed=1)
    assert robot.planner.no_reach == {}
