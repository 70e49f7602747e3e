"""Goal conditions (btcbr/goals.py, btcbr/data/goals.toml) on hand-made world states.

The end-to-end checks (PyBullet, the manager, the CLI) are in test_e2e_goals.py.
"""

from __future__ import annotations

from dataclasses import replace

import pytest
from fakes.robot import HOUSE

from btcbr import goals
from btcbr.casebase import parse
from btcbr.core.robot import WorldState
from btcbr.paths import CASES_DIR
from btcbr.rtdl.io import load

KB = HOUSE
START = WorldState(
    doors={"kitchen_door": "open", "living_room_door": "open", "bedroom_door": "closed"},
    rooms={"guest": "hallway", "user": "living_room", "box": "living_room"},
    positions={"box": (2.5, -1.0, 0.0), "coke_can": (4.0, 2.4, 0.8), "book": (6.4, -1.0, 0.8)})


def check(category, after, before=START, **asked):
    return goals.verify(goals.Request(category, **asked), KB, before, after)


def test_every_task_category_of_the_issue_has_a_condition_and_a_known_sense():
    conditions = goals.conditions()
    for category in ("bring", "fetch", "throw", "open", "close", "vacuum", "guide", "push",
                     "pull", "wait"):
        assert category in conditions
        assert conditions[category].sense in ("vision", "force_tactile", "sound", "world")
    assert conditions["bring"].sense == "force_tactile"
    assert conditions["open"].sense == "vision" and conditions["wait"].sense == "sound"


def test_bring_holds_only_for_the_requested_object_in_the_users_hand():
    coke = replace(START, in_hand={"coke_can": "user"})
    book = replace(START, in_hand={"book": "user"})
    assert check("bring", coke, object="coke", container="can", person="user").holds
    verdict = check("bring", book, object="coke", container="can", person="user")
    assert verdict.holds is False
    assert verdict.reason == ("handed over book to user, but the command asked for coke in a "
                              "can for user")
    assert check("bring", coke, object="coke", container="glass").holds is False
    assert check("bring", coke, object="coke", person="guest").holds is False
    kept = check("bring", replace(START, held="coke_can"), object="coke")
    assert kept.holds is False and kept.done == "kept coke_can in the gripper"


def test_an_object_already_in_the_hand_at_the_start_was_not_brought():
    both = replace(START, in_hand={"coke_can": "user"})
    assert check("bring", both, before=both, object="coke").holds is False


def test_throw_needs_the_object_inside_a_container():
    thrown = replace(START, inside={"empty_can": "wastebasket"})
    assert check("throw", thrown, object="can").holds
    handed = check("throw", replace(START, in_hand={"coke_can": "user"}), object="coke",
                   container="can")
    assert handed.holds is False
    assert handed.reason == ("coke_can is in user's hand, but the command asked for coke in a "
                             "can inside a container")


def test_what_goes_into_a_named_container_must_be_in_that_one():
    """'put the can in the laundry basket': in the wastebasket, it was not done as asked."""
    binned = replace(START, inside={"empty_can": "wastebasket"})
    assert check("throw", binned, object="can", destination="wastebasket").holds
    wrong = check("throw", binned, object="can", destination="laundry_basket")
    assert wrong.holds is False
    assert wrong.reason == ("put empty_can in the wastebasket, but the command asked for can "
                            "inside the laundry_basket")


@pytest.mark.parametrize("category, state, holds", [
    ("open", "open", True), ("open", "closed", False),
    ("close", "closed", True), ("close", "open", False)])
def test_the_named_doors_state(category, state, holds):
    after = replace(START, doors={**START.doors, "bedroom_door": state})
    verdict = check(category, after, object="door", place="bedroom")
    assert verdict.holds is holds
    assert "bedroom_door" in verdict.done and verdict.sense == "vision"


def test_a_door_named_by_its_room_is_that_rooms_door_not_another():
    after = replace(START, doors={**START.doors, "bedroom_door": "open"})
    assert check("open", after, object="door", place="kitchen").done == "the kitchen_door is open"


def test_vacuum_coverage_against_the_cases_threshold_or_the_default():
    after = replace(START, coverage={"kitchen": 0.6})
    assert check("vacuum", after, place="kitchen").holds  # default 0.5
    strict = check("vacuum", after, place="kitchen", constraints=(("coverage", "0.8"),))
    assert strict.holds is False and strict.done == "vacuumed 60% of the kitchen"
    other = check("vacuum", replace(START, coverage={"living_room": 0.9}), place="kitchen")
    assert other.holds is False and "none of the kitchen" in other.done


def test_threshold_parsing():
    assert goals.coverage_threshold((("coverage", "0.9"),)) == 0.9
    assert goals.coverage_threshold((("coverage", "7"),)) == 1.0
    assert goals.coverage_threshold() == goals.conditions()["vacuum"].threshold


