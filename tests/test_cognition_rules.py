"""Each rule fires on the facts it is for, and stays quiet on the others."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
from test_cognition_support import KNOWLEDGE, SEEN_CAN, facts, fig2_case, result

from btcbr.casebase.query import Query
from btcbr.cognition import CognitiveEngine, ops
from btcbr.cognition.facts import AskedQuestion
from btcbr.core.robot import Capabilities
from btcbr.dialogue import Question
from btcbr.rtdl.io import load
from btcbr.rtdl.model import AtomicAction, Case, Recovery, SubTask
from btcbr.sim.world import load_world

ENGINE = CognitiveEngine()


def rules(records) -> list[str]:
    return [r.rule for r in records]


def plan(query: Query | None = None, case: Case | None = None, **changes):
    f = facts(**changes)
    if query is not None:
        f = replace(f, query=query)
    return ENGINE.plan(case or fig2_case(), f.query, f)


def bring(obj: str = "coke", container: str = "", location: str = "", text: str = "") -> Query:
    return Query(text or f"bring me {obj}", category="bring", object=obj, container=container,
                 location=location)


# -- task model, plan time ------------------------------------------------------------------


def test_query_for_another_object_retargets_the_case_and_picks_the_grasp_by_shape():
    case, records = plan(bring("book"))
    assert ("RetargetToQueryObject", "retarget coke → book") in [
        (r.rule, str(r.change)) for r in records]
    assert case.object == "book" and case.container == ""
    assert case.object_state == "closed"  # as home.toml describes the book
    assert all(st.object in ("", "book") for st in case.subtasks)
    assert [st.target for st in case.subtasks] == ["user", "living_room", "book", "book",
                                                   "user", "user"]
    assert case.context.location == "living_room"
    steps = {a.id: a for _, a in case.steps()}
    assert steps["4.5"].name == "GraspBox"
    assert "SlowForOpenLiquid" not in rules(records)  # a book does not spill


def test_query_for_the_case_object_changes_nothing():
    case, records = plan(bring("coke"))
    assert case == fig2_case()
    assert rules(records) == ["SlowForOpenLiquid"]


def test_query_naming_a_place_retargets_the_place():
    case, records = plan(bring("coke", location="living_room"))
    assert "RetargetToQueryLocation" in rules(records)
    assert "RelocateToObjectRoom" not in rules(records)
    assert case.context.location == "living_room"
    assert case.subtask("2").target == "living_room"


def test_query_naming_a_container_sets_it():
    case, records = plan(bring("tea", container="cup"))
    assert case.container == "cup" and case.object_state == "hot"
    assert "SlowForOpenLiquid" in rules(records)


def test_query_naming_another_container_for_the_same_object():
    case, records = plan(bring("coke", container="can"))
    assert rules(records) == ["ContainerFromQuery"]  # and a can needs no slow carry
    assert case.container == "can"
    f = facts()
    assert ENGINE.on_result(case, result(case, "2.2", **SEEN_CAN), f) == []  # nothing to ask
    q = Query("throw the can into the wastebasket", category="throw", object="can",
              container="wastebasket")
    throw = fig2_case().with_changes(category="throw", object="can", container="",
                                     object_state="empty")
    assert "ContainerFromQuery" not in rules(plan(q, case=throw)[1])


def test_unknown_object_stops_before_anything_runs():
    case, records = plan(bring("pizza"))
    assert rules(records) == ["UnknownObject", "UnknownObject"]
    assert isinstance(records[-1].change, ops.Stop)
    assert "no pizza" in records[-1].reason
    assert case == fig2_case()


def test_unknown_word_for_a_task_without_an_object_is_no_reason_to_stop():
    q = Query("vacuum the floor", category="vacuum", object="floor")
    _, records = plan(q, case=replace(fig2_case(), category="vacuum", object="floor"))
    assert "UnknownObject" not in rules(records)


def test_without_world_knowledge_nothing_is_unknown():
    _, records = plan(bring("pizza"), knowledge={})
    assert "UnknownObject" not in rules(records)


def test_explicit_preshape_value_follows_the_shape():
    base = fig2_case()
    st = base.subtask("4")
    actions = tuple(replace(a, value="box") if a.name == "PreshapeGripper" else a
                    for a in st.actions)
    case = base.with_changes(subtasks=tuple(replace(s, actions=actions) if s.id == "4" else s
                                            for s in base.subtasks))
    adapted, records = plan(bring("coke"), case=case)
    assert "PreshapeForShape" in rules(records)
    assert {a.id: a for _, a in adapted.steps()}["4.4"].value == "cylinder"


# -- task model, run time --------------------------------------------------------------------


@pytest.mark.parametrize("grasp, preshape, action", [
    ("cylinder", "cylinder", "GraspCylinder"), ("box", "box", "GraspBox"),
    ("sphere", "sphere", "Grasp")])
def test_grasp_type_sets_preshape_and_grasp_action(grasp, preshape, action):
    case = fig2_case()
    records = ENGINE.on_result(case, result(case, "4.1", grasp=grasp), facts())
    adapted = ops.apply_all(case, [r.change for r in records])
    steps = {a.id: a for _, a in adapted.steps()}
    assert steps["4.4"].value == preshape and steps["4.5"].name == action
    assert ("SetGraspType" in rules(records))
    assert ("GraspActionForType" in rules(records)) == (action != "GraspCylinder")


def test_failed_grasp_type_changes_nothing():
    case = fig2_case()
    assert ENGINE.on_result(case, result(case, "4.1", "FAILURE", "unknown_target"),
                            facts()) == []


# -- interaction model --------------------------------------------------------------------


def test_seen_container_equal_to_the_case_asks_nothing():
    case = fig2_case().with_changes(container="can")
    assert ENGINE.on_result(case, result(case, "2.2", **SEEN_CAN), facts()) == []


def test_no_question_when_the_case_names_no_container():
    case = fig2_case().with_changes(container="")
    assert ENGINE.on_result(case, result(case, "2.2", **SEEN_CAN), facts()) == []


def test_several_alternatives_seen_gives_a_choice():
    knowledge = {**KNOWLEDGE, "coke_cup": {**KNOWLEDGE["coke_can"], "container": "cup"}}
    seen = {**SEEN_CAN, "visible": ["coke_can", "coke_cup"]}
    case = fig2_case()
    records = ENGINE.on_result(case, result(case, "2.2", **seen), facts(knowledge=knowledge))
    ask = records[0].change
    assert isinstance(ask, ops.Ask) and ask.kind == "choice"
    assert ask.choices == ("a can of coke", "a cup of coke", "no, thanks")
    assert ask.values == ("can", "cup", "")
    q = Question(1, ask.text, ask.kind, ask.choices)
    f = facts(knowledge=knowledge).after_ask(ask, q)
    answered = ENGINE.on_answer(case, q, "the cup please", f)
    assert str(answered[0].change) == "case container = cup"
    assert "NormalSpeedClosed" not in rules(answered)  # a cup is open: stays slow


def test_no_second_question_once_the_container_was_asked():
    case = fig2_case()
    f = facts().after_ask(ops.Ask("?", "yesno", (), "container"))
    assert ENGINE.on_result(case, result(case, "2.2", **SEEN_CAN), f) == []


def test_nothing_seen_asks_where_then_stops():
    case = fig2_case()
    r = result(case, "2.2", "FAILURE", "not_visible")
    records = ENGINE.on_result(case, r, facts())
    ask = records[0].change
    assert rules(records) == ["AskWhereNotSeen"] and ask.topic == "where"
    assert ask.text == "I cannot see the coke in the kitchen. Where is it?"
    assert "living room" in ask.choices and "living_room" in ask.values
    q = Question(7, ask.text, ask.kind, ask.choices)
    f = facts().after_ask(ask, q)
    answered = ENGINE.on_answer(case, q, "in the living room", f)
    adapted = ops.apply_all(case, [a.change for a in answered])
    assert adapted.context.location == "living_room"
    assert adapted.subtask("2").target == "living_room"
    again = ENGINE.on_result(adapted, r, f)
    assert rules(again) == ["NotFoundAgain", "NotFoundAgain"]
    assert isinstance(again[-1].change, ops.Stop)
    dunno = ENGINE.on_answer(case, q, "I don't know", f)
    assert rules(dunno) == ["NowhereKnown"] and isinstance(dunno[0].change, ops.Stop)


def test_near_field_failure_is_left_to_the_recovery_edge():
    case = fig2_case()
    r = result(case, "3.3", "FAILURE", "not_visible")
    assert ENGINE.on_result(case, r, facts()) == []


def test_far_failure_covered_by_a_case_level_retry_asks_nothing():
    case = fig2_case().with_changes(recoveries=(Recovery("3", retry_from="2"),))
    r = result(case, "2.2", "FAILURE", "not_visible")
    assert ENGINE.on_result(case, r, facts()) == []
    case = fig2_case().with_changes(recoveries=(Recovery("4", retry_from="3"),))
    assert rules(ENGINE.on_result(case, r, facts())) == ["AskWhereNotSeen"]


def test_answer_to_an_unknown_question_is_ignored():
    assert ENGINE.on_answer(fig2_case(), Question(9, "?"), "yes", facts()) == []


def test_answer_found_by_text_when_the_id_is_not_known():
    ask = ops.Ask("Is a can of coke OK?", "yesno", ("yes, a can of coke", "no, thanks"),
                  "container", ("can", ""))
    f = replace(facts(), questions=(AskedQuestion(ask),))
    records = ENGINE.on_answer(fig2_case(), Question(3, ask.text), "yes", f)
    assert rules(records)[0] == "AcceptAlternative"


# -- needs model --------------------------------------------------------------------------


def test_open_liquid_is_carried_slowly_but_not_a_closed_can():
    _, records = plan()
    assert [str(r.change) for r in records] == ["speed limit = 0.25 m/s"]
    _, records = plan(case=fig2_case().with_changes(container="can"))
    assert records == []
    _, records = plan(case=fig2_case().with_changes(object_state="empty"))
    assert records == []


def test_no_hot_drink_for_a_child():
    _, records = plan(bring("tea", container="cup"), user="child")
    assert isinstance(records[-1].change, ops.Stop)
    assert records[-1].reason == "the user is 8 years old: no hot drink is handed to a child"
    _, records = plan(bring("tea", container="cup"), user="young-adult")
    assert not any(isinstance(r.change, ops.Stop) for r in records)
    case = fig2_case()
    seen_tea = {**SEEN_CAN, "found": "tea", "type": "tea", "container": "cup", "state": "hot"}
    child = ENGINE.on_result(case.with_changes(container="cup"),
                             result(case, "2.2", **seen_tea), facts("child"))
    assert rules(child) == ["NoHotDrinkForChild", "NoHotDrinkForChild"]


def test_two_grippers_noted_one_gripper_stops():
    case = fig2_case()
    r = result(case, "4.2", capability="grippers", grippers=2)
    assert rules(ENGINE.on_result(case, r, facts())) == ["GrippersSuffice"]
    r1 = result(case, "4.2", capability="grippers", grippers=1)
    records = ENGINE.on_result(case, r1, facts())
    assert rules(records) == ["TooFewGrippers", "TooFewGrippers"]
    assert "needs 2 grippers but the robot has 1" in records[-1].reason
    failed = result(case, "4.2", "FAILURE", "incapable")
    assert rules(ENGINE.on_result(case, failed, facts()))[-1] == "Incapable"


def test_a_robot_without_a_hand_does_not_start_a_grasping_task():
    _, records = plan(capabilities=Capabilities(grippers=0))
    assert rules(records) == ["TooFewGrippers"]


@pytest.mark.parametrize("battery, expected", [
    (1.0, []), (0.25, ["DockWhenLow"]), (0.05, ["BatteryCritical", "BatteryCritical"])])
def test_battery(battery, expected):
    can = fig2_case().with_changes(container="can")  # closed: no speed limit in the way
    case, records = plan(case=can, capabilities=Capabilities(battery=battery))
    assert rules(records) == expected
    if "DockWhenLow" in expected:
        assert case.subtasks[-1].name == "Dock" and case.subtasks[-1].id == "7"
        assert case.subtasks[-1].actions == (AtomicAction("7.1", "Dock", ""),)
        assert "25%" in records[0].reason


def test_battery_low_with_a_dock_already_planned_inserts_nothing():
    base = fig2_case()
    dock = SubTask("7", "Dock", target="dock", actions=(AtomicAction("7.1", "Dock"),))
    _, records = plan(case=base.with_changes(subtasks=base.subtasks + (dock,)),
                      capabilities=Capabilities(battery=0.25))
    assert "DockWhenLow" not in rules(records)


def test_battery_low_in_a_house_without_a_dock_says_so_and_docks_nowhere():
    """A Dock inserted where there is none failed the task after it was done."""
    can = fig2_case().with_changes(container="can")
    knowledge = {"kitchen": {"kind": "room", "type": "room", "room": "kitchen"},
                 "user": {"kind": "person", "type": "person", "room": "kitchen"},
                 "coke_can": {"kind": "object", "type": "coke", "container": "can",
                              "state": "liquid", "room": "kitchen"}}
    case, records = plan(case=can, capabilities=Capabilities(battery=0.25), knowledge=knowledge)
    assert "Dock" not in [st.name for st in case.subtasks]
    said = [r.change.text for r in records if isinstance(r.change, ops.Say)]
    assert "My battery is at 25%, and there is no dock here to charge on." in said


def test_forbidden_zone_from_the_profile_or_the_case():
    profile = {**facts().profile, "forbidden": ("living_room",)}
    _, records = plan(profile=profile)
    assert rules(records)[-2:] == ["ForbiddenZone", "ForbiddenZone"]
    assert "living room" in records[-1].reason
    case = fig2_case()
    ctx = replace(case.context, constraints=(("forbidden", "bedroom, kitchen"),))
    _, records = plan(case=case.with_changes(context=ctx))
    assert isinstance(records[-1].change, ops.Stop) and "kitchen" in records[-1].reason
    ctx = replace(case.context, constraints=(("forbidden", "bedroom"),))
    _, records = plan(case=case.with_changes(context=ctx))
    assert "ForbiddenZone" not in rules(records)


def test_a_plan_retargeted_into_a_forbidden_zone_stops():
    profile = {**facts().profile, "forbidden": ("bedroom",)}
    case, records = plan(bring("coke", location="bedroom"), profile=profile)
    assert "RetargetToQueryLocation" in rules(records)
    assert rules(records)[-2:] == ["ForbiddenZone", "ForbiddenZone"]  # as adapted, not as found
    assert "bedroom" in records[-1].reason


def test_told_to_look_in_a_forbidden_zone_stops():
    profile = {**facts().profile, "forbidden": ("bedroom",)}
    case = fig2_case()
    ask = ENGINE.on_result(case, result(case, "2.2", "FAILURE", "not_visible"),
                           facts(profile=profile))[0].change
    q = Question(1, ask.text, ask.kind, ask.choices)
    f = facts(profile=profile).after_ask(ask, q)
    records = ENGINE.on_answer(case, q, "the bedroom", f)
    assert rules(records) == ["ForbiddenZone", "ForbiddenZone"]
    assert rules(ENGINE.on_answer(case, q, "the hallway", f)) == ["LookWhereTold"] * 2


# -- user model ---------------------------------------------------------------------------


@pytest.mark.parametrize("profile, manner, reason", [
    ({"age": 20}, "normally", "the user is 20 years old: polite manner not required"),
    ({"age": 78}, "politely", "the user is 78 years old: polite manner"),
    ({"age": 30, "handover": "politely"}, "politely",
     "the user's profile asks for a polite handover"),
    ({"age": 70, "handover": "normally"}, "normally",
     "the user's profile asks for a normal handover"),
    ({}, "normally", "the user's age is not known: normal manner"),
])
def test_handover_manner_from_the_profile(profile, manner, reason):
    case = fig2_case()
    records = ENGINE.on_result(case, result(case, "6.1"), facts(profile=profile))
    assert [(str(r.change), r.reason) for r in records] == [
        (f"HandOver 6.2 manner = {manner}", reason)]


def test_handover_without_consulting_is_decided_at_plan_time():
    base = fig2_case()
    st = base.subtask("6")
    case = base.with_changes(subtasks=base.subtasks[:-1] + (
        replace(st, actions=st.actions[1:]),))
    adapted, records = plan(case=case, user="elder")
    assert "HandoverManner" in rules(records)
    assert adapted.steps()[-1][1].value == "politely"


def test_preferred_drink_and_container_fill_gaps_only():
    case, records = plan(bring("", text="bring me a drink"), user="elder")
    assert rules(records)[0] == "PreferredDrink" and case.object == "tea"
    case, records = plan(bring("", text="bring me a drink"), user="child")
    assert case.object == "coke" and case.container == "can"
    assert "SlowForOpenLiquid" not in rules(records)
    case, _ = plan(bring("coke", container="glass"), user="child")  # said: not overridden
    assert case.container == "glass"
    _, records = plan(user="young-adult")
    assert "PreferredContainer" not in rules(records)  # Fig. 7's question must still come


def test_a_preferred_container_the_house_has_not_for_that_drink_is_kept_out():
    """The elder prefers a glass; the house's tea is in a cup: 'I found a cup of tea, not a
    glass of tea. Is a cup of tea OK?' asked for nothing, and the tea then in their hand was
    not 'already' theirs (the goal asked for it in a glass)."""
    knowledge = {"tea": {"kind": "object", "type": "tea", "container": "cup", "state": "hot",
                         "room": "kitchen"},
                 "user": {"kind": "person", "type": "person", "room": "kitchen"}}
    tea = fig2_case().with_changes(object="tea", container="cup")
    case, records = plan(bring("", text="bring me a drink"), case=tea, user="elder",
                         knowledge=knowledge)
    assert case.container == "cup"
    assert any(r.rule == "PreferredContainer" and "has a cup of tea only" in r.reason
               for r in records)


# -- where the thing goes -------------------------------------------------------------------


def deliveries(case: Case) -> list[tuple[str, str, tuple[tuple[str, str], ...]]]:
    """The case's last two sub-tasks: (name, target, (action, VALUE) …)."""
    return [(st.name, st.target, tuple((a.name, a.value) for a in st.actions))
            for st in case.subtasks[-2:]]


