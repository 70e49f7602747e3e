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
from itertools import chain, repeat
from typing import Any

from experta import KnowledgeEngine, watchers
from experta.agenda import Agenda
from experta.conditionalelement import ConditionalElement
from experta.fact import Fact, InitialFact
from experta.factlist import FactList

_INFO = logging.INFO


def _special(key: object) -> bool:
    """experta's `Fact.is_special`: a `__name__` key the engine sets (fact id, binding)."""
    return isinstance(key, str) and key.startswith("__") and key.endswith("__")


_is_element = ConditionalElement.__instancecheck__


def _all_plain(facts: tuple) -> bool:
    """Whether experta's checks before a declaration pass on all `facts` and none holds a
    special key: `Fact`s keyed by strings without a double underscore, no value a conditional
    element. (Their key checks and fact ids are then the plain ones.)"""
    if not all(map(isinstance, facts, repeat(Fact))):
        return False
    try:
        keys = " ".join(chain.from_iterable(facts))
    except TypeError:  # a positional field
        return False
    return "__" not in keys and not any(map(_is_element,
                                            chain.from_iterable(map(dict.values, facts))))


def _check_declarable(facts: tuple) -> None:
    """experta's checks before a declaration, with its errors: no conditional elements among
    the values, no nested accessor (a double underscore inside a key)."""
    if any(f.has_field_constraints() for f in facts):
        raise TypeError("Declared facts cannot contain conditional elements")
    if any(f.has_nested_accessor() for f in facts):
        raise KeyError("Cannot declare facts containing double underscores as keys.")


class LeanFactList(FactList):
    """experta's `FactList`: the same ids, duplicate rule and change lists, computed inline."""

    last_index: int  # (experta's, set by its constructor)

    def declare(self, fact: Any) -> Any:
        if not isinstance(fact, Fact):
            raise ValueError("The fact must descend the Fact class.")
        if fact.__fields__:
            fact.validate()
        return self._add(fact, frozenset([fact.__class__, *(
            (k, v) for k, v in fact.items() if not _special(k))]))

    def declare_plain(self, facts: tuple) -> Any:
        """`declare` of each of `facts` (`_all_plain`: the id of each is its class and all its
        items); the last one's answer. A declared fact's hash (which experta computes from
        all its items on first use, and keeps) is made from its id and its index instead, at
        no cost: equal facts (same class and items, the index included) hash alike still."""
        counter, added, duplication = self.reference_counter, self.added, self.duplication
        logged = watchers.FACTS.isEnabledFor(_INFO)
        last = None
        for fact in facts:
            if fact.__fields__:
                fact.validate()
            fact_id = frozenset((fact.__class__, *fact.items()))
            if fact_id in counter and not duplication:
                last = None
                continue
            idx = self.last_index
            dict.__setitem__(fact, "__factid__", idx)
            vars(fact).setdefault("_hash", hash((fact_id, idx)))  # see below
            self[idx] = last = fact
            self.last_index = idx + 1
            added.append(fact)
            counter[fact_id] = counter.get(fact_id, 0) + 1
            if logged:
                watchers.FACTS.info(" ==> %s: %r", fact, fact)
        return last

    def _add(self, fact: Any, fact_id: frozenset) -> Any:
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
        self.agenda = Agenda()
        self.facts = LeanFactList()
        self.matcher.reset()
        if self._initial_only:  # what it yields (a copy of InitialFact()), made at once
            self._declare((InitialFact(),))
        else:
            self._declare(tuple(chain.from_iterable(d() for d in self._deffacts)))
        self.running = False

    def declare(self, *facts: Any) -> Any:
        if not self.facts:
            watchers.ENGINE.warning("Declaring fact before reset()")
        return self._declare(facts)

    def _declare(self, facts: tuple) -> Any:
        if _all_plain(facts):
            last = self.facts.declare_plain(facts)
        else:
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
            activation.rule(self, **{k: v for k, v in activation.context.items()
                                     if not k.startswith("__")})
        self.running = False
