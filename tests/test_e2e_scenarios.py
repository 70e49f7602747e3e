"""End to end in PyBullet: command → retrieve → adapt → compile → tick → recover → retain.

One PyBullet house is built for the whole module and reset between runs; every run gets a case
base of its own, seeded from the shipped cases.
"""

from __future__ import annotations

import json

import pytest

from btcbr.casebase import CaseBase
from btcbr.cli import main
from btcbr.cognition import load_profiles
from btcbr.dialogue import Channel
from btcbr.manager import Manager
from btcbr.sim import PyBulletRobot
from btcbr.trace import Trace

FIG7_ANSWER = "A can of coke is also OK"


@pytest.fixture(scope="module")
def house():
    robot = PyBulletRobot(seed=1)
    yield robot
    robot.close()


@pytest.fixture(scope="module")
def profiles():
    return load_profiles()


@pytest.fixture
def serve(house, profiles, tmp_path):
    """Run one command in a freshly reset house; returns (outcome, trace records)."""
    casebases = {}

    def run(command, *answers, user="young-adult", seed=1, faults="", db="cases"):
        if db not in casebases:
            casebases[db] = CaseBase.open(tmp_path / f"{db}.db")
        house.reset(seed=seed, faults=faults)
        trace = Trace()
        outcome = Manager(casebases[db], house, profiles).run(
            command, user=user, dialogue=Channel(answers), trace=trace)
        return outcome, trace.records

    yield run
    for casebase in casebases.values():
        casebase.close()


def kinds(records, kind):
    return [r for r in records if r["kind"] == kind]


def action(records, name, status="SUCCESS"):
    return [r for r in kinds(records, "action") if r["name"] == name and r["status"] == status]


def index_of(records, predicate):
    return next(i for i, r in enumerate(records) if predicate(r))


def test_fig7_bring_me_a_coke_young_adult(serve):
    outcome, records = serve("Bring me a coke", FIG7_ANSWER)
    assert outcome.status == "SUCCESS", outcome.reason
    assert kinds(records, "retrieve")[0]["case"] == "bring-glass-of-coke"
    far = action(records, "FindLocationFromVision")[0]
    assert far["value"] == "far" and far["result"]["container"] == "can"
    ask = index_of(records, lambda r: r["kind"] == "ask")
    assert ask > records.index(far)
    answer = index_of(records, lambda r: r["kind"] == "answer")
    assert records[answer]["text"] == FIG7_ANSWER
    resolved = index_of(records, lambda r: r["kind"] == "adapt" and r["model"] == "task"
                        and "can" in r["change"])
    planner = index_of(records, lambda r: r["kind"] == "action" and r["step"] == "3.1")
    assert ask < answer < resolved < planner
    assert action(records, "CalculateGraspType")[0]["result"]["grasp"] == "cylinder"
    assert action(records, "IntrospectCapabilities")
    assert action(records, "GraspCylinder")
    user_rule = [r for r in kinds(records, "adapt") if r["model"] == "user"]
    assert user_rule and "normally" in user_rule[-1]["change"]
    assert action(records, "HandOver")[0]["value"] == "normally"
    retain = kinds(records, "retain")[0]
    assert retain["result"] == "stored"
    assert records[-1] == {**records[-1], "kind": "done", "status": "SUCCESS"}


def test_fig7_elder_gets_a_polite_handover(serve):
    outcome, records = serve("Bring me a coke", FIG7_ANSWER, user="elder")
    assert outcome.status == "SUCCESS", outcome.reason
    assert action(records, "HandOver")[0]["value"] == "politely"
    assert any(r["model"] == "user" and "politely" in r["change"] for r in kinds(records, "adapt"))