@pytest.mark.parametrize("destination, surface", [
    ("kitchen", "kitchen_table"),  # a room: its table
    ("bedroom", "desk"),  # the bedroom's table is the desk (the bed is no surface)
    ("counter", "counter"),  # furniture named by name
    ("shelf", "shelf")])
def test_a_place_to_bring_it_to_puts_it_down_there_instead_of_handing_it_over(destination,
                                                                              surface):
    query = replace(bring("coke"), destination=destination)
    case, records = plan(query)
    assert deliveries(case) == [
        ("Move_to_location", surface, (("InvokePathPlanner", ""), ("Navigation", ""))),
        ("Place_object", surface, (("FaceToward", ""), ("PlaceObject", surface)))]
    assert rules(records).count("FitDeliveryToRequest") == 2
    assert not any(a.name == "HandOver" for _, a in case.steps())


def test_a_place_with_nothing_to_put_the_thing_on_stops_the_task_before_it_starts():
    case, records = plan(replace(bring("coke"), destination="hallway"))  # only the dock there
    said = [r for r in records if r.rule == "FitDeliveryToRequest"]
    assert [type(r.change) for r in said] == [ops.Say, ops.Stop]
    assert said[1].reason == "there is nothing in the hallway to put the coke down on"
    assert case.subtasks[-1].name == "Handover_object"  # unchanged: the task does not run


