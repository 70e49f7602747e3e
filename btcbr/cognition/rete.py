"""experta's Rete network, run by lean nodes; experta's depth strategy without its cache.

A plan declares some thirty facts into a network of about 180 nodes. experta's nodes spend
most of their time on bookkeeping, not on matching: every node copies the token it gets
(asserting its types), every fact visits every alpha root, every test logs, and every join
compares two whole contexts. `LeanReteMatcher` builds experta's own network (experta's
`build_network`: the same alpha tests, joins, negations and conflict-set nodes, in the same
order) and runs lean twins of it that compute what experta's nodes compute:
- a fact goes only down the alpha paths of its own class (every path starts with an
  exact-type test), of those its value of the class's most tested field can pass; those
  paths run as one function of Python code made for them when the network is built
  (`_compile_paths`): each field read once, each path's tests (the tests of one pattern,
  those that bind nothing first) one condition, its context one dict display, its ports
  called by name;
- tokens are `(valid, facts, context)` passed along, never copied: a node that adds bindings
  makes a new context, none changes one it got; a token's facts are a tuple (its left side's
  first), not a set;
- a join compares only the bindings both of its sides can hold, known from the patterns
  (none, for a join on the phase: every pair matches);
- a join's ports and a TEST's run code made for them too (`_Join.build`, `_Where.build`):
  their memories, tests and children are constants of it, not looked up per activation.
Activations (rule, facts, context) come out as experta's conflict-set nodes make them, node by
node in experta's order, so the agenda and the firing order are experta's. Nothing is kept
from one run to the next but the network. What it gives up: experta's match logging
(`experta.watch`) shows no match steps, only facts, activations and firings.

`DepthStrategy.get_key` is an `lru_cache` shared by every run: activations of equal facts hash
alike but never compare equal (a new one has no key yet), so each look-up walks the cached
twins of earlier runs and never hits. `DepthStrategy` here computes the same key (salience,
then the newest facts first) without it, and breaks its ties by definition order.
"""

from __future__ import annotations

import bisect
import inspect
from collections.abc import Callable
from functools import cache
from operator import attrgetter, itemgetter
from types import CodeType
from typing import Any

from experta.activation import Activation
from experta.fieldconstraint import ANDFC, NOTFC, ORFC, L, P, W
from experta.matchers import ReteMatcher
from experta.matchers.rete.check import (
    FactCapture,
    FeatureCheck,
    SameContextCheck,
    TypeCheck,
    WhereCheck,
)
from experta.matchers.rete.nodes import (
    BusNode,
    ConflictSetNode,
    FeatureTesterNode,
    NotNode,
    OrdinaryMatchNode,
    WhereNode,
)
from experta.strategies import DepthStrategy as _CachedDepthStrategy

Emit = Callable[[bool, Any, dict], None]  # (valid, facts, context): a node's input port


# -- alpha tests --------------------------------------------------------------------------
def _value_test(check: FeatureCheck) -> Callable[[Any], Any] | None:
    """What experta's check function computes for a field's value (False, True or the
    bindings), from the constraint it holds (experta shares one check among equal
    constraints: the first one's), without logging; None for one it does not mirror (a
    negation)."""
    how, expected = check.how, check.expected
    if isinstance(how, L):
        value, bind = expected.value, expected.__bind__
        if bind is None:
            return lambda actual: True if value == actual else False
        return lambda actual: {bind: actual} if value == actual else False
    if isinstance(how, W):
        bind = expected.__bind__
        return (lambda actual: True) if bind is None else (lambda actual: {bind: actual})
    if isinstance(how, P):
        match, bind = expected.match, expected.__bind__
        if bind is None:
            return lambda actual: True if match(actual) else False
        return lambda actual: {bind: actual} if match(actual) else False
    made = [_value_test(x) for x in expected] if isinstance(how, (ANDFC, ORFC)) else [None]
    parts = [part for part in made if part is not None]
    if len(parts) < len(made):
        return None
    if isinstance(how, ORFC):
        def any_of(actual: Any) -> Any:
            for part in parts:
                got = part(actual)
                if got:
                    return got
            return False
        return any_of

    def all_of(actual: Any) -> Any:
        value: dict = {}
        for part in parts:
            got = part(actual)
            if got is False:
                return False
            if got is not True:
                value.update(got)
        return value or True
    return all_of