def test_near_field_vision_failure_recovers_back_to_step_7(serve):
    outcome, records = serve("Bring me a coke", FIG7_ANSWER, faults="vision_near=1x")
    assert outcome.status == "SUCCESS", outcome.reason
    near = [r for r in kinds(records, "action") if r["step"] == "3.3"]
    assert [r["status"] for r in near] == ["FAILURE", "SUCCESS"]
    recover = kinds(records, "recover")
    assert recover and recover[0]["from_step"] == "3.3" and recover[0]["back_to"] == "3.1"
    assert recover[0]["attempt"] == 1
    assert len([r for r in kinds(records, "action") if r["step"] == "3.1"]) == 2


@pytest.mark.parametrize("command, case_id", [
    ("please throw this can into the wastebasket", "throw-can"),
    ("take the guest to the kitchen", "guide-guest-to-kitchen"),
    ("open the bedroom door", "open-bedroom-door"),
    ("vacuum the living room", "vacuum-living-room"),
    ("bring me a book", "bring-book"),
    # and every other shipped case, in the same house
    ("bring me a cup", "bring-cup"),
    ("bring me a cup of tea", "bring-cup-of-tea"),
    ("push the box", "push-box"),
    ("pull the box", "pull-box"),
    # ("close the bedroom door": shut at the start, nothing to do; test_e2e_goals opens it)
    ("vacuum the bedroom", "vacuum-bedroom"),
    ("take the guest to the living room", "guide-guest-to-living-room"),
    ("wait for a command", "wait-for-command"),
])
def test_other_commands_run_to_success(serve, command, case_id):
    outcome, records = serve(command)
    assert kinds(records, "retrieve")[0]["case"] == case_id
    assert outcome.status == "SUCCESS", outcome.reason
    assert all(r["status"] == "SUCCESS" for r in kinds(records, "action")
               if r["step"] not in {x["from_step"] for x in kinds(records, "recover")})
    shown = [str(r["value"]) for r in kinds(records, "action")]  # as the log prints them
    assert not [v for v in shown if "{target}" in v or "{object}" in v]


def test_unknown_task_is_taught_then_retrieved(serve):
    demonstration = ("Move_to_location kitchen_table: InvokePathPlanner, Navigation\n"
                     "Move_to_location user: InvokePathPlanner, Navigation")
    outcome, records = serve("patrol the kitchen table", demonstration)
    assert not kinds(records, "retrieve")[0]["similar"]
    taught = kinds(records, "teach")[0]["case"]
    assert outcome.status == "SUCCESS", outcome.reason
    outcome, records = serve("patrol the kitchen table")
    assert kinds(records, "retrieve")[0]["case"] == taught
    assert not kinds(records, "teach")
    assert outcome.status == "SUCCESS", outcome.reason


def test_an_adapted_non_ascii_task_is_retained_under_an_ascii_id(serve, tmp_path):
    with CaseBase.open(tmp_path / "cases.db") as cb:
        cb.teach("gieße die blumen", "Move_to_location kitchen: InvokePathPlanner, Navigation")
    outcome, records = serve("gieße die blumen in the bedroom")  # adapted: a new location
    assert outcome.status == "SUCCESS", outcome.reason
    assert outcome.retained == "giesse-die-bedroom"
    assert kinds(records, "retain")[0]["case"] == "giesse-die-bedroom"


def test_nonsense_answers_are_asked_again_then_the_robot_stops_politely(serve):
    outcome, records = serve("Bring me a coke", "banana", "purple monkey", "xyzzy")
    asks = kinds(records, "ask")
    assert len(asks) == 3  # the question and two re-asks
    assert outcome.status == "FAILURE"
    assert kinds(records, "say"), "the robot says why it stops"
    assert not action(records, "HandOver")


def test_same_seed_and_answers_give_the_same_trace(serve):
    _, first = serve("Bring me a coke", FIG7_ANSWER, seed=3, db="first")
    _, second = serve("Bring me a coke", FIG7_ANSWER, seed=3, db="second")
    assert first == second
    _, other = serve("Bring me a coke", FIG7_ANSWER, seed=3, faults="vision_near=0.5", db="third")
    assert other != first  # the trace does depend on what happened


