"""experta's engine cycle (fact list, declare, reset, run loop), without its overhead.

With the matcher made lean (`rete.py`), most of a plan's adaptation went to experta's engine
around it: every declared fact is checked key by key through method calls (`is_special`,
`has_nested_accessor`), every firing formats its log line whether or not anyone logs, and a
reset rebuilds its deffacts by signature. `LeanEngine` is `KnowledgeEngine` with lean twins of
`reset`, `declare`, `retract` and `run` that do what experta's do in the same order: the same
checks and errors, the same fact ids and duplicate rule, the same activations handed to the
same strategy, the same firings; experta's watchers still log facts, activations and firings
when watched. Rules stay written as experta `Rule`s on a `KnowledgeEngine`.
"""

from __future__ import annotations

import logging
from collections import Counter, deque
from collections.abc import Callable
from itertools import chain, repeat
from typing import Any

from experta import KnowledgeEngine, Rule, watchers
from experta.agenda import Agenda
from experta.conditionalelement import ConditionalElement
from experta.fact import Fact, InitialFact
from experta.factlist import FactList

_INFO = logging.INFO


def _special(key: object) -> bool:
    """experta's `Fact.is_special`: a `__name__` key the engine sets (fact id, binding)."""
    return isinstance(key, str) and key.startswith("__") and key.endswith("__")


def _check_declarable(facts: tuple) -> None:
    """experta's checks before a declaration, with its errors: no conditional elements among
    the values, no nested accessor (a double underscore inside a key)."""
    if any(f.has_field_constraints() for f in facts):
        raise TypeError("Declared facts cannot contain conditional elements")
    if any(f.has_nested_accessor() for f in facts):
        raise KeyError("Cannot declare facts containing double underscores as keys.")


NOT_PLAIN = object()  # `declare_plain`'s answer when a fact is not plain (nothing declared)
_ORDERS: dict[type, tuple] = {}  # a fact class -> the keys its identities list values by
_SETDEFAULT: Callable[..., Any] = dict.setdefault  # (vars: a mapping proxy, to mypy)
_KEPT_KINDS = frozenset((str, int, float, bool, type(None), tuple))  # no conditional elements


def _identity(cls: type, keys: tuple, values: tuple) -> tuple:
    """A fact's identity for the duplicate rule from its class and its (non-special) keys and
    values: equal for two facts exactly when experta's ids (the frozenset of the class and
    the items) are. A tuple of its values in the order of its class's keys (`_ORDERS`: the
    keys of the first fact of the class identified) when it has the same keys, else the set
    of its items (never equal to a tuple)."""
    order = _ORDERS.setdefault(cls, keys)
    if keys == order:
        return cls, values
    if len(keys) == len(order) and set(keys) == set(order):
        by_key = dict(zip(keys, values, strict=True))
        return cls, tuple([by_key[k] for k in order])
    return cls, frozenset(zip(keys, values, strict=True))


def _identities(classes: list, keys: list, values: list) -> list[tuple]:
    """The identities (`_identity`) of facts of these classes, keys and values: at once when
    each is keyed as its class is."""
    if list(map(_ORDERS.get, classes)) == keys:
        return list(zip(classes, values, strict=True))
    return list(map(_identity, classes, keys, values))


