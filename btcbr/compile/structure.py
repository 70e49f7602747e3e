"""The composite and decorator nodes a compiled case is made of (py_trees 2.6 subclasses).

Why subclasses and not plain py_trees nodes:

- `SubTaskSequence` remembers that its sub-task is *done*: ticked again it returns SUCCESS at once
  without touching its leaves, so a parent that restarts (py_trees restarts a memory Sequence at
  child 0 after `replace_subtree`/`prune_subtree` on its running child) never re-runs finished
  work. It also *holds* (RUNNING, nothing started) while structural changes are queued, so a
  change decided in the middle of a tick lands before the next sub-task begins.
- `ProgressSequence` (the case root and case-level retry spans) resumes its running child and
  otherwise runs the first child that is not done, instead of py_trees' positional memory; a
  sub-task inserted before the running one is therefore not skipped.
- `RecoveryRetry` is `decorators.Retry` that fires only for failures of the edge's step (and
  reason), records attempts and notifies listeners. py_trees' `num_failures` counts *all*
  failures including the first, so `num_failures = MAXATTEMPTS + 1`: MAXATTEMPTS is the number
  of re-runs after the first failure (RTDL: "at most MAXATTEMPTS more times").
- `Fallback` is a memory Selector of exactly (primary, alternative) that falls back only when
  the primary's failure matches the edge's reason, and says so to the listeners.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, Protocol, TypeVar, runtime_checkable

from py_trees import behaviour, composites, decorators
from py_trees.common import Status

from btcbr.compile.events import Alternative, Recover
from btcbr.nodes import light
from btcbr.nodes.light import FAILURE, INVALID, RUNNING, SUCCESS
from btcbr.rtdl.model import AtomicAction, Recovery, SubTask

Notify = Callable[[Any], None]
Gate = Callable[[], bool]
B = TypeVar("B", bound=behaviour.Behaviour)


@runtime_checkable
class Leaf(Protocol):
    """A compiled step: what the action registry builds for one atomic action of a sub-task
    (`btcbr.nodes.base.ActionNode`, or a test's stand-in)."""

    step: AtomicAction
    subtask: SubTask


def _never() -> bool:
    return False


def _drop(event: Any) -> None:
    return None


def describe(leaf: behaviour.Behaviour | None) -> tuple[str, str, str]:
    """(step id, reason, detail) of a failed leaf (`node.tip()` after a FAILURE)."""
    step = getattr(getattr(leaf, "step", None), "id", None) or (leaf.name if leaf else "")
    reason = getattr(leaf, "reason", "") or "failed"
    detail = getattr(leaf, "detail", "") or (leaf.feedback_message if leaf else "")
    return step, reason, detail


def nodes(root: behaviour.Behaviour) -> list[behaviour.Behaviour]:
    """`root.iterate()` as a list (each node after its children, in order), without a
    generator per level: the nodes in pre-order with the children taken last to first, then
    reversed."""
    out: list[behaviour.Behaviour] = []
    stack = [root]
    while stack:
        node = stack.pop()
        out.append(node)
        stack += node.children
    out.reverse()
    return out


_NOTHING_TO_SET_UP = behaviour.Behaviour.setup
_WIRED = light.Wired.setup


def wire(root: behaviour.Behaviour, wiring: light.Wiring,
         kwargs: Mapping[str, Any] | None = None) -> None:
    """Set up the nodes under `root` as py_trees' setup does (each node's `setup(**kwargs)`,
    children first), the cheap way: a `Wired` node not yet wired shares `wiring` (which has
    taken the arguments), one wired on its own takes them too, and a node whose setup is
    py_trees' own (it does nothing) is skipped. `kwargs`: what the setup gives (None: what
    `wiring` was given, and nodes of other kinds are set up only if it was given anything)."""
    given = wiring.given if kwargs is None else kwargs
    others: list[behaviour.Behaviour] = []  # in `nodes` order: pre-order, children last
    # to first, then reversed
    stack = [root]
    while stack:
        node = stack.pop()
        stack += node.children
        setup = type(node).setup
        # a Wired node's own setup, not one changed in place (asked of the node, as its
        # `__dict__` would make it one)
        if (setup is _WIRED and isinstance(node, light.Wired)
                and getattr(node.setup, "__func__", None) is _WIRED):
            had = node.wiring
            if had is light.UNWIRED:
                node.wiring = wiring
            elif had is not wiring:
                others.append(node)
        elif setup is not _NOTHING_TO_SET_UP:
            others.append(node)
    for node in reversed(others):
        if isinstance(node, light.Wired) and getattr(node.setup, "__func__", None) is _WIRED:
            node.wire(given)
        elif given or kwargs is not None:
            node.setup(**given)


class TreeWiring(light.Wiring):
    """A compiled tree's `Wiring`, and the nodes the compiler built into the tree that have a
    setup, in the order built (children before their parents), so that the tree's setup
    reaches them without a walk over the tree: the `Wired` ones (`wired`), which share this
    wiring from the start, and those of other kinds (`others`)."""

    def __init__(self) -> None:
        super().__init__()
        self.wired: list[light.Wired] = []
        self.others: list[behaviour.Behaviour] = []

    def join(self, node: B) -> B:
        """`node`, built into the tree, one of `wired` (sharing this wiring) or `others` if it
        has a setup."""
        setup = type(node).setup
        if setup is _WIRED and isinstance(node, light.Wired):
            node.wiring = self
            self.wired.append(node)
        elif setup is not _NOTHING_TO_SET_UP:
            self.others.append(node)
        return node

    def set_up(self, kwargs: Mapping[str, Any]) -> None:
        """py_trees' setup of every node that has one (its `setup(**kwargs)`), the cheap way:
        a `Wired` one that shares this wiring has what it needs once this has taken `kwargs`
        (the `Wired` ones first, then the others)."""
        self.take(kwargs)
        for node in self.wired:
            if getattr(node.setup, "__func__", None) is not _WIRED:  # changed in place
                node.setup(**kwargs)
            elif node.wiring is not self:  # wired on its own since
                node.wire(kwargs)
        for other in self.others:
            other.setup(**kwargs)


def reason_matches(wanted: str | None, reason: str) -> bool:
    """An edge without REASON fires on any failure; with one, on those reasons ("a|b")."""
    return not wanted or reason in wanted.split("|")


def is_done(node: behaviour.Behaviour) -> bool:
    """Whether every sub-task under `node` has finished (a Fallback: either branch)."""
    if isinstance(node, SubTaskSequence):
        return node.done
    if isinstance(node, composites.Selector):
        return any(is_done(c) for c in node.children)
    if isinstance(node, ProgressSequence | decorators.Decorator):
        return bool(node.children) and all(is_done(c) for c in node.children)
    return False


def is_held(node: behaviour.Behaviour | None) -> bool:
    """Whether `node` is RUNNING only because a sub-task under it holds (has not started)."""
    if node is None:
        return False
    if isinstance(node, SubTaskSequence):
        return node.held
    if isinstance(node, decorators.Decorator):
        return is_held(node.decorated)
    if isinstance(node, ProgressSequence | Fallback):
        return is_held(node.current_child)
    return False


def reset_progress(node: behaviour.Behaviour) -> None:
    """Forget that the sub-tasks under `node` are done (a case-level retry runs them again)."""
    for n in node.iterate():
        if isinstance(n, SubTaskSequence):
            n.done = False
            n.held = False


def descends_from(node: behaviour.Behaviour | None, ancestor: behaviour.Behaviour) -> bool:
    while node is not None:
        if node is ancestor:
            return True
        node = node.parent
    return False


class SubTaskSequence(light.Sequence):
    """One RTDL sub-task: a memory Sequence of its action slots that stays done once done."""

    def __init__(self, subtask: SubTask, children: list[behaviour.Behaviour],
                 gate: Gate = _never) -> None:
        super().__init__(f"{subtask.id} {subtask.name}", True, children)
        self.subtask = subtask
        self.done = False
        self.held = False
        self.gate = gate

    @property
    def started(self) -> bool:
        """Done, running or failed: anything but not-yet-begun (a held sub-task has not)."""
        return self.done or (self.status is not INVALID and not self.held)

    def tick(self):  # noqa: ANN201 - py_trees generator protocol
        if self.done:
            self.status = SUCCESS
            yield self
            return
        if self.status is not RUNNING or self.held:
            if self.gate():
                self.held = True
                self.status = RUNNING
                yield self
                return
            if self.held:
                self.held = False
                self.status = INVALID
        yield from super().tick()
        if self.status is SUCCESS:
            self.done = True


class AlternativeSequence(light.Sequence):
    """A step-level alternative's actions in order; `subtask` names it in Fallback's events."""

    def __init__(self, subtask: SubTask, children: list[behaviour.Behaviour]) -> None:
        super().__init__(f"{subtask.id} {subtask.name}", True, children)
        self.subtask = subtask


class StepSpan(light.Sequence):
    """The steps RETRYFROM..STEP of a step-level retry edge: a memory Sequence."""

    def __init__(self, name: str, children: list[behaviour.Behaviour]) -> None:
        super().__init__(name, True, children)


class ProgressSequence(light.Sequence):
    """A memory Sequence over sub-task slots driven by their done flags, not by position."""

    def __init__(self, name: str, children: list[behaviour.Behaviour] | None = None) -> None:
        super().__init__(name, True, children or ())

    def _next(self, ticked: list[behaviour.Behaviour]) -> behaviour.Behaviour | None:
        current = self.current_child
        if (current is not None and current.status is RUNNING and current not in ticked
                and not is_held(current) and any(c is current for c in self.children)):
            return current
        for child in self.children:
            if not is_done(child) and not any(c is child for c in ticked):
                return child
        return None

    def tick(self):  # noqa: ANN201 - py_trees generator protocol
        if self.status is not RUNNING:
            self.initialise()
        ticked: list[behaviour.Behaviour] = []
        while (child := self._next(ticked)) is not None:
            ticked.append(child)
            self.current_child = child
            yield from child.tick()
            if child.status is SUCCESS:
                continue
            if child.status is RUNNING:
                self.status = RUNNING
            else:
                self.stop(child.status)
            yield self
            return
        self.stop(SUCCESS)
        yield self


class RecoveryRetry(light.Retry):
    """A retry edge: re-run the span RETRYFROM..STEP when STEP fails, at most MAXATTEMPTS times."""

    def __init__(self, name: str, child: behaviour.Behaviour, recovery: Recovery,
                 trigger: behaviour.Behaviour, notify: Notify = _drop) -> None:
        super().__init__(name=name, child=child, num_failures=recovery.max_attempts + 1)
        self.recovery = recovery
        self.trigger = trigger  # the slot node of STEP; failures below it fire the edge
        self.notify = notify
        self.last_failure: tuple[str, str, str] | None = None

    @property
    def attempts(self) -> int:
        """Re-runs done so far in this activation."""
        return min(self.failures, self.recovery.max_attempts)

    def update(self) -> Status:
        if self.decorated.status is not FAILURE:
            return super().update()
        leaf = self.decorated.tip()
        step, reason, detail = describe(leaf)
        self.last_failure = (step, reason, detail)
        if not (descends_from(leaf, self.trigger)
                and reason_matches(self.recovery.reason, reason)):
            self.feedback_message = f"{step} failed ({reason}): not this edge's step or reason"
            return FAILURE
        self.failures += 1
        if self.failures < self.num_failures:
            reset_progress(self.decorated)
            self.feedback_message = (f"{step} failed ({reason}): back to {self.recovery.retry_from}"
                                     f", retry {self.failures} of {self.recovery.max_attempts}")
            self.notify(Recover(self.recovery.step, self.recovery.retry_from or step,
                                self.failures, self.recovery.max_attempts, reason, detail))
            return RUNNING
        self.feedback_message = (f"{step} failed ({reason}) after "
                                 f"{self.recovery.max_attempts} retries: giving up")
        return FAILURE


class Fallback(light.Selector):
    """An alternative edge: run `alternative` when `primary` fails with a matching reason."""

    def __init__(self, name: str, primary: behaviour.Behaviour, alternative: behaviour.Behaviour,
                 recovery: Recovery, notify: Notify = _drop) -> None:
        super().__init__(name, True, (primary, alternative))
        self.recovery = recovery
        self.notify = notify
        self.fell_back = False

    def tick(self):  # noqa: ANN201 - py_trees generator protocol
        if self.status is not RUNNING:
            self.current_child = self.children[0]
            self.fell_back = False
            self.initialise()
        child = self.current_child
        assert child is not None  # set above, or by the tick that left it RUNNING
        yield from child.tick()
        if child is self.children[0] and child.status is FAILURE:
            step, reason, detail = describe(child.tip())
            if reason_matches(self.recovery.reason, reason):
                alternative = self.children[1]
                self.current_child, self.fell_back = alternative, True
                self.notify(Alternative(self.recovery.step, _alt_id(alternative), reason, detail))
                child = alternative
                yield from child.tick()
        if child.status is RUNNING:
            self.status = RUNNING
        else:
            self.stop(child.status)
            self.current_child = child
        yield self


def _alt_id(node: behaviour.Behaviour) -> str:
    subtask = getattr(node, "subtask", None)
    return subtask.id if subtask is not None else node.name.split(" ", 1)[0]
