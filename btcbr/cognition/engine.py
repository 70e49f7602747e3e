"""The cognitive engine: the four rule sets in one experta engine, facts in, records out.

Building a Rete network costs milliseconds, so the engine builds its networks once (one per
phase: plan, result, answer, each holding that phase's rules of all four models); each call
resets one, declares the facts of the moment (case, user, robot, world, and the query, result
or answer at hand) and runs the rules. No state survives a call: what the run has learnt so far
comes in with `Facts`, so the same inputs always give the same records.
"""

from __future__ import annotations

import inspect
from dataclasses import replace

from experta import Rule

from btcbr.casebase.query import Query
from btcbr.casebase.vocabulary import words_of
from btcbr.cognition import ops
from btcbr.cognition.facts import (
    Answer,
    CaseFeatures,
    Constraint,
    Facts,
    Phase,
    PlainFact,
    Profile,
    Request,
    Result,
    Robot,
    StepFact,
    SubTaskFact,
    Tie,
    Wanted,
    kept_facts,
    plain_facts,
)
from btcbr.cognition.interaction_model import InteractionModel
from btcbr.cognition.needs_model import NeedsModel
from btcbr.cognition.rulebase import Adaptation
from btcbr.cognition.task_model import TaskModel
from btcbr.cognition.user_model import UserModel
from btcbr.core.results import ActionResult
from btcbr.dialogue import Question
from btcbr.rtdl.model import Case

MAX_FIRINGS = 500


PHASES = ("request", "plan", "result", "answer")


class _Models(TaskModel, InteractionModel, NeedsModel, UserModel):
    """All four models' rules in one Rete network, so they react to each other's facts."""


def _phase_of(rule: Rule) -> str:
    first = rule[0]
    if not isinstance(first, Phase) or first.get("name") not in PHASES:
        raise TypeError(f"rule {rule._wrapped.__name__} must start with Phase(name=<literal>)")
    return str(first["name"])


def _phase_class(phase: str) -> type[_Models]:
    """`_Models` with only the rules of one phase: every fact then meets only the patterns that
    can matter now, which makes a run several times cheaper than one network of all rules.
    Their Phase pattern is dropped: in a network of one phase it always holds, and as every
    rule's first pattern it put a join under every token."""
    rules = {name: (member.new_conditions(*list(member)[1:]) if _phase_of(member) == phase
                    else None)
             for name, member in inspect.getmembers(_Models) if isinstance(member, Rule)}
    return type(f"_{phase.capitalize()}Models", (_Models,), rules)


