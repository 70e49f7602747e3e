"""The adaptation operators: each does what it says, and any sequence of them leaves a case
that still passes the RTDL checks (ids unique and consistent, counts, values, recovery edges)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_cognition_support import fig2_case

from btcbr.cognition import ops
from btcbr.paths import CASES_DIR
from btcbr.rtdl import check_case, dump, load, load_library
from btcbr.rtdl.model import AtomicAction, Case, Recovery, SubTask

LIBRARY = load_library(CASES_DIR)
DOCK = SubTask("x", "Dock", target="dock", actions=(AtomicAction("x.9", "Dock"),))
LOOK = SubTask("x", "Find_object", target="kitchen", object="coke", actions=(
    AtomicAction("a", "FindLocationFromKB"), AtomicAction("b", "FindLocationFromVision", "near")))


def ids(case: Case) -> list[str]:
    return [s.id for s in case.subtasks] + [a.id for _, a in case.steps()]


def test_the_python_fig2_case_is_the_shipped_exemplar():
    shipped = load(CASES_DIR / "bring-glass-of-coke.xml")
    assert shipped.subtasks == fig2_case().subtasks
    assert shipped.context == fig2_case().context


def test_set_parameter_and_substitute_action():
    case = ops.apply(fig2_case(), ops.SetParameter("6.2", "politely"))
    assert case.steps()[-1][1] == AtomicAction("6.2", "HandOver", "politely")
    case = ops.apply(case, ops.SubstituteAction("4.5", "GraspBox"))
    assert {a.id: a.name for _, a in case.steps()}["4.5"] == "GraspBox"
    assert check_case(case) == []


@pytest.mark.parametrize("op, message", [
    (ops.SetParameter("9.9", "x"), "has no step 9.9"),
    (ops.SetParameter("6.2", "rudely"), "is not one of normally, politely"),
    (ops.SubstituteAction("4.5", "GraspJelly"), "unknown atomic action 'GraspJelly'"),
    (ops.SetFeature("colour", "red"), "unknown case feature 'colour'"),
    (ops.RemoveSubTask("9"), "has no sub-task 9"),
    (ops.InsertSubTask(DOCK, before="9"), "has no sub-task 9"),
    (ops.SubstituteSubTask("9", DOCK), "has no sub-task 9"),
])
def test_operators_that_do_not_fit_raise_one_line_errors(op, message):
    with pytest.raises(ops.AdaptationError) as e:
        ops.apply(fig2_case(), op)
    assert message in str(e.value) and "\n" not in str(e.value)


def test_set_feature_reaches_case_and_context():
    case = ops.apply(fig2_case(), ops.SetFeature("container", "can"))
    case = ops.apply(case, ops.SetFeature("location", "living_room"))
    assert case.container == "can" and case.context.location == "living_room"
    assert case.context.user == "user"


def test_retarget_renames_targets_and_objects_only():
    case = ops.apply(fig2_case(), ops.RetargetObject("coke", "book"))
    assert [(s.target, s.object) for s in case.subtasks] == [
        ("user", ""), ("kitchen", "book"), ("book", "book"), ("book", "book"), ("user", "book"),
        ("user", "book")]
    assert case.object == "coke"  # the case feature is SetFeature's job


def test_insert_keeps_existing_ids_and_numbers_the_new_one():
    case = ops.apply(fig2_case(), ops.InsertSubTask(DOCK))
    assert case.subtasks[-1].id == "7" and case.subtasks[-1].actions[0].id == "7.1"
    case = ops.apply(case, ops.InsertSubTask(LOOK, before="3"))
    assert [s.id for s in case.subtasks] == ["1", "2", "8", "3", "4", "5", "6", "7"]
    assert [a.id for a in case.subtask("8").actions] == ["8.1", "8.2"]
    case = ops.apply(case, ops.InsertSubTask(DOCK, after="1"))
    assert [s.id for s in case.subtasks][:3] == ["1", "9", "2"]
    assert check_case(case) == []


def test_substitute_sub_task_takes_the_old_id_and_remaps_its_recoveries():
    new = SubTask("z", "Find_object", target="living_room", object="coke", actions=(
        AtomicAction("z.1", "InvokePathPlanner"), AtomicAction("z.2", "Navigation")),
        recoveries=(Recovery("z.2", retry_from="z.1"),))
    case = ops.apply(fig2_case(), ops.SubstituteSubTask("2", new))
    st2 = case.subtask("2")
    assert [a.id for a in st2.actions] == ["2.1", "2.2"]
    assert st2.recoveries[0].step == "2.2" and st2.recoveries[0].retry_from == "2.1"
    assert check_case(case) == []


def test_remove_drops_the_edges_of_its_failure_and_a_span_from_it_starts_at_the_next():
    """The one meaning (btcbr.rtdl.edit), the same as the running tree's: the retry span 3..5
    without 3 is 4..5; an edge for the failure of 3 itself goes."""
    base = fig2_case().with_changes(recoveries=(Recovery("5", retry_from="3"),
                                                Recovery("3", retry_from="2")))
    case = ops.apply(base, ops.RemoveSubTask("3"))
    assert "3" not in [s.id for s in case.subtasks]
    assert case.recoveries == (Recovery("5", retry_from="4"),)
    assert check_case(case) == []


def test_manager_operators_leave_the_case_alone():
    case = fig2_case()
    for op in (ops.SetLimit("speed", 0.25), ops.Ask("?"), ops.Say("hi"), ops.Stop("why"),
               ops.Note("n")):
        assert ops.apply(case, op) is case
        assert not ops.changes_case(op)


@pytest.mark.parametrize("op, text", [
    (ops.SetParameter("6.2", "normally"), "step 6.2 VALUE = normally"),
    (ops.SetFeature("container", "can"), "case container = can"),
    (ops.RetargetObject("coke", "book"), "retarget coke → book"),
    (ops.SetParameter("6.2", "normally", "HandOver"), "HandOver 6.2 manner = normally"),
    (ops.SubstituteAction("4.5", "GraspBox"), "step 4.5 → GraspBox"),
    (ops.SubstituteAction("4.5", "GraspBox", "", "GraspCylinder"), "GraspCylinder 4.5 → GraspBox"),
    (ops.InsertSubTask(DOCK), "insert sub-task Dock at the end"),
    (ops.InsertSubTask(DOCK, after="3"), "insert sub-task Dock after 3"),
    (ops.RemoveSubTask("3"), "remove sub-task 3"),
    (ops.SetLimit("speed", 0.25), "speed limit = 0.25 m/s"),
    (ops.SetLimit("speed", None), "speed limit lifted"),
    (ops.Ask("Is a can OK?"), 'ask "Is a can OK?"'),
    (ops.Stop("no coke"), "stop the task: no coke"),
    (ops.Note("two grippers"), "note: two grippers"),
])
def test_operators_read_well(op, text):
    assert str(op) == text


# -- property: random operator sequences keep every shipped case valid ----------------------

SUBTASKS = [DOCK, LOOK, SubTask("x", "Handover_object", target="user", object="coke", actions=(
    AtomicAction("1", "ConsultUserProfile", "user"), AtomicAction("2", "HandOver", "politely")))]
NAMES = ["coke", "book", "kitchen", "user", "living_room", "tea"]


@st.composite
def op_for(draw, case: Case):
    steps = [a for _, a in case.steps()]
    sub_ids = [s.id for s in case.subtasks]
    choices = ["feature", "retarget", "insert"]
    if steps:
        choices += ["param", "substitute"]
    if len(sub_ids) > 1:
        choices += ["remove", "replace"]
    kind = draw(st.sampled_from(choices))
    if kind == "param":
        step = draw(st.sampled_from([a for a in steps if a.name in (
            "HandOver", "PreshapeGripper", "FindLocationFromVision")] or steps))
        value = {"HandOver": "politely", "PreshapeGripper": "box",
                 "FindLocationFromVision": "near"}.get(step.name, step.value)
        return ops.SetParameter(step.id, value)
    if kind == "substitute":
        grasps = [a for a in steps if a.name in ("GraspCylinder", "GraspBox", "Grasp")]
        step = draw(st.sampled_from(grasps or steps))
        name = draw(st.sampled_from(["GraspCylinder", "GraspBox", "Grasp"])) if grasps \
            else step.name
        return ops.SubstituteAction(step.id, name, step.value)
    if kind == "feature":
        return ops.SetFeature(draw(st.sampled_from(["object", "container", "location"])),
                              draw(st.sampled_from(NAMES)))
    if kind == "retarget":
        return ops.RetargetObject(draw(st.sampled_from(NAMES)), draw(st.sampled_from(NAMES)))
    if kind == "insert":
        where = draw(st.sampled_from(["end", "before", "after"]))
        new = draw(st.sampled_from(SUBTASKS))
        if where == "end" or not sub_ids:
            return ops.InsertSubTask(new)
        anchor = draw(st.sampled_from(sub_ids))
        return ops.InsertSubTask(new, before=anchor) if where == "before" else \
            ops.InsertSubTask(new, after=anchor)
    if kind == "remove":
        return ops.RemoveSubTask(draw(st.sampled_from(sub_ids)))
    return ops.SubstituteSubTask(draw(st.sampled_from(sub_ids)), draw(st.sampled_from(SUBTASKS)))


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_any_operator_sequence_keeps_a_shipped_case_valid(data):
    case = LIBRARY[data.draw(st.sampled_from(sorted(LIBRARY)))]
    assert check_case(case) == []
    for _ in range(data.draw(st.integers(1, 6))):
        op = data.draw(op_for(case))
        before = set(ids(case))
        changed = op.subtask_id if isinstance(op, (ops.RemoveSubTask,
                                                    ops.SubstituteSubTask)) else None
        case = ops.apply(case, op)
        after = ids(case)
        assert len(after) == len(set(after))  # unique
        kept = {i for i in before if changed is None or i.split(".")[0] != changed
                or (i == changed and isinstance(op, ops.SubstituteSubTask))}
        assert kept <= set(after)  # existing steps keep their ids
        for sub in case.subtasks:
            assert all(a.id.startswith(sub.id + ".") for a in sub.actions)
        assert check_case(case) == [], (op, check_case(case))
    assert load(dump(case)) == case  # NUMST/NUMAT are written from the tuples and agree
