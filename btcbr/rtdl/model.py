"""The RTDL data model: a case, its sub-tasks, their atomic actions and the recovery edges.

Frozen dataclasses mirror the paper's Fig. 1 tree one to one, so `dump(load(x))` loses nothing.
Every stage after parsing works on these objects, never on raw XML.

Step ids: a sub-task's `id` ("3") and an atomic action's `id` ("3.2") are both *steps*. A recovery
edge lives in the parent of the steps it names: a sub-task's recoveries name its own actions, the
case's recoveries name its sub-tasks. The edge's `step` and `retry_from` are siblings, so a retry
span is always a contiguous run of siblings and compiles to one `Retry` over them.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import StrEnum
from typing import Any

RTDL_NAMESPACE = "urn:btcbr:rtdl:1"
RTDL_VERSION = "1.0"


class Source(StrEnum):
    """How a case came to be in the case base."""

    HAND_MADE = "hand-made"
    ADAPTED = "adapted"
    TAUGHT = "taught"


@dataclass(frozen=True)
class AtomicAction:
    """One leaf of the plan: a taxonomy action with its parameter (`VALUE`, as text)."""

    id: str
    name: str
    value: str = ""


@dataclass(frozen=True)
class Recovery:
    """An error-recovery edge (the dashed arrows of Fig. 2).

    On `trigger` ("FAILURE") of `step` (optionally only when the failure `reason` matches),
    either go back to the earlier sibling `retry_from` and run the span again, at most
    `max_attempts` more times, or run `alternative` instead of the failed step.
    Exactly one of `retry_from` / `alternative` is set.
    """

    step: str
    trigger: str = "FAILURE"
    reason: str | None = None
    retry_from: str | None = None
    max_attempts: int = 1
    alternative: SubTask | None = None


@dataclass(frozen=True)
class SubTask:
    """A sub-goal (Table 1): a named run of atomic actions, or a reference to another case."""

    id: str
    name: str
    target: str = ""
    object: str = ""  # SHOBJECT
    actions: tuple[AtomicAction, ...] = ()
    recoveries: tuple[Recovery, ...] = ()
    case_ref: str | None = None  # multi-level cases: this sub-task *is* that case

    @property
    def num_actions(self) -> int:
        return len(self.actions)

    def spoken(self, text: str) -> str:
        """`text` with `{object}` and `{target}` as this sub-task's, read aloud ("living room"):
        what the robot says, and what a label of a step shows."""
        return (text.replace("{object}", self.object.replace("_", " "))
                .replace("{target}", self.target.replace("_", " ")))


@dataclass(frozen=True)
class Context:
    """CONTEXTINFORMATION: where, for whom and when, plus free-form environmental constraints."""

    location: str = ""
    user: str = ""
    time: str = ""  # "HH:MM", 24 h; empty when not known
    constraints: tuple[tuple[str, str], ...] = ()  # (name, value) pairs, in document order


@dataclass(frozen=True)
class Metadata:
    """What the case base needs to retain and rank cases."""

    source: Source = Source.HAND_MADE
    usage: int = 0
    created: str = ""  # ISO 8601 UTC, e.g. "2026-12-13T00:00:00Z"
    description: str = ""


@dataclass(frozen=True)
class Case:
    """A robot task case (Fig. 1): the problem features and the solution (its sub-tasks)."""

    id: str
    category: str  # CTASKCATEGORY, e.g. "bring"
    object: str = ""  # CHANDLINGOBJECT, e.g. "coke"
    object_state: str = ""  # OBJECTSTATE, e.g. "liquid"
    container: str = ""  # CONTAINER, e.g. "glass"
    context: Context = field(default_factory=Context)
    subtasks: tuple[SubTask, ...] = ()
    recoveries: tuple[Recovery, ...] = ()
    metadata: Metadata = field(default_factory=Metadata)
    version: str = RTDL_VERSION

    @property
    def num_subtasks(self) -> int:
        return len(self.subtasks)

    def steps(self) -> list[tuple[SubTask, AtomicAction]]:
        """Every atomic action in execution order with its sub-task (sub-case refs not expanded)."""
        return [(st, a) for st in self.subtasks for a in st.actions]

    def subtask(self, subtask_id: str) -> SubTask:
        for st in self.subtasks:
            if st.id == subtask_id:
                return st
        raise KeyError(subtask_id)

    def with_changes(self, **changes: Any) -> Case:
        """A copy with some fields replaced (the dataclasses are frozen)."""
        return replace(self, **changes)
