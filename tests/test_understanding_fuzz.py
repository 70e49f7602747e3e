"""Generated commands (verbs x things x places x second clauses, negations, questions) in six
houses and five profiles, answered at random from the questions' own choices: understanding
and planning never raise. (A rule that changed the request twice in one firing broke the
matcher on one of 5,500 such commands.) Deterministic: one seed."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from test_understanding import knowledge_of

from btcbr.casebase import CaseBase, parse
from btcbr.cognition import CognitiveEngine, Facts, load_profiles
from btcbr.cognition.profiles import as_known
from btcbr.cognition.request import Request
from btcbr.sim.world import load_world

DATA = Path(__file__).parent / "data"
HOUSES = (None, DATA / "loft.toml", DATA / "annex.toml", DATA / "cabin.toml",
          DATA / "flatshare.toml", DATA / "cottage.toml")
VERBS = ("bring me", "get", "take", "put", "throw away", "toss", "vacuum", "clean", "open",
         "close", "shut", "push", "pull", "go to", "come to", "find", "fetch", "give", "hand",
         "place", "move", "wait for", "guide", "take me to", "walk", "don't", "please",
         "is the", "can you", "I need", "I want")
THINGS = ("the coke", "a cup", "the book", "the can", "the mug", "the bottle", "the carton",
          "the box", "the door", "the kitchen door", "the guest", "grandma", "dad", "the nurse",
          "the remote", "the water", "a drink", "something", "the floor", "the apple",
          "the glasses", "the newspaper", "the wrapper", "")
PLACES = ("", "to the kitchen", "in the bedroom", "from the lounge", "on the desk",
          "into the bin", "to me", "to dad", "to the guest", "in the bin", "on the counter",
          "to the dock", "and then vacuum the kitchen", "tomorrow", "please", "now",
          "and the book")


@pytest.fixture(scope="module")
def world():
    houses = [knowledge_of(load_world(p)) for p in HOUSES]
    with CaseBase.open(":memory:") as casebase:
        yield houses, casebase, CognitiveEngine(), load_profiles()


def test_no_generated_command_breaks_understanding_or_planning(world):
    houses, casebase, engine, profiles = world
    rng = random.Random(7)
    planned = 0
    for _ in range(600):
        text = " ".join(w for w in (rng.choice(VERBS), rng.choice(THINGS), rng.choice(PLACES))
                        if w)
        user = rng.choice(sorted(profiles))
        profile = {"id": user, **profiles[user]}
        kb = as_known(profile, rng.choice(houses))
        query = parse(text, casebase.vocabulary.for_house(kb))
        facts = Facts(profile=profile, knowledge=kb, query=query)
        request = Request(engine, query, facts, casebase.choose)
        step = request.advance(None)
        for _ in range(3):
            if step.ask is None:
                break
            step = request.advance(rng.choice(["yes", "no", *step.ask.choices[:2], "whatever"]))
        if step.ask is None and step.stop is None and step.done is None and request.best:
            engine.plan(request.best.case, request.query, facts)
            planned += 1
    assert planned > 100  # (most commands reach a plan: the test covers planning too)
