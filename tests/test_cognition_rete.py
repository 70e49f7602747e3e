"""The lean matcher (`btcbr.cognition.rete`) and engine cycle (`btcbr.cognition.cycle`) decide
exactly as experta's own do: the same records and adapted cases from the engine, and the same
activations from the matcher after every change, on the shipped rules and on rules that use
every construct experta offers."""

from __future__ import annotations

import functools
import itertools
import random
from collections.abc import Callable
from dataclasses import replace

import pytest

import btcbr.cognition  # noqa: F401  (first: it makes experta importable on this Python)

# isort: split
from experta import (
    AS,
    EXISTS,
    FORALL,
    MATCH,
    NOT,
    OR,
    TEST,
    Fact,
    Field,
    KnowledgeEngine,
    L,
    P,
    Rule,
    W,
)
from experta.fact import InitialFact
from experta.matchers import ReteMatcher
from experta.matchers.rete.check import FeatureCheck, TypeCheck
from test_cognition_support import SEEN_CAN, facts, result

from btcbr.casebase import parse
from btcbr.cognition import CognitiveEngine, load_profiles, ops
from btcbr.cognition.cycle import LeanEngine, LeanFactList
from btcbr.cognition.facts import Phase
from btcbr.cognition.rete import DepthStrategy, LeanReteMatcher
from btcbr.core.robot import Capabilities
from btcbr.dialogue import Question
from btcbr.paths import CASES_DIR
from btcbr.rtdl import load

CASES = sorted(CASES_DIR.glob("*.xml"))
COMMANDS = ("Bring me a coke", "Bring me a cup of tea in the kitchen", "I am thirsty",
            "Open the kitchen door", "Throw the can away", "Vacuum the bedroom")
# odd but fair commands (the hostile-command tests' fair text, unknown words, places the
# house lacks, other objects and containers) and every shipped case's own phrasing
VARIED = ("bring me a cöke", "gieß die Blumen ☕", "bring me\ta coke\n", "Bring me the book",
          "bring me a glass of water from the garage", "fetch the cup in the living room",
          "bring me a can of coke", "close the bedroom door", "wait for the doorbell",
          "guide the guest to the kitchen", "bring me something", "coke", "",
          *sorted({load(p).metadata.description for p in CASES}))


EXPERTAS_CYCLE = {name: getattr(KnowledgeEngine, name)
                  for name in ("reset", "declare", "run", "get_deffacts")}


def experta_declare_checked(engine: KnowledgeEngine, checked: int, *facts: Fact) -> object:
    """What `LeanEngine.declare_checked` stands for: experta's declare, every fact checked."""
    return KnowledgeEngine.declare(engine, *facts)


def experta_reset_declare(engine: KnowledgeEngine, checked: int, *facts: Fact,
                          distinct: bool = False) -> object:
    """What `LeanEngine.reset_declare` stands for: experta's reset, then its declare (which
    finds out for itself that no two facts are equal)."""
    KnowledgeEngine.reset(engine)
    return KnowledgeEngine.declare(engine, *facts)


def stock_engine() -> CognitiveEngine:
    """The same rule sets over experta's own matcher, strategy and engine cycle, as shipped
    (imported after btcbr.cognition, which makes experta importable on this Python), but for
    the tie-break of equal keys (experta's follows PYTHONHASHSEED)."""
    from experta.strategies import DepthStrategy as StockDepthStrategy

    class TieBrokenDepthStrategy(StockDepthStrategy):
        """experta's key, then the rule written first (`first`, as the engine sets it)."""

        def get_key(self, activation):  # noqa: ANN001, ANN202 - experta's signature
            salience, facts = super().get_key(activation)
            return salience, facts, -self.first.get(activation.rule._wrapped, 0)

    engine = CognitiveEngine()
    for phase, tuned in engine._engines.items():
        cls = type(tuned)
        stock = type(f"Stock{cls.__name__}", (cls,), {
            **EXPERTAS_CYCLE, "declare_checked": experta_declare_checked,
            "reset_declare": experta_reset_declare,
            "__matcher__": ReteMatcher, "__strategy__": TieBrokenDepthStrategy})
        engine._engines[phase] = stock()
    engine._engine = engine._engines["plan"]
    return engine


