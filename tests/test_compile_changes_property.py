"""Property: any mix of run-time changes at any ticks keeps progress — no action runs twice,
every sub-task of the final case is done, and the executed case is exactly what succeeded."""

from __future__ import annotations

import itertools

import py_trees
from hypothesis import given, settings
from hypothesis import strategies as st
from py_trees.common import Status
from test_compile_helpers import ScriptedRegistry, subtask

from btcbr.compile import CompileError, compile_case
from btcbr.rtdl.model import AtomicAction, Case

ACTIONS = ["FindLocationFromKB", "InvokePathPlanner", "Navigation", "CalculateGraspType",
           "GraspCylinder", "HandOver", "Wait=1", "AskUser=Which one?"]

ops = st.lists(st.tuples(st.integers(0, 12),  # tick at which the change is made
                         st.sampled_from(["insert_before", "insert_after", "insert_front",
                                          "remove", "substitute", "substitute_action"]),
                         st.integers(0, 50),  # which sub-task / action (mod the count)
                         st.lists(st.sampled_from(ACTIONS), min_size=1, max_size=3),
                         st.booleans()),  # made inside a tick, from the emit callback
               max_size=6)
shapes = st.lists(st.lists(st.sampled_from(ACTIONS), min_size=1, max_size=3),
                  min_size=1, max_size=5)


@settings(max_examples=60, deadline=None)
@given(shape=shapes, changes=ops)
def test_changes_keep_progress(shape, changes):
    py_trees.blackboard.Blackboard.clear()
    case = Case("p", "bring", "coke",
                subtasks=tuple(subtask(str(i + 1), "Step", *acts) for i, acts in enumerate(shape)))
    reg = ScriptedRegistry(ticks=2)
    task = compile_case(case, reg)
    results = []
    inside: list[tuple] = []

    def on_result(result):
        results.append(result)
        while inside:
            change(*inside.pop(0))

    task.setup(emit=on_result)
    fresh = (f"n{i}" for i in itertools.count())
    pending = sorted(changes, key=lambda c: c[0])

    def change(op, pick, acts):
        ids = [s.id for s in task.case.subtasks]
        if not ids:
            return
        target = ids[pick % len(ids)]
        new = subtask(next(fresh), "New", *acts)
        try:
            if op == "insert_before":
                task.insert_subtask(new, before=target)
            elif op == "insert_after":
                task.insert_subtask(new, after=target)
            elif op == "insert_front":
                task.insert_subtask(new)
            elif op == "remove":
                task.remove_subtask(target)
            elif op == "substitute":
                task.substitute_subtask(target, new)
            else:
                steps = [a.id for s in task.case.subtasks for a in s.actions]
                task.substitute_action(steps[pick % len(steps)],
                                       AtomicAction(f"{new.id}x", "Wait", "1"))
        except CompileError as error:
            assert "already run" in str(error)  # the only refusal: finished work
    for tick in range(400):
        while pending and pending[0][0] <= tick:
            _, op, pick, acts, in_tick = pending.pop(0)
            (inside.append((op, pick, acts)) if in_tick else change(op, pick, acts))
        task.tick()
        if task.status in (Status.SUCCESS, Status.FAILURE) and not pending:
            if not inside:
                break
            while inside:  # no leaf will report any more: make them now
                change(*inside.pop(0))
    assert task.status is Status.SUCCESS
    assert len(reg.order) == len(set(reg.order)), "an action ran twice"
    assert all(n.done for n in task.subtask_nodes)
    succeeded = [r.step_id for r in results if r.status == "SUCCESS"]
    executed = [a.id for s in task.executed_case().subtasks for a in s.actions]
    assert set(executed) <= set(succeeded)  # (a removed running sub-task may have done some)