class LeanFactList(FactList):
    """experta's `FactList`: the same ids, duplicate rule and change lists, computed inline.

    experta identifies a fact, for its duplicate rule, by the frozenset of its class and its
    items (but the special ones): building that set costs more than declaring the fact. Here
    its identity is its class and its values, in its class's key order (`_identity`). The
    identities of a batch of distinct facts declared into an empty list (`declare_plain`'s
    `distinct`: how every run of the engine begins) are counted when first asked for (by a
    later declaration or a retraction): most runs declare nothing after it."""

    last_index: int  # (experta's, set by its constructor)

    def __init__(self) -> None:
        self._uncounted: list = []  # declared facts whose identities are not counted yet
        super().__init__()

    @property
    def reference_counter(self) -> Counter:
        """experta's count of the declared facts by identity, the uncounted ones counted now
        (each holds its `__factid__` by now, set last: not part of its identity)."""
        if self._uncounted:
            facts, self._uncounted = self._uncounted, []
            self._counter.update(_identities(list(map(type, facts)),
                                             [k[:-1] for k in map(tuple, facts)],
                                             [v[:-1] for v in map(tuple, map(dict.values,
                                                                             facts))]))
        return self._counter

    @reference_counter.setter
    def reference_counter(self, counter: Counter) -> None:
        self._counter = counter

    def _get_fact_id(self, fact: Any) -> tuple:  # experta's retract asks for it
        items = [(k, v) for k, v in fact.items() if not _special(k)]
        return _identity(type(fact), tuple([k for k, _ in items]), tuple([v for _, v in items]))

    def declare(self, fact: Any) -> Any:
        if not isinstance(fact, Fact):
            raise ValueError("The fact must descend the Fact class.")
        if fact.__fields__:
            fact.validate()
        return self._add(fact, self._get_fact_id(fact))

    def declare_plain(self, facts: tuple, checked: int = 0, distinct: bool = False) -> Any:
        """`declare` of each of `facts`, the last one's answer, when experta's checks before a
        declaration pass on all of them and none holds a special key: `Fact`s keyed by
        strings without a double underscore (or as an identified fact of their class is), no
        value a conditional element; else NOT_PLAIN, nothing declared. Checked, identified and
        declared over all of them at once (builtins looping), one by one only when a class
        validates its fields, the watcher logs or one is a duplicate. A declared fact's hash
        (which experta computes from all its items on first use, and keeps) is its index
        instead, at no cost: equal facts (same class and items, the index included) hash
        alike still. The values of the first `checked` facts are not looked at: their maker
        checked they are of types experta's `freeze` keeps (none a conditional element).
        `distinct`: their maker knows them to be `Fact`s keyed by strings without a double
        underscore, no two equal; declared into an empty list, none is then a duplicate, and
        their identities are counted when first needed (`reference_counter`)."""
        if distinct and not (self or self._uncounted or self._counter or self.duplication):
            tail = list(map(tuple, map(dict.values, facts[checked:])))
            kinds = set(map(type, chain.from_iterable(tail)))
            if not kinds <= _KEPT_KINDS and any(issubclass(kind, ConditionalElement)
                                                for kind in kinds):
                return NOT_PLAIN
            if not self._declared_at_once(facts):
                return self._declare_each(facts, _identities(
                    list(map(type, facts)), list(map(tuple, facts)),
                    list(map(tuple, map(dict.values, facts)))))
            self._uncounted = list(facts)
            return facts[-1] if facts else None
        classes: list[Any] = list(map(type, facts))
        orders = list(map(_ORDERS.get, classes))
        if None in orders and not all(isinstance(fact, Fact) for fact in facts):
            return NOT_PLAIN
        keys = list(map(tuple, facts))
        canonical = orders == keys  # each keyed as its class is
        if not canonical and not all(type(k) is str and "__" not in k
                                     for shape in keys for k in shape):
            return NOT_PLAIN
        values = list(map(tuple, map(dict.values, facts)))
        kinds = set(map(type, chain.from_iterable(values[checked:])))
        if not kinds <= _KEPT_KINDS and any(issubclass(kind, ConditionalElement)
                                            for kind in kinds):
            return NOT_PLAIN
        identities = list(zip(classes, values, strict=True)) if canonical else \
            list(map(_identity, classes, keys, values))
        if not self._at_once(classes):
            return self._declare_each(facts, identities)
        counter = self.reference_counter
        known = len(counter)
        counter.update(identities)
        if not self.duplication and len(counter) - known < len(identities):  # a duplicate
            counter.subtract(identities)
            for fact_id in identities:
                if fact_id in counter and counter[fact_id] <= 0:
                    del counter[fact_id]
            return self._declare_each(facts, identities)
        self._number(facts)
        return facts[-1] if facts else None

    @staticmethod
    def _at_once(classes: Any) -> bool:
        """Whether facts of these classes may be declared at once: none validates its fields
        and the watcher does not log."""
        return not (any(cls.__fields__ for cls in set(classes))
                    or watchers.FACTS.isEnabledFor(_INFO))

    def _declared_at_once(self, facts: tuple) -> bool:
        """`facts` (no duplicates among them or the declared ones) declared at once, if they
        may be (`_at_once`)."""
        if not self._at_once(map(type, facts)):
            return False
        self._number(facts)
        return True

    def _number(self, facts: tuple) -> None:
        """`facts` declared at once: each its index (and hash, see `declare_plain`), in the
        list and among the added."""
        start = self.last_index
        ids = range(start, start + len(facts))
        deque(map(dict.__setitem__, facts, repeat("__factid__"), ids), 0)
        deque(map(_SETDEFAULT, map(vars, facts), repeat("_hash"), ids), 0)  # see above
        self.update(zip(ids, facts, strict=True))
        self.last_index = start + len(facts)
        self.added.extend(facts)

    def _declare_each(self, facts: tuple, identities: list) -> Any:
        """`declare_plain` one fact after the other, as experta declares them."""
        counter, added, duplication = self.reference_counter, self.added, self.duplication
        logged = watchers.FACTS.isEnabledFor(_INFO)
        last = None
        for fact, fact_id in zip(facts, identities, strict=True):
            if fact.__fields__:
                fact.validate()
            if fact_id in counter and not duplication:
                last = None
                continue
            idx = self.last_index
            dict.__setitem__(fact, "__factid__", idx)
            vars(fact).setdefault("_hash", idx)  # see declare_plain
            self[idx] = last = fact
            self.last_index = idx + 1
            added.append(fact)
            counter[fact_id] = counter.get(fact_id, 0) + 1
            if logged:
                watchers.FACTS.info(" ==> %s: %r", fact, fact)
        return last

    def _add(self, fact: Any, fact_id: tuple) -> Any:
        counter = self.reference_counter
        if fact_id in counter and not self.duplication:
            return None
        idx = self.last_index
        dict.__setitem__(fact, "__factid__", idx)
        self[idx] = fact
        self.last_index = idx + 1
        self.added.append(fact)
        counter[fact_id] = counter.get(fact_id, 0) + 1
        if watchers.FACTS.isEnabledFor(_INFO):
            watchers.FACTS.info(" ==> %s: %r", fact, fact)
        return fact


