"""The adaptation operators: what a cognitive rule may change, as small frozen values.

A rule never edits a case in place; it emits an operator inside an `Adaptation` record. The
operators that change the plan are applied with `apply(case, op)`, which returns a new `Case`
whose step ids stay unique and consistent (recovery edges keep pointing at real steps) and whose
sub-task/action counts follow from the tuples (NUMST/NUMAT are derived when dumped). The others
(`SetLimit`, `Ask`, `Say`, `Stop`, `Note`) are instructions to the manager and leave a case alone.

Step ids of existing steps never change, so an operator can be applied while the tree runs:
an inserted sub-task gets the next free id, and a sub-task put in its place keeps the old id.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from btcbr import taxonomy
from btcbr.core.errors import BtcbrError
from btcbr.rtdl import edit
from btcbr.rtdl.model import AtomicAction, Case, SubTask


class AdaptationError(BtcbrError):
    """An operator that does not fit the case it is applied to (no such step, bad value)."""


@dataclass(frozen=True)
class SetParameter:
    """Give a step a new VALUE (e.g. the HandOver manner, the PreshapeGripper grasp type)."""

    step_id: str
    value: str
    action: str = ""  # the step's action, for reading ("HandOver 6.2 manner = normally")

    def __str__(self) -> str:
        value = self.value or "(empty)"
        spec = taxonomy.actions().get(self.action)
        if spec is None:
            return f"step {self.step_id} VALUE = {value}"
        return f"{self.action} {self.step_id} {spec.param.value.replace('_', ' ')} = {value}"


FEATURES = ("object", "object_state", "container", "location", "user", "time")


@dataclass(frozen=True)
class SetFeature:
    """Change a case-level problem feature (object, object_state, container, location, user)."""

    name: str
    value: str

    def __str__(self) -> str:
        return f"case {self.name} = {self.value or '(none)'}"


QUERY_FEATURES = ("category", "object", "object_state", "container", "location")


@dataclass(frozen=True)
class SetQuery:
    """Read the command as asking for `value` in feature `name` (QUERY_FEATURES), before any
    case is retrieved: what an indirect request, the user profile or an answer says."""

    name: str
    value: str

    def __str__(self) -> str:
        return f"request {self.name} = {self.value.replace('_', ' ') or '(none)'}"


@dataclass(frozen=True)
class RetargetObject:
    """Every sub-task whose SHOBJECT or TARGET is `old` now names `new`."""

    old: str
    new: str

    def __str__(self) -> str:
        return f"retarget {self.old} → {self.new}"


@dataclass(frozen=True)
class SubstituteAction:
    """Put another taxonomy action (with its VALUE) in a step's place; the step id stays."""

    step_id: str
    new_name: str
    value: str = ""
    old_name: str = ""  # the action it replaces, for reading

    def __str__(self) -> str:
        value = f" {self.value}" if self.value else ""
        step = f"{self.old_name} {self.step_id}" if self.old_name else f"step {self.step_id}"
        return f"{step} → {self.new_name}{value}"


@dataclass(frozen=True)
class SubstituteSubTask:
    """Put another sub-task in a sub-task's place; it takes over the old id."""

    subtask_id: str
    new: SubTask

    def __str__(self) -> str:
        return f"sub-task {self.subtask_id} → {self.new.name} ({self.new.num_actions} actions)"


@dataclass(frozen=True)
class InsertSubTask:
    """Add a sub-task before or after another one (at the end when neither is given)."""

    new: SubTask
    before: str | None = None
    after: str | None = None

    def __str__(self) -> str:
        where = (f"before {self.before}" if self.before else
                 f"after {self.after}" if self.after else "at the end")
        return f"insert sub-task {self.new.name} {where}"


@dataclass(frozen=True)
class RemoveSubTask:
    """Drop a sub-task (and the case-level recovery edges that name it)."""

    subtask_id: str

    def __str__(self) -> str:
        return f"remove sub-task {self.subtask_id}"


@dataclass(frozen=True)
class SetLimit:
    """A run-time limit for the manager (e.g. "speed" in m/s → blackboard SPEED_LIMIT); None
    lifts it."""

    name: str
    value: float | None

    def __str__(self) -> str:
        if self.value is None:
            return f"{self.name} limit lifted"
        unit = " m/s" if self.name == "speed" else ""
        return f"{self.name} limit = {self.value:g}{unit}"


@dataclass(frozen=True)
class Ask:
    """Ask the user. `topic` says what the answer decides; `values` pairs each choice with what
    choosing it means (e.g. the container); `fallback` is the safe course when the answer is not
    understood after the re-asks: "stop" (stop politely) or "keep" (keep the original plan)."""

    text: str
    kind: str = "free"  # free | yesno | choice
    choices: tuple[str, ...] = ()
    topic: str = ""
    values: tuple[str, ...] = ()
    fallback: str = "stop"

    def __str__(self) -> str:
        return f'ask "{self.text}"'


@dataclass(frozen=True)
class Say:
    """Tell the user something that needs no answer."""

    text: str

    def __str__(self) -> str:
        return f'say "{self.text}"'


@dataclass(frozen=True)
class Stop:
    """The safe course: stop the task politely, for `reason`."""

    reason: str

    def __str__(self) -> str:
        return f"stop the task: {self.reason}"


