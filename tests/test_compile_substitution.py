"""Run-time changes: parameters through the blackboard, structural changes at sub-task
boundaries that keep progress (py_trees 2.6 alone would restart at child 0 or skip insertions)."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status
from test_compile_helpers import ScriptedRegistry, subtask

from btcbr.compile import CompileError
from btcbr.compile import compile_case as compile_with_defaults
from btcbr.nodes.blackboard import param_key
from btcbr.recovery import NONE
from btcbr.rtdl.model import AtomicAction, Case, Recovery, Source

pytestmark = pytest.mark.usefixtures("clean_blackboard")


def compile_case(*args, **kwargs):
    """These tests are about the case's own edges: compile without default recovery."""
    return compile_with_defaults(*args, recovery=NONE, **kwargs)


def four() -> Case:
    return Case("t", "bring", "coke", subtasks=(
        subtask("1", "Find_object", "FindLocationFromKB", "FindLocationFromVision=far"),
        subtask("2", "Move_to_location", "InvokePathPlanner", "Navigation"),
        subtask("3", "Grasp_object", "CalculateGraspType", "GraspCylinder"),
        subtask("4", "Handover_object", "HandOver"),
    ))


def started(reg: ScriptedRegistry) -> list[str]:
    return reg.order


def tick_until(task, reg, step: str, limit: int = 200) -> None:
    """Tick until `step` has started (and is running)."""
    for _ in range(limit):
        task.tick()
        if step in reg.order:
            return
    raise AssertionError(f"{step} never started")


def finish(task, limit: int = 500) -> Status:
    for _ in range(limit):
        task.tick()
        if task.status in (Status.SUCCESS, Status.FAILURE):
            break
    return task.status


@pytest.fixture
def reg():
    return ScriptedRegistry(ticks=3)  # every leaf runs 3 ticks, so there is a "mid-run"


def test_a_later_subtask_replaced_mid_run_runs_its_replacement(reg):
    task = compile_case(four(), reg)
    task.setup()
    tick_until(task, reg, "2.1")
    task.substitute_subtask("3", subtask("3", "Place_object", "PlaceObject=kitchen_table"))
    assert finish(task) is Status.SUCCESS
    assert reg.order == ["1.1", "1.2", "2.1", "2.2", "3.1", "4.1"]
    assert [a.name for a in task.case.subtask("3").actions] == ["PlaceObject"]


def test_the_running_subtask_replaced_is_preempted_and_finished_ones_never_rerun(reg):
    task = compile_case(four(), reg)
    task.setup()
    tick_until(task, reg, "2.2")
    assert task.current_subtask() == "2"
    task.substitute_subtask("2", subtask("2", "Move_to_location", "GoToward=kitchen_table"))
    assert reg.cancelled == ["2.2"]
    assert finish(task) is Status.SUCCESS
    assert reg.order == ["1.1", "1.2", "2.1", "2.2", "2.1", "3.1", "3.2", "4.1"]
    assert reg.started[4] == ("2.1", "kitchen_table")


def test_py_trees_replace_subtree_alone_would_rerun_finished_work(reg):
    """The pitfall the TaskTree designs around, measured: this is why sub-tasks are guarded."""
    plain = py_trees.composites.Sequence("root", memory=True, children=[
        py_trees.behaviours.Success("done"), py_trees.behaviours.Running("running")])
    tree = py_trees.trees.BehaviourTree(plain)
    tree.tick()
    assert plain.current_child.name == "running"
    tree.replace_subtree(plain.children[1].id, py_trees.behaviours.Running("new"))
    assert plain.current_child is None  # so the next tick restarts at child 0


def test_a_subtask_inserted_before_the_next_one_runs(reg):
    task = compile_case(four(), reg)
    task.setup()
    tick_until(task, reg, "2.1")
    task.insert_subtask(subtask("q1", "Ask_user", "AskUser=Which cup?"), before="3")
    assert finish(task) is Status.SUCCESS
    assert reg.order == ["1.1", "1.2", "2.1", "2.2", "q1.1", "3.1", "3.2", "4.1"]
    assert [st.id for st in task.case.subtasks] == ["1", "2", "q1", "3", "4"]


def test_a_subtask_inserted_before_the_running_one_runs_after_it(reg):
    task = compile_case(four(), reg)
    task.setup()
    tick_until(task, reg, "2.1")
    task.insert_subtask(subtask("q1", "Ask_user", "AskUser=Which cup?"), before="2")
    assert finish(task) is Status.SUCCESS
    assert reg.order == ["1.1", "1.2", "2.1", "2.2", "q1.1", "3.1", "3.2", "4.1"]


