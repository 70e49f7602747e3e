"""Semantic checks on model objects (no file), reference checks and CASEREF expansion."""

from __future__ import annotations

import pytest

from btcbr.core.errors import RtdlError
from btcbr.rtdl import (
    AtomicAction,
    Case,
    Recovery,
    SubTask,
    check_case,
    check_references,
    dump,
    expand,
    load,
)


def _st(sid: str, *names: str, recoveries=(), name="Move_to_location", **kw) -> SubTask:
    actions = tuple(AtomicAction(f"{sid}.{i}", n) for i, n in enumerate(names, 1))
    return SubTask(sid, name, actions=actions, recoveries=tuple(recoveries), **kw)


MOVE = _st("1", "InvokePathPlanner", "Navigation", "GoToward",
           recoveries=[Recovery("1.2", retry_from="1.1", max_attempts=3)])


def test_a_sound_case_has_no_problems():
    assert check_case(Case("ok", "bring", subtasks=(MOVE,))) == []


def test_errors_without_a_file_name_the_case():
    case = Case("c", "bring", subtasks=(_st("1", "Navigaton"),))
    (error,) = check_case(case)
    assert str(error) == ("case c: action 1.1: NAME 'Navigaton' is not in the taxonomy — "
                          "did you mean 'Navigation'?")


def test_unknown_names_without_a_close_match_say_where_to_look():
    case = Case("c", "bring", subtasks=(_st("1", "Xyzzy", name="Qwerty"),))
    messages = [str(e) for e in check_case(case)]
    assert any("sub-task catalogue — use a name from btcbr.taxonomy.SUBTASKS" in m
               for m in messages)
    assert any("run `btcbr actions`" in m for m in messages)


@pytest.mark.parametrize(("spans", "crossing"), [
    ([("1.2", "1.1"), ("1.3", "1.1")], False),  # nested
    ([("1.1", "1.1"), ("1.3", "1.2")], False),  # disjoint
    ([("1.2", "1.1"), ("1.3", "1.2")], True),   # share 1.2: cross
    ([("1.3", "1.2"), ("1.2", "1.1")], True),   # same, other order
    ([("1.3", "1.1"), ("1.2", "1.2")], False),  # inner single step
])
def test_retry_spans_must_nest_or_be_disjoint(spans, crossing):
    recs = [Recovery(step, retry_from=start, reason=f"r{i}") for i, (step, start) in
            enumerate(spans)]
    case = Case("c", "bring", subtasks=(_st("1", "InvokePathPlanner", "Navigation", "GoToward",
                                            recoveries=recs),))
    errors = check_case(case)
    assert any("crosses" in e.what for e in errors) is crossing
    assert all("crosses" in e.what for e in errors)


def test_alternatives_are_checked_like_sub_tasks():
    alt = SubTask("1a", "Ask_user", actions=(AtomicAction("1.9", "AskUser", "Where?"),))
    case = Case("c", "bring", subtasks=(_st("1", "InvokePathPlanner", "Navigation", recoveries=[
        Recovery("1.2", alternative=alt)]),))
    (error,) = check_case(case)
    assert "action id '1.9' does not start with its sub-task id '1a.'" in str(error)


def test_an_alternative_cannot_be_a_case_reference():
    alt = SubTask("1a", "Grasp_object", case_ref="fetch-book")
    case = Case("c", "bring", subtasks=(_st("1", "Navigation",
                                            recoveries=[Recovery("1.1", alternative=alt)]),))
    assert any("ALTERNATIVE 1a has a CASEREF" in str(e) for e in check_case(case))


def test_an_alternative_cannot_replace_a_caseref_sub_task():
    alt = _st("2a", "Grasp", name="Grasp_object")
    case = Case("c", "bring", subtasks=(MOVE, SubTask("2", "Grasp_object", case_ref="x")),
                recoveries=(Recovery("2", alternative=alt),))
    assert any("cannot replace sub-task 2" in str(e) for e in check_case(case))


def _ref_case(cid: str, *refs: str) -> Case:
    subs = tuple(SubTask(str(i), "Grasp_object", case_ref=r) for i, r in enumerate(refs, 1))
    return Case(cid, "bring", subtasks=subs or (MOVE,))


def test_references_must_exist_with_a_hint():
    cases = {"a": _ref_case("a", "fetch-boook"), "fetch-book": _ref_case("fetch-book")}
    (error,) = check_references(cases)
    assert str(error) == ("case a: sub-task 1 refers to case 'fetch-boook', which does not "
                          "exist — did you mean 'fetch-book'?")


