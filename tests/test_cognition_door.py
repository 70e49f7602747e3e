"""Task model: a closed door in the way is opened first, then the failed sub-task runs again."""

from __future__ import annotations

from test_cognition_support import facts

from btcbr.cognition import CognitiveEngine
from btcbr.core.results import ActionResult
from btcbr.rtdl.checks import check_case
from btcbr.rtdl.model import AtomicAction, Case, Recovery, SubTask

GUIDE = Case("guide-guest-to-bedroom", "guide", "guest", subtasks=(
    SubTask("1", "Move_to_location", "guest", "guest", (
        AtomicAction("1.1", "InvokePathPlanner"), AtomicAction("1.2", "Navigation"))),
    SubTask("2", "Guide_person", "bedroom", "guest", (
        AtomicAction("2.1", "GreetPerson", "guest"), AtomicAction("2.2", "GuidePerson")),
        recoveries=(Recovery("2.2", reason="path_blocked", retry_from="2.2"),)),
))


def failure(detail: str, reason: str = "door_closed") -> ActionResult:
    return ActionResult("2.2", "GuidePerson", "bedroom", "2", "Guide_person", "FAILURE",
                        reason, detail)


def test_door_named_by_the_failure_is_opened_before_guiding_again():
    records = CognitiveEngine().on_result(GUIDE, failure("bedroom_door is closed"), facts())
    assert [r.rule for r in records] == ["OpenTheDoorFirst"]
    new = records[0].change.new
    assert [a.name for a in new.actions] == [
        "InvokePathPlanner", "Navigation", "OpenDoor", "InvokePathPlanner", "Navigation",
        "GreetPerson", "GuidePerson"]
    assert [a.id for a in new.actions] == [f"2.{k}" for k in range(1, 8)]
    assert new.actions[2].value == "bedroom_door" and new.actions[3].value == "guest"
    assert new.recoveries[0].step == new.recoveries[0].retry_from == "2.7"
    check_case(GUIDE.with_changes(subtasks=(GUIDE.subtasks[0], new)))


def test_door_found_from_the_target_room_when_the_failure_names_none():
    records = CognitiveEngine().on_result(GUIDE, failure("no way", "no_path"), facts())
    assert records and records[0].change.new.actions[2].value == "bedroom_door"


def test_no_door_no_change_and_never_twice():
    engine = CognitiveEngine()
    assert engine.on_result(GUIDE, failure("blocked", "path_blocked"), facts()) == []
    opened = engine.on_result(GUIDE, failure("bedroom_door is closed"), facts())[0].change.new
    again = GUIDE.with_changes(subtasks=(GUIDE.subtasks[0], opened))
    assert engine.on_result(again, failure("bedroom_door is closed"), facts()) == []