def test_a_case_that_put_the_thing_down_hands_it_over_when_nobody_says_where():
    placed, _ = plan(replace(bring("coke"), destination="kitchen"))
    case, records = plan(bring("coke"), case=placed)
    assert deliveries(case) == [
        ("Move_to_location", "user", (("InvokePathPlanner", ""), ("Navigation", ""))),
        ("Handover_object", "user", (("ConsultUserProfile", "user"), ("HandOver", "")))]
    assert "FitDeliveryToRequest" in rules(records)
    # ... and one that puts it where asked already is left as it is
    _, again = plan(replace(bring("coke"), destination="kitchen"), case=placed)
    assert "FitDeliveryToRequest" not in rules(again)


def test_a_person_the_command_names_receives_the_thing():
    query = Query("bring the coke to the guest", category="bring", object="coke", user="guest")
    case, records = plan(query)
    assert deliveries(case) == [
        ("Move_to_location", "guest", (("InvokePathPlanner", ""), ("Navigation", ""))),
        ("Handover_object", "guest", (("ConsultUserProfile", "guest"), ("HandOver", "")))]
    assert "FitDeliveryToRequest" in rules(records)
    _, mine = plan(bring("coke"))  # nobody named: the case's user, unchanged
    assert "FitDeliveryToRequest" not in rules(mine)
    # a case learnt handing it to the guest, for "bring me the coke": to the user (it went to
    # the guest again, and the goal - the user's hand - failed)
    mine, records = plan(bring("coke"), case=case)
    assert deliveries(mine)[-1][:2] == ("Handover_object", "user")
    assert "FitDeliveryToRequest" in rules(records)


