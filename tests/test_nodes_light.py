"""`Light` builds a node py_trees cannot tell from one `Behaviour.__init__` built: the same
attributes of the same types once used, unique UUID ids, the same logger prefix, and the node
works in composites, decorators and a ticked tree."""

from __future__ import annotations

import uuid

import py_trees
import pytest
from py_trees import behaviour, composites, decorators
from py_trees.common import Status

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


def used(node: behaviour.Behaviour) -> dict[str, type]:
    """Attribute name -> type, after reading what `Light` makes on first use."""
    assert node.logger is not None and node.iterator is not None and node.id is not None
    assert node.blackboards == []
    return {k: behaviour.Behaviour if isinstance(v, behaviour.Behaviour) else type(v)
            for k, v in vars(node).items()}


@pytest.mark.parametrize(("light", "plain"), [
    (lambda: Lit("3.2 Navigation"), lambda: Plain("3.2 Navigation")),
    (lambda: LitSequence("3 Move", memory=True, children=[Lit("a")]),
     lambda: composites.Sequence("3 Move", memory=True, children=[Plain("a")])),
    (lambda: LitRetry("Retry", Lit("a"), 3), lambda: decorators.Retry("Retry", Plain("a"), 3)),
])
def test_a_light_node_has_what_behaviour_init_gives(light, plain) -> None:
    lit, ref = light(), plain()
    assert used(lit) == used(ref)  # a py_trees upgrade that adds an attribute fails here
    assert lit.logger.prefix == ref.logger.prefix
    assert lit.qualified_name.split("/", 1)[1] == ref.qualified_name.split("/", 1)[1]
    assert [c.parent for c in lit.children] == [lit] * len(lit.children)
    assert (lit.status, lit.feedback_message, lit.blackbox_level) == \
        (ref.status, ref.feedback_message, ref.blackbox_level)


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


def test_light_nodes_tick_and_are_found_by_id() -> None:
    root = LitSequence("root", memory=True, children=[Lit("a"), Lit("b")])
    tree = py_trees.trees.BehaviourTree(root)
    tree.tick()
    assert root.status is Status.SUCCESS
    assert [c.status for c in root.children] == [Status.SUCCESS, Status.SUCCESS]
    b = root.children[1]
    assert tree.prune_subtree(b.id)
    assert [c.name for c in root.children] == ["a"]
