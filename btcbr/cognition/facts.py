"""What the cognitive models know: `Facts` (filled by the manager) and the experta facts.

`Facts` is the manager's side: a frozen snapshot of the user, the robot, the world's knowledge,
the query and what happened so far. The engine turns it (plus the case and the event at hand)
into experta `Fact`s, one class per kind of knowledge, so the rules of the four models can
match on them and talk to each other by declaring new ones (e.g. `Understood`, `Changed`).
Fact values are plain scalars or tuples: experta freezes values and compares facts by value.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from itertools import chain
from operator import itemgetter
from typing import Any

from experta import Fact

from btcbr.casebase.query import Query
from btcbr.cognition import ops
from btcbr.core.results import ActionResult
from btcbr.core.robot import Capabilities
from btcbr.dialogue import Question


@dataclass(frozen=True)
class AskedQuestion:
    """A question the engine asked (its latest `Ask`), the Dialogue's id for it, how often it
    was put, and the first wording (re-asks rephrase that one)."""

    ask: ops.Ask
    question_id: int | None = None
    attempts: int = 1
    first_text: str = ""

    @property
    def original(self) -> str:
        return self.first_text or self.ask.text


@dataclass(frozen=True)
class Facts:
    """Everything the manager knows that the rules may use. Build it once per run; update it
    with `after_result` and `after_ask` as the run goes on (it is frozen: they return copies)."""

    profile: Mapping[str, Any] = field(default_factory=dict)
    capabilities: Capabilities = field(default_factory=Capabilities)
    knowledge: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    query: Query | None = None
    perceived: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)  # name → look result
    questions: tuple[AskedQuestion, ...] = ()
    done: tuple[str, ...] = ()  # step ids that finished with SUCCESS, in order
    results: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)  # step id → result
    decided: Mapping[str, str] = field(default_factory=dict)  # before retrieval: topic → value
    ties: tuple[tuple[str, tuple[str, ...]], ...] = ()  # equally near cases: (feature, values)
    # what `of_type` found, per word, filled on first use (a `cached_property` takes a lock)
    _of_type: dict[str, tuple[str, ...]] = field(default_factory=dict, init=False,
                                                 repr=False, compare=False)

    # -- updates (the manager calls these) --------------------------------------------------
    def after_result(self, result: ActionResult) -> Facts:
        """Facts after a leaf finished: successes are `done`, look results are `perceived`."""
        if result.status != "SUCCESS":
            return self
        perceived = dict(self.perceived)
        found = result.result.get("found")
        seen = found if isinstance(found, str) else result.result.get("type")
        if result.action == "FindLocationFromVision" and found and seen:
            perceived[str(seen)] = dict(result.result)
        results = dict(self.results)
        results[result.step_id] = dict(result.result)
        return replace(self, done=self.done + (result.step_id,), perceived=perceived,
                       results=results)

    def after_ask(self, ask: ops.Ask, question: Question | None = None) -> Facts:
        """Facts after the manager posted `ask`: a re-ask of the same topic counts an attempt."""
        qid = question.id if question is not None else None
        asked = list(self.questions)
        for i, old in enumerate(asked):
            if old.ask.topic == ask.topic:
                asked[i] = AskedQuestion(ask, qid, old.attempts + 1, old.original)
                return replace(self, questions=tuple(asked))
        return replace(self, questions=self.questions + (AskedQuestion(ask, qid),))

    # -- look-ups (the rules use these) -----------------------------------------------------
    def asked(self, question: Question) -> AskedQuestion | None:
        """The engine's question behind a Dialogue question: by id, else by text, else the last."""
        for a in self.questions:
            if a.question_id is not None and a.question_id == question.id:
                return a
        for a in reversed(self.questions):
            if a.ask.text == question.text:
                return a
        return self.questions[-1] if self.questions else None

    def attempts(self, topic: str) -> int:
        return next((a.attempts for a in self.questions if a.ask.topic == topic), 0)

    def thing(self, word: str) -> tuple[str, Mapping[str, Any]] | None:
        """The world thing a word names: by name, else the first (by name) of that type."""
        if not word:
            return None
        if word in self.knowledge:
            return word, self.knowledge[word]
        names = self.of_type(word)
        return (names[0], self.knowledge[names[0]]) if names else None

    def of_type(self, word: str) -> tuple[str, ...]:
        """The names of the world's things of type `word`, in name order. Looked for once per
        word (per `Facts`: per call of the engine; a plan asks for one or two words)."""
        found = self._of_type.get(word)
        if found is None:
            found = self._of_type[word] = tuple(sorted([
                name for name, info in self.knowledge.items() if info.get("type") == word]))
        return found

    def room_of(self, word: str) -> str:
        """The room a world name or type is in ("" when not known); a room is its own room."""
        found = self.thing(word)
        if found is None:
            return ""
        name, info = found
        return name if info.get("kind") == "room" else str(info.get("room", ""))