def test_pushing_a_thing_to_another_place_is_refused_before_it_starts():
    push = Query("push the box to the kitchen", category="push", object="box",
                 destination="kitchen")
    push_case = replace(fig2_case(), category="push", object="box")
    _, records = plan(push, case=push_case)
    said = [r for r in records if r.rule == "TooFarToPush"]
    assert [type(r.change) for r in said] == [ops.Say, ops.Stop]
    _, short = plan(replace(push, destination=""), case=push_case)
    assert "TooFarToPush" not in rules(short)


def test_retargeting_a_case_retargets_the_values_that_name_the_thing():
    """A guide case for the guest retargeted to the user greets the user ('Hello, guest!' to
    the user before; in a house without a guest GreetPerson failed)."""
    from btcbr.rtdl import edit
    case = Case(id="guide", category="guide", object="guest", subtasks=(
        SubTask("1", "Move_to_person", "guest", "guest", actions=(
            AtomicAction("1.1", "InvokePathPlanner", "guest"),)),
        SubTask("2", "Guide_to_location", "kitchen", "guest", actions=(
            AtomicAction("2.1", "GreetPerson", "guest"),
            AtomicAction("2.2", "PromptToUserVoice", "guest"),  # text: kept as written
            AtomicAction("2.3", "GuidePerson", "kitchen")))))
    got = edit.retarget(case, "guest", "user")
    assert [(a.name, a.value) for _, a in got.steps()] == [
        ("InvokePathPlanner", "user"), ("GreetPerson", "user"), ("PromptToUserVoice", "guest"),
        ("GuidePerson", "kitchen")]
    assert [st.object for st in got.subtasks] == ["user", "user"]


