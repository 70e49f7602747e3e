"""The action registry: one class per taxonomy action, found by name, extensible."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import pytest

from btcbr import taxonomy
from btcbr.nodes import registry
from btcbr.nodes.base import ActionNode
from btcbr.nodes.skill import SkillNode
from btcbr.rtdl.model import AtomicAction, SubTask

pytestmark = pytest.mark.usefixtures("clean_blackboard")

NODES = Path(registry.__file__).parent


def test_every_taxonomy_action_has_exactly_one_class():
    assert registry.names() == set(taxonomy.actions())
    classes = [registry.get(name) for name in taxonomy.actions()]
    assert len(set(classes)) == len(classes)  # no class serves two actions
    for name, cls in zip(taxonomy.actions(), classes, strict=True):
        assert issubclass(cls, ActionNode) and cls.actions == (name,)
        assert cls.__name__ == name


def test_leaves_live_in_their_category_module():
    for name, spec in taxonomy.actions().items():
        assert registry.get(name).__module__ == f"btcbr.nodes.{spec.category}"


def test_skill_leaves_run_the_taxonomy_skill():
    for name, spec in taxonomy.actions().items():
        cls = registry.get(name)
        if spec.skill in ("dialogue", "introspect", "profile"):
            assert not issubclass(cls, SkillNode), name
        else:
            step = AtomicAction("1.1", name)
            assert registry.create(step, SubTask("1", "T", actions=(step,))).skill_name == \
                spec.skill


def test_create_builds_a_named_leaf():
    step = AtomicAction("3.2", "Navigation")
    leaf = registry.create(step, SubTask("3", "Move_to_location", "coke", "coke", (step,)))
    assert leaf.name == "3.2 Navigation" and leaf.value == "coke"


def test_unknown_action_is_a_key_error():
    with pytest.raises(KeyError, match="Fly"):
        registry.create(AtomicAction("1.1", "Fly"), SubTask("1", "T"))
    with pytest.raises(KeyError):
        registry.get("Fly")


def test_register_adds_an_action_without_touching_anything_else():
    reg = registry.Registry()

    class Sing(SkillNode):
        actions = ("Sing",)

    reg.register(Sing)
    assert reg.get("Sing") is Sing and "Sing" in reg and "Sing" not in registry.default()


def test_two_classes_for_one_name_is_refused():
    reg = registry.Registry()

    class A(SkillNode):
        actions = ("Twice",)

    class B(SkillNode):
        actions = ("Twice",)

    reg.register(A)
    with pytest.raises(ValueError, match="both"):
        reg.register(B)
    with pytest.raises(ValueError, match="no actions"):
        reg.register(SkillNode)


def test_nodes_never_import_pybullet():
    for path in NODES.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import | ast.ImportFrom):
                names = [a.name for a in node.names] + [getattr(node, "module", "") or ""]
                assert not any(n.startswith(("pybullet", "btcbr.sim")) for n in names), path


def test_leaf_modules_have_docstrings():
    for cls in {registry.get(n) for n in registry.names()}:
        assert inspect.getmodule(cls).__doc__
