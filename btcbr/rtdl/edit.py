"""The case-edit algebra: what each change to a case's plan means, defined once.

The cognitive models change a case before it runs (`btcbr.cognition.ops.apply`) and the running
tree changes its case view while it runs (`btcbr.compile.TaskTree`); both call these functions,
so a change means the same in both places. Each takes a valid case and ids that exist in it
(the callers check, with their own errors) and returns a new case:

- `insert_subtask(case, new, after)`: `new` goes right after sub-task `after` (None: first);
  no recovery edge changes (a retry span does not grow to take it in);
- `remove_subtask(case, id)`: the sub-task goes, and with it the edges of its failure; a retry
  span that started at it starts at the next sub-task (the span lost its first member);
- `substitute_subtask(case, id, new)`: `new` takes its place; edges naming `id` name `new.id`;
- `substitute_action(case, step_id, new)`: the action `new` takes the step's place; edges of
  its sub-task naming the step name `new.id`;
- `set_value(case, step_id, value)`: the step's VALUE (its type is the caller's to check);
  steps of alternatives are steps too, for both;
- `retarget(case, old, new)`: every sub-task target or object `old` (alternatives too) is `new`,
  and so is every VALUE `old` that names a place or a thing (GreetPerson's person).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from btcbr import taxonomy
from btcbr.rtdl.model import AtomicAction, Case, Recovery, SubTask


def insert_subtask(case: Case, new: SubTask, after: str | None) -> Case:
    ids = [st.id for st in case.subtasks]
    pos = 0 if after is None else ids.index(after) + 1
    subtasks = list(case.subtasks)
    subtasks.insert(pos, new)
    return case.with_changes(subtasks=tuple(subtasks))


def remove_subtask(case: Case, subtask_id: str) -> Case:
    ids = [st.id for st in case.subtasks]
    return case.with_changes(
        subtasks=tuple(st for st in case.subtasks if st.id != subtask_id),
        recoveries=edges_without(case.recoveries, ids, subtask_id))


def substitute_subtask(case: Case, subtask_id: str, new: SubTask) -> Case:
    return case.with_changes(
        subtasks=tuple(new if st.id == subtask_id else st for st in case.subtasks),
        recoveries=tuple(rename_edge(r, subtask_id, new.id) for r in case.recoveries))


def substitute_action(case: Case, step_id: str, new: AtomicAction) -> Case:
    def change(st: SubTask) -> SubTask:
        if not any(a.id == step_id for a in st.actions):
            return st
        return replace(st, actions=tuple(new if a.id == step_id else a for a in st.actions),
                       recoveries=tuple(rename_edge(r, step_id, new.id) for r in st.recoveries))
    return map_subtasks(case, change)


def set_value(case: Case, step_id: str, value: str) -> Case:
    return map_actions(case, lambda a: replace(a, value=value) if a.id == step_id else a)


def retarget(case: Case, old: str, new: str) -> Case:
    return case.with_changes(
        subtasks=tuple(_retarget(st, old, new) for st in case.subtasks),
        recoveries=tuple(_retarget_edge(r, old, new) for r in case.recoveries))


# -- the recovery-edge rules ---------------------------------------------------------------------

def rename_edge(r: Recovery, old: str, new: str) -> Recovery:
    """`r` with sibling `old` called `new` (as its failing step or where its retry starts)."""
    return replace(r, step=new if r.step == old else r.step,
                   retry_from=new if r.retry_from == old else r.retry_from)


def edges_without(edges: tuple[Recovery, ...], ids: list[str], gone: str) -> tuple[Recovery, ...]:
    """Edges after removing sibling `gone` of `ids`: the edges of its failure go; a retry span
    that started at it starts at the next sibling."""
    out = []
    for r in edges:
        if r.step == gone:
            continue
        if r.retry_from == gone:
            r = replace(r, retry_from=ids[ids.index(gone) + 1])
        out.append(r)
    return tuple(out)


def find_action(case: Case, step_id: str) -> AtomicAction | None:
    """The action of the case (alternatives included) with id `step_id`, if any."""
    found: list[AtomicAction] = []

    def visit(action: AtomicAction) -> AtomicAction:
        if action.id == step_id:
            found.append(action)
        return action

    map_actions(case, visit)
    return found[0] if found else None


def map_subtasks(case: Case, change: Callable[[SubTask], SubTask]) -> Case:
    """Every sub-task of the case, alternatives included, through `change`."""
    def walk(st: SubTask) -> SubTask:
        st = change(st)
        return replace(st, recoveries=_walk_edges(st.recoveries, walk))

    return case.with_changes(subtasks=tuple(walk(st) for st in case.subtasks),
                             recoveries=_walk_edges(case.recoveries, walk))


def map_actions(case: Case, change: Callable[[AtomicAction], AtomicAction]) -> Case:
    """Every action of the case (alternatives included) through `change`."""
    return map_subtasks(case, lambda st: replace(st, actions=tuple(change(a)
                                                                  for a in st.actions)))


def _walk_edges(edges: tuple[Recovery, ...], walk: Callable[[SubTask], SubTask]
                ) -> tuple[Recovery, ...]:
    return tuple(replace(r, alternative=walk(r.alternative)) if r.alternative else r
                 for r in edges)


def _retarget(st: SubTask, old: str, new: str) -> SubTask:
    return replace(st, target=new if st.target == old else st.target,
                   object=new if st.object == old else st.object,
                   actions=tuple(_retarget_value(a, old, new) for a in st.actions),
                   recoveries=tuple(_retarget_edge(r, old, new) for r in st.recoveries))


def _retarget_value(a: AtomicAction, old: str, new: str) -> AtomicAction:
    """`a`, its VALUE `new` where it is `old` and names a place or a thing: a case about the
    guest retargeted to the user greets the user."""
    if a.value != old or not new:
        return a
    spec = taxonomy.actions().get(a.name)
    return replace(a, value=new) if spec is not None and spec.param in ("place", "object") \
        else a


def _retarget_edge(r: Recovery, old: str, new: str) -> Recovery:
    return r if r.alternative is None else replace(r, alternative=_retarget(r.alternative, old,
                                                                            new))