def _fact_test(check: Callable) -> Callable[[Any], Any]:
    """`check(fact)` as experta computes it: a capture binds the fact, a test of one plain
    field reads `fact[field]` (False when missing) and tests the value; any other check is
    called itself."""
    if isinstance(check, FactCapture):
        bind = check.bind
        return lambda fact: {bind: fact}
    what = getattr(check, "what", None)
    if not isinstance(check, FeatureCheck) or not isinstance(what, str) or "__" in what:
        return check
    key: str | int = int(what) if what.isnumeric() else what
    test = _value_test(check)
    if test is None:
        return check

    def field_test(fact: Any) -> Any:
        try:
            actual = fact[key]
        except (IndexError, KeyError, TypeError):
            return False
        return test(actual)
    return field_test


_MISSING = object()


def _plain_field(check: object) -> str | None:
    """The field a `FeatureCheck` reads when it is a plain field name, else None."""
    what = getattr(check, "what", None)
    if isinstance(check, FeatureCheck) and isinstance(what, str) and "__" not in what \
            and not what.isnumeric():
        return what
    return None


class _Path:
    """One alpha path (experta's tests of one pattern, from its type test down), read for the
    code that runs it (`_compile_paths`): its tests by kind, or, for a path the kinds do not
    cover, one test of it all (`ordered`)."""

    def __init__(self) -> None:
        self.literals: list[tuple[str, Any]] = []  # L(value) on a plain field, binding nothing
        self.predicates: list[tuple[str, Callable]] = []  # P(f) on a plain field: f of its value
        self.guards: list[Callable] = []  # other tests that bind nothing: of the fact
        self.wilds: list[tuple[str, str]] = []  # (name, field): the field's value bound
        self.binders: list[Callable] = []  # other tests that bind: of the fact
        self.capture: str | None = None  # the name the fact itself is bound to
        self.ordered: Callable[[Any], dict | None] | None = None  # (see _ordered_path_test)

    def test(self) -> Callable[[Any], dict | None]:
        """The path as a function of its own: the context a fact leaves it with, None when a
        test fails (what the code `_compile_paths` makes runs inline)."""
        answer: list = []
        run = _compile_paths([(self, [lambda valid, facts, context: answer.append(context)])])

        def path(fact: Any) -> dict | None:
            answer.clear()
            run(True, fact)
            return answer[0] if answer else None
        return path


def _path_test(checks: list, fact_type: type) -> _Path:
    """One alpha path's tests (see `_Path`), as experta's nodes compute them: the context the
    fact leaves it with, None when a test fails or two bindings disagree. Tests that bind
    nothing run first (they are pure: the order does not change the answer), literal ones
    read inline; the bindings then as experta's `FeatureTesterNode`s make them, in the path's
    order (`ordered`), or, when no name is bound twice and no field has a default, at once
    (the parts of an and of plain constraints, such as MATCH.x & P(f), then each go with their
    kind: an and fails when one of its parts does, and binds what they bind)."""
    checks = [c for c in checks if not isinstance(c, TypeCheck)]
    binds = [b for c in checks for b in _check_binds(c)]
    path = _Path()
    if len(set(binds)) < len(binds) or any(isinstance(b, tuple) for b in binds) \
            or getattr(fact_type, "__fields__", None):
        path.ordered = _ordered_path_test(checks)
        return path
    literals, predicates, guards = path.literals, path.predicates, path.guards
    wilds, binders = path.wilds, path.binders
    for check in checks:
        field = _plain_field(check)
        how = getattr(check, "how", None)
        if isinstance(check, FactCapture):
            path.capture = check.bind
        elif field is not None and isinstance(how, L) and how.__bind__ is None:
            literals.append((field, check.expected.value))
        elif field is not None and isinstance(how, P) and how.__bind__ is None:
            predicates.append((field, check.expected.match))
        elif field is not None and isinstance(how, W) and how.__bind__ is not None:
            wilds.append((how.__bind__, field))
        elif field is not None and isinstance(how, ANDFC) and all(
                isinstance(sub.how, (L, P, W)) for sub in check.expected):
            for sub in check.expected:  # (MATCH.x & P(f)): each part as a check of its own
                bind = sub.expected.__bind__
                if isinstance(sub.how, W) and bind is not None:
                    wilds.append((bind, field))
                elif isinstance(sub.how, L) and bind is None:
                    literals.append((field, sub.expected.value))
                elif isinstance(sub.how, P) and bind is None:
                    predicates.append((field, sub.expected.match))
                else:
                    (guards if bind is None else binders).append(_fact_test(sub))
        elif _check_binds(check):
            binders.append(_fact_test(check))
        else:
            guards.append(_fact_test(check))
    return path


