"""Compilation: the tree's shape (Fig. 2), compile errors, retry and alternative edges."""

from __future__ import annotations

import pytest
from py_trees import composites
from py_trees.common import Status
from test_compile_helpers import ScriptedRegistry, run, subtask

from btcbr.compile import Alternative, CompileError, Recover
from btcbr.compile import compile_case as compile_with_defaults
from btcbr.compile.structure import RecoveryRetry, SubTaskSequence
from btcbr.paths import CASES_DIR
from btcbr.recovery import NONE
from btcbr.rtdl import load, load_with_source
from btcbr.rtdl.model import Case, Recovery, SubTask

COKE = CASES_DIR / "bring-glass-of-coke.xml"

pytestmark = pytest.mark.usefixtures("clean_blackboard")


def compile_case(*args, **kwargs):
    """These tests are about the case's own edges: compile without default recovery."""
    return compile_with_defaults(*args, recovery=NONE, **kwargs)


def move_case(*recoveries: Recovery, case_recoveries: tuple = ()) -> Case:
    """Three sub-tasks; the middle one is Fig. 2's Move_to_location (3 actions)."""
    return Case("t", "bring", "coke", subtasks=(
        subtask("1", "Find_object", "FindLocationFromKB"),
        subtask("2", "Move_to_location", "InvokePathPlanner", "Navigation",
                "FindLocationFromVision=near", recoveries=recoveries),
        subtask("3", "Handover_object", "HandOver"),
    ), recoveries=case_recoveries)


def test_shape_reads_like_fig2():
    task = compile_case(load(COKE), ScriptedRegistry())
    root = task.tree.root
    assert root.name == "bring-glass-of-coke"
    assert isinstance(root, composites.Sequence) and root.memory
    assert [c.name for c in root.children] == [
        "1 Get_command", "2 Find_object", "3 Move_to_location", "4 Grasp_object",
        "5 Move_to_location", "6 Handover_object"]
    assert all(isinstance(c, SubTaskSequence) and c.memory for c in root.children)
    move = root.children[2]
    (retry,) = move.children
    assert isinstance(retry, RecoveryRetry) and retry.num_failures == 4  # MAXATTEMPTS 3 + 1
    assert [n.name for n in retry.decorated.children] == [
        "3.1 InvokePathPlanner", "3.2 Navigation", "3.3 FindLocationFromVision"]
    assert task.node_for("3.2").name == "3.2 Navigation"
    assert [n.name for n in task.subtask_nodes] == [c.name for c in root.children]


def test_every_leaf_gets_its_value_and_runs_in_order():
    reg = ScriptedRegistry()
    results = run(compile_case(load(COKE), reg))
    assert [r.step_id for r in results] == [a.id for _, a in load(COKE).steps()]
    assert ("2.2", "far") in reg.started and ("3.3", "near") in reg.started


def _bad(tmp_path, old: bytes, new: bytes):
    path = tmp_path / "bad.xml"
    path.write_bytes(COKE.read_bytes().replace(old, new))
    case, where = load_with_source(path)
    return path, case, where


def test_unknown_action_is_a_compile_error_with_file_and_line(tmp_path):
    path, case, where = _bad(tmp_path, b'NAME="Navigation" VALUE=""/>\n    <ATOMICACTION ID="3.3"',
                             b'NAME="Teleport" VALUE=""/>\n    <ATOMICACTION ID="3.3"')
    reg = ScriptedRegistry()
    with pytest.raises(CompileError) as error:
        compile_case(case, reg, source=where)
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1) if "Teleport" in text)
    assert str(error.value).startswith(f"{path}:{line}: step 3.2: unknown atomic action 'Teleport'")
    assert reg.started == []


def test_bad_value_is_a_compile_error(tmp_path):
    path, case, where = _bad(tmp_path, b'VALUE="near"', b'VALUE="middle"')
    with pytest.raises(CompileError, match=r"bad.xml:\d+: step 3.3 .*'middle' is not one of"):
        compile_case(case, ScriptedRegistry(), source=where)


def test_crossing_retry_spans_are_a_compile_error():
    st = subtask("2", "Move_to_location", "InvokePathPlanner", "Navigation", "Stop", "Wait=1",
                 recoveries=(Recovery("2.3", retry_from="2.1"), Recovery("2.4", retry_from="2.2")))
    with pytest.raises(CompileError, match="cross"):
        compile_case(Case("x", "bring", subtasks=(st,)), ScriptedRegistry())


def test_caseref_without_a_case_base_is_a_compile_error():
    case = Case("x", "bring", subtasks=(SubTask("1", "Find_object", case_ref="other"),))
    with pytest.raises(CompileError, match="no case base"):
        compile_case(case, ScriptedRegistry())