_INITIAL = KnowledgeEngine._declare_initial_fact._wrapped  # experta's one deffacts


def _takes_any(cls: type) -> bool:
    """What a matcher that cannot say which classes its patterns take is taken to say."""
    return True


class LeanEngine(KnowledgeEngine):
    """`KnowledgeEngine` with the lean cycle (see the module docstring)."""

    def __init__(self) -> None:
        super().__init__()
        self.facts = LeanFactList()
        self._deffacts = super().get_deffacts()  # experta looks them up among all members
        self._initial_only = [d._wrapped for d in self._deffacts] == [_INITIAL]

    def get_deffacts(self) -> list:
        return self._deffacts

    def reset(self, **kwargs: Any) -> None:
        """experta's reset: empty agenda, fact list and matcher, then the deffacts declared
        (given the keyword arguments they name, as experta does)."""
        if kwargs:
            super().reset(**kwargs)
            return
        if not self._pristine():
            self.forget()
        if self._initial_only:  # what it yields (a copy of InitialFact()), made at once
            self._declare((InitialFact(),))
        else:
            self._declare(tuple(chain.from_iterable(d() for d in self._deffacts)))
        self.running = False

    def reset_declare(self, checked: int, *facts: Any, distinct: bool = False) -> Any:
        """`reset()`, then `declare_checked(checked, *facts)`: in one declaration when the
        deffacts are experta's initial fact alone and no pattern takes it (the matcher makes
        nothing of it alone): the same fact ids, activations and agenda, one pass through the
        fact list and the matcher instead of two. `distinct`: the caller knows `facts` to be
        `Fact`s keyed by strings without a double underscore, no two equal, none an initial
        fact (`LeanFactList.declare_plain`)."""
        if not facts or not self._initial_only or \
                getattr(self.matcher, "takes", _takes_any)(InitialFact):
            self.reset()
            return self.declare_checked(checked, *facts)
        if not self._pristine():
            self.forget()
        self.running = False
        return self._declare((InitialFact(), *facts), checked + 1, distinct)

    def forget(self) -> None:
        """What a reset empties (agenda, fact list, matcher), emptied now: the next reset
        then has nothing left to free."""
        self.agenda = Agenda()
        self.facts = LeanFactList()
        self.matcher.reset()

    def _pristine(self) -> bool:
        """Whether agenda, fact list and matcher are as `forget` leaves them (none used since:
        a reset has nothing to empty)."""
        facts = self.facts
        return type(facts) is LeanFactList and not (
            facts or facts.last_index or facts.added or facts.removed or facts._uncounted
            or facts._counter or facts.duplication or self.agenda.activations) \
            and type(self.agenda) is Agenda and getattr(self.matcher, "_empty", False)

    def declare(self, *facts: Any) -> Any:
        if not self.facts:
            watchers.ENGINE.warning("Declaring fact before reset()")
        return self._declare(facts)

    def declare_checked(self, checked: int, *facts: Any) -> Any:
        """`declare(*facts)`, the first `checked` of which hold values of the types experta's
        `freeze` keeps as they are only (str, int, float, bool, None, tuple: their maker
        checked), none a conditional element: those values are not looked at again."""
        if not self.facts:
            watchers.ENGINE.warning("Declaring fact before reset()")
        return self._declare(facts, checked)

    def _declare(self, facts: tuple, checked: int = 0, distinct: bool = False) -> Any:
        last = self.facts.declare_plain(facts, checked, distinct)
        if last is NOT_PLAIN:
            _check_declarable(facts)
            last = None
            for fact in facts:
                last = self.facts.declare(fact)
        if not self.running:
            added, removed = self.get_activations()
            self.strategy.update_agenda(self.agenda, added, removed)
        return last

    def run(self, steps: float = float("inf")) -> None:
        """experta's run loop: fire the agenda's next activation until it is empty, the steps
        are spent or a rule halts."""
        self.running = True
        execution = 0
        agenda_watched = watchers.worth("AGENDA", "DEBUG")
        while steps > 0 and self.running:
            if self.facts.added or self.facts.removed:  # (else the matcher has nothing new)
                added, removed = self.get_activations()
                self.strategy.update_agenda(self.agenda, added, removed)
            if agenda_watched:  # pragma: no cover - experta's debug listing
                for idx, act in enumerate(self.agenda.activations):
                    watchers.AGENDA.debug("%d: %r %r", idx, act.rule.__name__,
                                          ", ".join(str(f) for f in act.facts))
            activation = self.agenda.get_next()
            if activation is None:
                break
            steps -= 1
            execution += 1
            if watchers.RULES.isEnabledFor(_INFO):
                watchers.RULES.info("FIRE %s %s: %s", execution, activation.rule.__name__,
                                    ", ".join(str(f) for f in activation.facts))
            _fire(activation.rule, self, activation.context)
        self.running = False


_RULE_CALL = Rule.__call__


def _fire(rule: Rule, engine: KnowledgeEngine, context: dict) -> None:
    """`rule(engine, **bindings)`, the bindings but the engine's own (`__name__` keys), as
    experta's run loop fires it: a `Rule` calls its function with the bindings it names (all
    of them when it takes `**kwargs`), here called at once, in one filtering of the context."""
    wrapped = rule._wrapped
    if type(rule).__call__ is not _RULE_CALL or wrapped is None:
        rule(engine, **{k: v for k, v in context.items() if not k.startswith("__")})
        return
    named = rule._wrapped_args
    kwargs = {k: v for k, v in context.items() if k in named and not k.startswith("__")} \
        if named else {k: v for k, v in context.items() if not k.startswith("__")}
    if rule._wrapped_self is None:
        wrapped(engine, **kwargs)
    else:
        wrapped(rule._wrapped_self, engine, **kwargs)