TUNED, STOCK = CognitiveEngine(), stock_engine()


def test_the_engines_differ_only_in_the_matcher_and_cycle():
    tuned, stock = TUNED._engines["plan"], STOCK._engines["plan"]
    assert isinstance(tuned.matcher, LeanReteMatcher)
    assert not isinstance(stock.matcher, LeanReteMatcher)
    assert isinstance(tuned.facts, LeanFactList)
    assert tuned.strategy.first == stock.strategy.first and len(tuned.strategy.first) > 20
    for name, method in EXPERTAS_CYCLE.items():
        assert getattr(type(stock), name) is method
        assert getattr(type(tuned), name) is not method
    assert type(stock).declare_checked is experta_declare_checked
    assert type(stock).reset_declare is experta_reset_declare


def test_forgetting_leaves_nothing_of_the_last_run():
    engine = CognitiveEngine()
    f = facts()
    engine.plan(load(CASES[0]), f.query, f)
    assert len(engine._engines["plan"].facts) > 10
    engine.forget()
    for tuned in engine._engines.values():
        assert not tuned.facts and not tuned.agenda.activations
        assert tuned.matcher._empty and not any(
            getattr(node, "left", None) or getattr(node, "right", None) or
            getattr(node, "memory", None) for node in tuned.matcher._memories)


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_every_case_is_adapted_alike_for_every_user_and_command(path):
    case = load(path)
    given = [replace(facts(user=user), query=parse(command))
             for user in sorted(load_profiles()) for command in COMMANDS[::2]]
    given += [replace(f, capabilities=Capabilities(grippers=1, battery=0.2)) for f in given[:3]]
    given += [replace(facts(), query=parse(text)) for text in VARIED if text.strip()]
    given += [replace(f, knowledge={}) for f in given[-4:]]
    for k, f in enumerate(given):
        if k % 2:
            TUNED.forget()  # the call bench/plan.py makes before every plan changes nothing
        assert TUNED.plan(case, f.query, f) == STOCK.plan(case, f.query, f)


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_every_result_and_request_is_understood_alike(path):
    case = load(path)
    f = facts()
    outcomes = (("SUCCESS", "", SEEN_CAN), ("FAILURE", "not_visible", {}),
                ("FAILURE", "slipped", {}), ("SUCCESS", "", {"grasp": "box"}))
    for k, (_, step) in enumerate(case.steps()):
        status, reason, data = outcomes[k % len(outcomes)]
        r = result(case, step.id, status, reason, **data)
        assert TUNED.on_result(case, r, f) == STOCK.on_result(case, r, f)
    for command in COMMANDS + VARIED:
        q = parse(command)
        assert TUNED.interpret(q, f) == STOCK.interpret(q, f)


ASKS = (ops.Ask("Shall I bring a can of coke instead?", "yesno", (), "container", ("can",)),
        ops.Ask("Which one?", "choice", ("a can of coke", "a cup of coke", "no, thanks"),
                "container", ("can", "cup", "")),
        ops.Ask("Where is it?", "choice", ("kitchen", "living room"), "where",
                ("kitchen", "living_room")))
ANSWERS = ("yes", "no", "the cup please", "in the living room", "I don't know", "never mind",
           "ja", "")


@pytest.mark.parametrize("path", CASES[::3], ids=lambda p: p.stem)
def test_every_answer_is_understood_alike(path):
    case = load(path)
    for ask, text in itertools.product(ASKS, ANSWERS):
        q = Question(1, ask.text, ask.kind, ask.choices)
        f = facts().after_ask(ask, q)
        assert TUNED.on_answer(case, q, text, f) == STOCK.on_answer(case, q, text, f)