def test_guide_needs_the_person_in_the_named_room():
    there = replace(START, rooms={**START.rooms, "guest": "kitchen"})
    assert check("guide", there, object="guest", place="kitchen").holds
    verdict = check("guide", START, object="guest", place="kitchen")
    assert verdict.holds is False and verdict.done == "guest is in the hallway"


@pytest.mark.parametrize("category", ["push", "pull"])
def test_push_and_pull_need_the_object_moved(category):
    moved = replace(START, positions={**START.positions, "box": (2.9, -1.0, 0.0)})
    assert check(category, moved, object="box").holds
    assert check(category, START, object="box").holds is False


def test_wait_needs_the_sound_heard_during_the_run():
    assert check("wait", replace(START, heard=("call",))).holds
    assert check("wait", replace(START, heard=("doorbell",))).holds is False
    assert check("wait", replace(START, heard=("doorbell",)), object="doorbell").holds
    heard_before = replace(START, heard=("call",))
    assert check("wait", heard_before, before=heard_before).holds is False


def test_dock_needs_the_robot_on_its_dock():
    assert goals.conditions()["dock"].sense == "force_tactile"
    assert check("dock", replace(START, docked=True)).holds
    verdict = check("dock", START)
    assert verdict.holds is False and verdict.done == "not on the dock"


def test_a_category_without_a_condition_is_not_checked_and_says_so():
    verdict = check("patrol", START)
    assert verdict.holds is None and "no goal condition" in verdict.asked


def test_the_request_is_the_command_as_the_adaptations_amended_it():
    bring_book = load(CASES_DIR / "bring-book.xml")
    # the models retargeted the case to coke: the adapted value is what was asked
    adapted = bring_book.with_changes(object="coke", container="can")
    req = goals.request(parse("bring me a drink"), bring_book, adapted, KB)
    assert (req.category, req.object, req.container, req.person) == ("bring", "coke", "can",
                                                                      "user")
    # nothing retargeted the case: the command's own word stands
    req = goals.request(parse("bring me a coke"), bring_book, bring_book, KB)
    assert req.object == "coke"
    # the verb decides the category, whatever case was retrieved
    assert goals.request(parse("throw the coke can in the trash"), bring_book, bring_book,
                         KB).category == "throw"


def test_bring_to_a_place_needs_the_object_put_down_there_out_of_every_hand():
    there = replace(START, rooms={**START.rooms, "coke_can": "kitchen"})
    placed = check("bring", there, object="coke", container="can", destination="kitchen")
    assert placed.holds and (placed.check, placed.sense) == ("placed", "vision")
    handed = check("bring", replace(START, in_hand={"coke_can": "user"},
                                    rooms={**START.rooms, "coke_can": "living_room"}),
                   object="coke", container="can", destination="kitchen")
    assert handed.holds is False
    assert handed.reason == ("coke_can is in user's hand, but the command asked for coke in a "
                             "can in the kitchen")
    held = check("bring", replace(there, held="coke_can"), object="coke", destination="kitchen")
    assert held.holds is False and held.done == "coke_can is in the robot's gripper"
    in_bedroom = replace(START, rooms={**START.rooms, "book": "bedroom"})
    on_desk = check("bring", replace(in_bedroom, on={"book": "desk"}), object="book",
                    destination="desk")
    assert on_desk.holds and on_desk.asked == "book on the desk"
    assert on_desk.done == "book is on the desk"
    on_bed = check("bring", replace(in_bedroom, on={"book": "bed"}), object="book",
                   destination="desk")  # the desk's room, not the desk
    assert on_bed.holds is False and on_bed.done == "book is on the bed"
    assert check("bring", there, object="book", destination="kitchen").holds is False


def test_the_request_says_where_the_thing_goes_and_then_nobody_receives_it():
    bring_coke = load(CASES_DIR / "bring-glass-of-coke.xml")
    req = goals.request(parse("bring the coke to the kitchen"), bring_coke, bring_coke, KB)
    assert (req.destination, req.person) == ("kitchen", "")
    req = goals.request(parse("bring me the coke"), bring_coke, bring_coke, KB)
    assert (req.destination, req.person) == ("", "user")


def test_push_to_a_place_needs_the_thing_in_that_room_not_moved_a_little():
    nudged = replace(START, positions={**START.positions, "box": (3.0, -1.0, 0.0)})
    assert check("push", nudged, object="box").holds  # moved 0.5 m: a push's goal
    verdict = check("push", nudged, object="box", destination="kitchen")
    assert verdict.holds is False and verdict.check == "placed"
    assert verdict.reason == ("box is in the living_room, but the command asked for box in the "
                              "kitchen")


