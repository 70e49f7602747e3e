"""The Robot Task Manager (paper Fig. 3): the one place where the pipeline's stages meet.

command → parse → retrieve → plan-time adapt → compile → tick against the robot and dialogue →
run-time adapt → verify the goal (btcbr/goals.py) → finish → retain if novel. A tree that
succeeds while its goal does not hold is a FAILURE, and only a run whose goal holds is retained.
When no case is similar enough, the robot asks the user to demonstrate the task as text, stores
it (the case base's teach) and runs it.

A `Run` is a small state machine advanced one tick at a time by `step()`, so `btcbr run` (a
plain loop) and the dashboard (a timer) drive exactly the same code.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

from py_trees.common import Status

from btcbr import goals
from btcbr.casebase import CaseBase, Duplicate, Match, Queued, parse
from btcbr.casebase.command import check_command
from btcbr.casebase.teach import FORMAT_HELP
from btcbr.cognition import Adaptation, CognitiveEngine, Facts, ops
from btcbr.cognition.profiles import as_known
from btcbr.cognition.request import Request
from btcbr.cognition.understand import cancels
from btcbr.compile import Alternative, DefaultRecover, GaveUp, Recover, TaskTree, compile_case
from btcbr.compile.recovery import tree_size
from btcbr.core.errors import BtcbrError, CaseBaseError
from btcbr.core.results import ActionResult
from btcbr.core.robot import Robot, WorldState
from btcbr.core.status import RunState
from btcbr.dialogue import Channel, Question, Utterance
from btcbr.nodes import blackboard as keys
from btcbr.recovery import Repertoire
from btcbr.rtdl.expand import expand
from btcbr.rtdl.model import AtomicAction, Case, Metadata, Source, SubTask
from btcbr.trace import Trace

_RUN_NUMBERS = itertools.count(1)  # blackboard namespaces, unique in the process
CANCELLED = "cancelled by the user"
MAX_TICKS = 6000  # 600 s of simulated time: a household task that takes longer has failed
DEMONSTRATION_ATTEMPTS = 3


@dataclass(frozen=True)
class Outcome:
    status: str  # SUCCESS | FAILURE
    reason: str
    case_id: str | None
    retained: str | None


class Manager:
    """Owns the long-lived parts (case base, robot, rule engine, profiles); starts runs."""

    def __init__(self, casebase: CaseBase, robot: Robot, profiles: Mapping[str, Mapping[str, Any]],
                 engine: CognitiveEngine | None = None, max_ticks: int = MAX_TICKS,
                 recovery: Repertoire | None = None) -> None:
        self.casebase = casebase
        self.robot = robot
        self.profiles = profiles
        self.engine = engine or CognitiveEngine()
        self.max_ticks = max_ticks
        self.recovery = recovery  # the default-recovery repertoire (None: the shipped one)
        self._last: Run | None = None  # its blackboard namespace is dropped when the next starts

    def start(self, command: str, *, user: str, dialogue: Channel,
              trace: Trace | None = None) -> Run:
        check_command(command)  # empty, overlong or control characters: CommandError
        if self._last is not None:
            self._last.blackboard.clear()
        self._last = Run(self, command, user, dialogue, trace or Trace())
        return self._last

    def run(self, command: str, *, user: str, dialogue: Channel,
            trace: Trace | None = None) -> Outcome:
        run = self.start(command, user=user, dialogue=dialogue, trace=trace)
        while run.step():
            pass
        assert run.outcome is not None
        return run.outcome


class Run:
    """One command served from start to finish. `step()` → False once done."""

    def __init__(self, manager: Manager, command: str, user: str, dialogue: Channel,
                 trace: Trace) -> None:
        self.manager, self.command, self.user, self.dialogue, self.trace = (
            manager, command, user, dialogue, trace)
        self.robot = manager.robot
        self.profile = dict(manager.profiles[user])
        self.state = RunState.PLANNING
        self.blackboard = keys.Scope(f"/run/{next(_RUN_NUMBERS)}")  # this run's own state
        self.task: TaskTree | None = None
        self.case: Case | None = None
        self.retrieved: Case | None = None
        self.matches: list[Match] = []
        self.outcome: Outcome | None = None
        self.ticks = 0
        self._asked: dict[str, ops.Ask] = {}  # step id of an inserted ask leaf -> its question
        self._questions: set[str] = set()  # ids of the Ask_user sub-tasks this run inserted
        self._derived: dict[str, str] = {}  # step id -> its VALUE before a run-time parameter
        self._teach_question: Question | None = None
        self._request_question: Question | None = None
        self._teach_attempts = 0
        self._stop_reason: str | None = None
        self._explained = False  # a Say was enacted in this tick (so a Stop needs no words)
        self._ask_serial = 0
        self._detours: dict[str, SubTask | None] = {}  # sub-task changed after a failure ->
        #   what it was before (None: inserted); not the solution unless the world confirms it
        self._after_failure = False  # the records being applied react to a failed step
        self._cancelled = False  # the user called the task off ("never mind") in an answer
        self._last_answer: str | None = None
        self._unclear: str | None = None  # the last answer, when it was asked again
        self._topic: str | None = None  # what the last question asked about
        self._before = self.robot.world_state()  # goal checks compare the end with this
        dialogue.listeners.append(self._on_utterance)
        self._begin()

    # -- helpers ----------------------------------------------------------------------------
    @property
    def t(self) -> float:
        return self.robot.time

    @property
    def compiled(self) -> TaskTree:
        """The running tree (the run is past planning)."""
        assert self.task is not None, "the case is not compiled yet"
        return self.task

    def _on_utterance(self, utterance: Utterance) -> None:
        if utterance.speaker == "user":
            self.trace.add(self.t, "answer", text=utterance.text,
                           question_id=utterance.question_id)
            self._last_answer = utterance.text
            self._cancelled = self._cancelled or cancels(utterance.text)
        elif utterance.question_id is not None:
            self.trace.add(self.t, "ask", question=utterance.text,
                           question_id=utterance.question_id)
        else:
            self.trace.add(self.t, "say", text=utterance.text)

    # -- planning ---------------------------------------------------------------------------
    def _begin(self) -> None:
        self.trace.add(self.t, "command", text=self.command, user=self.user)
        profile = {"id": self.user, **self.profile}
        knowledge = as_known(profile,  # ("user": who commands)
                             as_it_stands(self.robot.knowledge(), self._before))
        self.query = parse(self.command, self.manager.casebase.vocabulary.for_house(knowledge))
        self.facts = Facts(profile=profile,
                           capabilities=self.robot.capabilities(),
                           knowledge=knowledge, query=self.query)
        self.request = Request(self.manager.engine, self.query, self.facts,
                               self.manager.casebase.choose)
        self._settle(None)

    def _settle(self, answer: str | None) -> None:
        """Before retrieval, the models settle what the command leaves open (cognition.request):
        trace their records, put their question, or stop; once settled, reuse the chosen case."""
        step = self.request.advance(answer)
        for record in step.records:
            self._trace_adaptation(record)
            if isinstance(record.change, ops.Say):
                self._enact(record.change)
        if step.stop is not None:
            self._finish("FAILURE", step.stop.reason)
        elif step.done is not None:
            self._finish("SUCCESS", step.done.reason)
        elif step.ask is not None:
            self.state = RunState.ASKING
            self._note_question(step.ask)
            self._request_question = self.dialogue.ask(step.ask.text, kind=step.ask.kind,
                                                       choices=tuple(step.ask.choices))
        else:
            self._retrieved()

    def _take_request_answer(self) -> None:
        assert self._request_question is not None  # asked before this state
        text = self.dialogue.answer(self._request_question)
        if text is not None:
            self._settle(text)
        elif self.dialogue.exhausted:
            self._no_answer("nobody answered the robot's question")

    def _note_question(self, ask: ops.Ask) -> None:
        """The same topic asked again means the answer before it was not understood."""
        again = bool(ask.topic) and ask.topic == self._topic
        self._unclear = self._last_answer if again else None
        self._topic = ask.topic

    def _no_answer(self, reason: str) -> None:
        """No (further) answer comes. If the last one was not understood, say that instead of
        "nobody answered": the user did answer."""
        if self._unclear is not None:
            reason = f"I did not understand '{self._unclear}'"
            self.dialogue.say(f"Sorry, {reason}, so I will stop here.")
        self._finish("FAILURE", reason)

    def _cancel(self) -> None:
        """The user called the task off in an answer: stop politely and learn nothing."""
        if self.task is not None:
            self.compiled.tree.interrupt()
        self.dialogue.say("All right, I will stop here.")
        self._finish("FAILURE", CANCELLED)

    def _retrieved(self) -> None:
        self.query, self.matches, best = self.request.query, self.request.matches, \
            self.request.best
        self.facts = replace(self.facts, query=self.query)
        shown = best or (self.matches[0] if self.matches else None)
        self.trace.add(
            self.t, "retrieve", case=shown.case.id if shown else None,
            distance=round(shown.distance, 4) if shown else None, similar=best is not None,
            query={k: v for k, v in vars(self.query).items() if v and k != "text"},
            top=[{"case": m.case.id, "distance": round(m.distance, 4),
                  "contributions": {f: round(c, 4) for f, c in m.contributions.items()}}
                 for m in self.matches])
        if best is None:
            self._ask_for_demonstration()
            return
        self._plan(best.case)

    def _ask_for_demonstration(self) -> None:
        self._teach_attempts += 1
        self.state = RunState.TEACHING
        self._teach_question = self.dialogue.ask(
            f'I do not know how to "{self.command}". Please show me, {FORMAT_HELP}',
            kind="demonstration")

    def _take_demonstration(self) -> None:
        assert self._teach_question is not None
        text = self.dialogue.answer(self._teach_question)
        if text is None:
            if self.dialogue.exhausted and self._teach_attempts > 1:
                self._finish("FAILURE", "the demonstration could not be understood")
            elif self.dialogue.exhausted:
                self._finish("FAILURE", "no similar case and no demonstration was given")
            return
        try:
            case = self.manager.casebase.teach(self.command, text)
        except CaseBaseError as error:  # the steps were fine; the case base cannot take them
            self._finish("FAILURE", f"the demonstration cannot be stored: {error.what}")
            return
        except BtcbrError as error:
            self.dialogue.say(f"I could not follow that: {error.what}")
            if self._teach_attempts >= DEMONSTRATION_ATTEMPTS:
                self._finish("FAILURE", "the demonstration could not be understood")
            else:
                self._ask_for_demonstration()
            return
        self.trace.add(self.t, "teach", case=case.id, subtasks=case.num_subtasks)
        self._plan(case, taught=True)

    def _plan(self, case: Case, taught: bool = False) -> None:
        """Adapt the case with its CASEREF sub-cases inlined, so whatever retargets the case
        retargets their steps too (bring-book's fetch-book fetches the drink, not the book)."""
        self.retrieved = case
        flat = expand(case, self.manager.casebase.get)
        adapted, records = self.manager.engine.plan(flat, self.query, self.facts)
        for record in records:
            self._trace_adaptation(record)
        stop = next((r.change for r in records if isinstance(r.change, ops.Stop)), None)
        self.trace.add(self.t, "plan", case=adapted.id, subtasks=adapted.num_subtasks,
                       actions=len(adapted.steps()), taught=taught)
        knowledge = self.facts.knowledge
        holds = goals.already(goals.request(self.query, case, adapted, knowledge), knowledge,
                              self.robot.world_state())
        if holds is not None:  # "take the towel to the bathroom" where it hangs: nothing to do
            # (before a refusal: "throw away the can" once in the bin is not "cannot reach")
            refusing = {r.rule for r in records if isinstance(r.change, ops.Stop)}
            for record in records:
                if isinstance(record.change, ops.Say) and record.rule not in refusing:
                    self._enact(record.change)
            self.dialogue.say(holds)
            self._finish("SUCCESS", holds)
            return
        if stop is not None:
            for record in records:
                if isinstance(record.change, ops.Say):
                    self._enact(record.change)
            self._enact(stop)
            self._finish("FAILURE", stop.reason)
            return
        self.case = adapted
        self.task = task = compile_case(adapted, resolve=self.manager.casebase.get,
                                        recovery=self.manager.recovery)
        task.listeners.append(self._on_recovery)
        self._reset_blackboard(adapted)
        task.setup(robot=self.robot, dialogue=self.dialogue, emit=self._on_result,
                   namespace=self.blackboard.namespace)
        self.trace.add(self.t, "compile", case=adapted.id,
                       nodes=tree_size(task.tree.root))
        self.state = RunState.RUNNING
        for record in records:  # what plan time decided that is not part of the case
            if isinstance(record.change, ops.SetLimit | ops.Say | ops.Ask):
                self._enact(record.change)

    def _reset_blackboard(self, case: Case) -> None:
        self.blackboard.clear()
        self.blackboard.set(keys.COMMAND, self.command)
        self.blackboard.set(keys.USER_PROFILE, {"id": self.user, **self.profile})
        if any(name == goals.COVERAGE for name, _ in case.context.constraints):
            self.blackboard.set(keys.COVERAGE_GOAL,
                                goals.coverage_threshold(case.context.constraints))

    # -- running ----------------------------------------------------------------------------
    def step(self) -> bool:
        """Advance by one tick. False once the run is over."""
        if self._cancelled and self.state is not RunState.DONE:
            self._cancel()
        elif self.state is RunState.ASKING:
            self._take_request_answer()
        elif self.state is RunState.TEACHING:
            self._take_demonstration()
        elif self.state is RunState.RUNNING:
            self._explained = False
            self.compiled.tick()
            self.robot.advance()
            self.ticks += 1
            status = self.compiled.status
            if self._cancelled:
                self._cancel()
            elif self._stop_reason is not None:
                self.compiled.tree.interrupt()
                self._finish("FAILURE", self._stop_reason)
            elif status is Status.SUCCESS:
                self._verify()
            elif status is Status.FAILURE:
                self._finish("FAILURE", self._failure_reason())
            elif self.ticks >= self.manager.max_ticks:
                self.compiled.tree.interrupt()
                self._finish("FAILURE", f"not done after {self.ticks} ticks")
        return self.state is not RunState.DONE

    def _verify(self) -> None:
        """The tree succeeded: does the goal hold in the world? Only then is the run a success."""
        assert self.retrieved is not None  # a run that compiled a case retrieved one
        knowledge = self.facts.knowledge
        req = goals.request(self.query, self.retrieved, self.compiled.case, knowledge)
        verdict = goals.verify(req, knowledge, self._before,
                               self.robot.world_state())
        self.trace.add(self.t, "verify", category=req.category, holds=verdict.holds,
                       check=verdict.check, sense=verdict.sense, done=verdict.done,
                       asked=verdict.asked)
        if verdict.holds is False:
            self._finish("FAILURE", verdict.reason)
        else:
            self._finish("SUCCESS", "")

    def _failure_reason(self) -> str:
        """'2.1 FindLocationFromKB failed: unknown_target (no 'bedroom' in this house)': the
        step, its action and what the robot said, not just a reason code."""
        failure = self.compiled.failure
        if not failure:
            return "the task failed"
        step, reason = failure[0], failure[1]
        last = next((r for r in reversed(self.trace.of_kind("action"))
                     if r.get("step") == step and r.get("status") != "SUCCESS"), None)
        if last is None:
            return f"{step} failed: {reason}"
        detail = str(last.get("detail") or "")
        gave_up = next((r["why"] for r in reversed(self.trace.of_kind("recover"))
                        if r.get("step") == step and "why" in r), "")
        gave_up = f"; {gave_up}" if gave_up else ""
        stopped = [r for r in self.trace.of_kind("action")  # what stopped its recovery: the
                   if str(r.get("step", "")).startswith(f"{step}/")  # way there, else the last
                   and r.get("status") != "SUCCESS"]
        stopped.sort(key=lambda r: r.get("name") == "InvokePathPlanner")
        inner = str(stopped[-1].get("detail") or "") if stopped else ""
        inner = f"; in its recovery: {_short(inner)}" if inner and inner not in detail else ""
        detail = f" ({_short(detail)})" if detail else ""
        return f"{step} {last.get('name', '')} failed: {reason}{detail}{gave_up}{inner}"

    def _on_recovery(self, event: Recover | Alternative | DefaultRecover | GaveUp) -> None:
        """A recovery fired: a retry edge (back to an earlier step), an alternative, a default
        recovery (with its diagnosed cause and policy), or default recovery gave up."""
        self.trace.add(self.t, "recover", **vars(event))

    def _shown(self, result: ActionResult) -> str:
        """The step's VALUE as the robot used it: `{target}`/`{object}` filled from its
        sub-task ("Here is the kitchen"), so the log never shows a placeholder."""
        try:
            return self.case_now.subtask(result.subtask_id).spoken(result.value)
        except KeyError:  # a step of an inlined sub-case or a recovery handler
            return result.value

    def _on_result(self, result: ActionResult) -> None:
        """A leaf finished: trace it, then let the cognitive models react at once (the next
        leaf may start in this same tick, so its parameters must be set now)."""
        self.trace.add(self.t, "action", step=result.step_id, name=result.action,
                       value=self._shown(result), subtask=result.subtask_id, status=result.status,
                       reason=result.reason, detail=result.detail,
                       summary=_summary(result.result), result=_plain(result.result))
        self.facts = self.facts.after_result(result)
        if self._cancelled:  # the run ends after this tick: nothing to adapt
            return
        if result.reason == "no_answer" and self._unclear is not None:
            self._stop_reason = f"I did not understand '{self._unclear}'"
            self.dialogue.say(f"Sorry, {self._stop_reason}, so I will stop here.")
            self._explained = True
            return
        engine = self.manager.engine
        asked = self._asked.pop(result.step_id, None)
        if asked is not None and result.status == "SUCCESS":
            question = Question(int(result.result.get("question_id", 0) or 0), asked.text,
                                asked.kind, tuple(asked.choices))
            records = engine.on_answer(self.case_now, question, str(result.result.get("answer")),
                                       self.facts)
        elif result.status == "FAILURE" and self.compiled.recovering(result.step_id):
            records = []  # default recovery takes it: the models see only failures that stand
        else:
            records = engine.on_result(self.case_now, result, self.facts)
        self._after_failure = result.status == "FAILURE"
        for record in records:
            self._apply(record)
        self._after_failure = False

    @property
    def case_now(self) -> Case:
        if self.task is not None:
            return self.task.case
        assert self.case is not None, "no case yet"
        return self.case

    def _trace_adaptation(self, record: Adaptation) -> None:
        self.trace.add(self.t, "adapt", model=record.model, rule=record.rule,
                       change=str(record.change), reason=record.reason)

    def _apply(self, record: Adaptation) -> None:
        """Turn one adaptation into a change of the running tree (through the compiler's API)."""
        self._trace_adaptation(record)
        self._enact(record.change)

    def _enact(self, change: ops.Op) -> None:
        if isinstance(change, ops.SetParameter):
            self._derived.setdefault(change.step_id, _value_of(self.compiled.case, change.step_id))
            self.compiled.set_parameter(change.step_id, change.value)
        elif isinstance(change, ops.SetLimit):
            if change.name == "speed":  # None lifts the limit
                self.blackboard.set(keys.SPEED_LIMIT, change.value)
        elif isinstance(change, ops.Ask):
            self._insert_question(change)
        elif isinstance(change, ops.Say):
            self.dialogue.say(change.text)
            self._explained = True
        elif isinstance(change, ops.Stop):
            if not self._explained:  # the rules usually say why first; if not, say it here
                self.dialogue.say(f"Sorry, I have to stop: {change.reason}.")
            self._stop_reason = change.reason
        elif isinstance(change, ops.Note):
            pass
        else:
            self._apply_structural(change)

    def _apply_structural(self, change: ops.Op) -> None:
        """Apply a case-changing operator: compute the new case, then move the tree to it
        sub-task by sub-task (only sub-tasks not started yet change; case features are kept
        for the executed case)."""
        before = self.compiled.case
        after = ops.apply(before, change)
        old = {st.id: st for st in before.subtasks}
        new = {st.id: st for st in after.subtasks}
        started = self.compiled.started_subtasks()
        started -= {n.subtask.id for n in self.compiled.subtask_nodes  # a failed one runs again:
                    if n.status is Status.FAILURE and not n.done}  # it may change first
        for sid in old:
            if sid not in new and sid not in started:
                self.compiled.remove_subtask(sid)
        previous = None
        for st in after.subtasks:
            if st.id not in old:
                self.compiled.insert_subtask(st, after=previous)
            elif st != old[st.id] and st.id not in started:
                self.compiled.substitute_subtask(st.id, st)
            else:
                previous = st.id
                continue
            if self._after_failure:
                self._detours.setdefault(st.id, old.get(st.id))
            previous = st.id
        self.compiled.set_features(after)

    def _insert_question(self, op: ops.Ask) -> None:
        self._note_question(op)
        self._ask_serial += 1
        self.facts = self.facts.after_ask(op)
        sid = f"q{self._ask_serial}"
        value = op.text + (f" [{'|'.join(op.choices)}]" if op.choices else "")
        action = "GetConfirmationFromUser" if op.kind == "yesno" else "AskUser"
        subtask = SubTask(sid, "Ask_user", target=self.user, object=self.case_now.object,
                          actions=(AtomicAction(f"{sid}.1", action, value),))
        self._asked[f"{sid}.1"] = op
        self._questions.add(sid)
        current = self.compiled.current_subtask()
        if current is None and not self.compiled.started_subtasks():  # asked at plan time
            self.compiled.insert_subtask(subtask, before=self.compiled.case.subtasks[0].id)
        elif self._after_failure and current is not None:  # answered before it runs again
            self.compiled.insert_subtask(subtask, before=current)
        else:
            self.compiled.insert_subtask(subtask, after=current)

    # -- finishing --------------------------------------------------------------------------
    def _finish(self, status: str, reason: str) -> None:
        retained = None
        if status == "SUCCESS" and self.task is not None:
            retained = self._retain()
        self.trace.add(self.t, "done", status=status, reason=reason, ticks=self.ticks)
        self.state = RunState.DONE
        self.outcome = Outcome(status, reason, self.case.id if self.case else None, retained)
        self.dialogue.listeners.remove(self._on_utterance)

    def _solution(self, subtasks: tuple[SubTask, ...]) -> list[SubTask]:
        """The executed sub-tasks without the detours failures caused: a sub-task changed or
        inserted after a failed step goes back to what it was, unless the world at the start
        confirms the diagnosis (a door it opens was closed then). A fault (a path planner that
        failed once, a slip) or a wrong diagnosis is not knowledge for the next run."""
        out = []
        for st in subtasks:
            if st.id not in self._detours:
                out.append(st)
                continue
            was = self._detours[st.id]
            opened = _doors_opened(st) - (_doors_opened(was) if was is not None else set())
            if any(self._before.doors.get(d) == "closed" for d in opened):
                out.append(st)  # the door really was closed: the next run needs it too
            elif was is not None:
                out.append(was)
        return out

    def _retain(self) -> str | None:
        """Keep what this run learned. Two things of a run are not the solution: the questions
        (how it adapted; a later run from this case must not ask them again) and the parameters
        the models set while it ran (grasp type, handover manner: derived again on every run
        from the object and the user). A run that did what its case says counts a use of it."""
        executed = self.compiled.executed_case()
        executed = replace(executed, subtasks=tuple(
            _with_values(st, self._derived) for st in self._solution(executed.subtasks)
            if st.id not in self._questions))
        retrieved = self.retrieved
        if retrieved is not None and _same_solution(
                executed, expand(retrieved, self.manager.casebase.get)):
            executed = retrieved
        else:
            origin = retrieved.id if retrieved is not None else "?"
            executed = replace(executed, id=_new_id(executed, self.manager.casebase),
                               metadata=Metadata(Source.ADAPTED, 0, "",
                                                 f'adapted from {origin} for "{self.command}"'))
        try:
            result = self.manager.casebase.retain(executed)
        except CaseBaseError as error:  # e.g. a read-only case base: the task itself was done
            self.trace.add(self.t, "retain", result="failed", why=error.what)
            return None
        if isinstance(result, Duplicate):
            self.trace.add(self.t, "retain", result="duplicate", case=result.nearest_id,
                           distance=round(result.distance, 4))
            return None
        if isinstance(result, Queued):  # the fleet's server is away: sent when it is back
            self.trace.add(self.t, "retain", result="queued", case=result.case_id)
            return result.case_id
        self.trace.add(self.t, "retain", result="stored", case=result.case_id)
        return result.case_id


def _short(text: str, limit: int = 120) -> str:
    """`text` cut to `limit` characters, an ellipsis ending what was cut."""
    return f"{text[:limit - 3]}…" if len(text) > limit else text


def as_it_stands(knowledge: Mapping[str, Mapping[str, Any]], now: WorldState
                 ) -> Mapping[str, Mapping[str, Any]]:
    """The robot's knowledge base (where it left its things: `Robot.knowledge()`) with what it
    sees now: each door open or shut ("close the door" of four, three of them shut, is the
    open one) and each person in their room (a guest it guided is in the kitchen now)."""
    out: dict[str, Mapping[str, Any]] = {}
    for name, info in knowledge.items():
        kind = info.get("kind")
        holder = str(info.get("held_by") or "")
        if kind == "door" and name in now.doors:
            info = {**info, "open": now.doors[name] == "open"}
        elif kind == "person" and now.rooms.get(name):
            info = {**info, "room": now.rooms[name]}
        elif kind == "object" and now.rooms.get(holder):  # in the hand of someone who moved
            info = {**info, "room": now.rooms[holder]}
        out[name] = info
    return out


def _doors_opened(st: SubTask) -> set[str]:
    return {a.value or st.target for a in st.actions if a.name == "OpenDoor"}


def _value_of(case: Case, step_id: str) -> str:
    return next((a.value for _, a in case.steps() if a.id == step_id), "")


def _with_values(st: SubTask, values: Mapping[str, str]) -> SubTask:
    """`st` with the VALUE of the steps named in `values` put back."""
    if not any(a.id in values for a in st.actions):
        return st
    return replace(st, actions=tuple(replace(a, value=values.get(a.id, a.value))
                                     for a in st.actions))


def _same_solution(a: Case, b: Case) -> bool:
    return (a.category, a.object, a.object_state, a.container, a.context, a.subtasks,
            a.recoveries) == (b.category, b.object, b.object_state, b.container, b.context,
                              b.subtasks, b.recoveries)


def _new_id(case: Case, casebase: CaseBase) -> str:
    """A readable, deterministic id for an adapted case: bring-can-of-coke,
    bring-book-to-desk (put down there), guide-guest-to-bedroom, vacuum-floor-kitchen, then -2,
    -3 … (ASCII, as an RTDL id must be)."""
    parts = [case.category]
    if case.container and case.object and case.category in ("bring", "fetch"):
        parts += [case.container, "of", case.object]
    elif case.object:
        parts.append(case.object)
    if case.subtasks and case.subtasks[-1].name == "Place_object":
        parts += ["to", case.subtasks[-1].target]
    if case.context.location and case.category not in ("bring", "fetch"):
        parts += (["to"] if case.category == "guide" else []) + [case.context.location]
    return casebase.free_id("-".join(p for p in parts if p), fallback="adapted")


def _plain(value: Any) -> Any:
    """Result dicts as JSON-friendly data (tuples → lists, numbers rounded)."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items() if k != "path"}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value][:20]
    if isinstance(value, float):
        return round(value, 3)
    if isinstance(value, str | int | bool) or value is None:
        return value
    return str(value)


def _summary(result: Mapping[str, Any]) -> str:
    """A few words for the readable log."""
    parts = []
    for key in ("found", "container", "grasp", "held", "manner", "length", "coverage", "answer",
                "asked"):
        if key in result and result[key] not in (None, ""):
            value = result[key]
            if isinstance(value, float):
                value = f"{value:.2f}"
            parts.append(f"{key} {value}")
    return ", ".join(parts)