def _compile_paths(paths: list[tuple[_Path, list[Emit]]]) -> Callable[[bool, Any], None]:
    """`send(valid, fact)`: the fact down each of `paths` in turn, into its ports (a token of
    the fact and the path's context) when it passes, as Python made for them: the fields the
    paths read read once (`dict.get`: pure; a fact lacking one fails the tests of it), each
    path's tests inline, in their order, no loop and no call but the tests' own and the
    ports'. experta's nodes, and the lean twins before, walked lists of tests per fact (a
    call and a loop each): most of a plan's matching went to that walk."""
    name = _Names(get=dict.get, M=_MISSING)
    fields: dict[str, str] = {}  # field -> the local its value is read into

    def read(field: str) -> str:
        """The local the value of `field` is read into."""
        return fields.setdefault(field, f"f{len(fields)}")

    body = [line for path, ports in paths for line in _path_lines(path, ports, name, read)]
    return _made(["def send(valid, fact):",
                  *(f"    {local} = get(fact, {field!r}, M)" for field, local in fields.items()),
                  "    token = (fact,)", *body], name.space)


def _made(lines: list[str], space: dict[str, Any]) -> Callable:
    """The function `lines` define (its names those of `space`), its code kept as `source`.
    Code that reads alike is compiled once (`_compiled`: the names of the patterns' own
    captures, made anew with every engine, are constants, not text, so that the code of every
    engine of the same rules reads alike); each function gets its own copy of the code object,
    as Python specialises a code object's instructions to the globals it last ran with (one
    code object shared by many joins cost ~2 % of a plan)."""
    code = "\n".join(lines) + "\n"
    exec(_compiled(code), space)  # noqa: S102
    made = space[lines[0].split()[1].split("(")[0]]
    made.__code__ = made.__code__.replace()
    made.source = code
    return made


@cache
def _compiled(code: str) -> CodeType:
    """`code` compiled, once per text: the code of most joins and TESTs reads alike (their
    constants differ, not their names), and compiling was most of what building an engine
    cost (~120 ms an engine compiling each function; ~50 ms, as before any code was made,
    for each engine after the first)."""
    return compile(code, "<btcbr.cognition.rete>", "exec")


class _Names:
    """The names code made for a node knows its constants by: `name(value)` gives one,
    `space` (a plain dict: Python looks globals of an exact dict up fastest) holds them."""

    def __init__(self, **given: Any) -> None:
        self.space: dict[str, Any] = dict(given)

    def __call__(self, value: Any) -> str:
        key = f"c{len(self.space)}"
        self.space[key] = value
        return key


def _path_lines(path: _Path, ports: list[Emit], name: Callable[[Any], str],
                read: Callable[[str], str]) -> list[str]:
    """`_compile_paths`' code of one path: its tests in one condition (each field's presence
    before its first use), then its context, its binders' tests, and its ports."""
    lines: list[str] = []
    depth = 1

    def line(text: str) -> None:
        lines.append("    " * depth + text)

    if path.ordered is not None:
        line(f"ctx = {name(path.ordered)}(fact)")
        line("if ctx is not None:")
        depth += 1
    else:
        tests: list[str] = []
        present: set[str] = set()

        def given(field: str) -> str:
            if field not in present:
                present.add(field)
                tests.append(f"{read(field)} is not M")
            return read(field)
        for field, value in path.literals:
            tests.append(f"{name(value)} == {given(field)}")
        for field, match in path.predicates:
            tests.append(f"{name(match)}({given(field)})")
        tests += [f"{name(guard)}(fact)" for guard in path.guards]
        for _, field in path.wilds:
            given(field)
        if tests:
            line(f"if {' and '.join(tests)}:")
            depth += 1
        items = [] if path.capture is None else [f"{name(path.capture)}: fact"]  # (see _made)
        items += [f"{bind!r}: {read(field)}" for bind, field in path.wilds]
        line(f"ctx = {{{', '.join(items)}}}")
        for binder in path.binders:
            line(f"b = {name(binder)}(fact)")
            line("if b:")
            depth += 1
            line("if b is not True:")
            line("    ctx.update(b)")
    for port in ports:
        line(f"{name(port)}(valid, token, ctx)")
    if not ports:
        line("pass")
    return lines


