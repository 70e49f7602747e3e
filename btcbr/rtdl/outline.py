"""A case as a readable outline for people (`btcbr cases show`, logs, the dashboard).

Header lines give the problem features, context and metadata; then each sub-task with its
actions and values, and the recovery edges as `↺ on FAILURE of 3.3 back to 3.1 (≤3×)` (retry)
or `⤳ on FAILURE of 2.2 run 2a Ask_user instead` (alternative) under the part they belong to.
"""

from __future__ import annotations

from btcbr.rtdl.model import Case, Recovery, Source, SubTask


def outline(case: Case, *, origin: str | None = None) -> str:
    """The whole case, one line per feature, sub-task, action and edge."""
    lines = [f"{case.id}  (RTDL {case.version}" + (f", {origin})" if origin else ")")]
    features = [f"task {case.category}"]
    features += [f"{label} {value}" for label, value in (
        ("object", case.object), ("state", case.object_state), ("container", case.container))
        if value]
    lines.append("  " + " · ".join(features))
    ctx = case.context
    context = [f"{label} {value}" for label, value in (
        ("location", ctx.location), ("user", ctx.user), ("time", ctx.time)) if value]
    context += [f"{name}={value}" for name, value in ctx.constraints]
    lines.append("  context: " + (" · ".join(context) if context else "none"))
    meta = case.metadata
    created = f" · created {meta.created}" if meta.created else ""
    lines.append(f"  metadata: {Source(meta.source).value} · used {meta.usage}×{created}")
    if meta.description:
        lines.append(f"  “{meta.description}”")
    lines.append(f"  {case.num_subtasks} sub-task{'s' * (case.num_subtasks != 1)}:")
    for st in case.subtasks:
        lines += _subtask(st, "  ")
    for rec in case.recoveries:
        lines += _recovery(rec, "  ")
    return "\n".join(lines)


def _subtask(st: SubTask, indent: str) -> list[str]:
    where = f" → {st.target}" if st.target else ""
    what = f" [{st.object}]" if st.object else ""
    head = f"{indent}{st.id} {st.name}{where}{what}"
    if st.case_ref is not None:
        return [f"{head}  = case {st.case_ref}"]
    lines = [head]
    for a in st.actions:
        lines.append(f"{indent}    {a.id} {a.name}" + (f" = {a.value}" if a.value else ""))
    for rec in st.recoveries:
        lines += _recovery(rec, indent + "    ")
    return lines


def _recovery(rec: Recovery, indent: str) -> list[str]:
    trigger = rec.trigger + (f" ({rec.reason})" if rec.reason else "")
    if rec.alternative is None:
        times = f"≤{rec.max_attempts}×"
        target = "again" if rec.retry_from == rec.step else f"back to {rec.retry_from}"
        return [f"{indent}↺ on {trigger} of {rec.step} {target} ({times})"]
    alt = rec.alternative
    lines = [f"{indent}⤳ on {trigger} of {rec.step} run {alt.id} {alt.name} instead:"]
    if alt.case_ref is not None:
        return [*lines, f"{indent}    = case {alt.case_ref}"]
    return lines + _subtask(alt, indent)[1:]
