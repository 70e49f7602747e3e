"""Facts: what the manager tells the engine, and how it grows during a run."""

from __future__ import annotations

import pytest
from test_cognition_support import KNOWLEDGE, SEEN_CAN, facts, fig2_case, result

from btcbr.cognition import Facts, ops
from btcbr.cognition.facts import PlainFact, StepFact
from btcbr.dialogue import Question


def test_after_result_records_successes_and_what_was_seen():
    case = fig2_case()
    f = facts()
    failed = f.after_result(result(case, "2.2", "FAILURE", "not_visible"))
    assert failed == f  # a failure teaches nothing
    seen = f.after_result(result(case, "2.2", **SEEN_CAN))
    assert seen.done == ("2.2",)
    assert seen.perceived["coke_can"]["container"] == "can"
    assert seen.results["2.2"]["type"] == "coke"
    grasp = seen.after_result(result(case, "4.1", grasp="cylinder"))
    assert grasp.done == ("2.2", "4.1") and grasp.results["4.1"] == {"grasp": "cylinder"}
    assert set(grasp.perceived) == {"coke_can"}


def test_after_ask_counts_attempts_per_topic_and_keeps_the_first_wording():
    first = ops.Ask("Is a can OK?", "yesno", topic="container")
    again = ops.Ask("Sorry? Is a can OK?", "yesno", topic="container")
    where = ops.Ask("Where is it?", "choice", topic="where")
    f = Facts().after_ask(first, Question(1, first.text))
    f = f.after_ask(where).after_ask(again, Question(3, again.text))
    assert f.attempts("container") == 2 and f.attempts("where") == 1
    assert f.attempts("other") == 0
    asked = f.asked(Question(3, again.text))
    assert asked.ask == again and asked.original == "Is a can OK?"
    assert f.asked(Question(99, "Where is it?")).ask == where  # by text when the id is unknown
    assert Facts().asked(Question(1, "?")) is None


def test_world_look_ups():
    f = Facts(knowledge=KNOWLEDGE)
    assert f.thing("coke") == ("coke_can", KNOWLEDGE["coke_can"])  # by type
    assert f.thing("book")[0] == "book"  # by name
    assert f.thing("pizza") is None and f.thing("") is None
    assert f.room_of("coke") == "kitchen" and f.room_of("kitchen") == "kitchen"
    assert f.room_of("user") == "living_room" and f.room_of("nowhere") == ""


def test_a_plain_fact_is_what_experta_builds():
    """Plain values are stored at once; the fact equals, hashes and behaves as experta's own
    constructor makes it (values experta freezes, and positional ones, still go through it)."""
    from experta import Fact, KnowledgeEngine  # after btcbr.cognition (see its __init__)

    class Stock(Fact):
        pass

    class Plain(PlainFact):
        pass

    for args, fields in (((), dict(id="4.5", name="Grasp", value="", order=12, known=None,
                                   speed=0.25, done=True, rooms=("kitchen", "hall"))),
                         ((), dict(seen=["coke_can"], info={"k": [1]})), (("a", 1), dict(b=2)),
                         ((), {})):
        stock, plain = Stock(*args, **fields), Plain(*args, **fields)
        assert dict(plain) == dict(stock) and hash(plain) == hash(stock)
        assert [type(v) for v in plain.values()] == [type(v) for v in stock.values()]
        assert type(plain.copy()) is Plain and dict(plain.copy()) == dict(plain)
        assert plain == Plain(*args, **fields) and not plain == stock  # another class
    engine = KnowledgeEngine()
    engine.reset()
    fact = engine.declare(StepFact(id="1.1", name="Navigation"))
    with pytest.raises(RuntimeError):
        fact["name"] = "Grasp"  # declared: frozen, as experta's facts are
    with pytest.raises(KeyError):
        fact["missing"]


def test_plain_facts_made_at_once_are_those_their_constructors_make():
    from btcbr.cognition.facts import Constraint, Profile, plain_facts

    plain = [(StepFact, dict(id="4.5", name="Grasp", value="", order=12)),
             (Profile, dict(id="u", age=-1, forbidden=("garage",), known=None, speed=0.25)),
             (Constraint, {})]
    odd = [*plain, (Constraint, dict(name="carry", value=["upright"]))]  # experta freezes it
    for made in (plain, odd):
        got, expected = plain_facts(made), [cls(**fields) for cls, fields in made]
        assert got == expected and [type(f) for f in got] == [type(f) for f in expected]
        assert [[type(v) for v in f.values()] for f in got] == \
            [[type(v) for v in f.values()] for f in expected]
        assert [hash(f) for f in got] == [hash(f) for f in expected]
        assert all(type(f.copy()) is type(f) and f.copy() == f for f in got)
    with pytest.raises(KeyError):
        plain_facts(plain)[0]["missing"]


def test_things_by_type_are_those_a_scan_of_the_house_finds():
    """`of_type`, `thing` and the rules' `things_of` (one look at each thing per Facts) answer
    as a scan over the knowledge does, types compared with ==: odd types, missing ones, a
    name that is also a type."""
    from btcbr.cognition.engine import CognitiveEngine

    house = {**KNOWLEDGE, "cup_2": {"type": "cup"}, "cup": {"type": "mug"}, "odd": {"type": 3},
             "bare": {}, "listed": {"type": ["cup"]}, "three": {"type": 3.0}}
    f = Facts(knowledge=house)
    engine = CognitiveEngine()._engine
    engine.begin(None, f)
    for word in ["cup", "mug", "coke", 3, "missing", "", "kitchen", *house]:
        scan = sorted(n for n, info in house.items() if info.get("type") == word)
        assert list(f.of_type(word)) == scan, word
        assert engine.things_of(word) == sorted(
            (n, info) for n, info in house.items() if n == word or info.get("type") == word)
        if word:
            named = (word, house[word]) if word in house else \
                (scan[0], house[scan[0]]) if scan else None
            assert f.thing(word) == named


def test_facts_are_made_at_once_only_of_values_experta_keeps():
    from btcbr.cognition.facts import Constraint, kept_facts

    assert kept_facts([(Constraint, dict(name="carry", value="upright"))]) is not None
    assert kept_facts([(Constraint, dict(name="carry", value=["upright"]))]) is None