def test_caseref_is_expanded_with_prefixed_ids():
    inner = Case("inner", "bring", subtasks=(subtask("1", "Find_object", "FindLocationFromKB"),))
    case = Case("outer", "bring", subtasks=(SubTask("1", "Get", case_ref="inner"),
                                            subtask("2", "Handover_object", "HandOver")))
    reg = ScriptedRegistry()
    task = compile_case(case, reg, resolve={"inner": inner}.__getitem__)
    run(task)
    assert task.status is Status.SUCCESS and reg.order == ["1.1.1", "2.1"]
    assert [st.id for st in task.case.subtasks] == ["1.1", "2"]


# -- retry edges -----------------------------------------------------------------------------

RETRY = Recovery("2.3", retry_from="2.1", max_attempts=3)


@pytest.mark.parametrize("k", [1, 2, 3])
def test_k_failures_below_the_limit_go_back_k_times_then_succeed(k):
    reg = ScriptedRegistry(failures={"2.3": ["not_visible"] * k})
    task = compile_case(move_case(RETRY), reg)
    events = []
    task.listeners.append(events.append)
    run(task)
    assert task.status is Status.SUCCESS
    assert reg.order == ["1.1", *(["2.1", "2.2", "2.3"] * (k + 1)), "3.1"]
    assert events == [Recover("2.3", "2.1", i, 3, "not_visible", "scripted not_visible")
                      for i in range(1, k + 1)]


def test_failing_past_the_limit_fails_with_the_last_reason():
    reg = ScriptedRegistry(failures={"2.3": ["not_visible"] * 3 + ["out_of_reach"]})
    task = compile_case(move_case(RETRY), reg)
    events = []
    task.listeners.append(events.append)
    run(task)
    assert task.status is Status.FAILURE
    assert task.failure == ("2.3", "out_of_reach", "scripted out_of_reach")
    assert reg.order.count("2.1") == 4 and "3.1" not in reg.order
    assert len(events) == 3


def test_zero_attempts_is_refused_as_the_file_checks_refuse_it():
    """MAXATTEMPTS counts re-runs after the first failure: 0 is an edge that never fires, which
    `btcbr cases validate` rejects; the compiler used to accept it (one rule now, in rtdl)."""
    with pytest.raises(CompileError, match="MAXATTEMPTS is 0"):
        compile_case(move_case(Recovery("2.3", retry_from="2.1", max_attempts=0)),
                     ScriptedRegistry())


def test_a_failure_of_another_step_in_the_span_does_not_fire_the_edge():
    reg = ScriptedRegistry(failures={"2.2": ["path_blocked"]})
    task = compile_case(move_case(RETRY), reg)
    run(task)
    assert task.status is Status.FAILURE and task.failure.step == "2.2"
    assert reg.order == ["1.1", "2.1", "2.2"]


def test_the_edge_fires_only_for_its_reason():
    edge = Recovery("2.3", reason="not_visible", retry_from="2.1", max_attempts=3)
    reg = ScriptedRegistry(failures={"2.3": ["not_visible", "out_of_reach"]})
    task = compile_case(move_case(edge), reg)
    run(task)
    assert task.status is Status.FAILURE and task.failure.reason == "out_of_reach"
    assert reg.order.count("2.1") == 2


def test_nested_spans_nest():
    inner = Recovery("2.3", retry_from="2.2", max_attempts=1)
    outer = Recovery("2.3", retry_from="2.1", max_attempts=1)
    reg = ScriptedRegistry(failures={"2.3": ["not_visible"] * 3})
    task = compile_case(move_case(inner, outer), reg)
    events = []
    task.listeners.append(events.append)
    run(task)
    assert task.status is Status.SUCCESS
    assert reg.order[1:-1] == ["2.1", "2.2", "2.3", "2.2", "2.3", "2.1", "2.2", "2.3", "2.2", "2.3"]
    assert [e.back_to for e in events] == ["2.2", "2.1", "2.2"]


def test_case_level_retry_reruns_finished_subtasks_of_its_span():
    edge = Recovery("2", retry_from="1", max_attempts=2)
    reg = ScriptedRegistry(failures={"2.2": ["path_blocked"]})
    task = compile_case(move_case(case_recoveries=(edge,)), reg)
    events = []
    task.listeners.append(events.append)
    run(task)
    assert task.status is Status.SUCCESS
    assert reg.order == ["1.1", "2.1", "2.2", "1.1", "2.1", "2.2", "2.3", "3.1"]
    assert events[0].from_step == "2" and events[0].back_to == "1"


# -- alternative edges -----------------------------------------------------------------------

ASK = subtask("2.3a", "Ask_user", "AskUser=Where is the coke?", target="user")


def test_an_alternative_runs_instead_of_the_failed_step():
    reg = ScriptedRegistry(failures={"2.3": ["not_visible"]})
    task = compile_case(move_case(Recovery("2.3", alternative=ASK)), reg)
    events = []
    task.listeners.append(events.append)
    run(task)
    assert task.status is Status.SUCCESS
    assert reg.order == ["1.1", "2.1", "2.2", "2.3", "2.3a.1", "3.1"]
    assert events == [Alternative("2.3", "2.3a", "not_visible", "scripted not_visible")]