def _ordered_path_test(checks: list) -> Callable[[Any], dict | None]:
    """`_path_test` for any path: each binding checked against those made before it."""
    tests = [(bool(_check_binds(c)), _fact_test(c)) for c in checks]
    guards = tuple(t for binds, t in tests if not binds)
    binders = tuple(t for binds, t in tests if binds)

    def path(fact: Any) -> dict | None:
        for guard in guards:
            if not guard(fact):
                return None
        context: dict = {}
        for binder in binders:
            match = binder(fact)
            if not match:
                return None
            if match is True:
                continue
            for key, value in match.items():
                if isinstance(key, tuple):  # a negated binding
                    if key[1] in context and context[key[1]] == value:
                        return None
                else:
                    if context.get(key, value) != value:
                        return None
                    if (False, key) in context and context[(False, key)] == value:
                        return None
            context.update(match)
        return context
    return path


def _binds(how: object) -> set:
    """The context keys a field constraint may bind ((False, name) under a negation)."""
    if isinstance(how, NOTFC):
        return {(False, k) for k in _binds(how[0])}
    if isinstance(how, (ANDFC, ORFC)):
        return set().union(*(_binds(x) for x in how))
    bind = getattr(how, "__bind__", None)
    return {bind} if bind is not None else set()


def _check_binds(check: object) -> set:
    if isinstance(check, FactCapture):
        return {check.bind}
    if isinstance(check, FeatureCheck):
        return _binds(check.how)
    return set()


def _same_context(left: dict, right: dict) -> bool:
    """experta's `SameContextCheck`, the general case (contexts that may hold negations)."""
    for key, value in left.items():
        if key[0] is False:
            raise RuntimeError(f'Negated value "{key[1]}" present before capture.')
        if key in right and value != right[key]:
            return False
        if (False, key) in right and value == right[(False, key)]:
            return False
    return True


def _join_test(left_keys: frozenset, right_keys: frozenset, left: str = "left",
               right: str = "right") -> str | None:
    """`SameContextCheck(left, right)` for contexts with these possible keys, as code over the
    names `left` and `right` (`same`: `_same_context`): None when no key can be on both sides
    (every pair matches); the general check when a negation may be."""
    if any(isinstance(k, tuple) for k in left_keys | right_keys):
        return f"same({left}, {right})"
    shared = tuple(left_keys & right_keys)
    if not shared:
        return None
    return " and ".join(f"({k!r} not in {left} or {k!r} not in {right} or "
                        f"not {left}[{k!r}] != {right}[{k!r}])" for k in shared)


def _merge(first: dict, second: dict) -> dict:
    """A joined token's context as experta builds it: `first`'s string keys, then `second`'s
    keys but its negations."""
    out = {k: v for k, v in first.items() if isinstance(k, str)}
    out.update((k, v) for k, v in second.items() if not isinstance(k, tuple))
    return out


# -- lean nodes ---------------------------------------------------------------------------
class _Node:
    """A lean twin of one experta node: its input ports take (valid, facts, context)."""

    def __init__(self) -> None:
        self.children: list[Emit] = []
        self.keys: frozenset | None = None  # the context keys its output tokens may hold
        self.reset()

    def reset(self) -> None:
        """Wipe the node's memory (the nodes without one have none to wipe)."""

    def build(self) -> None:
        """Make the node's ports, once its children's are (see `_Join`)."""