def test_going_holds_in_the_named_room_or_near_the_named_person():
    here = replace(START, base=(3.0, 2.0), base_room="kitchen",
                   positions={**START.positions, "user": (3.5, 2.5, 0.85)})
    assert check("go", here, place="kitchen").holds
    verdict = check("go", here, place="bedroom")
    assert verdict.holds is False and verdict.done == "the robot is in the kitchen"
    assert check("go", here, person="user").holds  # "come here": 0.7 m away
    far = replace(here, base=(0.0, -2.0))
    assert check("go", far, person="user").holds is False
    assert check("go", far).holds is False  # nowhere named: nothing to have reached


def test_a_kind_it_goes_on_is_the_piece_of_furniture_the_case_puts_it_on():
    """'put the book on the table' in a house of tables: the models chose the coffee table;
    the book on it is the goal (it failed as 'book on the table' before)."""
    from btcbr.rtdl.model import AtomicAction, Case, SubTask

    placing = Case("c", "bring", subtasks=(
        SubTask("1", "Move_to_location", "coffee_table", "book",
                actions=(AtomicAction("1.1", "Navigation"),)),
        SubTask("2", "Place_object", "coffee_table", "book",
                actions=(AtomicAction("2.1", "PlaceObject"),))))
    req = goals.request(parse("put the book on the table"), placing, placing, KB)
    assert (req.destination, req.person) == ("coffee_table", "")
    on_it = replace(START, rooms={**START.rooms, "book": KB["coffee_table"]["room"]},
                    on={"book": "coffee_table"})
    assert goals.verify(req, KB, START, on_it).holds
    # a word the house has as a name stays that name
    assert goals.request(parse("put the book on the desk"), placing, placing,
                         KB).destination == "desk"


def already(category, now=START, **asked):
    return goals.already(goals.Request(category, **asked), KB, now)


def test_a_goal_that_is_a_state_may_hold_before_the_robot_acts_and_is_said():
    desk_room = KB["desk"]["room"]
    on_desk = replace(START, rooms={**START.rooms, "book": desk_room}, on={"book": "desk"})
    assert already("bring", on_desk, object="book", destination="desk") == \
        "The book is already on the desk."
    assert already("bring", on_desk, object="book", destination=desk_room) == \
        f"The book is already in the {desk_room.replace('_', ' ')}."
    assert already("bring", START, object="book", destination="desk") is None
    assert already("close", object="door", place="bedroom") == \
        "The bedroom door is already closed."
    assert already("open", object="door", place="bedroom") is None
    assert already("guide", object="guest", place="hallway") == \
        "The guest is already in the hallway."
    assert already("guide", object="user", place="living_room") == \
        "You are already in the living room."
    assert already("guide", object="guest", place="kitchen") is None
    here = replace(START, base=(3.0, 2.0), base_room="kitchen")
    assert already("go", here, place="kitchen") == "I am already in the kitchen."
    assert already("dock", replace(START, docked=True)) == "I am already on my dock."
    assert already("dock") is None


def test_a_user_the_house_calls_by_name_is_you():
    kb = {**KB, "dad": {**KB["user"]}, "user": {**KB["user"], "alias_of": "dad"}}
    now = replace(START, rooms={**START.rooms, "dad": "living_room"})
    assert goals.already(goals.Request("guide", object="dad", place="living_room"), kb,
                         now) == "You are already in the living room."


def test_a_thing_already_in_the_hand_it_is_for_is_said():
    """'bring me the remote' twice: the robot took it from the user's hand and handed it back,
    and the run failed ('handed nothing over')."""
    held = replace(START, in_hand={"coke_can": "user"})
    assert already("bring", held, object="coke", person="user") == \
        "You already have the coke can."
    assert already("bring", held, object="coke", person="guest") is None
    assert already("bring", held, object="book", person="user") is None
    assert already("bring", START, object="coke", person="user") is None
    guest = replace(START, in_hand={"book": "guest"})
    assert already("bring", guest, object="book", person="guest") == \
        "The guest already has the book."


def test_a_goal_that_is_a_change_never_holds_before_the_robot_acts():
    """A throw, a push, a vacuumed floor, a sound: only the task makes them, whatever holds
    now (the can in the wastebasket was not thrown by this run)."""
    held = replace(START, in_hand={"coke_can": "user"}, inside={"empty_can": "wastebasket"},
                   coverage={"kitchen": 1.0}, heard=("call",))
    assert already("throw", held, object="can") is None
    assert already("vacuum", held, place="kitchen") is None
    assert already("wait", held) is None
    assert already("push", held, object="box") is None
    assert already("patrol", held) is None


def test_of_several_things_one_elsewhere_is_the_one_meant():
    """'put the book on the desk' with one book on it and one on the shelf: the other one."""
    kb = {**KB, "novel": {**KB["book"]}}
    desk_room = KB["desk"]["room"]
    now = replace(START, rooms={**START.rooms, "book": desk_room, "novel": "living_room"},
                  on={"book": "desk", "novel": "shelf"},
                  positions={**START.positions, "novel": (1.0, 1.0, 0.5)})
    assert goals.already(goals.Request("bring", object="book", destination="desk"), kb,
                         now) is None