class CognitiveEngine:
    """Plan-time and run-time adaptation (see the module docstring). Builds its Rete networks
    (one per phase: plan, result, answer) once; every call resets one and runs it."""

    def __init__(self) -> None:
        self._engines = {phase: _phase_class(phase)() for phase in PHASES}
        self._engine = self._engines["plan"]  # helpers (shape look-ups) before a run

    def forget(self) -> None:
        """Empty every network's memories, fact list and agenda, as the next run's reset would:
        nothing of earlier runs stays but the networks (their matchers keep nothing per fact
        value)."""
        for engine in self._engines.values():
            engine.forget()

    def plan(self, case: Case, query: Query | None, facts: Facts) -> tuple[Case, list[Adaptation]]:
        """Adapt the retrieved case to the query, user, robot and world before it is compiled.
        Returns the adapted case (every case-changing operator applied in order) and the records;
        a `Stop` among them means the task should not start."""
        if query is not None and query is not facts.query:
            facts = replace(facts, query=query)
        records = self._run(case, facts, "plan", self._wanted(facts))
        adapted = case
        for record in records:
            adapted = ops.apply(adapted, record.change)
        return adapted, records

    def on_result(self, case: Case, result: ActionResult, facts: Facts) -> list[Adaptation]:
        """A leaf finished: what the models make of it."""
        order = next((i for i, (_, a) in enumerate(case.steps()) if a.id == result.step_id), -1)
        data = result.result
        grippers = data.get("grippers", -1)
        visible = data.get("visible", ())
        visible = tuple(str(v) for v in visible) if isinstance(visible, (list, tuple)) else ()
        fact = Result(step=result.step_id, action=result.action, value=result.value,
                      subtask=result.subtask_id, status=result.status, reason=result.reason,
                      detail=result.detail,
                      order=order, found=bool(data.get("found", False)),
                      type=str(data.get("type", "") or ""),
                      container=str(data.get("container", "") or ""),
                      state=str(data.get("state", "") or ""),
                      grasp=str(data.get("grasp", "") or ""),
                      grippers=grippers if isinstance(grippers, int) else -1, visible=visible)
        return self._run(case, facts, "result", [fact])

    def on_answer(self, case: Case, question: Question, answer_text: str,
                  facts: Facts) -> list[Adaptation]:
        """The user answered `question` (one the engine asked, found in `facts.questions`)."""
        asked = facts.asked(question)
        if asked is None:
            return []
        ask = asked.ask
        fact = Answer(topic=ask.topic, text=answer_text, question=question.text or ask.text,
                      original=asked.original, attempts=asked.attempts, kind=ask.kind,
                      choices=tuple(ask.choices), values=tuple(ask.values),
                      fallback=ask.fallback)
        return self._run(case, facts, "answer", [fact])

    def interpret(self, query: Query, facts: Facts) -> list[Adaptation]:
        """Before retrieval: what the command asks for in this house, for this user (an indirect
        request mapped to a task, the drink the profile names, a place the house lacks, equally
        near cases, a guess to confirm). `facts.decided` holds the answers so far, `facts.tie`
        the feature equally near cases differ in. `SetQuery` records change the query."""
        words = tuple(words_of(query.text))
        fact = Request(category=query.category, object=query.object,
                       object_state=query.object_state, container=query.container,
                       location=query.location, destination=query.destination,
                       unknown=tuple(query.unknown),
                       absent=tuple(query.absent), then=query.then, words=words)
        tie = [Tie(feature=feature, values=tuple(values)) for feature, values in facts.ties]
        return self._run(None, replace(facts, query=query), "request",
                         [self._profile_fact(facts), fact, *tie], _distinct(facts.ties))

    # -- internals ------------------------------------------------------------------------------
    def _run(self, case: Case | None, facts: Facts, phase: str, extra: list,
             distinct: bool = True) -> list[Adaptation]:
        """Reset the phase's network, declare the facts of the moment (`extra` after the
        case's: `distinct` when no two of them are equal) and run its rules."""
        engine = self._engines[phase]
        engine.begin(case, facts)
        case_facts, checked = self._case_facts(case, facts) if case is not None else ([], True)
        # the phase's and the case's facts hold plain values only (checked as they were made);
        # no two facts are equal: one of each class but the sub-tasks and steps (each of its
        # own order), the constraints (unless one is given twice) and `extra`'s
        engine.reset_declare(1 + len(case_facts) if checked else 0,
                             Phase(name=phase), *case_facts, *extra,
                             distinct=distinct and (case is None or _distinct(
                                 case.context.constraints)))
        engine.run(MAX_FIRINGS)
        # still firing (and not stopped on purpose): a rule re-activates itself, which is a bug
        if engine.agenda.activations and not engine.stopped:
            raise RuntimeError(f"cognitive rules still firing after {MAX_FIRINGS} steps: "
                               f"{engine.agenda.activations[0].rule.__name__}")
        return list(engine.records)

    def _case_facts(self, case: Case, facts: Facts) -> tuple[list, bool]:
        """The facts of the case, the user and the robot, and whether they were made at once
        (`kept_facts`: every value's type checked)."""
        shape = ""
        if case.object:
            engine = self._engine
            engine.begin(case, facts)
            shape = engine.shape_of(case.object, case.container)
        made: list[tuple[type[PlainFact], dict]] = [(CaseFeatures, {
            "id": case.id, "category": case.category, "object": case.object,
            "object_state": case.object_state, "container": case.container,
            "location": case.context.location, "user": case.context.user, "shape": shape})]
        order = 0
        for k, st in enumerate(case.subtasks):
            subtask = st.id
            made.append((SubTaskFact, {"id": subtask, "name": st.name, "target": st.target,
                                       "object": st.object, "order": k}))
            for a in st.actions:
                made.append((StepFact, {"id": a.id, "name": a.name, "value": a.value,
                                        "subtask": subtask, "order": order}))
                order += 1
        made += [(Constraint, dict(name=n, value=v)) for n, v in case.context.constraints]
        made.append((Profile, self._profile_fields(facts)))
        c = facts.capabilities
        made.append((Robot, dict(grippers=c.grippers, arms=c.arms, battery=c.battery,
                                 payload_kg=c.payload_kg)))
        kept = kept_facts(made)
        return (plain_facts(made), False) if kept is None else (kept, True)

    @staticmethod
    def _profile_fact(facts: Facts) -> Profile:
        return Profile(**CognitiveEngine._profile_fields(facts))

    @staticmethod
    def _profile_fields(facts: Facts) -> dict:
        p = facts.profile
        return dict(id=str(p.get("id", "")), name=str(p.get("name", "")),
                    age=p.get("age") if isinstance(p.get("age"), int) else -1,
                    preferred_drink=str(p.get("preferred_drink", "")),
                    preferred_container=str(p.get("preferred_container", "")),
                    handover=str(p.get("handover", "")),
                    language=str(p.get("language", "en")),
                    forbidden=tuple(p.get("forbidden", ())))

    @staticmethod
    def _wanted(facts: Facts) -> list:
        q = facts.query
        if q is None:
            return []
        known: bool | None = None
        if facts.knowledge and q.object:
            known = facts.thing(q.object) is not None
        return [Wanted(category=q.category, object=q.object, object_state=q.object_state,
                       container=q.container, location=q.location, known=known)]


def _distinct(items: tuple) -> bool:
    """Whether no two of `items` are equal (False when one cannot be hashed: not known)."""
    if len(items) < 2:
        return True
    try:
        return len(set(items)) == len(items)
    except TypeError:
        return False
