"""Interaction leaves (Table 2, "Interaction"): talk, ask, take commands, consult the profile.

They go through the Dialogue channel given at setup (`dialogue=`), never a robot skill, except
DetectSound (the robot's `listen`). A question leaf posts its question in `initialise` and stays
RUNNING until the channel has an answer; if the channel is exhausted (a script that ran out, no
one live) it fails with `no_answer` instead of waiting forever.

Question syntax (the VALUE of AskUser, GetConfirmationFromUser, GetDemonstrationFromUser):

    Which drink do you want? [coke|tea|water]

A trailing `[a|b|c]` lists the choices (trimmed, empty ones dropped) and is not spoken; without it
the question is free (AskUser), yes/no (GetConfirmationFromUser) or a demonstration request.
`{object}` and `{target}` in any spoken text are replaced by the sub-task's SHOBJECT and TARGET.
"""

from __future__ import annotations

import re
from typing import Any

from py_trees.common import Status

from btcbr.core.status import State
from btcbr.dialogue import Question
from btcbr.nodes import blackboard as keys
from btcbr.nodes.light import RUNNING, SUCCESS
from btcbr.nodes.skill import Leaf, SkillNode
from btcbr.rtdl.model import AtomicAction, SubTask

COMMAND_QUESTION = "What can I do for you?"
_CHOICES = re.compile(r"^(?P<text>.*?)\s*\[(?P<choices>[^\[\]]*)\]\s*$", re.DOTALL)
YES = frozenset({"yes", "y", "yeah", "yep", "sure", "ok", "okay", "certainly"})
NO = frozenset({"no", "n", "nope", "don't"})


def parse_question(value: str) -> tuple[str, tuple[str, ...]]:
    """'Which one? [a|b]' -> ('Which one?', ('a', 'b')); no brackets -> (value, ())."""
    match = _CHOICES.match(value.strip()) if "[" in value else None  # (most have none)
    if not match:
        return value.strip(), ()
    choices = tuple(c.strip() for c in match["choices"].split("|") if c.strip())
    return match["text"], choices


def yes_no(answer: str) -> bool | None:
    """True / False when the answer starts with a clear yes / no word, else None."""
    words = re.findall(r"[a-z']+", answer.lower())
    if words and words[0] in YES:
        return True
    if words and words[0] in NO:
        return False
    return None


class _Talking(Leaf):
    """Shared: the dialogue channel and the sub-task placeholders in spoken text."""

    def text(self, raw: str) -> str:
        """`{object}` and `{target}` in a text become the sub-task's, read aloud ("living room")."""
        return self.subtask.spoken(raw)


class _Say(_Talking):
    """Say (or show) VALUE; done once it is out."""

    def start(self) -> None:
        self._said = False
        if self.dialogue is not None and self.value.strip():
            self.dialogue.say(self.text(self.value.strip()))
            self._said = True

    def poll(self) -> Status:
        if self.dialogue is None:
            return self.fail("no_dialogue")
        if not self._said:
            return self.fail("bad_parameter", "nothing to say: give the text as VALUE")
        self.result = {"said": self.text(self.value.strip())}
        return SUCCESS


class PromptToUserVoice(_Say):
    actions = ("PromptToUserVoice",)


class PromptToUserText(_Say):
    actions = ("PromptToUserText",)


class _Ask(_Talking):
    """Post a question, wait for its answer, write ANSWER."""

    kind = "free"

    writes = (keys.ANSWER,)

    def __init__(self, step: AtomicAction, subtask: SubTask) -> None:
        super().__init__(step, subtask)
        self.question: Question | None = None

    def question_text(self) -> str:
        return self.value

    def start(self) -> None:
        self.question = None
        text, choices = parse_question(self.text(self.question_text()))
        if self.dialogue is None or not text:
            return
        kind = "choice" if choices else self.kind
        if self.kind == "yesno" and not choices:
            choices = ("yes", "no")
        self.question = self.dialogue.ask(text, kind, choices)

    def poll(self) -> Status:
        if self.dialogue is None:
            return self.fail("no_dialogue")
        if self.question is None:
            return self.fail("bad_parameter", "no question: give the question as VALUE")
        answer = self.dialogue.answer(self.question)
        if answer is None:
            if getattr(self.dialogue, "exhausted", False):
                return self.fail("no_answer", f"nobody answered '{self.question.text}'")
            self.feedback_message = f"waiting for an answer to '{self.question.text}'"
            return RUNNING
        self.answered(answer)
        return SUCCESS

    def answered(self, answer: str) -> None:
        q = self.question
        assert q is not None
        record: dict[str, Any] = {"question": q.text, "question_id": q.id, "kind": q.kind,
                                  "choices": list(q.choices), "text": answer, "answer": answer}
        if self.kind == "yesno":
            record["yes"] = yes_no(answer)
        self.write(keys.ANSWER, record)
        self.result = record

    def cancel(self) -> None:
        self.question = None


class AskUser(_Ask):
    actions = ("AskUser",)


class GetConfirmationFromUser(_Ask):
    actions = ("GetConfirmationFromUser",)
    kind = "yesno"


