"""understand(): lenient, deterministic answers to the robot's questions."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from btcbr.cognition import understand
from btcbr.dialogue import Question

CAN = Question(1, "I found a can of coke, not a glass of coke. Is a can of coke OK?", "yesno",
               ("yes, a can of coke", "no, thanks"))
WHICH = Question(2, "I found a can of coke and a cup of coke, not a glass of coke. Which one "
                    "would you like?", "choice", ("a can of coke", "a cup of coke", "no, thanks"))
ONE = Question(3, "Is a can of coke OK?", "choice", ("a can of coke", "no, thanks"))
PLAIN = Question(4, "Shall I go on?", "yesno", ("yes", "no"))
WHERE = Question(5, "Where is it?", "choice", ("bedroom", "hallway", "living room",
                                                 "I don't know"))


@pytest.mark.parametrize("text, question, kind, value", [
    ("A can of coke is also OK", CAN, "yes", ""),
    ("A can of coke is also O.K.", CAN, "yes", ""),
    ("yes", CAN, "yes", ""),
    ("Yeah!", CAN, "yes", ""),
    ("sure, a can is fine", CAN, "yes", ""),
    ("can is fine", CAN, "yes", ""),
    ("no problem", CAN, "yes", ""),
    ("a can", CAN, "yes", ""),
    ("nope", CAN, "no", ""),
    ("No thanks.", CAN, "no", ""),
    ("I'd rather not", CAN, "no", ""),
    ("not a can, no", CAN, "no", ""),
    ("of course", CAN, "yes", ""),
    ("of course not", CAN, "no", ""),
    ("absolutely not!", CAN, "no", ""),
    ("I don't mind", CAN, "yes", ""),
    ("I can't accept that", CAN, "no", ""),
    ("go for it", CAN, "yes", ""),
    ("Yes please", CAN, "yes", ""),
    ("yes, but not a can", CAN, "unknown", ""),  # both at once: ask again
    ("not a can", CAN, "no", ""),  # names the can to refuse it
    ("that is not fine", CAN, "no", ""),
    ("purple elephants", CAN, "unknown", ""),
    ("", CAN, "unknown", ""),
    ("?!", CAN, "unknown", ""),
    ("a glass please", CAN, "unknown", ""),
    ("the cup", WHICH, "choice", "a cup of coke"),
    ("A can of coke is also OK", WHICH, "choice", "a can of coke"),
    ("the can one", WHICH, "choice", "a can of coke"),
    ("a cna of coke", WHICH, "choice", "a can of coke"),  # typo, still the can (coke + fuzzy)
    ("yes", WHICH, "unknown", ""),  # yes to which one?
    ("coke", WHICH, "unknown", ""),  # both are coke
    ("none of them", WHICH, "no", ""),
    ("whatever", WHICH, "choice", "a can of coke"),  # left to the robot: the first offered
    ("you choose", WHICH, "choice", "a can of coke"),
    ("I don't mind", WHICH, "choice", "a can of coke"),
    ("doesn't matter", WHICH, "choice", "a can of coke"),
    ("any cup of coke", WHICH, "choice", "a cup of coke"),  # it names one: that one
    ("no thanks", WHICH, "no", ""),
    ("yes", ONE, "choice", "a can of coke"),
    ("fine", ONE, "choice", "a can of coke"),
    ("nah", ONE, "no", ""),
    ("ok", PLAIN, "yes", ""),
    ("negative", PLAIN, "no", ""),
    ("banana", PLAIN, "unknown", ""),
    ("in the living room", WHERE, "choice", "living room"),
    ("bedrom", WHERE, "choice", "bedroom"),
    ("I don't know", WHERE, "no", ""),
    ("no idea", WHERE, "no", ""),
])
def test_understand_table(text, question, kind, value):
    got = understand(text, question)
    assert (got.kind, got.value) == (kind, value)


def test_understand_is_deterministic():
    answers = ["A can of coke is also OK", "nope", "the cup", "zzz"]
    first = [understand(a, WHICH) for a in answers]
    assert all([understand(a, WHICH) for a in answers] == first for _ in range(20))


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=60))
def test_any_text_gets_an_answer_kind_and_never_raises(text):
    for question in (CAN, WHICH, PLAIN, WHERE):
        got = understand(text, question)
        assert got.kind in ("yes", "no", "choice", "unknown")
        assert (got.kind == "choice") == bool(got.value)
        assert got == understand(text, question)
