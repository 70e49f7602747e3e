"""Understanding a request before any case is retrieved: the dialogue that settles what the
command leaves open in this house, for this user.

The cognitive models' `request` rules read the query (an indirect request mapped to a task, the
drink the profile names, a place the house lacks, equally near cases) and answer with records:
`SetQuery` changes, one question at a time, or a `Stop`. `Request` runs them, puts the question
to the user, feeds the answer back (`Facts.decided`) and runs them again, until the query is
settled and a case is chosen. Every round starts from the command as parsed, so the same
command, profile and answers always give the same records.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from btcbr.casebase.query import Query
from btcbr.cognition import ops
from btcbr.cognition.facts import Facts
from btcbr.cognition.rulebase import ABSENT, MAX_ASKS, Adaptation
from btcbr.cognition.understand import understand
from btcbr.dialogue import Question

# (query) -> (ranked matches, the match to reuse or None, (feature, values) of a tie or None)
Choose = Callable[[Query], tuple[list[Any], Any, tuple[str, tuple[str, ...]] | None]]


@dataclass
class Step:
    """What the manager does next: trace `records`; then ask `ask`, stop for `stop`, end with
    nothing to do (`done`), or (all None) go on with `Request.query` and its chosen case."""

    records: list[Adaptation] = field(default_factory=list)
    ask: ops.Ask | None = None
    stop: ops.Stop | None = None
    done: ops.NothingToDo | None = None


class Request:
    def __init__(self, engine: Any, query: Query, facts: Facts, choose: Choose) -> None:
        self.engine, self.parsed, self.facts, self.choose = engine, query, facts, choose
        self.query = query
        self.matches: list[Any] = []
        self.best: Any = None
        self._decided: dict[str, str] = {}
        self._ties: list[tuple[str, tuple[str, ...]]] = []
        self._seen: set[tuple[str, str]] = set()
        self._pending: ops.Ask | None = None
        self._attempts = 0
        self._first: ops.Ask | None = None  # the question as first put (re-asks rephrase it)

    def advance(self, answer: str | None = None) -> Step:
        """The next step; `answer` is the user's reply to the last question asked."""
        if answer is not None and self._pending is not None:
            step = self._take(self._pending, answer)
            if step is not None:
                return step
        out: list[Adaptation] = []
        while True:
            facts = replace(self.facts, decided=dict(self._decided), ties=tuple(self._ties))
            records = self.engine.interpret(self.parsed, facts)
            for record in records:
                key = (record.rule, str(record.change))
                if key not in self._seen:
                    self._seen.add(key)
                    out.append(record)
            stop = next((r.change for r in records if isinstance(r.change, ops.Stop)), None)
            if stop is not None:
                return Step(out, stop=stop)
            done = next((r.change for r in records if isinstance(r.change, ops.NothingToDo)),
                        None)
            if done is not None:
                return Step(out, done=done)
            ask = next((r.change for r in records if isinstance(r.change, ops.Ask)
                        and r.change.topic not in self._decided), None)
            if ask is not None:
                self._pending, self._attempts, self._first = ask, 1, ask
                return Step(out, ask=ask)
            self.query = self._settled(records)
            self.matches, self.best, tie = self.choose(as_retrieved(self.query,
                                                                    self.facts.knowledge))
            if tie is None or any(t[0] == tie[0] for t in self._ties):
                return Step(out)
            self._ties.append(tie)

    def _settled(self, records: list[Adaptation]) -> Query:
        changes: dict[str, Any] = {r.change.name: r.change.value for r in records
                                   if isinstance(r.change, ops.SetQuery)}
        absent = tuple(a for a in self.parsed.absent if ABSENT + a not in self._decided)
        return replace(self.parsed, **changes, absent=absent)

    def _take(self, ask: ops.Ask, text: str) -> Step | None:
        """Note what the answer decides; a step when it must be asked again (or given up)."""
        got = understand(text, Question(0, ask.text, ask.kind, tuple(ask.choices)))
        offers = [c for c in ask.choices if c.lower() not in ("yes", "no")]
        if got.kind == "no":
            self._decided[ask.topic] = ""
        elif got.kind == "yes":
            self._decided[ask.topic] = next((v for v in ask.values if v), "yes")
        elif got.kind == "choice" and got.value in offers and len(ask.values) == len(offers):
            self._decided[ask.topic] = ask.values[offers.index(got.value)]
        elif got.kind == "choice":
            self._decided[ask.topic] = got.value
        else:
            self._attempts += 1
            if self._attempts > MAX_ASKS:
                reason = f"the answer was not understood {MAX_ASKS} times: stopping is the " \
                         f"safe course"
                return Step([Adaptation("interaction", "SafeCourseStop", ops.Stop(reason),
                                        reason)], stop=ops.Stop(reason))
            hint = " or ".join(f'"{c}"' for c in ask.choices) if ask.choices else "in a word"
            first = self._first or ask
            again = replace(ask, text=f"Sorry, I did not understand '{text}'. {first.text} "
                                      f"Please answer {hint}.")
            self._pending = again
            return Step([Adaptation("interaction", "AskAgain", again,
                                    f"'{text}' was not understood: asking again "
                                    f"({self._attempts} of {MAX_ASKS})")], ask=again)
        self._pending = None
        return None


def as_retrieved(query: Query, knowledge: Mapping[str, Mapping[str, Any]]) -> Query:
    """The query cases are compared with: a thing the command names by its house name ('the
    old newspaper') by its type (a newspaper: near a book; the name is near nothing). The
    adaptation still fetches that very thing."""
    info = knowledge.get(query.object, {})
    kind = info.get("type")
    if info.get("kind") == "object" and isinstance(kind, str) and kind and kind != query.object:
        return replace(query, object=kind)
    return query