def test_a_change_asked_for_during_a_tick_holds_the_next_subtask_until_applied(reg):
    """The manager reacts in the leaf's emit callback, inside the tick: sub-task 3 must not
    start before the inserted question does."""
    task = compile_case(four(), reg)

    def on_result(result):
        if result.step_id == "2.2":
            task.insert_subtask(subtask("q1", "Ask_user", "AskUser=Which cup?"),
                                after=task.current_subtask())
            assert task.pending == 1

    task.setup(emit=on_result)
    assert finish(task) is Status.SUCCESS
    assert reg.order == ["1.1", "1.2", "2.1", "2.2", "q1.1", "3.1", "3.2", "4.1"]
    assert task.pending == 0


def test_changes_in_one_tick_build_on_each_other(reg):
    """Two insertions from one callback: the second names the first, the case view shows both
    at once, the tree runs both before sub-task 3."""
    task = compile_case(four(), reg)
    seen = []

    def on_result(result):
        if result.step_id == "2.2":
            task.insert_subtask(subtask("q1", "Ask_user", "AskUser=Which cup?"), after="2")
            task.insert_subtask(subtask("q2", "Wait", "Wait=1"), after="q1")
            seen.append([st.id for st in task.case.subtasks])
            task.remove_subtask("q2")

    task.setup(emit=on_result)
    assert finish(task) is Status.SUCCESS
    assert seen == [["1", "2", "q1", "q2", "3", "4"]]
    assert reg.order == ["1.1", "1.2", "2.1", "2.2", "q1.1", "3.1", "3.2", "4.1"]
    assert task.started_subtasks() == {"1", "2", "q1", "3", "4"}


def test_a_parameter_change_is_seen_by_the_next_initialise(reg):
    task = compile_case(four(), reg)
    task.setup()
    tick_until(task, reg, "2.1")
    task.set_parameter("2.2", "counter")
    task.set_parameter("2.1", "fridge")  # already running: takes effect only on a re-run
    assert finish(task) is Status.SUCCESS
    assert ("2.2", "counter") in reg.started and ("2.1", "fridge") not in reg.started
    assert py_trees.blackboard.Blackboard.get(param_key("2.2")) == "counter"
    assert task.case.subtask("2").actions[1].value == "counter"
    executed = task.executed_case()
    assert executed.subtask("2").actions[1].value == "counter"
    assert executed.metadata.source is Source.ADAPTED


def test_a_bad_parameter_is_refused(reg):
    task = compile_case(four(), reg)
    with pytest.raises(CompileError, match="not one of"):
        task.set_parameter("1.2", "middle")
    with pytest.raises(CompileError, match="no step 9.9"):
        task.set_parameter("9.9", "x")


def test_a_later_subtask_removed_does_not_run(reg):
    task = compile_case(four(), reg)
    task.setup()
    tick_until(task, reg, "1.1")
    task.remove_subtask("3")
    assert finish(task) is Status.SUCCESS
    assert reg.order == ["1.1", "1.2", "2.1", "2.2", "4.1"]
    assert [st.id for st in task.executed_case().subtasks] == ["1", "2", "4"]


def test_an_action_substituted_ahead_runs_the_new_action(reg):
    task = compile_case(four(), reg)
    task.setup()
    tick_until(task, reg, "3.1")
    task.substitute_action("3.2", AtomicAction("3.2", "GraspBox", ""))
    assert finish(task) is Status.SUCCESS
    assert reg.order[-3:] == ["3.1", "3.2", "4.1"]
    assert task.node_for("3.2").name == "3.2 GraspBox"
    assert task.case.subtask("3").actions[1].name == "GraspBox"


def test_the_running_action_substituted_restarts_only_that_action(reg):
    task = compile_case(four(), reg)
    task.setup()
    tick_until(task, reg, "2.2")
    task.substitute_action("2.2", AtomicAction("2.2", "GoToward", "counter"))
    assert finish(task) is Status.SUCCESS
    assert reg.order == ["1.1", "1.2", "2.1", "2.2", "2.2", "3.1", "3.2", "4.1"]
    assert reg.cancelled == ["2.2"]