def test_a_thing_thrown_away_is_fetched_from_the_room_the_house_has_it_in():
    """As for bringing: the case's room is where the house has the thing (a throw case learnt
    in one house named a living room that the next house did not have)."""
    throw = replace(fig2_case(), category="throw")
    case, records = plan(Query("throw the book away", category="throw", object="book"), throw)
    assert "RelocateToObjectRoom" in rules(records)
    assert case.context.location == "living_room"  # where home.toml has the book


def test_a_door_of_this_house_into_another_room_is_no_step_of_the_task():
    """A case that opens the office door, reused for the apartment's hallway (two doors lead
    off it, neither the office's): the office door steps go (they were kept, being a door of
    this house)."""
    kb = load_world(Path(__file__).parent / "data" / "apartment.toml").knowledge()
    case = Case("vacuum-office", "vacuum", "floor", subtasks=(
        SubTask("1", "Open_door", "office_door", actions=(
            AtomicAction("1.1", "InvokePathPlanner"), AtomicAction("1.2", "OpenDoor"))),
        SubTask("2", "Vacuum_area", "office", actions=(AtomicAction("2.1", "Vacuum"),))))
    case = replace(case, context=replace(case.context, location="office"))
    query = Query("vacuum the hallway", category="vacuum", location="hallway")
    adapted, records = ENGINE.plan(case, query, facts(knowledge=kb, query=query))
    assert [st.name for st in adapted.subtasks] == ["Vacuum_area"]
    assert any(r.rule == "FitDoorsToHouse" and isinstance(r.change, ops.RemoveSubTask)
               for r in records)