def test_no_alternative_when_the_reason_does_not_match():
    reg = ScriptedRegistry(failures={"2.3": ["out_of_reach"]})
    task = compile_case(move_case(Recovery("2.3", reason="not_visible", alternative=ASK)), reg)
    run(task)
    assert task.status is Status.FAILURE and "2.3a.1" not in reg.order


def test_case_level_alternative_replaces_a_failed_subtask():
    alt = subtask("2b", "Move_to_location", "GoToward")
    reg = ScriptedRegistry(failures={"2.2": ["path_blocked"]})
    task = compile_case(move_case(case_recoveries=(Recovery("2", alternative=alt),)), reg)
    run(task)
    assert task.status is Status.SUCCESS
    assert reg.order == ["1.1", "2.1", "2.2", "2b.1", "3.1"]


def test_retry_around_an_alternative():
    """A span whose step has an alternative: the span is retried only once both failed."""
    reg = ScriptedRegistry(failures={"2.3": ["not_visible"], "2.3a.1": ["no_answer"]})
    task = compile_case(move_case(Recovery("2.3", alternative=ASK), RETRY), reg)
    run(task)
    assert task.status is Status.SUCCESS
    assert reg.order[1:-1] == ["2.1", "2.2", "2.3", "2.3a.1", "2.1", "2.2", "2.3"]


def test_default_handlers_are_built_on_the_first_failure_and_counted_before():
    """A step's default recoveries cost nothing until it fails; the tree's size (the trace's
    node count) and every picture still include them."""
    from btcbr.compile.recovery import DefaultRecovery, expand_defaults, tree_size

    reg = ScriptedRegistry(failures={"3.2": ["path_blocked"]})
    task = compile_with_defaults(load(COKE), reg)
    wrappers = [n for n in task.tree.root.iterate() if isinstance(n, DefaultRecovery)]
    assert wrappers and all(len(w.children) == 1 and w.pending > 0 for w in wrappers)
    before = tree_size(task.tree.root)
    run(task)
    assert task.status is Status.SUCCESS and "3.2/replan.1" in reg.order
    built = {w.step_node.name.split(" ")[0] for w in wrappers if len(w.children) > 1}
    assert built == {"3.2"}  # only the step that failed
    assert tree_size(task.tree.root) == before
    expand_defaults(task.tree.root)
    assert sum(1 for _ in task.tree.root.iterate()) == before
    assert all(w.pending == 0 and len(w.children) == 1 + len(w.policies) for w in wrappers)


@pytest.mark.parametrize("nest", [0, 1, 2])
def test_the_counted_size_is_the_built_one_with_nested_recoveries(nest):
    """`pending` (counted without building) equals what building every handler adds, also
    when the steps of a recovery get default recoveries of their own."""
    from dataclasses import replace

    from btcbr.compile.recovery import expand_defaults, tree_size
    from btcbr.recovery import Repertoire, default

    shipped = default()
    repertoire = Repertoire(shipped.policies, replace(shipped.limits, nest=nest))
    task = compile_with_defaults(load(COKE), ScriptedRegistry(), recovery=repertoire)
    counted = tree_size(task.tree.root)
    expand_defaults(task.tree.root)
    assert sum(1 for _ in task.tree.root.iterate()) == counted
    assert counted > tree_size(compile_with_defaults(load(COKE), ScriptedRegistry()).tree.root) \
        or nest == 0


def test_the_tree_walks_sets_up_and_ticks_every_node_as_py_trees_does():
    """`nodes` lists what `iterate` yields; setup without a visitor reaches every node; with a
    visitor the tree takes py_trees' own setup and tick, and the visitor sees every node."""
    import py_trees

    from btcbr.compile.recovery import expand_defaults
    from btcbr.compile.structure import nodes

    task = compile_with_defaults(load(COKE), ScriptedRegistry())
    root = task.tree.root
    assert nodes(root) == list(root.iterate())
    assert nodes(expand_defaults(root)) == list(root.iterate())
    seen: list[str] = []
    probe = task.subtask_nodes[0].children[0]
    probe.setup = lambda **kwargs: seen.append(kwargs.get("mark"))  # one node, wired
    task.tree.setup(mark="plain")
    assert seen == ["plain"]
    visitor = py_trees.visitors.SnapshotVisitor()
    task.tree.setup(visitor=visitor, mark="visited")
    assert seen == ["plain", "visited"]
    task.tree.add_visitor(visitor)
    task.tick()
    assert {n.id for n in root.iterate() if n.status is not Status.INVALID} <= set(visitor.visited)
    assert task.tree.count == 1 and visitor.visited
