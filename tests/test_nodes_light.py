"""`Light` builds a node py_trees cannot tell from one `Behaviour.__init__` built: the same
attributes of the same types once used, unique UUID ids, the same logger prefix, and the node
works in composites, decorators and a ticked tree."""

from __future__ import annotations

import uuid

import py_trees
import pytest
from py_trees import behaviour, composites, decorators
from py_trees.common import Status

from btcbr.nodes import light
from btcbr.nodes.light import Light


class Plain(behaviour.Behaviour):
    def update(self) -> Status:
        return Status.SUCCESS


class Lit(Light):
    def update(self) -> Status:
        return Status.SUCCESS


class LitSequence(composites.Sequence, Light):
    pass


class LitRetry(decorators.Retry, Light):
    pass


def used(node: behaviour.Behaviour, names: list[str]) -> dict[str, type]:
    """Attribute name -> type of the `names` a node reads (what `Light` makes on first use or
    keeps as a class default included)."""
    assert node.logger is not None and node.iterator is not None and node.id is not None
    assert node.blackboards == []
    return {k: behaviour.Behaviour if isinstance(v, behaviour.Behaviour) else type(v)
            for k, v in ((k, getattr(node, k)) for k in names)}


def plain_values(node: behaviour.Behaviour, names: list[str]) -> dict[str, object]:
    """Those of `names` that are plain values (not nodes, lists, ids, loggers, generators)."""
    made = (behaviour.Behaviour, list, uuid.UUID, py_trees.logging.Logger)
    return {k: v for k, v in ((k, getattr(node, k)) for k in names)
            if not isinstance(v, made) and k not in ("iterator", "qualified_name")}


@pytest.mark.parametrize(("light", "plain"), [
    (lambda: Lit("3.2 Navigation"), lambda: Plain("3.2 Navigation")),
    (lambda: LitSequence("3 Move", memory=True, children=[Lit("a")]),
     lambda: composites.Sequence("3 Move", memory=True, children=[Plain("a")])),
    (lambda: LitRetry("Retry", Lit("a"), 3), lambda: decorators.Retry("Retry", Plain("a"), 3)),
    (lambda: light.Sequence("3 Move", False, [Lit("a")]),
     lambda: composites.Sequence("3 Move", memory=False, children=[Plain("a")])),
    (lambda: light.Selector("Recover 3.1", True, [Lit("a")]),
     lambda: composites.Selector("Recover 3.1", memory=True, children=[Plain("a")])),
    (lambda: light.Retry("Retry", Lit("a"), 3), lambda: decorators.Retry("Retry", Plain("a"), 3)),
])
def test_a_light_node_has_what_behaviour_init_gives(light, plain) -> None:
    lit, ref = light(), plain()
    names = sorted(vars(ref))  # what py_trees' own __init__ gives (a new attribute: fails here)
    assert used(lit, names) == used(ref, names)
    assert lit.logger.prefix == ref.logger.prefix
    assert lit.qualified_name.split("/", 1)[1] == ref.qualified_name.split("/", 1)[1]
    assert [c.parent for c in lit.children] == [lit] * len(lit.children)
    assert (lit.status, lit.feedback_message, lit.blackbox_level) == \
        (ref.status, ref.feedback_message, ref.blackbox_level)
    assert plain_values(lit, names) == plain_values(ref, names)  # memory, failures ... alike


def test_ids_are_unique_uuids_made_once() -> None:
    nodes = [Lit(f"n{i}") for i in range(1000)]
    ids = [n.id for n in nodes]
    assert all(isinstance(i, uuid.UUID) and i.version == 4 for i in ids)
    assert len(set(ids)) == 1000 and [n.id for n in nodes] == ids


def test_adopted_children_are_as_add_child_makes_them() -> None:
    a, b = Lit("a"), Lit("b")
    lit = LitSequence("s", memory=True)
    lit.adopt([a, b])
    ref = composites.Sequence("s", memory=True, children=[Plain("a"), Plain("b")])
    assert [c.name for c in lit.children] == [c.name for c in ref.children]
    assert a.parent is lit and b.parent is lit
    with pytest.raises(RuntimeError, match="already has parent"):
        LitSequence("t", memory=True).adopt([a])
    lit.remove_child(a)  # py_trees' own surgery works on adopted children (it reads ids)
    assert lit.children == [b] and a.parent is None