@dataclass(frozen=True)
class NothingToDo:
    """The command asks for nothing to be done ("don't vacuum the bedroom", "thank you"): the
    run ends there, its goal met, and nothing is learnt."""

    reason: str

    def __str__(self) -> str:
        return f"nothing to do: {self.reason}"


@dataclass(frozen=True)
class Note:
    """A decision that changes nothing (e.g. "two grippers available: two-finger grasp")."""

    text: str

    def __str__(self) -> str:
        return f"note: {self.text}"


Op = (SetQuery | SetParameter | SetFeature | RetargetObject | SubstituteAction | SubstituteSubTask
      | InsertSubTask | RemoveSubTask | SetLimit | Ask | Say | Stop | NothingToDo | Note)

#: the operators that change a case (the others are for the manager and the dialogue)
CASE_OPS = (SetParameter, SetFeature, RetargetObject, SubstituteAction, SubstituteSubTask,
            InsertSubTask, RemoveSubTask)


def changes_case(op: Op) -> bool:
    return isinstance(op, CASE_OPS)


# -- apply ----------------------------------------------------------------------------------


def apply(case: Case, op: Op) -> Case:
    """The case with `op` applied (the same case for operators that do not change cases); what
    each change does to steps and recovery edges is `btcbr.rtdl.edit`'s, as for the running
    tree."""
    if isinstance(op, SetParameter):
        action = _action(case, op.step_id)
        return edit.set_value(case, op.step_id, _checked(action.name, op.value))
    if isinstance(op, SubstituteAction):
        if op.new_name not in taxonomy.actions():
            raise AdaptationError(f"unknown atomic action '{op.new_name}'",
                                  "use a name from `btcbr actions`")
        action = _action(case, op.step_id)
        return edit.substitute_action(case, op.step_id, replace(
            action, name=op.new_name, value=_checked(op.new_name, op.value)))
    if isinstance(op, SetFeature):
        return _set_feature(case, op)
    if isinstance(op, RetargetObject):
        return edit.retarget(case, op.old, op.new)
    if isinstance(op, SubstituteSubTask):
        _require_subtask(case, op.subtask_id)
        return edit.substitute_subtask(case, op.subtask_id, renumber(op.new, op.subtask_id))
    if isinstance(op, InsertSubTask):
        return _insert(case, op)
    if isinstance(op, RemoveSubTask):
        _require_subtask(case, op.subtask_id)
        return edit.remove_subtask(case, op.subtask_id)
    return case


def apply_all(case: Case, changes: list[Op] | tuple[Op, ...]) -> Case:
    for op in changes:
        case = apply(case, op)
    return case


def renumber(subtask: SubTask, subtask_id: str) -> SubTask:
    """`subtask` with id `subtask_id`, its actions numbered `id.1`, `id.2`, … and its own
    recovery edges following the renumbering."""
    mapping = {a.id: f"{subtask_id}.{k}" for k, a in enumerate(subtask.actions, 1)}
    actions = tuple(replace(a, id=mapping[a.id]) for a in subtask.actions)
    recoveries = tuple(
        replace(r, step=mapping.get(r.step, r.step),
                retry_from=mapping.get(r.retry_from, r.retry_from) if r.retry_from else None)
        for r in subtask.recoveries)
    return replace(subtask, id=subtask_id, actions=actions, recoveries=recoveries)


def next_subtask_id(case: Case) -> str:
    """The next free sub-task id (one more than the largest numeric id)."""
    numbers = [int(st.id) for st in case.subtasks if st.id.isdigit()]
    return str(max(numbers, default=0) + 1)


def _checked(action: str, value: str) -> str:
    spec = taxonomy.actions().get(action)
    if spec is None:
        raise AdaptationError(f"unknown atomic action '{action}'",
                              "use a name from `btcbr actions`")
    problem = spec.param.check(value)
    if problem:
        raise AdaptationError(f"{action}: {problem}", "give a VALUE of the action's type")
    return value


def _require_subtask(case: Case, subtask_id: str) -> None:
    if not any(st.id == subtask_id for st in case.subtasks):
        raise AdaptationError(f"case '{case.id}' has no sub-task {subtask_id}",
                              "name an existing sub-task id")


def _action(case: Case, step_id: str) -> AtomicAction:
    found = edit.find_action(case, step_id)
    if found is None:
        raise AdaptationError(f"case '{case.id}' has no step {step_id}",
                              "name an existing atomic-action id")
    return found


def _set_feature(case: Case, op: SetFeature) -> Case:
    if op.name in ("object", "object_state", "container"):
        return case.with_changes(**{op.name: op.value})
    if op.name in ("location", "user", "time"):
        field: dict[str, Any] = {op.name: op.value}
        return case.with_changes(context=replace(case.context, **field))
    raise AdaptationError(f"unknown case feature '{op.name}'", f"use one of {', '.join(FEATURES)}")


def _insert(case: Case, op: InsertSubTask) -> Case:
    """Before `op.before`, after `op.after`, else at the end."""
    anchor = op.before or op.after
    if anchor is not None:
        _require_subtask(case, anchor)
    ids = [st.id for st in case.subtasks]
    if op.before is not None:
        i = ids.index(op.before)
        after = ids[i - 1] if i else None
    else:
        after = op.after if op.after is not None else (ids[-1] if ids else None)
    return edit.insert_subtask(case, renumber(op.new, next_subtask_id(case)), after)
