"""Property: the case-edit algebra means the same before and while a case runs. A list of
operators applied to the case by the cognitive models (`ops.apply`) and the same changes made
to the compiled tree (`TaskTree`) give the same case, and running the tree executes exactly that
case's steps, in its order, with its recovery edges."""

from __future__ import annotations

import py_trees
from hypothesis import given, settings
from hypothesis import strategies as st
from py_trees.common import Status
from test_compile_helpers import ScriptedRegistry, run, subtask

from btcbr.cognition import ops
from btcbr.compile import compile_case
from btcbr.rtdl.model import AtomicAction, Case, Recovery

ACTIONS = ["FindLocationFromKB", "InvokePathPlanner", "Navigation", "Wait=1"]

edits = st.lists(st.tuples(st.sampled_from(["insert_before", "insert_after", "insert_end",
                                            "remove", "substitute", "substitute_action",
                                            "set_value", "retarget"]),
                           st.integers(0, 50), st.lists(st.sampled_from(ACTIONS), min_size=1,
                                                        max_size=2)),
                 max_size=6)
shapes = st.lists(st.lists(st.sampled_from(ACTIONS), min_size=1, max_size=3),
                  min_size=2, max_size=5)


def base_case(shape: list[list[str]], span: tuple[int, int]) -> Case:
    subtasks = tuple(subtask(str(i + 1), "Step", *acts, target=f"room{i % 2}")
                     for i, acts in enumerate(shape))
    first, last = sorted(i % len(shape) for i in span)
    edge = Recovery(str(last + 1), retry_from=str(first + 1), max_attempts=2)
    return Case("p", "bring", "coke", subtasks=subtasks, recoveries=(edge,))


def as_op(case: Case, kind: str, pick: int, acts: list[str]) -> ops.Op | None:
    ids = [s.id for s in case.subtasks]
    steps = [a.id for s in case.subtasks for a in s.actions]
    target = ids[pick % len(ids)]
    new = subtask("n", "New", *acts)
    if kind == "insert_before":
        return ops.InsertSubTask(new, before=target)
    if kind == "insert_after":
        return ops.InsertSubTask(new, after=target)
    if kind == "insert_end":
        return ops.InsertSubTask(new)
    if kind == "remove":
        return ops.RemoveSubTask(target) if len(ids) > 1 else None
    if kind == "substitute":
        return ops.SubstituteSubTask(target, new)
    if kind == "substitute_action":
        return ops.SubstituteAction(steps[pick % len(steps)], "Wait", "2")
    if kind == "set_value":
        waits = [a.id for s in case.subtasks for a in s.actions if a.name == "Wait"]
        return ops.SetParameter(waits[pick % len(waits)], "3") if waits else None
    return ops.RetargetObject("room0", "hall")


def on_tree(task, op: ops.Op) -> None:
    """The same change made to the running tree, as the manager makes it."""
    case = task.case
    after = ops.apply(case, op)
    if isinstance(op, ops.InsertSubTask):
        new = next(s for s in after.subtasks if s.id not in {x.id for x in case.subtasks})
        ids = [s.id for s in after.subtasks]
        i = ids.index(new.id)
        task.insert_subtask(new, after=ids[i - 1]) if i else task.insert_subtask(new)
    elif isinstance(op, ops.RemoveSubTask):
        task.remove_subtask(op.subtask_id)
    elif isinstance(op, ops.SubstituteSubTask):
        task.substitute_subtask(op.subtask_id, ops.renumber(op.new, op.subtask_id))
    elif isinstance(op, ops.SubstituteAction):
        task.substitute_action(op.step_id, AtomicAction(op.step_id, op.new_name, op.value))
    elif isinstance(op, ops.SetParameter):
        task.set_parameter(op.step_id, op.value)
    else:
        for old, new in zip(case.subtasks, after.subtasks, strict=True):
            if old != new:
                task.substitute_subtask(old.id, new)


@settings(max_examples=60, deadline=None)
@given(shape=shapes, span=st.tuples(st.integers(0, 9), st.integers(0, 9)), changes=edits)
def test_editing_the_case_and_editing_the_running_tree_agree(shape, span, changes):
    py_trees.blackboard.Blackboard.clear()  # parameters live there
    case = base_case(shape, span)
    reg = ScriptedRegistry()
    task = compile_case(case, reg)
    for kind, pick, acts in changes:
        op = as_op(case, kind, pick, acts)
        if op is None:
            continue
        case = ops.apply(case, op)
        on_tree(task, op)
        assert (task.case.subtasks, task.case.recoveries) == (case.subtasks, case.recoveries)
    run(task)
    assert task.status is Status.SUCCESS
    assert reg.order == [a.id for s in case.subtasks for a in s.actions]
    executed = task.executed_case()
    assert (executed.subtasks, executed.recoveries) == (case.subtasks, case.recoveries)
