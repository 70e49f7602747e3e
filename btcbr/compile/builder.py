"""RTDL case → py_trees nodes: validation first (nothing is built from a bad case), then shape.

Shape (Fig. 2): the case root is a memory Sequence named after the case; each sub-task is a
memory Sequence "3 Move_to_location" of its leaves "3.2 Navigation". A recovery edge wraps its
span: RETRYFROM..STEP becomes one `RecoveryRetry` over those siblings, an ALTERNATIVE becomes a
`Fallback(step, alternative)`. Spans are applied innermost first, so nested spans nest; spans
that cross cannot be a tree and are a compile error. Every leaf is wrapped in a `DefaultRecovery`
with the repertoire's policies for its action (`btcbr.compile.recovery`); the case's edges still
fire first for the reasons they name, and the defaults apply once those edges have given up.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from functools import cache
from typing import Any, Protocol

from py_trees import behaviour

from btcbr import taxonomy
from btcbr.compile.recovery import Budget, DefaultRecovery, RecoveryHandler
from btcbr.compile.structure import (
    AlternativeSequence,
    Fallback,
    Gate,
    Notify,
    ProgressSequence,
    RecoveryRetry,
    StepSpan,
    SubTaskSequence,
    TreeWiring,
)
from btcbr.core.errors import CompileError
from btcbr.recovery import Policy, Repertoire
from btcbr.recovery import default as default_repertoire
from btcbr.rtdl.checks import recovery_problems
from btcbr.rtdl.model import AtomicAction, Case, Recovery, SubTask

Key = tuple[object, ...]
Resolve = Callable[[str], Case]


class Registry(Protocol):
    """What the compiler needs of the action registry (`btcbr.nodes.registry`)."""

    def create(self, step: AtomicAction, subtask: SubTask) -> behaviour.Behaviour: ...

    def names(self) -> Iterable[str]: ...


def default_registry() -> Registry:
    try:
        from btcbr.nodes import registry
    except ModuleNotFoundError as missing:  # pragma: no cover - only before the leaves land
        raise CompileError("the atomic-action registry (btcbr.nodes.registry) is not installed",
                           "pass registry= to compile_case") from missing
    return registry.default()


@dataclass
class Where:
    """Turns a model position into `path:line` for errors (a `btcbr.rtdl.source.SourceMap`)."""

    source: Any = None  # SourceMap | None
    case_id: str = ""

    def error(self, what: str, todo: str, key: Key = ()) -> CompileError:
        path = getattr(self.source, "path", None) or f"case {self.case_id}"
        line = self.source.line(key) if self.source is not None else None
        return CompileError(what, todo, path=path, line=line)


# ------------------------------------------------------------------ validation

def validate(case: Case, registry: Registry, where: Where) -> None:
    """Every problem that would surface while running, raised now (first one wins)."""
    names = registry.names()
    if not isinstance(names, (set, frozenset)):  # (a tuple: `set | frozenset` is made anew)
        names = set(names)
    specs = taxonomy.actions()
    if _plainly_valid(case, names, specs):
        return
    seen: set[str] = set()

    def check_subtask(st: SubTask, key: Key) -> None:
        if st.id in seen:
            raise where.error(f"step id {st.id} is used twice", "give each step its own id", key)
        seen.add(st.id)
        for j, a in enumerate(st.actions):
            if a.id in seen:
                raise where.error(f"step id {a.id} is used twice", "give each step its own id",
                                  (*key, "a", j))
            seen.add(a.id)
            if a.name not in names:
                raise where.error(f"step {a.id}: unknown atomic action '{a.name}'",
                                  "use a name from `btcbr actions`", (*key, "a", j))
            spec = specs.get(a.name)  # None: registered outside the taxonomy (the leaf checks)
            problem = spec.param.check(a.value) if spec is not None else None
            if problem:
                raise where.error(f"step {a.id} ({a.name}): {problem}", "fix the VALUE",
                                  (*key, "a", j))
        if st.recoveries:
            check_edges([a.id for a in st.actions], st.recoveries, (*key, "r"))

    def check_edges(siblings: Sequence[str], edges: Sequence[Recovery], key: Key) -> None:
        for k, r in enumerate(edges):
            rkey = (*key, k)
            if r.step not in siblings:
                raise where.error(f"recovery names step {r.step}, which is not here",
                                  "name a step of the same sub-task (or a sub-task at case "
                                  "level)", rkey)
            problems = recovery_problems(r)  # TRIGGER, RETRYFROM xor ALTERNATIVE, MAXATTEMPTS
            if problems:
                raise where.error(*problems[0], rkey)
            if r.retry_from is not None:
                if r.retry_from not in siblings:
                    raise where.error(f"recovery of {r.step}: RETRYFROM {r.retry_from} is not a "
                                      "sibling step", "name an earlier step of the same parent",
                                      rkey)
                if siblings.index(r.retry_from) > siblings.index(r.step):
                    raise where.error(f"recovery of {r.step}: RETRYFROM {r.retry_from} comes "
                                      "after it", "go back to an earlier step", rkey)
            elif r.alternative is not None:
                check_subtask(r.alternative, (*rkey, "alt"))
        spans = sorted(_spans(siblings, edges), key=_narrowest_first)
        for a, b in ((x, y) for x in spans for y in spans if x[2] < y[2]):
            crossing = a[0] < b[0] <= a[1] < b[1] or b[0] < a[0] <= b[1] < a[1]
            if crossing:
                raise where.error(f"retry spans {siblings[a[0]]}..{siblings[a[1]]} and "
                                  f"{siblings[b[0]]}..{siblings[b[1]]} cross",
                                  "make retry spans nest or keep them apart", (*key, b[2]))

    for i, st in enumerate(case.subtasks):
        check_subtask(st, ("st", i))
    if case.recoveries:
        check_edges([st.id for st in case.subtasks], case.recoveries, ("r",))


def _plainly_valid(case: Case, names: set[str] | frozenset[str],
                   specs: dict[str, taxonomy.ActionSpec]) -> bool:
    """Whether `case` passes `validate` for reasons seen at a glance: step ids all its own,
    every action registered, every VALUE fitting (an empty one where the action's type takes
    none is), retry edges of sound attributes back to earlier siblings, at most one a parent,
    no alternative. False is no verdict: `validate` then looks step by step, the first
    problem it meets being the one raised."""
    subtasks = case.subtasks
    actions = [a for st in subtasks for a in st.actions]
    ids = [st.id for st in subtasks]
    ids += [a.id for a in actions]
    if len(set(ids)) != len(ids) or not {a.name for a in actions} <= names:
        return False
    empty_fits = _empty_fits()  # (`specs` is the taxonomy's: `validate` reads it)
    for a in actions:
        if a.value or a.name not in empty_fits:
            spec = specs.get(a.name)
            if spec is not None and spec.param.check(a.value):
                return False
    return all(not st.recoveries or _one_sound_retry(st.recoveries, st.actions)
               for st in subtasks) and (not case.recoveries
                                        or _one_sound_retry(case.recoveries, subtasks))


def _one_sound_retry(edges: Sequence[Recovery], parts: Sequence[SubTask | AtomicAction]
                     ) -> bool:
    """Whether `edges` is one retry edge of sound attributes back to an earlier one of
    `parts` (or to the same)."""
    if len(edges) > 1:
        return False
    r = edges[0]
    siblings = [p.id for p in parts]
    return not (r.trigger != "FAILURE" or r.max_attempts < 1 or r.alternative is not None
                or r.retry_from is None or r.step not in siblings
                or r.retry_from not in siblings
                or siblings.index(r.retry_from) > siblings.index(r.step))


@cache
def _empty_fits() -> frozenset[str]:
    """The taxonomy's actions whose type takes an empty VALUE (its data never changes)."""
    return frozenset(n for n, spec in taxonomy.actions().items() if spec.param.check("") is None)