def test_a_field_test_answers_as_experta_checks_it():
    """Literal, wildcard and predicate constraints, alone and combined, on values of several
    types (numpy's compare to arrays of booleans, not to bools)."""
    import numpy as np

    from btcbr.cognition.rete import _fact_test, _path_test

    hows = [L(1), "x" << L(1), W(), MATCH.v, P(bool), "p" << P(bool), MATCH.v & P(bool),
            L(1) | L(2), MATCH.v & L(np.int64(2)), L(1) & P(bool), (L(0) | L(1)) & MATCH.v]
    values = [0, 1, 2, "", "a", None, (), (1,), np.int64(1), np.float64(2.0), True]
    def outcome(test: Callable, fact: Fact) -> object:
        try:
            got = test(fact)
        except ValueError as error:  # e.g. an array's truth value: raised alike
            return type(error)
        return type(got), got

    def as_path(answer: object) -> object:
        """What a path of that one check leaves: no context when the check fails, else its
        bindings (none when it answers True)."""
        if answer is ValueError:
            return answer
        _, got = answer
        return None if not got else {} if got is True else got

    for how in hows:
        check = FeatureCheck("f", how)
        path = _path_test([TypeCheck(A), check], A).test()
        for value in values:
            fact = A(f=value)
            expected = outcome(check, fact)
            assert outcome(_fact_test(check), fact) == expected, (how, value)
            got = outcome(path, fact)
            assert (got if got is ValueError else got[1]) == as_path(expected), (how, value)
        assert _fact_test(check)(A()) is check(A()) is False  # no such field
        assert path(A()) is None


# -- the matcher alone: activations after every change ------------------------------------
class A(Fact):
    """x, z: small ints."""


class B(Fact):
    """x, y: small ints."""


class C(Fact):
    """positional (a, b), or v: a mapping."""


class D(Fact):
    """w, with a default."""

    w = Field(int, default=1)


class Every(KnowledgeEngine):
    """A rule for each construct experta's network has: joins on one and on two shared
    bindings, negation (leading and inner), OR, EXISTS, FORALL, TEST between patterns,
    literal, wildcard, predicate, and/or/not field constraints, a binding used twice in one
    pattern, positional fields, nested accessors and fact bindings, and two patterns one fact
    may match both.
    Firing logs the rule and its bindings, and some rules change working memory as they
    fire."""

    def __init__(self) -> None:
        super().__init__()
        self.log: list = []

    def note(self, name: str, **context: object) -> None:
        self.log.append((name, sorted((k, repr(v)) for k, v in context.items())))

    @Rule(A(x=MATCH.x), B(x=MATCH.x, y=MATCH.y))
    def join(self, x, y):
        self.note("join", x=x, y=y)

    @Rule(A(x=MATCH.x, z=MATCH.z), B(x=MATCH.z, y=MATCH.x))
    def join_twice(self, x, z):  # (a join on two bindings)
        self.note("join_twice", x=x, z=z)

    @Rule(A(x=MATCH.x), NOT(B(x=MATCH.x)), salience=2)
    def unmatched(self, x):
        self.note("unmatched", x=x)

    @Rule(NOT(C()), salience=-1)
    def no_c(self):
        self.note("no_c")

    @Rule(OR(A(x=1), B(y=2)))
    def either(self):
        self.note("either")

    @Rule(EXISTS(B(y=MATCH.y)))
    def some_b(self):
        self.note("some_b")

    @Rule(FORALL(A(x=MATCH.x), B(x=MATCH.x)))
    def all_a_have_b(self):
        self.note("all_a_have_b")

    @Rule(AS.a << A(x=~L(1)), B(x=MATCH.x), salience=1)
    def not_one(self, a, x):
        self.note("not_one", a=a, x=x)
        if x == 3:
            self.retract(a)

    @Rule(A(x=MATCH.x & P(lambda v: v > 1) | L(0)), B(y=~MATCH.x))
    def and_or(self, x=None):  # x is bound on the first branch only
        self.note("and_or", x=x)

    @Rule(A(x=MATCH.x, z=MATCH.x))
    def same_twice(self, x):
        self.note("same_twice", x=x)

    @Rule(A(x=MATCH.x), TEST(lambda x: x % 2 == 0), B(y=MATCH.x), salience=3)
    def tested(self, x):
        self.note("tested", x=x)

    @Rule(B(x=MATCH.x, y=MATCH.y), TEST(lambda *, x, y: x == y), salience=-1)
    def keyword_test(self, x, y):  # (its parameters can only be given by name)
        self.note("keyword_test", x=x, y=y)

    @Rule(AS.c << C(MATCH.a, W()), B(x=MATCH.a))
    def positional(self, c, a):
        self.note("positional", c=c, a=a)
        self.modify(c, _1=a + 1)

    @Rule(C(v__k=MATCH.k), A(z=MATCH.k))
    def nested(self, k):
        self.note("nested", k=k)

    @Rule(D(w=MATCH.w), A(x=MATCH.w), salience=1)
    def defaulted(self, w):
        self.note("defaulted", w=w)

    @Rule(B(y=0), A(x=2))
    def literal_zero(self):
        self.note("literal_zero")

    @Rule(B(y=1, x=MATCH.x), NOT(A(x=MATCH.x)), salience=1)
    def literal_one(self, x):
        self.note("literal_one", x=x)

    @Rule(A(x=2), A(z=2), salience=-2)  # one fact may match both: a token of it twice
    def two_twos(self):
        self.note("two_twos")

    @Rule(A(x=MATCH.x), A(z=MATCH.x), NOT(B(x=MATCH.x)), salience=-3)
    def crossed(self, x):
        self.note("crossed", x=x)

    @Rule(A(x=P(lambda v: v == 3)), NOT(B()), NOT(C()))
    def lonely_three(self):
        self.note("lonely_three")
        self.declare(B(x=3, y=0))


