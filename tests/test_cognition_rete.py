"""The tuned experta matcher (`btcbr.cognition.rete`) decides exactly as experta's own does."""

from __future__ import annotations

from dataclasses import replace

import pytest
from test_cognition_support import facts, result

from btcbr.casebase import parse
from btcbr.cognition import CognitiveEngine, load_profiles
from btcbr.cognition.rete import LeanReteMatcher
from btcbr.core.robot import Capabilities
from btcbr.paths import CASES_DIR
from btcbr.rtdl import load

CASES = sorted(CASES_DIR.glob("*.xml"))
COMMANDS = ("Bring me a coke", "Bring me a cup of tea in the kitchen", "I am thirsty",
            "Open the kitchen door", "Throw the can away", "Vacuum the bedroom")


def stock_engine() -> CognitiveEngine:
    """The same rule sets over experta's own matcher and strategy, as shipped (imported
    after btcbr.cognition, which makes experta importable on this Python)."""
    from experta.matchers import ReteMatcher
    from experta.strategies import DepthStrategy

    engine = CognitiveEngine()
    for phase, tuned in engine._engines.items():
        cls = type(tuned)
        stock = type(f"Stock{cls.__name__}", (cls,), {"__matcher__": ReteMatcher,
                                                        "__strategy__": DepthStrategy})
        engine._engines[phase] = stock()
    engine._engine = engine._engines["plan"]
    return engine


TUNED, STOCK = CognitiveEngine(), stock_engine()


def test_the_engines_differ_only_in_the_matcher():
    assert isinstance(TUNED._engines["plan"].matcher, LeanReteMatcher)
    assert not isinstance(STOCK._engines["plan"].matcher, LeanReteMatcher)


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_every_case_is_adapted_alike_for_every_user_and_command(path):
    case = load(path)
    given = [replace(facts(user=user), query=parse(command))
             for user in sorted(load_profiles()) for command in COMMANDS[::2]]
    given += [replace(f, capabilities=Capabilities(grippers=1, battery=0.2)) for f in given[:3]]
    for k, f in enumerate(given):
        if k % 2:
            TUNED.forget()  # cold or warm, the same decisions
        assert TUNED.plan(case, f.query, f) == STOCK.plan(case, f.query, f)


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_every_result_and_request_is_understood_alike(path):
    case = load(path)
    f = facts()
    outcomes = (("SUCCESS", ""), ("FAILURE", "not_visible"), ("FAILURE", "slipped"))
    for k, (_, step) in enumerate(case.steps()):
        r = result(case, step.id, *outcomes[k % len(outcomes)])
        assert TUNED.on_result(case, r, f) == STOCK.on_result(case, r, f)
    for command in COMMANDS:
        q = parse(command)
        assert TUNED.interpret(q, f) == STOCK.interpret(q, f)