# -- experta facts -------------------------------------------------------------------------
KEPT = frozenset((str, int, float, bool, type(None), tuple))  # values experta's freeze keeps


class PlainFact(Fact):
    """experta's `Fact`, built at a fraction of the cost when every value is one experta's
    `freeze` keeps as it is (a plain scalar or a tuple): experta's constructor then stores the
    values unchanged, one checked `__setitem__` each; this stores them at once. Anything
    else (positional values, other types) goes through experta's constructor."""

    def __init__(self, *args: Any, **fields: Any) -> None:
        if args or not all(map(_kept, map(type, fields.values()))):
            super().__init__(*args, **fields)
            return
        dict.update(self, fields)
        if self.__fields__:  # what experta's constructor sets (the defaults given out)
            self._Fact__defaults: dict = {}


_kept = KEPT.__contains__


def plain_facts(made: list[tuple[type[PlainFact], dict[str, Any]]]) -> list[PlainFact]:
    """`cls(**fields)` of each (cls, fields): the same facts, made at once when every value is
    one experta's `freeze` keeps and no class has fields (defaults) of its own (the only
    ones experta's constructor notes anything for)."""
    facts = kept_facts(made)
    return [cls(**values) for cls, values in made] if facts is None else facts


def kept_facts(made: list[tuple[type[PlainFact], dict[str, Any]]]) -> list[PlainFact] | None:
    """`plain_facts`' facts, made at once, when every value is of a type in KEPT and no class
    has fields of its own; else None."""
    classes = list(map(_first, made))
    fields = list(map(_second, made))
    if any(cls.__fields__ for cls in set(classes)) or \
            not set(map(type, chain.from_iterable(map(dict.values, fields)))) <= KEPT:
        return None
    out: list[PlainFact] = list(map(_new, classes))
    deque(map(_update, out, fields), 0)
    return out


_first, _second = itemgetter(0), itemgetter(1)
_new, _update = dict.__new__, dict.update


class Phase(PlainFact):
    """When the engine runs: name = plan | result | answer."""


class CaseFeatures(PlainFact):
    """The case's problem features: category, object, object_state, container, location, user,
    and `shape` (of the object, from world knowledge)."""


class SubTaskFact(PlainFact):
    """A sub-task: id, name, target, object, order."""


class StepFact(PlainFact):
    """An atomic action: id, name, value, subtask, order (global execution order)."""


class Constraint(PlainFact):
    """A context constraint of the case: name, value."""


class Profile(PlainFact):
    """The user: id, name, age, preferred_drink, preferred_container, handover, language,
    forbidden (tuple of rooms)."""


class Robot(PlainFact):
    """The robot's capabilities: grippers, arms, battery, payload_kg."""


class Wanted(PlainFact):
    """The query's features: category, object, object_state, container, location (empty = not
    said), `known` (whether the world knows the object; None when there is no world knowledge)."""


class Request(PlainFact):
    """What the command asks for, before a case is retrieved: category, object, object_state,
    container, location, destination (empty = not said), unknown and absent (Query), then (a
    second task it asks for), words (the command's words)."""


class Tie(PlainFact):
    """Equally near cases differ in a feature the command left open: feature, values."""


class Guessed(PlainFact):
    """A rule read the request as a task it did not name (need): to confirm with the user."""


class Result(PlainFact):
    """A finished leaf: step, action, value, subtask, status, reason, plus flattened result
    keys (found, type, container, state, grasp, grippers)."""


class Answer(PlainFact):
    """The user's answer to a question: topic, text, attempts, kind, choices, values, fallback."""


class Understood(PlainFact):
    """What the interaction model made of an answer: topic, kind (yes|no|choice|unknown),
    value (the choice, or the meaning paired with it)."""


class Changed(PlainFact):
    """A case feature a rule changed during this run: name, old, new."""