def facts_of(rng: random.Random, kinds: dict[type, list[dict]], n: int) -> list[Fact]:
    return [cls(**rng.choice(choices)) for cls, choices in
            (rng.choice(list(kinds.items())) for _ in range(n))]


SMALL = [dict(x=x, z=z) for x in range(-1, 4) for z in range(3)]
EVERY_KINDS = {A: SMALL + [dict(x=1), dict(z=2)],  # some fields missing
               B: [dict(x=x, y=y) for x in range(4) for y in range(3)] + [dict(y=2), {}]
               + [dict(x=1, y=y) for y in (1.0, True, (1,), "1", None)],  # 1, or not
               C: [{"v": {"k": k}} for k in range(3)], D: [dict(w=2), {}]}


def activations(pairs: tuple[list, list]) -> list:
    """What the agenda sees of one change: per conflict-set node in order, the rule and the
    (facts, bindings) of its activations made and unmade (an unnamed pattern's binding is
    named after the pattern object, which each network builds anew: its fact is in facts)."""
    def canon(acts: list) -> list:
        out = []
        for rule, group in itertools.groupby(acts, key=lambda a: a.rule):
            out.append((rule._wrapped.__name__, sorted(
                (sorted(f["__factid__"] for f in a.facts),
                 sorted((k, repr(v)) for k, v in a.context.items()
                        if not k.startswith("__pattern_"))) for a in group)))
        return out
    added, removed = pairs
    return [canon(list(added)), canon(list(removed))]


def drive(engine: KnowledgeEngine, kinds: dict[type, list[dict]], seed: int,
          *given: Fact) -> int:
    """Random declares and retracts (after `given`, which stay), given to experta's matcher
    and the lean one at once: after every change both hand the agenda the same activations.
    Returns how many."""
    rng = random.Random(seed)
    stock, lean = ReteMatcher(engine), LeanReteMatcher(engine)
    ids = itertools.count()
    live: list[Fact] = []
    first = [InitialFact(), *given]
    for fact in first:
        fact.__factid__ = next(ids)
    assert activations(stock.changes(first, [])) == activations(lean.changes(first, []))
    made = 0
    for _ in range(60):
        adding = facts_of(rng, kinds, rng.randint(0, 4))
        for fact in adding:
            fact.__factid__ = next(ids)
        deleting = rng.sample(live, min(len(live), rng.randint(0, 2)))
        live = [f for f in live if f not in deleting] + adding
        expected = stock.changes(adding, deleting)
        assert activations(expected) == activations(lean.changes(adding, deleting))
        made += len(expected[0]) + len(expected[1])
    stock.reset()
    lean.reset()
    again = facts_of(rng, kinds, 6)
    for fact in again:
        fact.__factid__ = next(ids)
    assert activations(stock.changes(again, [])) == activations(lean.changes(again, []))
    return made


def test_the_alpha_index_leaves_a_fact_only_the_paths_of_its_value():
    every, index = LeanReteMatcher(Every())._roots[B]
    field, buckets, rest = index
    assert field == "y" and {0, 1, 2} <= set(buckets)

    def paths(send: Callable) -> int:
        return send.source.count("ctx = ")
    assert all(paths(rest) < paths(some) <= paths(every) for some in buckets.values())