def test_a_name_that_is_not_text_is_refused_like_py_trees_does() -> None:
    with pytest.raises(TypeError, match="should be a string"):
        Lit(3)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="must be an instance"):
        light.Retry("r", "a", 3)  # type: ignore[arg-type]


def test_light_nodes_tick_and_are_found_by_id() -> None:
    root = LitSequence("root", memory=True, children=[Lit("a"), Lit("b")])
    tree = py_trees.trees.BehaviourTree(root)
    tree.tick()
    assert root.status is Status.SUCCESS
    assert [c.status for c in root.children] == [Status.SUCCESS, Status.SUCCESS]
    b = root.children[1]
    assert tree.prune_subtree(b.id)
    assert [c.name for c in root.children] == ["a"]


# -- ticking: the light composites do what py_trees' own do ---------------------------------

class Script:
    """A leaf that answers each update with the next status of its script (then SUCCESS) and
    notes each terminate in `log`."""

    def __init__(self, name: str, script: list[Status], log: list) -> None:
        super().__init__(name)
        self.script, self.log = list(script), log

    def update(self) -> Status:
        return self.script.pop(0) if self.script else Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        self.log.append((self.name, new_status))


class Scripted(Script, behaviour.Behaviour):
    pass


class LitScripted(Script, Light):
    pass


def run(root: behaviour.Behaviour, log: list, ticks: int, halt_at: int | None) -> list:
    """What a few ticks show: each node yielded with its status, the terminates, and the
    statuses after a halt (stop INVALID) at tick `halt_at`."""
    seen = []
    for k in range(ticks):
        if k == halt_at:
            root.stop(Status.INVALID)
        seen.append([(n.name, n.status) for n in root.tick()])
    seen.append([(n.name, n.status) for n in root.iterate()])
    return [*seen, list(log)]


S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING
SCRIPTS = [[[S], [R, S], [F]], [[S, R], [S], [R]], [[R, R], [R, F], []], [[F, S], [S], [R, R, S]],
           [[R], [F], [R]]]


@pytest.mark.parametrize("scripts", SCRIPTS)
@pytest.mark.parametrize("memory", [True, False])
@pytest.mark.parametrize("halt_at", [None, 1])
def test_a_light_sequence_ticks_as_py_trees_sequence(scripts, memory, halt_at) -> None:
    ref_log: list = []
    lit_log: list = []
    ref = composites.Sequence("s", memory=memory, children=[
        Scripted(f"c{i}", s, ref_log) for i, s in enumerate(scripts)])
    lit = light.Sequence("s", memory=memory)
    lit.adopt([LitScripted(f"c{i}", s, lit_log) for i, s in enumerate(scripts)])
    assert run(lit, lit_log, 4, halt_at) == run(ref, ref_log, 4, halt_at)


@pytest.mark.parametrize("script", [[F, F, S], [R, F, R, F, F], [F, F, F, F], [S]])
@pytest.mark.parametrize("halt_at", [None, 2])
def test_a_light_retry_ticks_as_py_trees_retry(script, halt_at) -> None:
    ref_log: list = []
    lit_log: list = []
    ref = decorators.Retry("r", Scripted("c", script, ref_log), 3)
    lit = light.Retry("r", LitScripted("c", script, lit_log), 3)
    assert run(lit, lit_log, 5, halt_at) == run(ref, ref_log, 5, halt_at)
    assert lit.feedback_message == ref.feedback_message


def test_a_light_selector_stops_as_py_trees_selector() -> None:
    ref_log: list = []
    lit_log: list = []
    ref = composites.Selector("f", memory=True, children=[
        Scripted("a", [F], ref_log), Scripted("b", [R, R], ref_log)])
    lit = light.Selector("f", memory=True)
    lit.adopt([LitScripted("a", [F], lit_log), LitScripted("b", [R, R], lit_log)])
    assert run(lit, lit_log, 3, 1) == run(ref, ref_log, 3, 1)
    assert lit.current_child.name == ref.current_child.name
    lit.stop(Status.INVALID)
    ref.stop(Status.INVALID)
    assert lit.current_child is None and ref.current_child is None
    assert lit_log == ref_log


def test_a_leaf_returning_no_status_is_invalid_as_in_py_trees() -> None:
    class Odd(Light):
        def update(self):  # noqa: ANN202 - a wrong return on purpose
            return "done"

    odd = Odd("odd")
    odd.tick_once()
    assert odd.status is Status.INVALID