def _narrowest_first(span: tuple[int, int, int]) -> tuple[int, int]:
    """Spans innermost first (then in edge order), so that nested spans nest."""
    return span[1] - span[0], span[2]


def _spans(siblings: Sequence[str], edges: Sequence[Recovery]) -> list[tuple[int, int, int]]:
    return [(siblings.index(r.retry_from), siblings.index(r.step), k)
            for k, r in enumerate(edges) if r.retry_from is not None]


# ------------------------------------------------------------------ building

@dataclass
class Built:
    """The nodes of a compiled case and the indexes the TaskTree keeps."""

    root: ProgressSequence
    steps: dict[str, behaviour.Behaviour] = field(default_factory=dict)  # step id -> node
    retries: list[RecoveryRetry] = field(default_factory=list)


class Builder:
    """Builds nodes for a validated case; reused by the TaskTree for runtime changes."""

    def __init__(self, registry: Registry, notify: Notify, gate: Gate,
                 repertoire: Repertoire | None = None) -> None:
        self.registry, self.notify, self.gate = registry, notify, gate
        self.repertoire = repertoire if repertoire is not None else default_repertoire()
        self.budget = Budget(self.repertoire.limits)  # one task's, shared by all its wrappers
        self.steps: dict[str, behaviour.Behaviour] = {}
        self.retries: list[RecoveryRetry] = []
        self.wiring = TreeWiring()  # the tree's: every node built joins it
        self._sizes = _sizes_of(self.repertoire)  # (action, depth) -> `_pending`
        self._nest = self.repertoire.limits.nest
        self._by_action = self.repertoire.by_action  # (`for_action`, a call less a step)

    def case(self, case: Case) -> Built:
        root = ProgressSequence(case.id, self.slots(
            [self.subtask(st) for st in case.subtasks], case.subtasks, case.recoveries,
            case_level=True))
        return Built(root, self.steps, self.retries)

    def subtask(self, st: SubTask) -> SubTaskSequence:
        node = SubTaskSequence(st, self.slots([self.leaf(a, st) for a in st.actions],
                                              st.actions, st.recoveries, case_level=False),
                               gate=self.gate)
        self.steps[st.id] = node
        return node

    def leaf(self, action: AtomicAction, st: SubTask) -> behaviour.Behaviour:
        try:
            node = self.registry.create(action, st)
        except KeyError:
            raise CompileError(f"step {action.id}: unknown atomic action '{action.name}'",
                               "use a name from `btcbr actions`",
                               path=f"sub-task {st.id}") from None
        self.steps[action.id] = node
        return self.wiring.join(node)

    def alternative(self, alt: SubTask, case_level: bool) -> behaviour.Behaviour:
        if case_level:
            return self.subtask(alt)
        seq = AlternativeSequence(alt, self.slots(
            [self.leaf(a, alt) for a in alt.actions], alt.actions, alt.recoveries,
            case_level=False))
        self.steps[alt.id] = seq
        return seq

    def slots(self, nodes: list[behaviour.Behaviour], parts: Sequence[SubTask | AtomicAction],
              edges: Sequence[Recovery], case_level: bool) -> list[behaviour.Behaviour]:
        """Wrap sibling nodes (those of `parts`, in order) with their recovery edges
        (alternatives first, then retries); leaves with the default recoveries for the
        failures no edge handles."""
        slot = nodes if case_level else [self.with_defaults(n) for n in nodes]
        if not edges:
            return slot
        ids = [p.id for p in parts]
        for r in edges:
            if r.alternative is not None:
                i = ids.index(r.step)
                slot[i] = Fallback(f"Fallback {r.step} | {r.alternative.id}", slot[i],
                                   self.alternative(r.alternative, case_level), r, self.notify)
        triggers = list(slot)
        los, his = list(range(len(slot))), list(range(len(slot)))  # each slot's span of parts
        spans = _spans(ids, edges)
        if len(spans) > 1:
            spans.sort(key=_narrowest_first)
        for lo, hi, k in spans:
            r = edges[k]
            first, last = los.index(lo), his.index(hi)
            inner = slot[first:last + 1]
            if len(inner) == 1:
                child = inner[0]
            elif case_level:
                child = ProgressSequence(f"{ids[lo]}..{ids[hi]}", inner)
            else:
                child = StepSpan(f"{ids[lo]}..{ids[hi]}", inner)
            retry = RecoveryRetry(retry_name(r), child, r, triggers[hi], self.notify)
            self.retries.append(retry)
            slot[first:last + 1], los[first:last + 1], his[first:last + 1] = [retry], [lo], [hi]
        return slot


    def with_defaults(self, leaf: behaviour.Behaviour, depth: int = 0) -> behaviour.Behaviour:
        """`leaf` in a `DefaultRecovery` with a handler per policy for its action (unless no
        policy fits; built when first needed); the case's edges above it still take its
        failures first."""
        step, st = getattr(leaf, "step", None), getattr(leaf, "subtask", None)
        if step is None or st is None or depth > self._nest:
            return leaf
        policies = self._by_action.get(step.name, ())
        if not policies:
            return leaf
        pending = self._sizes.get((step.name, depth))
        node = DefaultRecovery(leaf, policies, self.handler, (step, st, depth),
                               self._pending(step.name, depth) if pending is None else pending,
                               self.budget, self.notify)
        node.wiring = self.wiring  # (a `Wired` node: `TreeWiring.join` without asking)
        self.wiring.wired.append(node)
        return node

    def handler(self, policy: Policy, step: AtomicAction, st: SubTask,
                depth: int) -> RecoveryHandler:
        """The nodes of `policy` for `step`: its actions as leaves of a sub-task of their own
        ("3.2/replan"), not in the case (a recovery is not part of the solution)."""
        sid = f"{step.id}/{policy.name}"
        actions = tuple(AtomicAction(f"{sid}.{k}", name, value)  # templates filled when it fires
                        for k, (name, value) in enumerate(policy.steps, 1))
        own = SubTask(sid, "Recover", target=st.target, object=st.object, actions=actions)
        leaves = [self.with_defaults(self.wiring.join(self.registry.create(a, own)), depth + 1)
                  for a in actions]
        return RecoveryHandler(sid, policy, leaves, self.repertoire.limits.recovery_step_retries)

    def _pending(self, action: str, depth: int) -> int:
        """How many nodes the handlers of a step of `action` at `depth` build, their own
        default recoveries included (the recursion of `handler`, nothing built)."""
        key = (action, depth)
        if key not in self._sizes:
            self._sizes[key] = sum(1 + sum(self._slot_nodes(name, depth + 1)
                                           for name, _ in policy.steps)
                                   for policy in self.repertoire.for_action(action))
        return self._sizes[key]

    def _slot_nodes(self, action: str, depth: int) -> int:
        """The nodes of one step of `action` at `depth`: its leaf, and its `DefaultRecovery`
        and handlers if `with_defaults` gives it one."""
        if depth > self.repertoire.limits.nest or not self.repertoire.for_action(action):
            return 1
        return 2 + self._pending(action, depth)


#: id(repertoire) -> (the repertoire, its `Builder._pending` counts): counted once per
#: repertoire and process, as its data never changes (the repertoire is kept, so that its id
#: stays its own; hashing one would cost more than counting)
_SIZES: dict[int, tuple[Repertoire, dict[tuple[str, int], int]]] = {}


def _sizes_of(repertoire: Repertoire) -> dict[tuple[str, int], int]:
    entry = _SIZES.get(id(repertoire))
    if entry is None or entry[0] is not repertoire:
        entry = _SIZES[id(repertoire)] = (repertoire, {})
    return entry[1]


def retry_name(r: Recovery) -> str:
    return f"Retry {r.retry_from}..{r.step} (max {r.max_attempts})"