@pytest.mark.parametrize("seed", range(12))
def test_every_construct_gets_the_same_activations(seed):
    assert drive(Every(), EVERY_KINDS, seed) > 50


def test_every_construct_fires_alike_in_the_engine():
    """experta's engine and matcher against the lean ones: the same firings, fact list (ids
    and contents) and agenda, duplicates refused alike, with rules that declare, modify and
    retract as they fire."""
    class Stock(Every):
        __matcher__ = ReteMatcher

    class Lean(LeanEngine, Every):
        __matcher__ = LeanReteMatcher
        __strategy__ = DepthStrategy

    rng = random.Random(7)
    fired = 0
    for _ in range(30):
        given = facts_of(rng, EVERY_KINDS, rng.randint(1, 7))
        seen = []
        for cls in (Stock, Lean):
            engine = cls()
            engine.reset()
            declared = [engine.declare(*(type(f)(**f) for f in given[:2]))]
            declared += [engine.declare(type(f)(**f)) for f in given]  # some are duplicates
            engine.run(200)
            engine.declare(*(type(f)(**f) for f in given[-2:]))
            seen.append((engine.log, [None if f is None else f["__factid__"] for f in declared],
                         [(i, repr(f)) for i, f in engine.facts.items()],
                         [(a.rule._wrapped.__name__, a.key[:2])  # (no tie-break given)
                          for a in engine.agenda.activations]))
        assert seen[0] == seen[1]
        fired += len(seen[0][0])
    assert fired > 100  # the rules do fire


class Joins(KnowledgeEngine):
    """Joins, a test and a negation inside: no pattern takes the initial fact."""

    def __init__(self) -> None:
        super().__init__()
        self.log: list = []

    @Rule(A(x=MATCH.x), B(x=MATCH.x, y=MATCH.y), salience=2)
    def joined(self, x, y):
        self.log.append(("joined", x, y))

    @Rule(B(y=MATCH.y), NOT(A(z=MATCH.y)), TEST(lambda y: y != 1))
    def unblocked(self, y):
        self.log.append(("unblocked", y))
        self.declare(A(x=9, z=y))


@pytest.mark.parametrize("rules", [Joins, Every],
                         ids=["initial-fact-untaken", "initial-fact-taken"])
def test_a_reset_and_a_declaration_in_one_pass_are_a_reset_then_the_declaration(rules):
    """`reset_declare` (one declaration with the initial fact when no pattern takes it)
    against experta's reset and declare, after runs that left facts, and with duplicates:
    the same answers, fact list, agenda and firings."""
    class Lean(LeanEngine, rules):
        __matcher__ = LeanReteMatcher
        __strategy__ = DepthStrategy

    assert Lean().matcher.takes(InitialFact) is (rules is Every)
    rng = random.Random(11)
    for _ in range(20):
        runs = [facts_of(rng, EVERY_KINDS, rng.randint(0, 6)) for _ in range(3)]
        seen = []
        for one_pass in (False, True):
            engine = Lean()
            log = []
            for given in runs:
                copies = [type(f)(**f) for f in given + given[:1]]  # the last a duplicate
                if one_pass:
                    answer = engine.reset_declare(0, *copies)
                else:
                    engine.reset()
                    answer = engine.declare_checked(0, *copies)
                log.append((None if answer is None else answer["__factid__"],
                            [(i, repr(f)) for i, f in engine.facts.items()],
                            [(a.rule._wrapped.__name__, a.key) for a in engine.agenda.activations]))
                engine.run(200)
                log.append(list(engine.log))
            seen.append(log)
        assert seen[0] == seen[1]
        assert any(entry[1] for entry in seen[0][::2])  # facts were declared


class E(Fact):
    """Any fields: no rule names it."""


