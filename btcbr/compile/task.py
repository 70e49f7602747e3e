"""`TaskTree`: a compiled case that runs, reports recoveries and changes safely while it runs.

What the Robot Task Manager and the dashboard hold. It owns the py_trees tree and a *case view*
(the RTDL case the tree now represents), and keeps the two in step under run-time adaptation:

- parameters change through the blackboard (`param_key(step)` in the run's namespace, given as
  `setup(namespace=...)`), never by tree surgery; the next `initialise` of that leaf sees the
  value;
- structural changes (substitute / insert / remove a sub-task, substitute an action) are checked
  and built at once (a bad change raises `CompileError` before anything runs), and applied
  between ticks. A change requested *during* a tick (from an `emit` callback or a listener) is
  queued; while it is queued no sub-task starts (it *holds*), and it is applied right after
  the tick, so it lands at a sub-task boundary.
- progress is kept: finished sub-tasks are never run again (their nodes stay done); a
  substituted or removed *running* sub-task (or action) is preempted — its leaf cancelled — and
  the replacement starts from its first action; a sub-task inserted before the running one runs
  after it (every sub-task that is not done runs, in case order); changing a finished sub-task
  or a succeeded action — also one completing in this very tick — is refused (a failed action
  may be replaced: a retry or a resume runs the new one).
- after a structural change to a finished tree that leaves work undone (e.g. the failed sub-task
  replaced), `status` reads RUNNING and ticking goes on from the first sub-task not done.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any, NamedTuple

import py_trees
from py_trees import behaviour, composites, decorators
from py_trees.common import Status

from btcbr import taxonomy
from btcbr.compile.builder import Builder, Registry, Where, validate
from btcbr.compile.recovery import DefaultRecovery, with_learned
from btcbr.compile.structure import (
    Fallback,
    ProgressSequence,
    RecoveryRetry,
    SubTaskSequence,
    TreeWiring,
    describe,
    is_done,
    wire,
)
from btcbr.core.errors import CompileError
from btcbr.nodes.blackboard import Scope, param_key
from btcbr.nodes.light import FAILURE, INVALID, RUNNING, SUCCESS
from btcbr.recovery import Repertoire
from btcbr.rtdl import edit
from btcbr.rtdl.model import AtomicAction, Case, Recovery, Source, SubTask

_ALWAYS, _LAST, _NEVER = "always", "last", "never"
#: node class -> whether a node of it completes with its child: a selector's or decorator's
#: always, a sequence's (not a ProgressSequence) when the child is its last (found once per
#: class, as `isinstance` of py_trees' abstract classes is a call each time)
_ENDS: dict[type, str] = {}


def _ends(kind: type) -> str:
    if issubclass(kind, composites.Selector | decorators.Decorator):
        ends = _ALWAYS
    elif issubclass(kind, composites.Sequence) and not issubclass(kind, ProgressSequence):
        ends = _LAST
    else:
        ends = _NEVER
    _ENDS[kind] = ends
    return ends


#: the timeouts that mean none (read once: an Enum member is a lookup through its metaclass)
_NO_TIMEOUT = (py_trees.common.Duration.INFINITE, py_trees.common.Duration.INFINITE.value)


class _Tree(py_trees.trees.BehaviourTree):
    """`interrupt()` also halts the tree: running leaves are stopped and cancel their skills
    (py_trees' own interrupt only ends a `tick_tock` loop, leaving the robot moving). With no
    visitor, `tick()` skips py_trees' second walk over the whole tree (it only visits), and
    `setup()` fills the one `wiring` that the tree's `Wired` nodes share."""

    def __init__(self, root: behaviour.Behaviour, wiring: TreeWiring) -> None:
        super().__init__(root)
        self.wiring = wiring

    def setup(self, timeout: float | py_trees.common.Duration = py_trees.common.Duration.INFINITE,
              visitor: py_trees.visitors.VisitorBase | None = None, **kwargs: Any) -> None:
        """Set up every node; with no visitor or timeout, without py_trees' watchdog and its
        generator walk (a generator per level of the tree): `TreeWiring.set_up`."""
        if visitor is not None or timeout not in _NO_TIMEOUT:
            super().setup(timeout, visitor, **kwargs)
            return
        self.wiring.set_up(kwargs)

    def tick(self, pre_tick_handler: Callable[[py_trees.trees.BehaviourTree], None] | None = None,
             post_tick_handler: Callable[[py_trees.trees.BehaviourTree], None] | None = None
             ) -> None:
        if self.visitors:
            super().tick(pre_tick_handler, post_tick_handler)
            return
        if pre_tick_handler is not None:
            pre_tick_handler(self)
        for handler in self.pre_tick_handlers:
            handler(self)
        for _ in self.root.tick():
            pass
        for handler in self.post_tick_handlers:
            handler(self)
        if post_tick_handler is not None:
            post_tick_handler(self)
        self.count += 1

    def interrupt(self) -> None:
        super().interrupt()
        if self.root.status is RUNNING:
            self.root.stop(INVALID)


class Failure(NamedTuple):
    """Why the tree failed: the last failed step, its reason and the detail for people."""

    step: str
    reason: str
    detail: str


class TaskTree:
    """A compiled case: `tree`, `tick()`, `status`, recovery `listeners` and run-time changes."""

    def __init__(self, case: Case, registry: Registry, source: Any = None,
                 recovery: Repertoire | None = None) -> None:
        self.listeners: list[Callable[[Any], None]] = []
        self._case = self._original = case
        self._pending: list[Callable[[], None]] = []
        self._ticking = False
        self._resume = False
        self._setup: dict[str, Any] = {}
        self._params: dict[str, str] = {}
        self._board = Scope()  # the run's part of the blackboard, once setup names it
        self._emit: Callable[[Any], None] = _ignore
        self._finishing: set[int] = set()  # id() of nodes completing in this tick
        self._registry = registry
        validate(case, registry, Where(source, case.id))
        self._builder = Builder(registry, self._notify, self._gate, recovery)
        built = self._builder.case(case)
        self._steps = built.steps
        self._retries = built.retries
        self._builder.steps = {}
        self.tree = _Tree(built.root, self._builder.wiring)

    # -- running ----------------------------------------------------------------------------
    def setup(self, **kwargs: Any) -> None:
        """Wire the leaves (`robot=`, `dialogue=`, `emit=`, `namespace=` of the run's blackboard,
        whose `Scope` they share); nodes added later get the same."""
        if "namespace" in kwargs:
            self._board = Scope(kwargs["namespace"])
            kwargs = {**kwargs, "board": self._board}  # one Scope for all the run's leaves
        if "emit" in kwargs:
            self._emit = kwargs["emit"]
            kwargs = {**kwargs, "emit": self._on_result}
        self._setup.update(kwargs)
        self.tree.setup(**kwargs)
        for step_id, value in self._params.items():  # set before setup named the namespace
            self._board.set(param_key(step_id), value)

    def _on_result(self, result: Any) -> None:
        """Note what finishes in this tick before the manager hears of it: a change it asks
        for now must not touch a sub-task (or action) that is completing."""
        if getattr(result, "status", "") == "SUCCESS":
            node = self._steps.get(result.step_id)
            while node is not None:
                self._finishing.add(id(node))
                parent = node.parent
                if parent is None:
                    break
                ends = _ENDS.get(type(parent))
                if ends is None:
                    ends = _ends(type(parent))
                if ends is _ALWAYS or (ends is _LAST and parent.children
                                       and parent.children[-1] is node):
                    node = parent
                else:
                    break
        self._emit(result)

    def tick(self) -> None:
        self._resume = False
        self._finishing.clear()
        self._apply_pending()
        self._ticking = True
        try:
            self.tree.tick()
        finally:
            self._ticking = False
        self._apply_pending()

    @property
    def root(self) -> ProgressSequence:
        root = self.tree.root
        assert isinstance(root, ProgressSequence)  # the compiler builds it so
        return root

    @property
    def status(self) -> Status:
        status = self.root.status
        if self._resume and status in (SUCCESS, FAILURE):
            return RUNNING
        return status

    @property
    def failure(self) -> Failure | None:
        """The last failure when the tree failed (after retries ran out: the last attempt's)."""
        if self.root.status is not FAILURE:
            return None
        return Failure(*describe(self.root.tip()))

    def _notify(self, event: Any) -> None:
        for listener in list(self.listeners):
            listener(event)

    def _gate(self) -> bool:
        return bool(self._pending)

    def recovering(self, step_id: str) -> bool:
        """Whether a failure of `step_id` that its leaf is reporting now will be recovered by
        the tree's default recovery (a step of a recovery itself: always, its recovery goes on
        or gives up for the step it serves), so the cognitive models need not react to it."""
        node = self._steps.get(step_id)
        if node is None:
            return "/" in step_id  # a recovery's own step: not a step of the case
        parent = node.parent
        return isinstance(parent, DefaultRecovery) and parent.recovers(node)

    # -- the case it represents ---------------------------------------------------------------
    @property
    def case(self) -> Case:
        """The RTDL case the tree now represents (changes and parameters included)."""
        return self._case

    def executed_case(self) -> Case:
        """The case to retain: the case view with every run-time parameter baked into VALUE."""
        def bake(a: AtomicAction) -> AtomicAction:
            value = self._board.get(param_key(a.id))
            return a if value is None or str(value) == a.value else replace(a, value=str(value))

        def bake_st(st: SubTask) -> SubTask:
            return replace(st, actions=tuple(bake(a) for a in st.actions),
                           recoveries=tuple(bake_rec(r) for r in st.recoveries))

        def bake_rec(r: Recovery) -> Recovery:
            return replace(r, alternative=bake_st(r.alternative)) if r.alternative else r

        case = self._case.with_changes(subtasks=tuple(bake_st(st) for st in self._case.subtasks),
                                       recoveries=tuple(bake_rec(r)
                                                        for r in self._case.recoveries))
        case = with_learned(case, self._builder.budget.learned)  # a shut door the house has
        if (case.subtasks, case.recoveries) != (self._original.subtasks,
                                                 self._original.recoveries):
            case = case.with_changes(metadata=replace(case.metadata, source=Source.ADAPTED))
        return case

    def set_features(self, features: Case) -> None:
        """Take the problem features (category, object, state, container, context) of
        `features`; the solution (sub-tasks, edges) stays what the tree runs."""
        self._case = self._case.with_changes(
            category=features.category, object=features.object,
            object_state=features.object_state, container=features.container,
            context=features.context)

    # -- for the dashboard ----------------------------------------------------------------------
    def node_for(self, step_id: str) -> behaviour.Behaviour:
        """The node of a step: a leaf ("3.2"), a sub-task Sequence ("3") or an alternative."""
        return self._steps[step_id]

    @property
    def subtask_nodes(self) -> list[SubTaskSequence]:
        """The case's sub-task nodes in case order (`.subtask`, `.done`, `.started`, `.status`)."""
        return [self._steps[st.id] for st in self._case.subtasks]  # type: ignore[misc]

    def started_subtasks(self) -> set[str]:
        return {n.subtask.id for n in self.subtask_nodes if n.started}

    def current_subtask(self) -> str | None:
        """The running sub-task, else the last one that started, else None."""
        last = None
        for node in self.subtask_nodes:
            if node.status is RUNNING and not node.held:
                return node.subtask.id
            if node.started:
                last = node.subtask.id
        return last

    # -- parameters -----------------------------------------------------------------------------
    def set_parameter(self, step_id: str, value: str) -> None:
        """Change a step's VALUE through the blackboard; its next `initialise` sees it."""
        action = self._find_action(step_id)
        value = str(value)
        problem = _value_problem(action.name, value)
        if problem:
            raise CompileError(f"step {step_id} ({action.name}): {problem}", "give a fitting value",
                               path=f"case {self._case.id}")
        self._params[step_id] = value
        self._board.set(param_key(step_id), value)
        self._case = edit.set_value(self._case, step_id, value)

    # -- structure ------------------------------------------------------------------------------
    # Each change is checked and built at once, the case view and the step index change at once
    # (so a second change in the same tick builds on the first); the tree surgery is queued.

    def substitute_subtask(self, subtask_id: str, new: SubTask) -> None:
        """Replace a sub-task that has not finished; a running one is preempted."""
        old = self._subtask_node(subtask_id)
        self._refuse_done(old, f"sub-task {subtask_id}")
        node, steps = self._build_subtask(new, replacing=subtask_id)
        self._unindex(old)
        self._steps.update(steps)
        self._forget_parameters(old.subtask)
        self._case = edit.substitute_subtask(self._case, subtask_id, new)

        def swap() -> None:
            self._swap(old, node)
            self._rename_edges(subtask_id, new.id)

        self._request(swap)

    def insert_subtask(self, new: SubTask, before: str | None = None,
                       after: str | None = None) -> None:
        """Insert a sub-task before or after another (neither: at the front, so it runs next)."""
        if before is not None and after is not None:
            raise CompileError("insert_subtask takes before= or after=, not both", "give one")
        ref = before if before is not None else after
        ref_node = self._subtask_node(ref) if ref is not None else None
        node, steps = self._build_subtask(new)
        self._steps.update(steps)
        ids = [st.id for st in self._case.subtasks]
        if before is not None:
            after_id = ids[ids.index(before) - 1] if ids.index(before) else None
        else:
            after_id = after
        self._case = edit.insert_subtask(self._case, new, after_id)
        self._request(lambda: self._insert_node(node, ref_node, after=after is not None))

    def remove_subtask(self, subtask_id: str) -> None:
        """Remove a sub-task that has not finished; a running one is preempted."""
        old = self._subtask_node(subtask_id)
        self._refuse_done(old, f"sub-task {subtask_id}")
        self._unindex(old)
        self._forget_parameters(old.subtask)
        ids = [st.id for st in self._case.subtasks]
        self._case = edit.remove_subtask(self._case, subtask_id)
        following = ids[ids.index(subtask_id) + 1] if ids[-1] != subtask_id else subtask_id

        def remove() -> None:
            self._remove_node(old)
            self._rename_edges(subtask_id, following, step=False)

        self._request(remove)

    def substitute_action(self, step_id: str, new_action: AtomicAction) -> None:
        """Replace an atomic action that has not finished; a running one is preempted."""
        self._find_action(step_id)
        old = self._steps[step_id]
        subtask = self._owner(step_id)
        owner = self._steps.get(subtask.id)
        if (isinstance(owner, SubTaskSequence) and owner.done) or old.status is SUCCESS \
                or id(old) in self._finishing:
            raise CompileError(f"step {step_id} has already run", "change a step still to come",
                               path=f"case {self._case.id}")
        if new_action.id != step_id and new_action.id in self._steps:
            raise CompileError(f"step id {new_action.id} is already in the case",
                               "give the new action its own id", path=f"case {self._case.id}")
        st = replace(subtask, actions=tuple(new_action if a.id == step_id else a
                                            for a in subtask.actions))
        self._check(self._case.with_changes(subtasks=(st,), recoveries=()))
        leaf, steps = self._build(lambda: self._builder.leaf(new_action, subtask))
        del self._steps[step_id]
        self._steps.update(steps)
        self._forget_parameters(step_id=step_id)
        self._case = edit.substitute_action(self._case, step_id, new_action)

        def swap() -> None:
            self._swap(old, leaf)
            self._rename_edges(step_id, new_action.id)

        self._request(swap)

    @property
    def pending(self) -> int:
        """Structural changes waiting for the end of the current tick."""
        return len(self._pending)

    # -- internals ------------------------------------------------------------------------------
    def _request(self, apply: Callable[[], None]) -> None:
        self._pending.append(apply)
        if not self._ticking:
            self._apply_pending()

    def _apply_pending(self) -> None:
        if not self._pending:
            return
        pending, self._pending = self._pending, []
        for apply in pending:
            apply()
        self._retries = [n for n in self.root.iterate() if isinstance(n, RecoveryRetry)]
        if self.root.status in (SUCCESS, FAILURE) and not is_done(self.root):
            self._resume = True

    def _check(self, case: Case) -> None:
        validate(case, self._registry, Where(None, self._case.id))

    def _build(self, make: Callable[[], behaviour.Behaviour]
               ) -> tuple[behaviour.Behaviour, dict[str, behaviour.Behaviour]]:
        """Build nodes now (errors before anything runs); their step index goes with them."""
        self._builder.steps = {}
        node = make()
        steps, self._builder.steps = self._builder.steps, {}
        return node, steps

    def _build_subtask(self, new: SubTask, replacing: str | None = None
                       ) -> tuple[behaviour.Behaviour, dict[str, behaviour.Behaviour]]:
        if new.case_ref:
            raise CompileError(f"sub-task {new.id} is a CASEREF", "give its actions inline",
                               path=f"case {self._case.id}")
        taken = set(self._steps) - set(self._ids_under(replacing))
        clash = [i for i in [new.id, *(a.id for a in new.actions)] if i in taken]
        if clash:
            raise CompileError(f"step id {clash[0]} is already in the case",
                               "give the new sub-task its own ids", path=f"case {self._case.id}")
        self._check(self._case.with_changes(subtasks=(new,), recoveries=()))
        return self._build(lambda: self._builder.subtask(new))

    def _ids_under(self, subtask_id: str | None) -> list[str]:
        if subtask_id is None or subtask_id not in self._steps:
            return []
        node = self._steps[subtask_id]
        return [k for k, v in self._steps.items() if any(v is n for n in node.iterate())]

    def _unindex(self, node: behaviour.Behaviour) -> None:
        under = {id(n) for n in node.iterate()}
        for key in [k for k, v in self._steps.items() if id(v) in under]:
            del self._steps[key]

    def _wire(self, node: behaviour.Behaviour) -> None:
        wire(node, self.tree.wiring, self._setup)

    def _forget_parameters(self, subtask: SubTask | None = None, step_id: str = "") -> None:
        """A step that is replaced or removed takes its run-time VALUE with it (a new step of
        the same id starts from its own VALUE, as the edited case says)."""
        ids = [a.id for st in _all_in(subtask) for a in st.actions] if subtask else [step_id]
        for sid in ids:
            if self._params.pop(sid, None) is not None:
                self._board.unset(param_key(sid))

    def _subtask_node(self, subtask_id: str) -> SubTaskSequence:
        if subtask_id not in {st.id for st in self._case.subtasks}:
            raise CompileError(f"no sub-task {subtask_id} in case {self._case.id}",
                               "name one of its sub-tasks", path=f"case {self._case.id}")
        return self._steps[subtask_id]  # type: ignore[return-value]

    def _refuse_done(self, node: SubTaskSequence, what: str) -> None:
        if node.done or id(node) in self._finishing:
            raise CompileError(f"{what} has already run", "change a sub-task still to come",
                               path=f"case {self._case.id}")

    def _find_action(self, step_id: str) -> AtomicAction:
        for st in _all_subtasks(self._case):
            for a in st.actions:
                if a.id == step_id:
                    return a
        raise CompileError(f"no step {step_id} in case {self._case.id}", "name one of its steps",
                           path=f"case {self._case.id}")

    def _owner(self, step_id: str) -> SubTask:
        for st in _all_subtasks(self._case):
            if any(a.id == step_id for a in st.actions):
                return st
        raise KeyError(step_id)

    def _swap(self, old: behaviour.Behaviour, new: behaviour.Behaviour) -> None:
        """Put `new` where `old` is; a running `old` is stopped (its leaf cancels)."""
        if old.status is RUNNING:
            old.stop(INVALID)
        _put_in_place(old, new)
        for retry in self._retries:
            if retry.trigger is old:
                retry.trigger = new
        self._wire(new)

    def _rename_edges(self, old: str, new: str, step: bool = True) -> None:
        """Keep the edges the recovery nodes report in step with the case view."""
        for node in self.root.iterate():
            if isinstance(node, RecoveryRetry | Fallback):
                r = node.recovery
                node.recovery = replace(r, step=new if step and r.step == old else r.step,
                                        retry_from=new if r.retry_from == old else r.retry_from)

    def _slot(self, node: behaviour.Behaviour) -> behaviour.Behaviour:
        """The outermost wrapper that belongs to `node` alone (its Fallback, a one-step Retry)."""
        while isinstance(node.parent, Fallback | decorators.Decorator):
            node = node.parent
        return node

    @staticmethod
    def _container(node: behaviour.Behaviour) -> composites.Composite:
        """The composite `node` is a child of (a slot always has one)."""
        parent = node.parent
        assert isinstance(parent, composites.Composite), node.name
        return parent

    def _insert_node(self, node: behaviour.Behaviour, ref: behaviour.Behaviour | None,
                     after: bool) -> None:
        if ref is None:
            self.root.insert_child(node, 0)
            self._wire(node)
            return
        ref = self._slot(ref)
        container = self._container(ref)
        # leave a retry span when inserting at its edge: the new sub-task is not in the span
        while container is not self.root and isinstance(container, ProgressSequence):
            kids = container.children
            if (kids[-1] is not ref) if after else (kids[0] is not ref):
                break
            ref = self._slot(container)
            container = self._container(ref)
        index = next(i for i, c in enumerate(container.children) if c is ref)
        container.insert_child(node, index + 1 if after else index)
        self._wire(node)

    def _remove_node(self, node: behaviour.Behaviour) -> None:
        slot = self._slot(node)
        container = self._container(slot)
        while container is not self.root and len(container.children) == 1:
            slot = self._slot(container)
            container = self._container(slot)
        if slot.status is RUNNING:
            slot.stop(INVALID)
        container.remove_child(slot)
        self._unindex(slot)  # a Fallback's alternative goes with its step
        in_tree = {id(n) for n in self.root.iterate()}
        for retry in [n for n in self.root.iterate() if isinstance(n, RecoveryRetry)]:
            if id(retry.trigger) not in in_tree:  # its STEP is gone, so is the edge
                self._unwrap(retry)

    def _unwrap(self, retry: RecoveryRetry) -> None:
        """Put a retry's child where the retry is (nothing is stopped: work goes on)."""
        _put_in_place(retry, retry.decorated)


def _put_in_place(old: behaviour.Behaviour, new: behaviour.Behaviour) -> None:
    """Make `new` the child `old` is (a decorator's only child or a composite's, current child
    included); `old` leaves the tree."""
    parent = old.parent
    if isinstance(parent, decorators.Decorator):
        parent.children[0] = parent.decorated = new
    else:
        assert isinstance(parent, composites.Composite)
        index = next(i for i, c in enumerate(parent.children) if c is old)
        parent.children[index] = new
        if parent.current_child is old:
            parent.current_child = new
    new.parent, old.parent = parent, None


def _ignore(result: Any) -> None:
    return None


def _value_problem(name: str, value: str) -> str | None:
    try:
        return taxonomy.action(name).param.check(value)
    except KeyError:
        return None


def _all_in(st: SubTask) -> list[SubTask]:
    """`st` and its alternatives (and theirs)."""
    return [st, *(s for r in st.recoveries if r.alternative for s in _all_in(r.alternative))]


def _all_subtasks(case: Case) -> list[SubTask]:
    out: list[SubTask] = []

    def walk(st: SubTask) -> None:
        out.append(st)
        for r in st.recoveries:
            if r.alternative is not None:
                walk(r.alternative)

    for st in case.subtasks:
        walk(st)
    for r in case.recoveries:
        if r.alternative is not None:
            walk(r.alternative)
    return out
