"""experta's own Rete matcher and depth strategy, without costs that grow with every plan.

A plan declares some thirty facts into a network of about 300 nodes; experta then spends most
of its time on bookkeeping, not on matching:

- its bus node hands every fact to every alpha root — one per fact class, each a copied token
  and a type test that all but one reject — and then down every branch of that root, a copied
  token per test, although half of a case's facts (most of its steps) match no pattern at
  all. `TypedReteMatcher` sends each fact straight to the branches past its own class's type
  test (every alpha branch starts with an exact-type test, so no other root could accept
  it) that let it through, in the network's order: which those are, the branches' own tests
  decide, once per fact value. The others would have ended in the alpha network; the facts
  stay in working memory as before;
- `DepthStrategy.get_key` is an `lru_cache` shared by every run: activations of equal facts
  hash alike but never compare equal (a new one has no key yet), so each look-up walks the
  cached twins of earlier runs, up to 128 deep comparisons per activation, and never hits.
  `DepthStrategy` computes the same key (salience, then the newest facts first) without it;
- a reset walks the network once per path to each node; `TypedReteMatcher.reset` wipes each
  node with a memory once.

Rules, network, facts and firing order are experta's, unchanged.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable
from typing import Any

from experta.fact import Fact
from experta.matchers import ReteMatcher
from experta.matchers.rete.check import FeatureCheck, TypeCheck
from experta.matchers.rete.mixins import NoMemory
from experta.matchers.rete.nodes import BusNode, FeatureTesterNode
from experta.matchers.rete.token import Token
from experta.strategies import DepthStrategy as _CachedDepthStrategy

THROUGH_KEPT = 4096  # fact values whose alpha branches are kept


class TypedBusNode(BusNode):
    """The bus node, with its children indexed by the fact class their type test accepts; a
    fact goes straight to the branches past its class's type test that let it through."""

    def index(self) -> None:
        roots: dict[type, list] = defaultdict(list)
        self._through: dict[tuple, list] = {}  # (class, items) -> the branches it reaches
        self._roots: dict[type, list] | None = None
        for child in self.children:
            check = getattr(child.node, "matcher", None)
            if not isinstance(check, TypeCheck):  # not experta's shape: every root sees all
                return
            roots[check.fact_type].append(child)
        self._roots = dict(roots)

    def _children_for(self, fact: Fact) -> list:
        """The nodes `fact` goes to: every root when the network is not experta's usual
        shape, else the children of its class's type test (which `fact` passes: it is of
        that class) whose branch lets it on into the beta network. Alpha tests are pure, so
        the answer is kept per fact value. A branch's bindings are not compared here, so a
        branch kept may still reject the fact itself; one left out never takes it."""
        if self._roots is None:
            return self.children
        roots = self._roots.get(type(fact))
        if not roots:
            return []
        key = (type(fact), frozenset((k, v) for k, v in fact.items() if not fact.is_special(k)))
        known = self._through.get(key)
        if known is None:
            if len(self._through) > THROUGH_KEPT:
                self._through.clear()
            known = self._through[key] = [
                c for root in roots for c in root.node.children
                if not isinstance(c.node, FeatureTesterNode) or _accepts(c.node, fact)]
        return known

    def add(self, fact: Fact) -> None:
        token = Token.valid(fact)
        for child in self._children_for(fact):
            child.callback(token)

    def remove(self, fact: Fact) -> None:
        token = Token.invalid(fact)
        for child in self._children_for(fact):
            child.callback(token)


def _accepts(node: FeatureTesterNode, fact: Fact) -> bool:
    """Whether `fact` passes `node`'s test and goes on to a node past the alpha network."""
    if not _passes_test(node.matcher, fact):
        return False
    return any(not isinstance(c.node, FeatureTesterNode) or _accepts(c.node, fact)
               for c in node.children)


def _passes_test(check: Callable[[Fact], object], fact: Fact) -> object:
    """`check(fact)`, for a test of one plain field as experta's `FeatureCheck` reads it
    (`fact[what]`, False when missing) without its two log calls; any other test itself."""
    what = getattr(check, "what", None)
    if isinstance(check, FeatureCheck) and isinstance(what, str) and "__" not in what \
            and not what.isnumeric():
        try:
            record = fact[what]
        except (IndexError, KeyError, TypeError):
            return False
        return check.check(record, check.expected)
    return check(fact)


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
        self._memories = _with_memory(self.root_node)

    def forget(self) -> None:
        """Drop the kept alpha verdicts (the next facts are tested afresh)."""
        self.root_node._through.clear()

    def reset(self) -> None:
        """Wipe every node's memory once (experta's walk resets a shared node once per path
        to it, logging each)."""
        for node in self._memories:
            node._reset()

    def _get_conflict_set_nodes(self):  # noqa: ANN202 - experta's signature
        return self._conflict_set_nodes


def _with_memory(root: BusNode) -> list:
    """Every node under `root` that keeps a memory (joins, negations, conflict sets), once."""
    seen: set[int] = set()
    out: list = []

    def walk(node: Any) -> None:
        if id(node) in seen:
            return
        seen.add(id(node))
        if not isinstance(node, NoMemory):
            out.append(node)
        for child in node.children:
            walk(child.node)

    walk(root)
    return out


class DepthStrategy(_CachedDepthStrategy):
    """experta's depth strategy; the activation's key is computed, not looked up."""

    def get_key(self, activation):  # noqa: ANN001, ANN201 - experta's signature
        facts = sorted((f["__factid__"] for f in activation.facts), reverse=True)
        return (activation.rule.salience, facts)
