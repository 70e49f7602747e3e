"""Default recovery in the tree: every step is wrapped in a `DefaultRecovery`.

`DefaultRecovery` is a Selector of (step, handler, handler, …): one `RecoveryHandler` per policy
of the repertoire (`btcbr.recovery`) that can fire for the step's action. The case's own edges
come first: a failure that a retry edge with retries left or an alternative not yet taken will
handle passes up to it (`edge_first`). Otherwise, and once those edges have given up, the node
reads the cause from what the robot
perceived (`diagnose`), picks the first policy that matches with attempts left, fills the
handler's VALUEs in through the blackboard (the same channel run-time parameters use), runs it,
then runs the step again. Budgets of attempts and simulated seconds, per step and per task
(`Budget`, shared by one tree), bound it; when they run out the step fails with the reason
why. The handlers are ordinary nodes, so pictures, exports and the dashboard show them without
special cases; `RecoveryHandler.policy` and `DefaultRecovery.default = True` mark them.

A cause a later step refutes is dropped: when the open-door handler finds the door was open
after all, the step's next failure is not blamed on that door again.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any, TypeVar

from py_trees import behaviour
from py_trees.common import Status

from btcbr import taxonomy
from btcbr.compile.events import DefaultRecover, GaveUp
from btcbr.compile.structure import (
    Fallback,
    Leaf,
    RecoveryRetry,
    descends_from,
    describe,
    reason_matches,
    wire,
)
from btcbr.nodes import light
from btcbr.nodes.blackboard import Scope, param_key
from btcbr.nodes.light import FAILURE, INVALID, RUNNING, SUCCESS
from btcbr.recovery import Limits, Policy, fill
from btcbr.rtdl.model import AtomicAction, Case, SubTask

Notify = Callable[[Any], None]
B = TypeVar("B", bound=behaviour.Behaviour)

#: Failure reasons whose cause is the thing in the way (named by the planner's map or the
#: clearance sensor), and reasons that are their own cause.
_IN_THE_WAY = ("no_path", "path_blocked", "door_closed", "blocked")
_CAUSE_OF = {"out_of_reach": "reach", "slipped": "slip", "not_holding": "slip",
             "nothing_in_reach": "slip", "person_absent": "absent", "not_visible": "unseen",
             "not_heard": "unheard"}


@dataclass(frozen=True)
class Learned:
    """Steps a `learn` policy ran before `step` that the house will need again."""

    step: str
    steps: tuple[tuple[str, str], ...]  # (atomic action, VALUE)


@dataclass
class Budget:
    """What one task has spent on default recovery (shared by every wrapper of its tree), and
    what it learned."""

    limits: Limits
    attempts: int = 0
    seconds: float = 0.0
    learned: list[Learned] = field(default_factory=list)


@dataclass(frozen=True)
class Cause:
    kind: str  # see btcbr.recovery.CAUSES
    subject: str = ""  # the door, person or obstacle the world names


_UNKNOWN = Cause("unknown")


def diagnose(leaf: behaviour.Behaviour, knowledge: Mapping[str, Mapping[str, Any]]) -> Cause:
    """The cause of `leaf`'s failure from what the robot perceived: the thing its planner or
    clearance sensor named (a `door` or `blocker` in the skill's result), looked up in the
    knowledge base; a failure that names nothing is `unknown`, never a guess."""
    reason = getattr(leaf, "reason", "")
    result = getattr(leaf, "result", None) or {}
    door = str(result.get("door") or "")
    if reason not in _IN_THE_WAY and knowledge.get(door, {}).get("kind") == "door":
        return Cause("door", door)  # e.g. a look into a room that this shut door closes off
    if reason in _IN_THE_WAY:
        named = str(result.get("blocker") or (result.get("door") if reason != "blocked"
                                              else "") or "")
        if not named:
            return Cause("unknown")
        kind = knowledge.get(named, {}).get("kind")
        if kind == "door":
            return Cause("door", named)
        if kind == "person":
            return Cause("person", named)
        return Cause("obstacle", named)
    return Cause(_CAUSE_OF.get(reason, "unknown"))


def bindings(leaf: behaviour.Behaviour, cause: Cause,
             knowledge: Mapping[str, Mapping[str, Any]]) -> dict[str, str]:
    """The template names of a handler's VALUEs for a failure of `leaf`."""
    step, st = getattr(leaf, "step", None), getattr(leaf, "subtask", None)
    result = getattr(leaf, "result", None) or {}
    value = str(getattr(leaf, "value", "") or "")
    try:
        param = taxonomy.action(step.name).param if step is not None else None
    except KeyError:
        param = None
    target = str(result.get("target") or result.get("door") or "")
    if not target:
        target = value if param in (taxonomy.ParamType.PLACE, taxonomy.ParamType.OBJECT) else (
            st.target if st is not None else "")
    obj = st.object if st is not None else ""
    world_obj = _world_name(obj, leaf, knowledge)
    info = knowledge.get(world_obj, {})
    place = str(info.get("on") or info.get("room") or "") if info.get("kind") == "object" \
        else ""
    person = str(result.get("person") or "")
    if not person and st is not None:
        person = next((n for n in (st.object, st.target)
                       if knowledge.get(n, {}).get("kind") == "person"), "")
    door = cause.subject if cause.kind == "door" else str(result.get("door") or "")
    return {"target": target, "object": obj, "person": person, "door": door,
            "blocker": cause.subject, "place": place or (st.target if st is not None else "")}


def _world_name(name: str, leaf: behaviour.Behaviour,
                knowledge: Mapping[str, Mapping[str, Any]]) -> str:
    resolve = getattr(leaf, "resolve", None)
    found = resolve(name) if callable(resolve) else name
    if found in knowledge:
        return found
    return next((n for n, i in knowledge.items() if i.get("type") == name), name)


class RecoveryHandler(light.Sequence):
    """The steps of one policy for one step (a memory Sequence); `policy` says which. A step of
    it that fails for no cause in the world is tried again in place, at most `retries` times
    (a recovery's own steps meet the same transient faults); one stopped by something the
    robot perceived (a wall behind it, a shut door) is not: the same move meets the same wall.
    Then the recovery counts as failed — unless the step is one of the policy's `best_effort`
    ones (a move for a better view, backing off after a pull): it is skipped, the rest run."""

    def __init__(self, name: str, policy: Policy, children: list[behaviour.Behaviour],
                 retries: int = 0) -> None:
        super().__init__(name, True, children)
        self.policy = policy
        self.default = True
        self.retries = retries
        self.retried: dict[int, int] = {}  # child index -> in-place retries so far

    def tick(self):  # noqa: ANN201 - py_trees generator protocol
        if self.status is not RUNNING:
            self.retried = {}
        yield from super().tick()
        failed = self.current_child
        if self.status is not FAILURE or failed is None:
            return
        leaf = failed.tip() or failed
        index = self.children.index(failed)
        if self.retried.get(index, 0) < self.retries and not diagnose(leaf, {}).subject:
            self.retried[index] = self.retried.get(index, 0) + 1
            failed.stop(INVALID)
            self.status = RUNNING  # resumes at the failed step (a memory Sequence)
        elif self.skips(failed):
            self.status = self._skip(failed, index)

    def skips(self, child: behaviour.Behaviour) -> bool:
        """Whether this step of the policy is skipped when it cannot be done (best effort)."""
        return _action_of(child) in self.policy.best_effort

    def _skip(self, failed: behaviour.Behaviour, index: int) -> Status:
        """Go on after `failed` (a best-effort step, child `index`): RUNNING at the next step,
        or SUCCESS. A way that could not be planned is not driven: the Navigation after an
        InvokePathPlanner goes with it."""
        if _action_of(failed) == "InvokePathPlanner" and index + 1 < len(self.children) and \
                _action_of(self.children[index + 1]) == "Navigation":
            index += 1
        if index + 1 == len(self.children):
            self.stop(SUCCESS)
            return SUCCESS
        failed.stop(INVALID)  # keeps its trace record; the next tick starts the next one
        self.current_child = self.children[index + 1]
        return RUNNING

    def leaves(self) -> list[Leaf]:
        """The handler's own action leaves, in order (not those of nested recoveries)."""
        out: list[Leaf] = []
        for child in self.children:
            while isinstance(child, DefaultRecovery):
                child = child.children[0]
            assert isinstance(child, Leaf), child.name  # a policy's steps are atomic actions
            out.append(child)
        return out


def _action_of(node: behaviour.Behaviour) -> str:
    """The atomic action a policy step runs (under the default recoveries it may carry)."""
    while isinstance(node, DefaultRecovery):
        node = node.children[0]
    return getattr(getattr(node, "step", None), "name", "")


class DefaultRecovery(light.Wired, light.Selector):
    """A step with the default recoveries that can fire for it: (step, handler …).

    The handlers are built when first needed — the step's first failure, or a picture, export
    or count of the tree (`expand`, `expand_defaults`): most steps never fail, and building
    every handler of every step was most of what compiling a case cost. `policies` says from
    the start which handlers there are; `pending` how many nodes they will add; `build(policy,
    *made_for)` builds one (the builder's `handler`, and the step, sub-task and depth it was
    wrapped for)."""

    default = True
    # an activation's state, set anew when one starts (`_reset`); before the first, these
    used: dict[str, int] = {}  # policy name -> times run in this activation
    attempts = 0
    spent = 0.0
    refuted: frozenset[Cause] = frozenset()  # causes a handler found were not the cause
    running: RecoveryHandler | None = None
    started_at = 0.0
    failure: tuple[str, str, str] | None = None
    cause = _UNKNOWN

    def __init__(self, step: behaviour.Behaviour, policies: tuple[Policy, ...],
                 build: Callable[..., RecoveryHandler], made_for: tuple[Any, ...], pending: int,
                 budget: Budget, notify: Notify) -> None:
        super().__init__(f"Recover {step.name.split(' ', 1)[0]}", True, (step,))
        self.budget = budget
        self.notify = notify
        self.policies = policies
        self._build: Callable[..., RecoveryHandler] | None = build
        self._made_for = made_for
        self.pending = pending

    @property
    def step_node(self) -> behaviour.Behaviour:
        return self.children[0]

    @property
    def handlers(self) -> list[RecoveryHandler]:
        self.expand()
        return [h for h in self.children[1:] if isinstance(h, RecoveryHandler)]

    def expand(self) -> None:
        """Build the handlers (once), wired as this node is (`wiring`, which the handlers'
        `Wired` nodes share; any other node with a setup of its own is set up with what this
        node's setup gave)."""
        if self._build is None:
            return
        build, self._build, self.pending = self._build, None, 0
        for policy in self.policies:
            handler = build(policy, *self._made_for)
            self.add_child(handler)
            wire(handler, self.wiring)

    @property
    def robot(self) -> Any:
        return self.wiring.robot

    @property
    def board(self) -> Scope:
        """Where the handlers' VALUEs go: the run's part of the blackboard (the default
        namespace until setup names one)."""
        return self.wiring.board

    def _reset(self) -> None:
        self.used = {}
        self.attempts = 0
        self.spent = 0.0
        self.refuted = frozenset()
        self.running = None
        self.started_at = 0.0
        self.failure = None
        self.cause = _UNKNOWN

    def _now(self) -> float:
        return float(getattr(self.robot, "time", 0.0) or 0.0)

    def tick(self):  # noqa: ANN201 - py_trees generator protocol
        if self.status is not RUNNING:
            self._reset()
            self.current_child = self.children[0]  # (`step_node`, a call less a tick)
            self.initialise()
        while True:  # bounded: every pass either returns or spends one attempt
            node = self.running or self.children[0]
            self.current_child = node
            yield from node.tick()
            if node.status is RUNNING:
                self.status = RUNNING
                yield self
                return
            if node is self.running:  # a handler ended: the step again, or the next policy
                self._spend()
                self.running = None
                if node.status is SUCCESS:
                    self._note_refuted(node)
                    self._learn(node)
                    self.step_node.stop(INVALID)
                    continue
                started = self._recover("its recovery failed")
            elif node.status is SUCCESS:
                self.stop(SUCCESS)
                yield self
                return
            else:
                started = self._recover("")
            if not started:
                yield self
                return

    def _recover(self, why: str) -> bool:
        """The step failed (or its recovery did): start the next fitting handler (True), or
        fail with the step's failure and say why (False)."""
        if not why or self.failure is None:
            leaf = self.step_node.tip() or self.step_node
            self.failure = describe(leaf)
            knowledge = self.robot.knowledge() if self.robot is not None else {}
            self.cause = diagnose(leaf, knowledge)
            if self.cause in self.refuted:
                self.cause = Cause("unknown")
            self._bind = bindings(leaf, self.cause, knowledge)
        step_id, reason, detail = self.failure
        if not why and self.edge_first(reason):
            self._give_up(None)
            return False
        handler, out_of = self._choose(reason, self.cause)
        if handler is None:
            tried = ", ".join(f"{n} x{k}" for n, k in self.used.items())
            if out_of:
                self._give_up(f"default recovery gave up after {out_of}"
                              + (f" ({tried})" if tried else ""))
            else:
                self._give_up(f"default recovery gave up ({tried}; {why or 'no policy left'})"
                              if tried else None)
            return False
        policy = handler.policy
        self.used[policy.name] = self.used.get(policy.name, 0) + 1
        self.attempts += 1
        self.budget.attempts += 1
        self._values = policy.values(self._bind)
        shobject = fill(policy.object, self._bind) if policy.object else ""
        for step_leaf, value in zip(handler.leaves(), self._values, strict=True):
            self.board.set(param_key(step_leaf.step.id), value)
            if shobject:  # the thing it deals with, known only now (the box in the way)
                step_leaf.subtask = replace(step_leaf.subtask, object=shobject)
        self.notify(DefaultRecover(step_id, policy.name, self.cause.kind, self.cause.subject,
                                   self.used[policy.name], policy.attempts, reason, detail))
        handler.stop(INVALID)
        self.running = handler
        self.started_at = self._now()
        return True

    def _choose(self, reason: str, cause: Cause) -> tuple[RecoveryHandler | None, str]:
        """The handler to run for this failure, or None and which budget ran out ('')."""
        limits = self.budget.limits
        out_of = ""
        if self.attempts >= limits.step_attempts:
            out_of = f"{self.attempts} recoveries of this step"
        elif self.budget.attempts >= limits.task_attempts:
            out_of = f"{self.budget.attempts} recoveries in this task"
        elif self.spent >= limits.step_seconds:
            out_of = f"{self.spent:.0f} s recovering this step"
        elif self.budget.seconds >= limits.task_seconds:
            out_of = f"{self.budget.seconds:.0f} s recovering in this task"
        if out_of:
            return None, out_of
        action = getattr(getattr(self.step_node, "step", None), "name", "")
        return next((h for h in self.handlers if h.policy.matches(action, reason, cause.kind)
                     and self.used.get(h.policy.name, 0) < h.policy.attempts), None), ""

    def recovers(self, leaf: behaviour.Behaviour) -> bool:
        """Whether the failure `leaf` (the step) just reported will be recovered here, so the
        cognitive models need not react to it (asked while the leaf reports, before this node
        ticks on)."""
        reason = getattr(leaf, "reason", "")
        if leaf is not self.step_node or self.edge_first(reason):
            return False
        knowledge = self.robot.knowledge() if self.robot is not None else {}
        cause = diagnose(leaf, knowledge)
        if cause in self.refuted:
            cause = Cause("unknown")
        return self._choose(reason, cause)[0] is not None

    def edge_first(self, reason: str) -> bool:
        """Whether an edge of the case takes this failure first: a retry edge of this step (or
        of its sub-task) with a retry left, or an alternative not taken yet. Once the case's
        own edges have given up, the defaults still apply."""
        child: behaviour.Behaviour = self
        node = self.parent
        while node is not None:
            if isinstance(node, RecoveryRetry):
                if (descends_from(self, node.trigger) and reason_matches(node.recovery.reason,
                                                                         reason)
                        and node.failures + 1 < node.num_failures):
                    return True
            elif isinstance(node, Fallback):
                if child is node.children[0] and reason_matches(node.recovery.reason, reason):
                    return True
            child, node = node, node.parent
        return False

    def _spend(self) -> None:
        seconds = max(0.0, self._now() - self.started_at)
        self.spent += seconds
        self.budget.seconds += seconds

    def _give_up(self, why: str | None) -> None:
        """Fail with the step's own failure (its leaf stays the tip) and say why, if a
        recovery was tried."""
        self.running = None
        self.current_child = self.step_node
        self.stop(FAILURE)
        self.current_child = self.step_node
        if why and self.failure is not None:
            self.feedback_message = why
            self.notify(GaveUp(self.failure[0], self.failure[1], why))

    def _learn(self, handler: RecoveryHandler) -> None:
        """A `learn` policy removed a standing cause (a shut door, not refuted): keep it."""
        if handler.policy.learn and self.cause.kind == "door" and self.cause not in \
                self.refuted and self.failure is not None:
            steps = tuple(zip((n for n, _ in handler.policy.steps), self._values, strict=True))
            item = Learned(self.failure[0], steps)
            if item not in self.budget.learned:
                self.budget.learned.append(item)

    def _note_refuted(self, handler: RecoveryHandler) -> None:
        """A door blamed and then found open: do not blame it again for this step."""
        for leaf in handler.leaves():
            result = getattr(leaf, "result", None) or {}
            if result.get("was_open") and self.cause.kind == "door":
                self.refuted |= {self.cause}



def expand_defaults(root: B) -> B:
    """Every default recovery under `root` with its handlers built (theirs too), for whoever
    shows, exports or walks the whole tree; returns `root`."""
    if isinstance(root, DefaultRecovery):
        root.expand()
    for child in root.children:
        expand_defaults(child)
    return root


def tree_size(root: behaviour.Behaviour) -> int:
    """How many nodes the tree under `root` has, handlers not built yet included."""
    return sum(1 + (n.pending if isinstance(n, DefaultRecovery) else 0) for n in root.iterate())


def with_learned(case: Case, learned: list[Learned]) -> Case:
    """`case` with each learned run of steps before the step that needed it (renumbered
    st.1, st.2 …, the sub-task's edges moved along). Only the case's own sub-tasks learn."""
    before: dict[str, list[Learned]] = {}
    for item in learned:
        before.setdefault(item.step, []).append(item)

    def learn(st: SubTask) -> SubTask:
        if not any(a.id in before for a in st.actions):
            return st
        actions: list[AtomicAction] = []
        for a in st.actions:
            for item in before.get(a.id, []):
                actions += [AtomicAction("", name, value) for name, value in item.steps]
            actions.append(a)
        ids = {a.id: f"{st.id}.{k}" for k, a in enumerate(actions, 1) if a.id}
        edges = tuple(replace(e, step=ids.get(e.step, e.step),
                              retry_from=ids.get(e.retry_from or "", e.retry_from))
                      for e in st.recoveries)
        return replace(st, recoveries=edges, actions=tuple(
            replace(a, id=f"{st.id}.{k}") for k, a in enumerate(actions, 1)))

    if not learned:
        return case
    return case.with_changes(subtasks=tuple(learn(st) for st in case.subtasks))