# -- task model: where a thing is looked for, and what it goes into -------------------------
TOWNHOUSE = Path(__file__).parent / "data" / "townhouse.toml"


def townhouse_plan(text: str, category: str, obj: str, case_file: str, destination: str = ""):
    kb = load_world(TOWNHOUSE).knowledge()
    case = load(Path(__file__).parent.parent / "btcbr" / "cases" / case_file)
    query = Query(text, category=category, object=obj, destination=destination)
    return ENGINE.plan(case, query, facts(knowledge=kb, query=query))


def looks(case: Case) -> list[SubTask]:
    """The case's Find_object parts: its sub-tasks and the alternatives of its edges."""
    alternatives = [r.alternative for r in (*case.recoveries,
                                            *(r for st in case.subtasks for r in st.recoveries))]
    return [st for st in (*case.subtasks, *alternatives)
            if st is not None and st.name == "Find_object"]


def test_a_thing_is_looked_for_on_the_furniture_the_house_has_it_on():
    """bring-cup's alternative drives to the counter (where its cup stood); the townhouse's
    pills are on the bedroom's nightstand, and the townhouse has a counter too: the search
    goes to the nightstand, its path plan and its drive with it."""
    case, records = townhouse_plan("bring grandma her pills", "bring", "pills", "bring-cup.xml")
    assert "LookWhereItStands" in rules(records)
    alternative = next(st for st in looks(case) if st.id == "2a")
    assert alternative.target == "nightstand"
    assert [a.value for a in alternative.actions[:2]] == ["nightstand", "nightstand"]
    assert "counter" not in {st.target for st in looks(case)}