class _Where(_Node):
    """`WhereNode`: a TEST over the bindings (each of its parameters given the binding of its
    name, None when unbound), given in the order of its parameters when all of them may be
    (no keyword-only one): as experta gives them by name."""

    def __init__(self, check: WhereCheck) -> None:
        super().__init__()
        self.test, self.parameters = check.test, tuple(check.parameters)
        kinds = {p.kind for p in inspect.signature(self.test).parameters.values()}
        self.in_order = kinds <= {inspect.Parameter.POSITIONAL_OR_KEYWORD}

    def build(self) -> None:
        """`activate(valid, facts, context)` as code: the test called, its children in turn."""
        name = _Names()
        given = [f"context.get({k!r})" for k in self.parameters]
        call = ", ".join(given) if self.in_order else \
            "**{" + ", ".join(f"{k!r}: {g}" for k, g in zip(self.parameters, given,
                                                              strict=True)) + "}"
        self.activate = _made(["def activate(valid, facts, context):",
                               f"    if {name(self.test)}({call}):",
                               *_calls(self.children, "facts", "context", name, 2)],
                              name.space)


class _Join(_Node):
    """`OrdinaryMatchNode`: every left token with every right token whose bindings agree. Its
    ports run code made for it (`build`): its memories, its test of the bindings both sides
    hold and its children by name, not looked up on every activation."""

    def __init__(self) -> None:
        self.left: list[tuple[tuple, dict]] = []  # (the code holds these lists: never new)
        self.right: list[tuple[tuple, dict]] = []
        super().__init__()

    def reset(self) -> None:
        self.left.clear()
        self.right.clear()

    def wire(self, left_keys: frozenset, right_keys: frozenset) -> None:
        self.sides = left_keys, right_keys
        self.negated = any(isinstance(k, tuple) for k in left_keys | right_keys)
        self.keys = frozenset(k for k in left_keys | right_keys if not isinstance(k, tuple))

    def build(self) -> None:
        """`activate_left` and `activate_right`: the token kept in its side's memory (or the
        first equal one dropped, when invalid), then joined with each of the other side's
        whose bindings agree: its facts the left's then the right's, its context the
        activated side's bindings and the other's (`_merge`'s when a negation may be among
        them; else their union: contexts are never changed, so an empty side's other serves)."""
        for side, other in (("left", "right"), ("right", "left")):
            name = _Names(same=_same_context, merge=_merge, forget=_forget, mine=getattr(
                self, side), others=getattr(self, other))
            test = _join_test(*self.sides, *(("context", "other") if side == "left" else
                                             ("other", "context")))
            lines = ["def activate(valid, facts, context):",
                     "    if valid:",
                     "        mine.append((facts, context))",
                     "    else:",
                     "        forget(mine, facts, context)",
                     "    if not others:",
                     "        return",
                     "    for other_facts, other in others:"]
            depth = 2
            if test is not None:
                lines.append(f"        if {test}:")
                depth = 3
            pad = "    " * depth
            lines.append(pad + ("merged = merge(context, other)" if self.negated else
                                "merged = {**context, **other} if context and other "
                                "else context or other"))
            lines.append(pad + ("joined = facts + other_facts" if side == "left" else
                                "joined = other_facts + facts"))
            lines += _calls(self.children, "joined", "merged", name, depth)
            setattr(self, f"activate_{side}", _made(lines, name.space))


def _calls(children: list[Emit], facts: str, context: str, name: _Names, depth: int
           ) -> list[str]:
    """The code that hands a token (`facts`, `context`: names) to each child in turn."""
    pad = "    " * depth
    return [f"{pad}{name(child)}(valid, {facts}, {context})" for child in children] or \
        [f"{pad}pass"]


def _forget(memory: list, facts: tuple, context: dict) -> None:
    """An invalid token out of a join memory: the first equal one, if any."""
    try:
        memory.remove((facts, context))
    except ValueError:
        pass