class GetDemonstrationFromUser(_Ask):
    actions = ("GetDemonstrationFromUser",)
    kind = "demonstration"


class _GetCommand(_Ask):
    """The command being served: COMMAND from the blackboard, else ask for one."""

    writes = (keys.COMMAND,)

    def __init__(self, step: AtomicAction, subtask: SubTask) -> None:
        super().__init__(step, subtask)
        self.command = ""

    def question_text(self) -> str:
        return COMMAND_QUESTION

    def start(self) -> None:
        self.command = str(self.read(keys.COMMAND) or "")
        if not self.command:
            super().start()

    def poll(self) -> Status:
        if self.command:
            self.result = {"command": self.command, "how": "blackboard"}
            return SUCCESS
        return super().poll()

    def answered(self, answer: str) -> None:
        super().answered(answer)
        self.write(keys.COMMAND, answer)
        self.result = {**self.result, "command": answer, "how": "asked"}


class GetVoiceCommandFromUser(_GetCommand):
    """The spoken command: the robot's microphone must hear the user say it (`listen` for a
    voice); unheard, the leaf fails with not_heard (default recovery asks again)."""

    actions = ("GetVoiceCommandFromUser",)
    skill_name = "listen"

    def start(self) -> None:
        super().start()
        self.handle = None
        if self.command and self.robot is not None:
            self.handle = self.robot.start(self.skill_name, sound="voice")

    def poll(self) -> Status:
        if self.handle is not None and self.robot is not None:
            status = self.robot.poll(self.handle)
            if status.state is State.RUNNING:
                self.feedback_message = "listening"
                return RUNNING
            self.handle = None
            if status.state is State.FAILURE:
                return self.fail(status.reason, status.detail)
        return super().poll()

    def cancel(self) -> None:
        if self.handle is not None and self.robot is not None:
            self.robot.cancel(self.handle)
        self.handle = None
        super().cancel()


class GetTextCommandFromUser(_GetCommand):
    actions = ("GetTextCommandFromUser",)


class GreetPerson(_Talking):
    """Say hello to the person (VALUE, else a person SHOBJECT, else the TARGET) by name; the
    world's `user` is called by the USER_PROFILE's `name` when there is one. Once a run: a
    retry that runs the step again (a guide case starting over after the guest was lost) finds
    them in GREETED and does not say hello a second time."""

    actions = ("GreetPerson",)

    reads = (keys.USER_PROFILE, keys.GREETED)
    writes = (keys.GREETED,)

    def __init__(self, step: AtomicAction, subtask: SubTask) -> None:
        super().__init__(step, subtask)
        self._again = False

    def called(self, person: str) -> str:
        profile = self.read(keys.USER_PROFILE) or {}
        if person == "user" and profile.get("name"):
            return str(profile["name"])
        return person.replace("_", " ")

    def start(self) -> None:
        self._greeting = ""
        self._again = False
        person = self.person()
        kb = self.robot.knowledge() if self.robot is not None else {}
        if self.dialogue is None or not person:
            return
        if kb and kb.get(person, {}).get("kind") != "person":
            return
        self._greeting = f"Hello, {self.called(person)}!"
        greeted = list(self.read(keys.GREETED) or [])
        if person in greeted:
            self._again = True
            return
        self.dialogue.say(self._greeting)
        self.write(keys.GREETED, [*greeted, person])

    def poll(self) -> Status:
        if self.dialogue is None:
            return self.fail("no_dialogue")
        person = self.person()
        if not person:
            return self.fail("bad_parameter", "whom to greet: give a VALUE or the TARGET")
        if not self._greeting:
            return self.fail("unknown_target", f"{person} is not a person in this world")
        self.result = ({"person": person, "said": "", "greeted": "already in this run"}
                       if self._again else {"person": person, "said": self._greeting})
        return SUCCESS


class ConsultUserProfile(Leaf):
    """Read the USER_PROFILE the manager put on the blackboard and report it. A profile's
    `handover` (or `manner`) becomes MANNER unless a cognitive model already decided one."""

    actions = ("ConsultUserProfile",)

    reads = (keys.USER_PROFILE, keys.MANNER)  # a manner a model already decided is kept
    writes = (keys.MANNER,)

    def start(self) -> None:
        pass

    def poll(self) -> Status:
        profile = self.read(keys.USER_PROFILE)
        if not profile:
            return self.fail("no_profile", f"no profile for {self.value or 'the user'} on the "
                                           "blackboard")
        profile = dict(profile)
        self.result = {"user": self.value or str(profile.get("id", "")), "profile": profile}
        manner = profile.get("manner") or profile.get("handover")
        if manner and not self.read(keys.MANNER):
            self.write(keys.MANNER, manner)
        if self.read(keys.MANNER):
            self.result = {**self.result, "manner": self.read(keys.MANNER)}
        return SUCCESS


class DetectSound(SkillNode):
    actions = ("DetectSound",)

    def params(self) -> dict[str, Any]:
        return {"sound": self.value or "any"}