def test_duplicates_are_refused_whatever_the_order_of_their_keys():
    """experta's duplicate rule (same class, same items) against the lean fact list's
    identities (values in the class's key order): facts given with their keys in other
    orders, with fewer or more keys, positional ones, declared alone and in batches, the
    same fact list and answers; retracted ones may come again."""
    class Lean(LeanEngine, Every):
        __matcher__ = LeanReteMatcher
        __strategy__ = DepthStrategy

    rng = random.Random(3)
    kinds = [dict(x=1, z=2), dict(z=2, x=1), dict(x=1), dict(z=2), dict(x=1, z=2, w=3),
             dict(w=3, z=2, x=1), dict(x=(1, 2), z="2"), dict(z="2", x=(1, 2)), {}]
    for _ in range(20):
        batches = [[rng.choice(kinds) for _ in range(rng.randint(1, 4))] for _ in range(6)]
        seen = []
        for cls in (Every, Lean):
            engine = cls()
            engine.reset()
            answers = []
            for k, batch in enumerate(batches):
                given = [E(**fields) for fields in batch] + [C(k % 2, 0)]
                answers.append(engine.declare(*given))
                if k % 3 == 2 and len(engine.facts) > 2:  # one of them goes: it may come again
                    engine.retract(list(engine.facts.values())[1])
            seen.append(([None if a is None else a["__factid__"] for a in answers],
                         [(i, repr(f)) for i, f in engine.facts.items()]))
        assert seen[0] == seen[1]


@pytest.mark.parametrize("rules", [Joins, Every],
                         ids=["initial-fact-untaken", "initial-fact-taken"])
def test_distinct_facts_counted_later_are_refused_and_retracted_as_experta_does(rules):
    """`reset_declare(..., distinct=True)`, whose facts' identities are counted only when a
    later declaration or retraction asks (`LeanFactList.reference_counter`), against experta's
    reset and declare: then duplicates of them declared (refused), some retracted and given
    again, while the rules fire (some declare): the same answers, fact list, agenda and log."""
    class Lean(LeanEngine, rules):
        __matcher__ = LeanReteMatcher
        __strategy__ = DepthStrategy

    rng = random.Random(5)
    for _ in range(20):
        given = list({frozenset(f.items()) | {type(f)}: f for f in facts_of(
            rng, EVERY_KINDS, rng.randint(1, 6))}.values())  # no two equal
        later = facts_of(rng, EVERY_KINDS, 3) + given[:2]  # the last ones duplicates
        seen = []
        for lean in (False, True):
            engine = Lean() if lean else rules()
            copies = [type(f)(**f) for f in given]
            if lean:
                answer = engine.reset_declare(0, *copies, distinct=True)
            else:
                engine.reset()
                answer = engine.declare(*copies)
            log = [None if answer is None else answer["__factid__"]]
            engine.run(200)
            for k, fact in enumerate(later):
                if k == 2 and len(engine.facts) > 2:  # one goes: it may come again
                    engine.retract(list(engine.facts.values())[1])
                answer = engine.declare(type(fact)(**fact))
                log.append(None if answer is None else answer["__factid__"])
                engine.run(200)
            seen.append((log, [(i, repr(f)) for i, f in engine.facts.items()],
                         [(a.rule._wrapped.__name__, sorted(map(repr, a.facts)))
                          for a in engine.agenda.activations], list(engine.log)))
        assert seen[0] == seen[1]


@pytest.mark.parametrize("bad", [A(x=P(bool)), A(x__y=1), A(**{"_x__y_": 1}), "A(x=1)"])
def test_an_undeclarable_fact_is_refused_as_experta_refuses_it(bad):
    class Lean(LeanEngine, Every):
        __matcher__ = LeanReteMatcher

    refusals = []
    for engine in (Every(), Lean()):
        engine.reset()
        with pytest.raises(Exception) as refused:
            engine.declare(A(x=1), bad)
        said = str(refused.value) if isinstance(bad, Fact) else ""  # (a str: no such method)
        refusals.append((type(refused.value), said, len(engine.facts)))
    assert refusals[0] == refusals[1]