class _Not(_Node):
    """`NotNode`: a left token passes while no right token agrees with it; the count of those
    that do is kept per left token, in the order they came."""

    def reset(self) -> None:
        self.counts: dict[tuple, int] = {}
        self.tokens: dict[tuple, tuple[tuple, dict]] = {}
        self.right: list[tuple[tuple, dict]] = []

    def wire(self, left_keys: frozenset, right_keys: frozenset) -> None:
        self.match = _made(["def match(left, right):",
                            f"    return {_join_test(left_keys, right_keys) or True}"],
                           {"same": _same_context})
        self.keys = left_keys

    def activate_left(self, valid: bool, facts: tuple, context: dict) -> None:
        key = (frozenset(facts), frozenset(context.items()))  # experta's token info
        count = 0
        for _, other in self.right:
            if self.match(context, other):
                count += 1
                if not valid:
                    break
        if valid:
            self.counts[key] = count
            self.tokens.setdefault(key, (facts, context))
        else:
            del self.counts[key]
            del self.tokens[key]
        if count == 0:
            for child in self.children:
                child(valid, facts, context)

    def activate_right(self, valid: bool, facts: tuple, context: dict) -> None:
        if valid:
            self.right.append((facts, context))
        else:
            self.right.remove((facts, context))
        step = 1 if valid else -1
        for key, (left_facts, left) in self.tokens.items():
            if self.match(left, context):
                count = self.counts[key] = self.counts[key] + step
                if count == (1 if valid else 0):  # it just became blocked / free
                    for child in self.children:
                        child(not valid, left_facts, left)


class _Conflicts(_Node):
    """`ConflictSetNode`: a rule's activations made and unmade since the last look. experta
    keeps them in sets of `Activation`s, which hash their rule, facts and bindings anew on
    every look-up; here they are keyed by the set of their facts and of their bindings
    (hashed once: within one node, equal exactly when the activations are), in the order
    they came."""

    def __init__(self, rule: Any) -> None:
        self.rule = rule
        self.added: dict = {}
        self.removed: dict = {}
        self.touched: list = []  # the matcher's: the nodes activated since its last look
        self.pending = False  # whether in it
        self.place = 0  # its place in experta's order of the conflict sets
        self.negated = True  # whether its tokens may bind negations (set when wired)
        super().__init__()

    def reset(self) -> None:
        self.memory: set = set()

    def activate(self, valid: bool, facts: tuple, context: dict) -> None:
        if not self.pending:
            self.pending = True
            self.touched.append(self)
        members = frozenset(facts)
        info = (members, frozenset(context.items()))  # experta's token info
        key = info
        if self.negated:
            bound = {k: v for k, v in context.items() if isinstance(k, str)}
            if len(bound) < len(context):  # (else the key is the info: no set made twice)
                key = (members, frozenset(bound.items()))
            context = bound
        if valid:
            if info not in self.memory:
                self.memory.add(info)
                if key in self.removed:
                    del self.removed[key]
                else:
                    self.added[key] = Activation(self.rule, members, dict(context))
        else:
            self.memory.remove(info)
            if key in self.added:
                del self.added[key]
            else:
                self.removed[key] = Activation(self.rule, members, dict(context))


