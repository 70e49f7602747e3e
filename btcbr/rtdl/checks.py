"""Semantic checks: what `rtdl.xsd` cannot say about a case, each with its own message.

`check_case` looks at one case (counts, ids, taxonomy names, values, recovery edges);
`check_references` looks at a collection (referenced sub-cases exist, no cycles). Both return
every problem as a one-line `RtdlError`, with the file line when a `SourceMap` is given (cases
from the case base have none, so their errors name the case instead).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from btcbr import taxonomy
from btcbr.core.errors import RtdlError
from btcbr.core.names import did_you_mean
from btcbr.rtdl.model import Case, Recovery, SubTask
from btcbr.rtdl.source import Key, SourceMap


class _Reporter:
    """Collects errors for one case, locating each by its model key."""

    def __init__(self, case: Case, where: SourceMap | None) -> None:
        self.case, self.where = case, where
        self.errors: list[RtdlError] = []

    def add(self, key: Key, what: str, todo: str, line: int | None = None) -> None:
        if self.where is None:
            self.errors.append(RtdlError(f"case {self.case.id}: {what}", todo))
            return
        if line is None:
            line = self.where.line(key)
        self.errors.append(RtdlError(what, todo, path=self.where.path, line=line))

    def declared(self, key: Key) -> tuple[int, int] | None:
        return self.where.declared.get(key) if self.where is not None else None


def recovery_problems(rec: Recovery) -> list[tuple[str, str]]:
    """What is wrong with one recovery edge's own attributes, as (what, what to do): TRIGGER,
    exactly one of RETRYFROM and ALTERNATIVE, MAXATTEMPTS of 1 or more. The one place these
    rules live: the file checks here and the compiler (`btcbr.compile.builder`) both ask it."""
    problems = []
    if rec.trigger != "FAILURE":
        problems.append((f"RECOVERY of step {rec.step}: unknown TRIGGER '{rec.trigger}'",
                         'use TRIGGER="FAILURE"'))
    if rec.max_attempts < 1:
        problems.append((f"RECOVERY of step {rec.step}: MAXATTEMPTS is {rec.max_attempts}",
                         "give MAXATTEMPTS 1 or more"))
    if rec.retry_from is not None and rec.alternative is not None:
        problems.append((f"RECOVERY of step {rec.step} has both RETRYFROM and ALTERNATIVE",
                         "keep one: retry earlier steps, or run an alternative sub-task"))
    elif rec.retry_from is None and rec.alternative is None:
        problems.append((f"RECOVERY of step {rec.step} has neither RETRYFROM nor ALTERNATIVE",
                         'add RETRYFROM="step" or an ALTERNATIVE sub-task'))
    return problems


def check_case(case: Case, where: SourceMap | None = None) -> list[RtdlError]:
    """Every semantic problem of one case, in document order."""
    report = _Reporter(case, where)
    declared = report.declared(("st",))
    if declared and declared[0] != case.num_subtasks:
        report.add(("st",), f"NUMST is {declared[0]} but the case has {case.num_subtasks} "
                   "sub-tasks", f"set NUMST to {case.num_subtasks}", line=declared[1])
    seen: dict[str, Key] = {}
    for i, st in enumerate(case.subtasks):
        _check_subtask(report, st, ("st", i), seen)
    _check_recoveries(report, case.recoveries, [st.id for st in case.subtasks], ("r",),
                      "the case", "sub-tasks", seen)
    refs = {st.id for st in case.subtasks if st.case_ref is not None}
    for i, rec in enumerate(case.recoveries):
        if rec.alternative is not None and rec.step in refs:
            report.add(("r", i), f"an ALTERNATIVE cannot replace sub-task {rec.step}, which "
                       "refers to another case (CASEREF)",
                       "retry it (RETRYFROM) or give its sub-case the alternative")
    return report.errors


_NO_CASE = Case("", "")  # `recoveries_pass`'s reporter names no case (made once: a Case costs µs)


def recoveries_pass(recoveries: list[Recovery], siblings: list[str], key: Key,
                    seen: dict[str, Key], where: SourceMap) -> bool:
    """Whether recovery edges pass every rule `check_case` applies to them (`siblings`: the
    step ids they may name; `seen`: the case's step ids so far, theirs added; `where`: what
    `io` recorded of them under `key`). The import's fast path (`rtdl.fast`) asks this; the
    full path explains a no."""
    report = _Reporter(_NO_CASE, where)
    _check_recoveries(report, tuple(recoveries), siblings, key, "", "", seen)
    return not report.errors


def _check_id(report: _Reporter, step_id: str, key: Key, seen: dict[str, Key]) -> None:
    if step_id in seen:
        report.add(key, f"step id '{step_id}' is used twice",
                   "give every sub-task and atomic action its own id")
    else:
        seen[step_id] = key


def _check_subtask(report: _Reporter, st: SubTask, key: Key, seen: dict[str, Key]) -> None:
    _check_id(report, st.id, key, seen)
    if st.name not in taxonomy.subtasks():
        hint = did_you_mean(st.name, taxonomy.subtasks())
        report.add(key, f"sub-task {st.id}: NAME '{st.name}' is not in the sub-task catalogue",
                   hint or "use a name from btcbr.taxonomy.SUBTASKS (e.g. Move_to_location)")
    declared = report.declared((*key, "a"))
    if declared and declared[0] != st.num_actions:
        report.add(key, f"NUMAT of sub-task {st.id} is {declared[0]} but it has "
                   f"{st.num_actions} atomic actions", f"set NUMAT to {st.num_actions}",
                   line=declared[1])
    if st.case_ref is not None and (st.actions or st.recoveries):
        report.add(key, f"sub-task {st.id} refers to case {st.case_ref} (CASEREF) but also has "
                   "its own actions or recovery edges",
                   "remove its ATOMICACTION and RECOVERY elements, or the CASEREF")
    specs = taxonomy.actions()
    for i, a in enumerate(st.actions):
        akey = (*key, "a", i)
        _check_id(report, a.id, akey, seen)
        if not a.id.startswith(f"{st.id}.") or a.id == f"{st.id}.":
            report.add(akey, f"action id '{a.id}' does not start with its sub-task id '{st.id}.'",
                       f"number the actions of sub-task {st.id} as {st.id}.1, {st.id}.2, ...")
        spec = specs.get(a.name)
        if spec is None:
            hint = did_you_mean(a.name, specs)
            report.add(akey, f"action {a.id}: NAME '{a.name}' is not in the taxonomy",
                       hint or "run `btcbr actions` for the list of atomic actions")
            continue
        problem = spec.param.check(a.value)
        if problem:
            report.add(akey, f"action {a.id} {a.name}: {problem}",
                       f"give a {spec.param.value} VALUE (run `btcbr actions`), or leave it empty"
                       if spec.param is not taxonomy.ParamType.NONE else "remove the VALUE")
    _check_recoveries(report, st.recoveries, [a.id for a in st.actions], (*key, "r"),
                      f"sub-task {st.id}", "actions", seen)


def _check_recoveries(report: _Reporter, recoveries: tuple[Recovery, ...], siblings: list[str],
                      key: Key, parent: str, kind: str, seen: dict[str, Key]) -> None:
    if not recoveries:  # most steps have none (an import checks thousands of them)
        return
    order = {step: i for i, step in enumerate(siblings)}
    spans: list[tuple[int, int, Key]] = []
    edges: dict[tuple[str, str | None], bool] = {}  # -> has an alternative
    choices = ", ".join(siblings) or "none"
    for i, rec in enumerate(recoveries):
        rkey = (*key, i)
        if rec.step not in order:
            report.add(rkey, f"RECOVERY STEP '{rec.step}' is not one of the {kind} of {parent}",
                       f"name one of {choices} (an edge lives beside the steps it names)")
        # retries of one step nest (inner first); an alternative leaves no order to choose
        edge = (rec.step, rec.reason)
        if edge in edges and (rec.alternative is not None or edges[edge]):
            report.add(rkey, f"a second RECOVERY for step {rec.step}"
                       + (f" and REASON {rec.reason}" if rec.reason else "")
                       + " next to an ALTERNATIVE",
                       "an ALTERNATIVE must be the only edge for its step and reason")
        edges[edge] = edges.get(edge, False) or rec.alternative is not None
        for what, todo in recovery_problems(rec):
            report.add(rkey, what, todo)
        if rec.retry_from is not None:
            if rec.retry_from not in order:
                report.add(rkey, f"RECOVERY RETRYFROM '{rec.retry_from}' is not one of the "
                           f"{kind} of {parent}", f"name one of {choices}")
            elif rec.step in order:
                start, end = order[rec.retry_from], order[rec.step]
                if start > end:
                    report.add(rkey, f"RECOVERY of step {rec.step} retries from the later step "
                               f"{rec.retry_from}",
                               "retry from the failed step itself or an earlier one")
                else:
                    spans.append((start, end, rkey))
        if rec.alternative is not None:
            if rec.alternative.case_ref is not None:
                report.add((*rkey, "alt"), f"ALTERNATIVE {rec.alternative.id} has a CASEREF",
                           "give the alternative its own atomic actions")
            _check_subtask(report, rec.alternative, (*rkey, "alt"), seen)
    for x, (a, b, _) in enumerate(spans):
        for c, d, other in spans[x + 1:]:
            if a < c <= b < d or c < a <= d < b:
                report.add(other, f"retry span {siblings[c]}..{siblings[d]} crosses the span "
                           f"{siblings[a]}..{siblings[b]}",
                           "make retry spans nest or be disjoint")


def check_references(cases: Mapping[str, Case],
                     sources: Mapping[str, SourceMap] | None = None,
                     roots: Iterable[str] | None = None) -> list[RtdlError]:
    """Referenced sub-cases (CASEREF) exist among `cases` and no case reaches itself.

    Only the cases in `roots` (default: all) and what they reach are looked at, so a library
    can serve as the universe of references without its every case being reported on.
    """
    sources = sources or {}
    roots = sorted(cases) if roots is None else list(roots)
    errors: list[RtdlError] = []

    def err(case_id: str, key: Key, what: str, todo: str) -> RtdlError:
        where = sources.get(case_id)
        if where is None:
            return RtdlError(f"case {case_id}: {what}", todo)
        return RtdlError(what, todo, path=where.path, line=where.line(key))

    for case_id in roots:
        for key, ref, st in _refs(cases[case_id]):
            if ref not in cases:
                hint = did_you_mean(ref, cases)
                errors.append(err(case_id, key, f"sub-task {st.id} refers to case "
                                  f"'{ref}', which does not exist",
                                  hint or "add that case or fix the CASEREF"))
    # cycles: depth-first search, reporting each cycle once at its smallest member
    state: dict[str, int] = {}  # 1 = on the stack, 2 = done
    reported: set[frozenset[str]] = set()

    def visit(case_id: str, stack: list[tuple[str, Key]]) -> None:
        state[case_id] = 1
        for key, ref, _ in _refs(cases[case_id]):
            if ref not in cases:
                continue
            if state.get(ref) == 1:
                ids = [c for c, _ in stack] + [case_id]
                loop = ids[ids.index(ref):]
                members = frozenset(loop)
                if members not in reported:
                    reported.add(members)
                    chain = " → ".join([*loop, ref])
                    # report where the loop starts: the sub-task of `ref` that leads into it
                    at_id, at_key = next(((c, k) for c, k in stack if c == ref), (case_id, key))
                    at_st = _subtask_at(cases[at_id], at_key)
                    errors.append(err(at_id, at_key, f"sub-task {at_st.id} makes a cycle of "
                                      f"case references ({chain})",
                                      "a case must not contain itself: break the loop"))
            elif ref not in state:
                visit(ref, [*stack, (case_id, key)])
        state[case_id] = 2

    for case_id in roots:
        if case_id not in state:
            visit(case_id, [])
    return errors


def _refs(case: Case) -> list[tuple[Key, str, SubTask]]:
    """Every sub-task of `case` with a CASEREF (alternatives included): key, CASEREF, it."""
    found: list[tuple[Key, str, SubTask]] = []

    def walk(st: SubTask, key: Key) -> None:
        if st.case_ref is not None:
            found.append((key, st.case_ref, st))
        for i, rec in enumerate(st.recoveries):
            if rec.alternative is not None:
                walk(rec.alternative, (*key, "r", i, "alt"))

    for i, st in enumerate(case.subtasks):
        walk(st, ("st", i))
    for i, rec in enumerate(case.recoveries):
        if rec.alternative is not None:
            walk(rec.alternative, ("r", i, "alt"))
    return found


def _subtask_at(case: Case, key: Key) -> SubTask:
    """The sub-task (or alternative) a `_refs` key names."""
    return next(st for k, _, st in _refs(case) if k == key)