def test_finished_work_cannot_be_changed(reg):
    task = compile_case(four(), reg)
    task.setup()
    tick_until(task, reg, "2.1")
    with pytest.raises(CompileError, match="already run"):
        task.substitute_subtask("1", subtask("1", "Find_object", "FindLocationFromKB"))
    with pytest.raises(CompileError, match="already run"):
        task.remove_subtask("1")
    with pytest.raises(CompileError, match="already run"):
        task.substitute_action("1.1", AtomicAction("1.1", "FindLocationFromKB"))


def test_a_bad_replacement_is_refused_before_anything_changes(reg):
    task = compile_case(four(), reg)
    before = task.case
    with pytest.raises(CompileError, match="unknown atomic action 'Fly'"):
        task.substitute_subtask("3", subtask("3", "Grasp_object", "Fly"))
    with pytest.raises(CompileError, match="already in the case"):
        task.insert_subtask(subtask("2", "Wait", "Wait=1"))
    assert task.case == before and finish(task) is Status.SUCCESS


def test_replacing_the_failed_subtask_resumes_a_failed_tree(reg):
    reg.failures = {"3.2": ["slipped"]}
    task = compile_case(four(), reg)
    assert finish(task) is Status.FAILURE
    assert task.failure.step == "3.2"
    task.substitute_subtask("3", subtask("3", "Grasp_object", "CalculateGraspType", "GraspBox"))
    assert task.status is Status.RUNNING
    assert finish(task) is Status.SUCCESS
    assert reg.order == ["1.1", "1.2", "2.1", "2.2", "3.1", "3.2", "3.1", "3.2", "4.1"]


def test_edges_follow_a_removed_span_start(reg):
    case = four().with_changes(recoveries=(Recovery("3", retry_from="2", max_attempts=1),))
    reg.failures = {"3.2": ["slipped"]}
    task = compile_case(case, reg)
    task.setup()
    tick_until(task, reg, "1.1")
    task.remove_subtask("2")
    assert task.case.recoveries == (Recovery("3", retry_from="3", max_attempts=1),)
    assert finish(task) is Status.SUCCESS
    assert reg.order == ["1.1", "1.2", "3.1", "3.2", "3.1", "3.2", "4.1"]


def test_insert_at_a_span_edge_stays_outside_the_span(reg):
    case = four().with_changes(recoveries=(Recovery("3", retry_from="2", max_attempts=1),))
    reg.failures = {"3.2": ["slipped"]}
    task = compile_case(case, reg)
    task.setup()
    task.insert_subtask(subtask("w", "Wait", "Wait=1"), before="2")
    assert finish(task) is Status.SUCCESS
    # the retry re-runs 2..3, not the inserted "w" before it
    assert reg.order == ["1.1", "1.2", "w.1", "2.1", "2.2", "3.1", "3.2",
                         "2.1", "2.2", "3.1", "3.2", "4.1"]


def test_interrupt_halts_the_running_leaf(reg):
    task = compile_case(four(), reg)
    task.setup()
    tick_until(task, reg, "2.1")
    task.tree.interrupt()
    assert reg.cancelled == ["2.1"] and task.status is Status.INVALID
    assert task.started_subtasks() == {"1"}  # finished work stays finished


def test_a_change_inside_a_case_level_span_holds_and_joins_the_span(reg):
    case = four().with_changes(recoveries=(Recovery("3", retry_from="2", max_attempts=1),))
    reg.failures = {"3.2": ["slipped"]}
    task = compile_case(case, reg)

    def on_result(result):
        if result.step_id == "2.2" and "q" not in task.case.subtasks[2].id:
            task.insert_subtask(subtask("q", "Ask_user", "AskUser=Which cup?"), after="2")

    task.setup(emit=on_result)
    assert finish(task) is Status.SUCCESS
    # q sits between 2 and 3, inside the span 2..3, so the retry runs it again too
    assert reg.order == ["1.1", "1.2", "2.1", "2.2", "q.1", "3.1", "3.2",
                         "2.1", "2.2", "q.1", "3.1", "3.2", "4.1"]


def test_removing_an_edges_step_removes_its_retry(reg):
    case = four().with_changes(recoveries=(Recovery("3", retry_from="2", max_attempts=1),))
    task = compile_case(case, reg)
    task.remove_subtask("3")
    assert task.case.recoveries == ()
    assert not [n for n in task.tree.root.iterate() if type(n).__name__ == "RecoveryRetry"]
    assert finish(task) is Status.SUCCESS and reg.order == ["1.1", "1.2", "2.1", "2.2", "4.1"]