# -- the matcher --------------------------------------------------------------------------
class LeanReteMatcher(ReteMatcher):
    """experta's `ReteMatcher` interface over lean twins of the network experta builds."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super(ReteMatcher, self).__init__(*args, **kwargs)  # experta's Matcher: the engine
        self.root_node = BusNode()
        self.build_network()
        self._compile()

    def _compile(self) -> None:
        """Each alpha path of experta's network as one test, in experta's order, per fact
        class; the lean twin of every node past them, wired in experta's order."""
        twins: dict[int, _Node] = {}
        inputs: dict[int, dict[str, Any]] = {}  # twin id -> {port name: input keys or node}
        beta: list[Any] = []  # experta's nodes past the alpha network, parents first

        def visit(node: Any) -> None:
            for child, callback in node.children:
                inputs.setdefault(id(child), {})[callback.__name__] = node
                if id(child) not in twins:
                    twins[id(child)] = _twin_of(child)
                    beta.append(child)
                    visit(child)

        self._alpha: dict[type, list[tuple[_Path, list[tuple[Any, str]]]]] = {}
        literals: dict[_Path, dict[str, Any]] = {}  # a path -> its literal tests

        def alpha(node: Any, checks: list, paths: list, fact_type: type) -> None:
            """experta's alpha nodes under `node`, depth first: each step out of them as
            (the test of its path, its port), in the order experta's nodes take them."""
            checks = [*checks, node.matcher]
            test, binds = None, frozenset().union(*(_check_binds(c) for c in checks))
            for child, callback in node.children:
                if isinstance(child, FeatureTesterNode):
                    alpha(child, checks, paths, fact_type)
                    continue
                if test is None:
                    test = _path_test(checks, fact_type)
                    literals[test] = _literals(checks)
                    paths.append((test, []))
                elif paths[-1][0] is not test:
                    paths.append((test, []))
                paths[-1][1].append((child, callback.__name__))
                inputs.setdefault(id(child), {})[callback.__name__] = binds
                if id(child) not in twins:
                    twins[id(child)] = _twin_of(child)
                    beta.append(child)
                    visit(child)

        for root in self.root_node.children:
            check = root.node.matcher
            if not isinstance(check, TypeCheck):
                raise TypeError("experta's alpha network no longer starts with a type test")
            alpha(root.node, [], self._alpha.setdefault(check.fact_type, []), check.fact_type)

        def keys(node: Any) -> frozenset:
            """The context keys a node's output tokens may hold."""
            made = twins[id(node)]
            if made.keys is None:
                given = {p: parent if isinstance(parent, frozenset) else keys(parent)
                         for p, parent in inputs[id(node)].items()}
                if isinstance(made, (_Join, _Not)):
                    made.wire(given["activate_left"], given["activate_right"])
                else:
                    made.keys = given["activate"]
            assert made.keys is not None
            return made.keys

        built: set[int] = set()

        def build(node: Any) -> None:
            """The twin of `node` given its children's ports, made first, then built."""
            if id(node) not in built:
                built.add(id(node))
                for child, _ in node.children:
                    build(child)
                made = twins[id(node)]
                made.children = [getattr(twins[id(child)], callback.__name__)
                                 for child, callback in node.children]
                made.build()

        for node in beta:
            keys(node)
        for node in beta:
            build(node)
        roots = {cls: [(test, [getattr(twins[id(n)], port) for n, port in ports])
                       for test, ports in paths] for cls, paths in self._alpha.items() if paths}
        del self._alpha
        # per fact class: the code of all its paths, and of those of each value of its index
        self._roots = {cls: (_compile_paths(paths), _compiled_index(
            None if getattr(cls, "__fields__", None) else _alpha_index(paths, literals)))
            for cls, paths in roots.items()}
        self._memories = [n for n in twins.values() if isinstance(n, (_Join, _Not, _Conflicts))]
        self._conflict_sets = [made for n in ReteMatcher._get_conflict_set_nodes.__wrapped__(self)
                               if isinstance(made := twins[id(n)], _Conflicts)]
        self._touched: list[_Conflicts] = []
        for place, node in enumerate(self._conflict_sets):
            node.touched, node.place = self._touched, place
            node.negated = node.keys is None or any(isinstance(k, tuple) for k in node.keys)
        self._empty = True  # no fact sent since the last reset: the memories are empty

    def changes(self, adding=None, deleting=None):  # noqa: ANN001, ANN201 - experta's
        """What experta's matcher answers: the facts through the network, then each conflict
        set's activations made and unmade, in experta's order of those nodes (only the nodes
        activated since the last look can have any)."""
        if deleting:
            self._send(False, deleting)
        if adding:
            self._send(True, adding)
        added: list = []
        removed: list = []
        touched = self._touched
        if touched:
            touched.sort(key=_place)
            for node in touched:
                node.pending = False
                if node.added:
                    added.extend(node.added.values())
                    node.added = {}
                if node.removed:
                    removed.extend(node.removed.values())
                    node.removed = {}
            touched.clear()
        return added, removed

    def _send(self, valid: bool, facts: list) -> None:
        """Each fact down the alpha paths of its class (of those its value of the class's
        indexed field leaves: the others test another value), by the code made for them."""
        self._empty = False
        roots = self._roots
        for fact in facts:
            entry = roots.get(type(fact))
            if entry is not None:
                send, index = entry
                if index is not None:
                    field, buckets, rest = index
                    value = dict.get(fact, field, _MISSING)
                    if value is _MISSING or type(value) in _INDEXED:
                        send = buckets.get(value, rest)
                send(valid, fact)

    def takes(self, cls: type) -> bool:
        """Whether any pattern may take a fact of class `cls` (one none takes changes nothing)."""
        return cls in self._roots

    def reset(self) -> None:
        """Wipe the memories of the joins, negations and conflict sets (none to wipe when no
        fact came since the last wipe)."""
        if not self._empty:
            for node in self._memories:
                node.reset()
            self._empty = True