@functools.cache
def _seen() -> dict[str, dict[type, list[dict]]]:
    """Per phase, facts of the shipped kinds with the values real runs give them, fields mixed
    between facts of a kind: random facts that do meet the shipped networks (and whose values
    have the types the rules' tests expect)."""
    seen: dict[str, dict[type, list[dict]]] = {phase: {} for phase in TUNED._engines}

    def keep(_: object) -> None:
        for phase, engine in TUNED._engines.items():
            for fact in engine.facts.values():
                if not isinstance(fact, InitialFact):
                    seen[phase].setdefault(type(fact), []).append(fact.as_dict())

    outcomes = (("SUCCESS", "", SEEN_CAN), ("FAILURE", "not_visible", {}),
                ("SUCCESS", "", {"grasp": "box"}), ("FAILURE", "slipped", {}))
    for path in CASES:
        case = load(path)
        for command in COMMANDS:
            f = replace(facts(), query=parse(command))
            keep(TUNED.interpret(f.query, f))
            keep(TUNED.plan(case, f.query, f))
            for k, (_, step) in enumerate(case.steps()):
                keep(TUNED.on_result(case, result(case, step.id, *outcomes[k % 4][:2],
                                                  **outcomes[k % 4][2]), f))
            for ask, text in zip(ASKS, ANSWERS, strict=False):
                q = Question(1, ask.text, ask.kind, ask.choices)
                keep(TUNED.on_answer(case, q, text, f.after_ask(ask, q)))
    rng = random.Random(0)
    return {phase: {cls: [{k: (rng.choice(given).get(k, v) if rng.random() < 0.3 else v)
                           for k, v in rng.choice(given).items()} for _ in range(80)]
                    for cls, given in sorted(kinds.items(), key=lambda kv: kv[0].__name__)
                    if cls is not Phase}  # (by name: not by what earlier tests left declared)
            for phase, kinds in seen.items()}


@pytest.mark.parametrize("phase", ["request", "plan", "result", "answer"])
def test_the_shipped_networks_get_the_same_activations(phase):
    kinds = _seen()[phase]
    assert len(kinds) >= 3
    made = 0  # (random facts meet the rules by chance: seeds until enough activations came)
    for seed in range(40):
        made += drive(TUNED._engines[phase], kinds, seed, Phase(name=phase))
        if seed >= 5 and made > 20:
            break
    assert made > 20


# -- the firing order: the same whatever the hash seed ------------------------------------
FIRINGS = """
import logging, sys
sys.path.insert(0, sys.argv[1])
from dataclasses import replace
import btcbr.cognition  # first: it makes experta importable on this Python
from experta import watchers
from test_cognition_support import facts, result
from btcbr.casebase import parse
from btcbr.cognition import CognitiveEngine
from btcbr.paths import CASES_DIR
from btcbr.rtdl import load

class Firings(logging.Handler):
    def emit(self, record):  # FIRE <n> <rule>: <its facts, from a set>
        n, rule, facts = record.args
        print("FIRE", n, rule, sorted(facts.split(", ")))

watchers.RULES.setLevel(logging.INFO)
watchers.RULES.addHandler(Firings())
watchers.RULES.propagate = False
engine = CognitiveEngine()
for path in sorted(CASES_DIR.glob("*.xml")):
    case = load(path)
    for command in sys.argv[2:]:
        f = replace(facts(), query=parse(command))
        print(engine.interpret(f.query, f))
        print(engine.plan(case, f.query, f))
    for _, step in list(case.steps())[:4]:
        print(engine.on_result(case, result(case, step.id, "FAILURE", "slipped"), facts()))
"""


def test_the_rules_fire_in_the_same_order_whatever_the_hash_seed():
    """Rules of equal salience on the same facts (fit_doors_to_house, fit_furniture_to_house)
    fire in definition order; experta's own order changed with PYTHONHASHSEED (0 and 6 differ
    on these commands). Each run in a process of its own: the firings (watched through experta's
    RULES watcher) and records."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    commands = ("Bring me a coke", "Throw the can away", "Open the kitchen door",
                "bring me a glass of water from the garage", "I am thirsty")
    runs = {}
    for seed in (0, 6, 9, 13):
        run = subprocess.run([sys.executable, "-c", FIRINGS, str(Path(__file__).parent),
                              *commands], env={**os.environ, "PYTHONHASHSEED": str(seed)},
                             capture_output=True, text=True, check=True)
        runs[seed] = run.stdout
    assert runs[0].count("FIRE") > 300
    assert "fit_doors_to_house" in runs[0] and "fit_furniture_to_house" in runs[0]
    assert all(out == runs[0] for out in runs.values())
