"""Multi-level cases made flat: inline every CASEREF sub-task so the compiler sees one case.

A sub-task `2` with `CASEREF="fetch-book"` is replaced by the referenced case's sub-tasks, their
ids prefixed with `2.` (sub-task `1` becomes `2.1`, its action `1.3` becomes `2.1.3`), so ids stay
unique and every action id still starts with its sub-task's id. An inlined sub-task with an empty
TARGET or SHOBJECT takes the referring sub-task's. The referenced case's own case-level recovery
edges come along (prefixed, and first: they nest inside the referring case's edges over the same
run); the referring case's edges that name `2` now name the inlined run:
`STEP="2"` becomes its last sub-task, `RETRYFROM="2"` its first, so a retry covers all of it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from btcbr.core.errors import RtdlError
from btcbr.rtdl.model import Case, Recovery, SubTask

MAX_DEPTH = 16


def expand(case: Case, resolve: Callable[[str], Case]) -> Case:
    """`case` with every CASEREF sub-task inlined (recursively); `resolve` maps a case id to a
    case and raises KeyError when it has none."""
    return _expand(case, resolve, (case.id,))


def _expand(case: Case, resolve: Callable[[str], Case], stack: tuple[str, ...]) -> Case:
    if not any(st.case_ref for st in case.subtasks):
        return case
    subtasks: list[SubTask] = []
    extra: list[Recovery] = []
    first: dict[str, str] = {}
    last: dict[str, str] = {}
    for st in case.subtasks:
        if st.case_ref is None:
            subtasks.append(st)
            continue
        ref = st.case_ref
        if ref in stack:
            raise RtdlError(f"case {case.id}: sub-task {st.id} makes a cycle of case references "
                            f"({' → '.join([*stack, ref])})", "break the loop")
        if len(stack) >= MAX_DEPTH:
            raise RtdlError(f"case {case.id}: case references nest deeper than {MAX_DEPTH}",
                            "flatten some of the sub-cases")
        try:
            sub = resolve(ref)
        except KeyError:
            raise RtdlError(f"case {case.id}: sub-task {st.id} refers to case '{ref}', which "
                            "does not exist", "add that case or fix the CASEREF") from None
        sub = _expand(sub, resolve, (*stack, ref))
        inlined = [_prefixed(s, st.id, target=s.target or st.target, obj=s.object or st.object)
                   for s in sub.subtasks]
        subtasks.extend(inlined)
        extra.extend(_prefix_recovery(r, st.id) for r in sub.recoveries)
        first[st.id], last[st.id] = inlined[0].id, inlined[-1].id
    recoveries = []
    for rec in case.recoveries:
        if rec.step in last and rec.alternative is not None:
            raise RtdlError(f"case {case.id}: an ALTERNATIVE cannot replace the CASEREF "
                            f"sub-task {rec.step}", "retry it instead, or inline the sub-case")
        recoveries.append(replace(
            rec, step=last.get(rec.step, rec.step),
            retry_from=first.get(rec.retry_from, rec.retry_from) if rec.retry_from else None))
    # the referenced case's own edges first: over the same span they nest inside, so a sub-case
    # recovers on its own before the referring case retries all of it (as a SubTree would)
    return replace(case, subtasks=tuple(subtasks), recoveries=(*extra, *recoveries))


def _prefixed(st: SubTask, prefix: str, *, target: str | None = None,
              obj: str | None = None) -> SubTask:
    return replace(
        st, id=f"{prefix}.{st.id}",
        target=st.target if target is None else target,
        object=st.object if obj is None else obj,
        actions=tuple(replace(a, id=f"{prefix}.{a.id}") for a in st.actions),
        recoveries=tuple(_prefix_recovery(r, prefix) for r in st.recoveries))


def _prefix_recovery(rec: Recovery, prefix: str) -> Recovery:
    return replace(
        rec, step=f"{prefix}.{rec.step}",
        retry_from=f"{prefix}.{rec.retry_from}" if rec.retry_from is not None else None,
        alternative=_prefixed(rec.alternative, prefix) if rec.alternative is not None else None)