def _place(node: _Conflicts) -> int:
    return node.place


_INDEXED = frozenset((str, int, bool, type(None)))  # values whose == agrees with their hash


def _literals(checks: list) -> dict[str, Any]:
    """The plain field -> value tests of a path that bind nothing (values of _INDEXED types)."""
    out: dict[str, Any] = {}
    for check in checks:
        field, how = _plain_field(check), getattr(check, "how", None)
        if field is not None and isinstance(how, L) and how.__bind__ is None \
                and type(check.expected.value) in _INDEXED:
            out.setdefault(field, check.expected.value)
    return out


def _alpha_index(paths: list, literals: dict) -> tuple[str, dict, list] | None:
    """The field most of a class's paths test for a literal, with, per value tested, the paths
    a fact of that value may pass (in order: those testing that value or not the field) and
    the paths for any other value; None when no field is tested by two paths."""
    counts: dict[str, int] = {}
    for test, _ in paths:
        for field in literals[test]:
            counts[field] = counts.get(field, 0) + 1
    if not counts or max(counts.values()) < 2:
        return None
    field = max(counts, key=lambda f: counts[f])
    tested = {literals[test][field]: None for test, _ in paths if field in literals[test]}
    buckets = {value: [(t, p) for t, p in paths if field not in literals[t]
                       or literals[t][field] == value] for value in tested}
    return field, buckets, [(t, p) for t, p in paths if field not in literals[t]]


def _compiled_index(index: tuple[str, dict, list] | None) -> tuple[str, dict, Callable] | None:
    """`_alpha_index`'s paths as code (`_compile_paths`): per value, and for any other."""
    if index is None:
        return None
    field, buckets, rest = index
    return field, {value: _compile_paths(paths) for value, paths in buckets.items()}, \
        _compile_paths(rest)


def _twin_of(node: Any) -> _Node:
    """A new lean twin of one experta node (its ports wired later)."""
    if isinstance(node, WhereNode):
        return _Where(node.matcher)
    if isinstance(node, (OrdinaryMatchNode, NotNode)) and isinstance(node.matcher,
                                                                      SameContextCheck):
        return _Join() if isinstance(node, OrdinaryMatchNode) else _Not()
    if isinstance(node, ConflictSetNode):
        return _Conflicts(node.rule)
    raise TypeError(f"no lean twin for experta's {type(node).__name__}")


class DepthStrategy(_CachedDepthStrategy):
    """experta's depth strategy (salience, then the newest facts first), the key computed, not
    looked up; ties (rules of equal salience on the same facts) go to the rule defined first
    (`first`: each rule's function -> its place, set by the engine), where experta's order
    follows its network's, which it builds from sets: from PYTHONHASHSEED."""

    first: dict = {}  # noqa: RUF012 - never changed in place: an engine sets its own

    def get_key(self, activation):  # noqa: ANN001, ANN201 - experta's signature
        facts = sorted(map(_FACT_ID, activation.facts), reverse=True)
        return (activation.rule.salience, facts, -self.first.get(activation.rule._wrapped, 0))

    def _update_agenda(self, agenda, added, removed):  # noqa: ANN001, ANN202 - experta's
        """experta's: the removed out, then each added one put after those of a key not above
        its own (`bisect.insort`), the keys compared as such, not through `Activation`'s
        ordering (the same comparisons)."""
        if removed:
            super()._update_agenda(agenda, (), removed)
        activations = agenda.activations
        for act in added:
            act.key = key = self.get_key(act)
            activations.insert(bisect.bisect_right(activations, key, key=_KEY), act)


_FACT_ID, _KEY = itemgetter("__factid__"), attrgetter("key")