def test_cycles_are_found_once_and_self_loops_too():
    cases = {"a": _ref_case("a", "b"), "b": _ref_case("b", "c"), "c": _ref_case("c", "a"),
             "s": _ref_case("s", "s"), "ok": _ref_case("ok", "leaf"), "leaf": _ref_case("leaf")}
    errors = [str(e) for e in check_references(cases)]
    assert errors == [
        "case a: sub-task 1 makes a cycle of case references (a → b → c → a) — a case must not "
        "contain itself: break the loop",
        "case s: sub-task 1 makes a cycle of case references (s → s) — a case must not contain "
        "itself: break the loop"]


def test_roots_limit_what_is_reported():
    cases = {"a": _ref_case("a", "gone"), "b": _ref_case("b")}
    assert check_references(cases, roots=["b"]) == []


# ------------------------------------------------------------------ expand

FETCH = Case("fetch", "fetch", subtasks=(
    _st("1", "FindLocationFromKB", name="Find_object", target="shelf"),
    _st("2", "InvokePathPlanner", "Navigation",
        recoveries=[Recovery("2.2", retry_from="2.1", max_attempts=2)]),
), recoveries=(Recovery("2", retry_from="1"),))

BRING = Case("bring", "bring", subtasks=(
    _st("1", "GetVoiceCommandFromUser", name="Get_command"),
    SubTask("2", "Grasp_object", target="kitchen", object="book", case_ref="fetch"),
    _st("3", "HandOver", name="Handover_object"),
), recoveries=(Recovery("2", retry_from="2", max_attempts=2),
               Recovery("3", retry_from="2", reason="person_absent")))


def test_expand_inlines_a_sub_case_with_prefixed_ids():
    flat = expand(BRING, {"fetch": FETCH}.__getitem__)
    assert [st.id for st in flat.subtasks] == ["1", "2.1", "2.2", "3"]
    assert [a.id for a in flat.subtask("2.2").actions] == ["2.2.1", "2.2.2"]
    assert flat.subtask("2.1").target == "shelf"  # its own target wins
    assert flat.subtask("2.2").target == "kitchen"  # empty: the referring sub-task's
    assert flat.subtask("2.1").object == "book"
    assert flat.subtask("2.2").recoveries == (Recovery("2.2.2", retry_from="2.2.1",
                                                       max_attempts=2),)
    assert flat.recoveries == (
        Recovery("2.2", retry_from="2.1"),  # the sub-case's own edge, prefixed: it nests inside
        Recovery("2.2", retry_from="2.1", max_attempts=2),  # "retry 2" covers the inlined run
        Recovery("3", retry_from="2.1", reason="person_absent"),
    )
    assert check_case(flat) == []
    assert load(dump(flat)) == flat


def test_expand_is_recursive_and_leaves_flat_cases_alone():
    outer = Case("outer", "bring", subtasks=(SubTask("1", "Grasp_object", case_ref="bring"),))
    flat = expand(outer, {"fetch": FETCH, "bring": BRING}.__getitem__)
    assert [st.id for st in flat.subtasks] == ["1.1", "1.2.1", "1.2.2", "1.3"]
    assert check_case(flat) == []
    assert expand(FETCH, {}.__getitem__) is FETCH


def test_expand_refuses_missing_references_and_cycles():
    with pytest.raises(RtdlError, match="refers to case 'fetch', which does not exist"):
        expand(BRING, {}.__getitem__)
    loop = _ref_case("loop", "loop")
    with pytest.raises(RtdlError, match=r"cycle of case references \(loop → loop\)"):
        expand(loop, {"loop": loop}.__getitem__)


def test_retries_of_one_step_may_nest_but_an_alternative_stands_alone():
    alt = _st("1a", "GoToward", name="Move_to_location")
    nested = [Recovery("1.2", retry_from="1.2"), Recovery("1.2", retry_from="1.1")]
    case = Case("c", "bring", subtasks=(_st("1", "InvokePathPlanner", "Navigation",
                                            recoveries=nested),))
    assert check_case(case) == []
    clash = [Recovery("1.2", retry_from="1.1"), Recovery("1.2", alternative=alt)]
    case = Case("c", "bring", subtasks=(_st("1", "InvokePathPlanner", "Navigation",
                                            recoveries=clash),))
    (error,) = check_case(case)
    assert "a second RECOVERY for step 1.2 next to an ALTERNATIVE" in str(error)
    other_reason = [Recovery("1.2", retry_from="1.1", reason="no_path"),
                    Recovery("1.2", alternative=alt, reason="path_blocked")]
    case = Case("c", "bring", subtasks=(_st("1", "InvokePathPlanner", "Navigation",
                                            recoveries=other_reason),))
    assert check_case(case) == []
