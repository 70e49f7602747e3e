"""experta's own Rete matcher and depth strategy, without two costs that grow with every plan.

A plan declares some thirty facts into a network of about 300 nodes; experta then spends most
of its time on bookkeeping, not on matching:

- its bus node hands every fact to every alpha root — one per fact class, each a copied token
  and a type test that all but one reject. `TypedReteMatcher` sends each fact to the root of
  its own class only (every alpha branch starts with an exact-type test, so nothing else
  could accept it), in the roots' order;
- `DepthStrategy.get_key` is an `lru_cache` shared by every run: activations of equal facts
  hash alike but never compare equal (a new one has no key yet), so each look-up walks the
  cached twins of earlier runs, up to 128 deep comparisons per activation, and never hits.
  `DepthStrategy` computes the same key (salience, then the newest facts first) without it.

Rules, network, facts and firing order are experta's, unchanged.
"""

from __future__ import annotations

from collections import defaultdict

from experta.matchers import ReteMatcher
from experta.matchers.rete.check import TypeCheck
from experta.matchers.rete.nodes import BusNode
from experta.matchers.rete.token import Token
from experta.strategies import DepthStrategy as _CachedDepthStrategy


class TypedBusNode(BusNode):
    """The bus node, with its children indexed by the fact class their type test accepts."""

    def index(self) -> None:
        roots: dict[type, list] = defaultdict(list)
        for child in self.children:
            check = getattr(child.node, "matcher", None)
            if not isinstance(check, TypeCheck):  # not experta's shape: every root sees all
                self._roots = None
                return
            roots[check.fact_type].append(child)
        self._roots: dict[type, list] | None = dict(roots)

    def _children_for(self, fact: object) -> list:
        return self.children if self._roots is None else self._roots.get(type(fact), [])

    def add(self, fact: object) -> None:
        token = Token.valid(fact)
        for child in self._children_for(fact):
            child.callback(token)

    def remove(self, fact: object) -> None:
        token = Token.invalid(fact)
        for child in self._children_for(fact):
            child.callback(token)


class TypedReteMatcher(ReteMatcher):
    """experta's `ReteMatcher` over a `TypedBusNode`; its conflict-set nodes are listed once
    per network (experta's one-entry cache is shared by the phases' engines, which take turns
    evicting each other)."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super(ReteMatcher, self).__init__(*args, **kwargs)  # experta's Matcher: the engine
        self.root_node = TypedBusNode()
        self.build_network()
        self.root_node.index()
        self._conflict_set_nodes = ReteMatcher._get_conflict_set_nodes.__wrapped__(self)

    def _get_conflict_set_nodes(self):  # noqa: ANN202 - experta's signature
        return self._conflict_set_nodes


class DepthStrategy(_CachedDepthStrategy):
    """experta's depth strategy; the activation's key is computed, not looked up."""

    def get_key(self, activation):  # noqa: ANN001, ANN201 - experta's signature
        facts = sorted((f["__factid__"] for f in activation.facts), reverse=True)
        return (activation.rule.salience, facts)