def test_btcbr_run_prints_the_steps_and_writes_the_trace(tmp_path, capsys):
    trace = tmp_path / "trace.jsonl"
    code = main(["run", "Bring me a coke", "--user", "young-adult", "--answer", FIG7_ANSWER,
                 "--seed", "1", "--db", str(tmp_path / "c.db"), "--trace", str(trace)])
    out = capsys.readouterr().out
    assert code == 0
    assert "retrieved bring-glass-of-coke" in out and "HandOver (normally): done" in out
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    assert records[0]["kind"] == "command" and records[-1]["kind"] == "done"


def test_btcbr_run_bad_user_is_one_line_and_exit_2(tmp_path, capsys):
    code = main(["run", "Bring me a coke", "--user", "nobody", "--db", str(tmp_path / "c.db")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "young-adult" in err


def test_the_retained_case_serves_the_next_run_without_the_question(serve):
    serve("Bring me a coke", FIG7_ANSWER, db="learn")
    outcome, records = serve("Bring me a coke", db="learn")
    assert outcome.status == "SUCCESS", outcome.reason
    assert kinds(records, "retrieve")[0]["case"] == "bring-can-of-coke"
    assert not kinds(records, "ask")
    assert kinds(records, "retain")[0]["result"] == "duplicate"


def test_a_closed_door_in_the_way_is_opened_and_the_guide_tries_again(serve, house):
    """The door's blame comes from the world (the guide's planner names the shut door); the
    default recovery opens it, fetches the guest again and leads on; a shut door is a standing
    state of the house, so the retained case opens it first next time."""
    outcome, records = serve("take the guest to the bedroom")
    assert outcome.status == "SUCCESS", outcome.reason
    failed = [r for r in kinds(records, "action") if r["reason"] == "door_closed"]
    assert failed and failed[0]["name"] == "GuidePerson"
    fired = [(r["policy"], r["cause"], r["subject"]) for r in kinds(records, "recover")]
    assert fired == [("open_door_for_guest", "door", "bedroom_door")]
    opened = action(records, "OpenDoor")
    assert opened and records.index(opened[0]) > records.index(failed[0])
    assert action(records, "GuidePerson")
    assert house.door_open["bedroom_door"] == 1.0
    assert house.world.room_at(*house.people_at["guest"]) == "bedroom"
    assert kinds(records, "retain")[0]["case"] == "guide-guest-to-bedroom"
    again, records = serve("take the guest to the bedroom", db="cases")
    assert again.status == "SUCCESS", again.reason
    assert kinds(records, "retrieve")[0]["case"] == "guide-guest-to-bedroom"
    assert not kinds(records, "recover")  # it opens the door first now


def test_a_slipped_book_runs_the_alternative_grasp(serve):
    outcome, records = serve("bring me a book", faults="grasp=1x")
    assert outcome.status == "SUCCESS", outcome.reason
    alternative = [r for r in kinds(records, "recover") if "alternative_id" in r]
    assert alternative and alternative[0]["reason"] == "slipped"


def test_a_slipped_cup_is_found_again_before_the_next_grasp(serve):
    outcome, records = serve("bring me a cup", faults="grasp=1x")
    assert outcome.status == "SUCCESS", outcome.reason
    recover = kinds(records, "recover")[0]
    assert (recover["from_step"], recover["back_to"], recover["reason"]) == ("4", "3", "slipped")
    assert len([r for r in kinds(records, "action") if r["step"] == "3.3"]) == 2


def test_a_run_that_did_what_its_case_says_counts_a_use_of_it(serve):
    """bring-book is multi-level and its grasp type and handover manner are set while it runs:
    none of that is new knowledge, so nothing new is stored."""
    outcome, records = serve("bring me a book", db="uses")
    assert outcome.status == "SUCCESS", outcome.reason
    assert action(records, "HandOver")[0]["value"] == "normally"
    assert kinds(records, "retain")[0] == {**kinds(records, "retain")[0],
                                           "result": "duplicate", "case": "bring-book"}