def test_a_thing_the_house_has_where_the_case_looked_moves_no_search():
    case, records = townhouse_plan("bring me the soda", "bring", "soda", "bring-cup.xml")
    assert "LookWhereItStands" not in rules(records)  # the soda is on the counter
    assert next(st for st in looks(case) if st.id == "2a").target == "counter"


def test_a_thing_put_into_a_named_container_is_thrown_into_that_one():
    case, records = townhouse_plan("put the toy car in the laundry basket", "throw", "toy_car",
                                   "throw-can.xml", destination="laundry_basket")
    assert "ThrowIntoTheNamed" in rules(records)
    assert "FitFurnitureToHouse" not in rules(records)  # (not the house's trash can)
    assert {st.target for st in case.subtasks if st.name in ("Throw_object",
                                                            "Move_to_location")} >= \
        {"laundry_basket"}
    assert "wastebasket" not in {st.target for st in case.subtasks}
    case, records = townhouse_plan("throw away the banana peel", "throw", "banana_peel",
                                   "throw-can.xml")
    assert "ThrowIntoTheNamed" not in rules(records)
    assert [st.target for st in case.subtasks if st.name == "Throw_object"] == ["trash_can"]


def test_rubbish_goes_into_the_bin_not_into_another_open_container():
    """Of a laundry basket and a recycling bin (both open at the top, neither a word of the
    shipped lists), what is thrown away goes into the bin."""
    kb = {name: info for name, info in load_world(TOWNHOUSE).knowledge().items()
          if name != "trash_can"}
    kb["recycling_bin"] = load_world(TOWNHOUSE).knowledge()["trash_can"]
    case = load(Path(__file__).parent.parent / "btcbr" / "cases" / "throw-can.xml")
    query = Query("throw away the banana peel", category="throw", object="banana_peel")
    case, records = ENGINE.plan(case, query, facts(knowledge=kb, query=query))
    assert [st.target for st in case.subtasks if st.name == "Throw_object"] == ["recycling_bin"]


def test_what_the_hand_does_not_reach_up_to_is_refused_at_once():
    """A soda onto a 1.8 m fridge, a book from a 1.5 m shelf: said, not tried five times."""
    kb = dict(load_world(TOWNHOUSE).knowledge())
    kb["fridge"] = {"kind": "furniture", "type": "fridge", "room": "kitchenette",
                    "size": (0.6, 0.6, 1.8), "container": ""}
    case = load(Path(__file__).parent.parent / "btcbr" / "cases" / "bring-glass-of-coke.xml")
    caps = Capabilities(highest_m=1.1)
    for where, refused in (("fridge", True), ("counter", False)):
        query = Query(f"put the soda on the {where}", category="bring", object="soda",
                      destination=where)
        _, records = ENGINE.plan(case, query, facts(knowledge=kb, query=query,
                                                    capabilities=caps))
        assert ("TooHighToReach" in rules(records)) is refused, where
    kb["keys"] = {**kb["keys"], "on": "fridge"}  # on top of it
    query = Query("bring me the keys", category="bring", object="keys")
    _, records = ENGINE.plan(case, query, facts(knowledge=kb, query=query, capabilities=caps))
    assert "TooHighToReach" in rules(records)
    _, records = ENGINE.plan(case, query, facts(knowledge=kb, query=query))  # (no limit given)
    assert "TooHighToReach" not in rules(records)
