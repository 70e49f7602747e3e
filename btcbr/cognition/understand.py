"""Lenient, deterministic understanding of a user's answer (the interaction model's ear).

People do not answer "yes": they say "A can of coke is also OK", "sure, a can is fine", "nope".
`understand` maps such text to yes / no / a choice, and anything else to unknown, so the
interaction model can ask again instead of guessing. Choices are matched word by word and with
rapidfuzz, so small typos still count; nothing here is random.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from rapidfuzz import fuzz
from rapidfuzz.distance import OSA

from btcbr.dialogue import Question

YES_PHRASES = ("no problem", "no worries", "why not", "not a problem", "of course", "go ahead",
               "that works", "all right", "sounds good", "i don't mind", "i do not mind",
               "don't mind", "that is fine", "that's fine", "will do", "go for it", "i guess",
               "guess so", "i'd love", "love to", "not bad", "not at all bad")
NO_PHRASES = ("no thanks", "no thank you", "rather not", "don't want", "do not want",
              "not ok", "not okay", "not fine", "not good", "i don't", "i do not", "no way",
              "absolutely not", "of course not", "certainly not", "definitely not",
              "not really", "not at all", "better not")
YES_WORDS = {"yes", "yeah", "yep", "yup", "ya", "yea", "sure", "ok", "okay", "k", "fine", "good",
             "great", "alright", "certainly", "absolutely", "definitely", "correct", "right",
             "affirmative", "perfect", "accept", "accepted", "agree", "indeed", "aye",
             "acceptable", "also", "too", "works", "cool", "excellent", "gladly", "whatever"}
NO_WORDS = {"no", "nope", "nah", "not", "never", "negative", "refuse", "cancel", "stop",
            "wrong", "none", "neither", "nothing", "dont", "don't", "nay", "can't", "cannot",
            "won't", "wouldn't", "isn't", "doesn't", "didn't", "shouldn't", "mustn't"}
# "Which drink would you like?" - "whatever": the choice is left to the robot, which takes the
# first one offered (it asked again, and stopped on the second "whatever")
ANY_PHRASES = ("whatever", "anything", "any", "either", "any of them", "either one",
               "either of them", "you choose", "you decide", "you pick", "up to you",
               "your choice", "surprise me", "doesn't matter", "does not matter",
               "dont care", "don't care", "do not care", "i don't mind", "i do not mind",
               "don't mind", "no preference", "whichever", "either is fine",
               "any is fine", "whatever you like", "as you like")
NEGATORS = {"not", "never", "dont", "don't", "can't", "cannot", "won't", "wouldn't", "isn't",
            "doesn't", "didn't", "shouldn't", "mustn't"}
_FILLER = {"a", "an", "the", "of", "is", "it", "that", "this", "one", "some", "me", "i", "to",
           "be", "would", "will", "like", "want", "please", "and", "with", "for", "in"}
_WORD = re.compile(r"[a-z0-9']+")
FUZZY = 85  # rapidfuzz score (0..100) from which a word counts as the same word


# Calling the whole task off, as an answer to any question ("never mind", "oh, cancel that").
CANCEL_PHRASES = ("never mind", "nevermind", "cancel", "stop", "forget it", "forget about it",
                  "abort", "don't bother", "do not bother", "dont bother", "leave it",
                  "no need", "quit", "halt", "drop it", "skip it", "scratch that",
                  "changed my mind", "not anymore", "call it off", "stop it", "enough")
_COURTESY = {"oh", "ah", "uh", "um", "hm", "hmm", "well", "ok", "okay", "actually", "please",
             "just", "thanks", "thank", "you", "sorry", "robot", "then", "now", "it", "that",
             "this", "all", "everything", "the", "task", "whole", "thing", "after", "anyway",
             "i", "i've", "i'm", "we", "let's", "lets", "for", "no", "nope", "nah"}
_CANCEL_CORES = {" ".join(w for w in _WORD.findall(p) if w not in _COURTESY) or p
                 for p in CANCEL_PHRASES}
_SPELLED = tuple(c for c in _CANCEL_CORES if len(c) >= 6)  # long enough to forgive a typo


# A command that asks for nothing: it says not to ("don't vacuum", "you do not need to close
# the door": what may come before the negation, and the negations), or is courtesy alone.
_BEFORE_NOT = {"please", "you", "i", "am", "m", "robot", "just", "oh", "but", "so", "and",
               "now"}  # ("I'm not thirsty": the user's own need, negated)
_NOT = (("don", "t"), ("do", "not"), ("dont",), ("never",), ("no", "need", "to"),
        ("not", "need", "to"), ("need", "not"), ("needn", "t"), ("not",))
_STILL_DO = {"forget", "fail", "hesitate", "wait", "mind"}  # "don't forget to bring": do it
# ("never mind the tea, bring me a coke": "never mind" alone is calling it off)
THANKS = {"thanks", "thank", "you", "cheers", "much", "very", "so", "a", "lot", "ta", "great",
          "perfect", "lovely", "good", "job", "well", "done", "nice", "robot"}
GREETINGS = {"hello", "hi", "hey", "morning", "good", "evening", "afternoon", "night", "there",
             "robot", "bye", "goodbye", "see", "you", "later", "goodnight"}


def asks_nothing(words: tuple[str, ...]) -> str:
    """Whether the command's words (`words_of`: "don't" is "don", "t") ask for nothing to be
    done: 'not' when they say not to do a task, 'off' when they call it off ("never mind"),
    'thanks' or 'greeting' when they are courtesy alone; '' when they ask for something."""
    if not words:
        return ""
    if cancels(" ".join(words).replace("don t ", "don't ")):
        return "off"
    if set(words) <= THANKS and ("thank" in words or "thanks" in words or "cheers" in words
                                 or "ta" in words):
        return "thanks"
    if set(words) <= GREETINGS:
        return "greeting"
    at = 0
    while at < len(words) and words[at] in _BEFORE_NOT:
        at += 1
    for negation in _NOT:
        end = at + len(negation)
        if words[at:end] == negation and end < len(words) and words[end] not in _STILL_DO:
            return "not"
    return ""


def cancels(answer_text: str) -> bool:
    """Does the answer call the whole task off? Only when it says nothing but that (and
    courtesy): "never mind the glass, a can is fine" answers the question instead."""
    core = " ".join(w for w in _words(answer_text) if w not in _COURTESY)
    if core in _CANCEL_CORES:
        return True
    return len(core) >= 6 and any(OSA.distance(core, c) <= 1 for c in _SPELLED)


@dataclass(frozen=True)
class Understood:
    """kind: yes | no | choice | unknown; value: the choice text (choice), else ""."""

    kind: str
    value: str = ""


def _words(text: str) -> list[str]:
    return _WORD.findall(text.lower().replace("’", "'"))


def _longest(text: str, phrases: tuple[str, ...]) -> int:
    """Length of the longest phrase the text contains (0: none)."""
    padded = f" {' '.join(_words(text))} "
    return max((len(p) for p in phrases if f" {p} " in padded), default=0)


def _polarity(text: str) -> tuple[bool, bool]:
    """(says yes, says no). The longest phrase decides first ("no problem" is a yes, "of course
    not" a no); else single words, and both at once is no answer at all."""
    yes_len, no_len = _longest(text, YES_PHRASES), _longest(text, NO_PHRASES)
    if yes_len != no_len:
        return yes_len > no_len, no_len > yes_len
    words = _words(text)
    yes = no = False
    for before, word in zip(["", *words], words, strict=False):
        if word in YES_WORDS and before in NEGATORS:  # "can't accept", "not fine"
            no = True
        elif word in YES_WORDS:
            yes = True
        elif word in NO_WORDS:
            no = True
    return yes, no


def _key_words(choice: str) -> list[str]:
    return [w for w in _words(choice) if w not in _FILLER and w not in YES_WORDS | NO_WORDS]


def _choice_score(text: str, choice: str) -> float:
    """How well the answer names the choice: the share of the choice's key words it contains
    (fuzzily), or the whole-string similarity, whichever is higher (0..1)."""
    keys = _key_words(choice)
    words = _words(text)
    if not keys or not words:
        return 0.0
    hits = sum(1 for k in keys if any(fuzz.ratio(k, w) >= FUZZY for w in words))
    whole = fuzz.ratio(" ".join(_words(choice)), " ".join(words)) / 100
    return max(hits / len(keys), whole if whole >= FUZZY / 100 else 0.0)


def _is_refusal(choice: str) -> bool:
    yes, no = _polarity(choice)
    return no and not yes


def understand(answer_text: str, question: Question) -> Understood:
    """What the answer means for `question` (see the module docstring)."""
    text = answer_text or ""
    if not _words(text):
        return Understood("unknown")
    yes, no = _polarity(text)
    options = [c for c in question.choices if c.lower() not in ("yes", "no")]
    accepting = [c for c in options if not _is_refusal(c)]
    if question.kind == "choice" and accepting and _longest(text, ANY_PHRASES) and not any(
            _choice_score(text, c) >= 0.5 for c in options):
        return Understood("choice", accepting[0])
    scores = [(_choice_score(text, c), i) for i, c in enumerate(options)]
    best = max(scores, default=(0.0, -1))
    named = [i for s, i in scores if s > 0 and s == best[0]]
    if len(named) == 1 and best[0] >= 0.5:
        choice = options[named[0]]
        if _is_refusal(choice):
            return Understood("no")
        if no and yes:
            return Understood("unknown")  # "yes, but not a can": ask again
        if no:
            return Understood("no")  # "not a can" names the choice to refuse it
        return Understood("choice", choice) if question.kind == "choice" else Understood("yes")
    if yes and not no:
        if question.kind == "choice":
            if len(accepting) == 1:  # "yes" to "Is a can of coke OK?" picks the can
                return Understood("choice", accepting[0])
            return Understood("unknown") if accepting else Understood("yes")
        return Understood("yes")
    if no and not yes:
        return Understood("no")
    if question.kind == "free" and not options:
        return Understood("choice", " ".join(_words(text)))
    return Understood("unknown")
