"""The Dialogue channel: how the robot talks to its user, whoever (or whatever) answers.

A leaf that must ask posts a `Question` with `ask` and stays RUNNING until `answer` returns
something. Scripted answers serve tests and `btcbr run --answer`; the TUI and
`btcbr run --interactive` post answers as they come. Understanding an answer is not done here
(that is the interaction model's job): the channel carries text.
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Protocol


@dataclass(frozen=True)
class Question:
    """A question to the user. `kind`: free | yesno | choice | demonstration."""

    id: int
    text: str
    kind: str = "free"
    choices: tuple[str, ...] = ()


@dataclass(frozen=True)
class Utterance:
    """One line of the conversation, for logs and the dashboard."""

    speaker: str  # "robot" | "user"
    text: str
    question_id: int | None = None


class Dialogue(Protocol):
    def say(self, text: str) -> None:
        """The robot says something that needs no answer."""

    def ask(self, text: str, kind: str = "free", choices: tuple[str, ...] = ()) -> Question:
        """Post a question; returns at once."""

    def answer(self, question: Question) -> str | None:
        """The user's answer to `question`, or None while there is none yet."""


class Channel:
    """The one Dialogue implementation: answers come from a script, a callback, or `post`.

    - scripted: `Channel(["A can of coke is also OK"])` answers each question with the next line;
      when the script runs out, questions stay unanswered (`exhausted` tells).
    - live: `Channel(responder=fn)` calls `fn(question)` on each ask (stdin prompt; None
      from `fn` means nobody can answer, as with a used-up script);
      or `live=True` and someone calls `post(answer)` later (the TUI).
    Not live, with the script used up and no responder, a question can never be answered:
    `exhausted` turns True so the caller can take the safe course instead of waiting forever.
    """

    def __init__(self, script: Iterable[str] = (),
                 responder: Callable[[Question], str | None] | None = None,
                 live: bool = False) -> None:
        self._script = deque(script)
        self._responder = responder
        self._ids = itertools.count(1)
        self._answers: dict[int, str] = {}
        self.pending: Question | None = None
        self.log: list[Utterance] = []
        self.listeners: list[Callable[[Utterance], None]] = []
        self.live = live
        self.exhausted = False

    def _record(self, utterance: Utterance) -> None:
        self.log.append(utterance)
        for listener in self.listeners:
            listener(utterance)

    def say(self, text: str) -> None:
        self._record(Utterance("robot", text))

    def ask(self, text: str, kind: str = "free", choices: tuple[str, ...] = ()) -> Question:
        question = Question(next(self._ids), text, kind, tuple(choices))
        self.pending = question
        self._record(Utterance("robot", text, question.id))
        if self._script:
            self.post(self._script.popleft())
        elif self._responder is not None:
            reply = self._responder(question)
            if reply is None:  # the responder has nobody to ask (stdin at its end)
                self.exhausted = True
            else:
                self.post(reply)
        elif not self.live:
            self.exhausted = True
        return question

    def post(self, text: str) -> None:
        """The user answers the pending question."""
        if self.pending is None:
            return
        question, self.pending = self.pending, None
        self._answers[question.id] = text
        self._record(Utterance("user", text, question.id))

    def answer(self, question: Question) -> str | None:
        return self._answers.get(question.id)
