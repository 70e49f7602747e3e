"""Saying no and cancelling (issue 10): "never mind" and the like, as the answer to any question,
end the run politely with nothing stored; an answer given but not understood is named as such,
never reported as "nobody answered". Runs are served in PyBullet and judged by the world too.
"""

from __future__ import annotations

import pytest

from btcbr.casebase import CaseBase
from btcbr.cli import main
from btcbr.cognition import load_profiles
from btcbr.cognition.understand import cancels
from btcbr.dialogue import Channel
from btcbr.manager import CANCELLED, Manager
from btcbr.trace import Trace


@pytest.mark.parametrize("text", [
    "never mind", "Never mind!", "nevermind", "nevr mind", "oh, cancel that", "cancle", "stop",
    "Stop it, please", "forget it", "forget about it", "no, never mind", "I changed my mind",
    "don't bother", "abort", "leave it", "call it off", "quit", "scratch that"])
def test_the_class_of_cancellations(text):
    assert cancels(text)


@pytest.mark.parametrize("text", [
    "no", "no thanks", "yes", "a can is fine", "never mind the glass, a can is fine",
    "don't stop", "stop at the kitchen first", "about", "purple monkey", ""])
def test_answers_that_do_not_call_the_task_off(text):
    assert not cancels(text)


@pytest.fixture(scope="module")
def profiles():
    return load_profiles()


@pytest.fixture
def serve(pybullet_robot, profiles, fresh):
    """serve(command, *answers) -> (outcome, records, world state after, case ids before/after)."""
    opened: list[CaseBase] = []

    def run(command, *answers, user="young-adult"):
        casebase = CaseBase.open(fresh)
        opened.append(casebase)
        before = casebase.ids()
        pybullet_robot.reset(seed=1)
        trace = Trace()
        outcome = Manager(casebase, pybullet_robot, profiles).run(
            command, user=user, dialogue=Channel(answers), trace=trace)
        return outcome, trace.records, pybullet_robot.world_state(), (before, casebase.ids())

    yield run
    for casebase in opened:
        casebase.close()


def kinds(records, kind):
    return [r for r in records if r["kind"] == kind]


@pytest.mark.parametrize("command, answer, asked", [
    ("Bring me a coke", "never mind", "while running: is a can OK?"),
    ("I could do with something to drink", "oh, forget it", "before retrieval: which task?"),
    ("patrol the kitchen table", "cancel", "the request for a demonstration"),
])
def test_a_cancellation_ends_the_run_politely_and_stores_nothing(serve, command, answer, asked):
    outcome, records, world, (before, after) = serve(command, answer)
    assert kinds(records, "ask"), f"the robot asked ({asked})"
    assert outcome.status == "FAILURE" and outcome.reason == CANCELLED
    assert kinds(records, "say")[-1]["text"] == "All right, I will stop here."
    assert not kinds(records, "teach") and not kinds(records, "retain") and after == before
    assert world.in_hand == {} and world.held is None  # nothing was handed over or carried off
    assert records[-1] == {**records[-1], "kind": "done", "status": "FAILURE", "reason": CANCELLED}


def test_an_answer_not_understood_is_named_not_nobody_answered(serve):
    outcome, records, world, (before, after) = serve("Bring me a coke", "purple monkey")
    assert outcome.status == "FAILURE"
    assert outcome.reason == "I did not understand 'purple monkey'"
    assert "nobody" not in outcome.reason
    assert "I did not understand 'purple monkey'" in kinds(records, "say")[-1]["text"]
    assert world.in_hand == {} and after == before


def test_cancelling_from_the_cli_exits_1(tmp_path, capsys):
    code = main(["run", "Bring me a coke", "--answer", "never mind", "--db",
                 str(tmp_path / "c.db")])
    assert code == 1
    assert capsys.readouterr().err.strip() == f"btcbr: failed — {CANCELLED}"
