"""The compiler's validation: its glance (`_plainly_valid`) passes only cases that the step by
step check passes, so that a bad case is refused with the same first error either way; and the
nodes of a compiled tree share one wiring, which its setup fills."""

from __future__ import annotations

from dataclasses import replace

import pytest
from test_compile_helpers import ScriptedRegistry, subtask

from btcbr import taxonomy
from btcbr.compile import compile_case
from btcbr.compile.builder import Where, _plainly_valid, validate
from btcbr.compile.recovery import DefaultRecovery
from btcbr.compile.structure import nodes
from btcbr.core.errors import CompileError
from btcbr.nodes import registry
from btcbr.nodes.blackboard import Scope
from btcbr.nodes.light import Wired
from btcbr.paths import CASES_DIR
from btcbr.rtdl import load
from btcbr.rtdl.model import Case, Recovery

LIBRARY = {c.id: c for c in (load(p) for p in sorted(CASES_DIR.glob("*.xml")))}
NAMES = registry.names()
SPECS = taxonomy.actions()

MOVE = subtask("2", "Move_to_location", "InvokePathPlanner", "Navigation",
               "FindLocationFromVision=near", recoveries=(Recovery("2.3", retry_from="2.1"),))
FIND = subtask("1", "Find_object", "FindLocationFromKB", "FindLocationFromVision=far")


def case_of(*subtasks, recoveries: tuple = ()) -> Case:
    return Case("x", "bring", object="coke", subtasks=subtasks, recoveries=recoveries)


def with_action(st, i: int, **change):
    actions = list(st.actions)
    actions[i] = replace(actions[i], **change)
    return replace(st, actions=tuple(actions))


def with_edge(st, **change):
    return replace(st, recoveries=(replace(st.recoveries[0], **change),))


BAD = {
    "a step id twice": case_of(FIND, with_action(MOVE, 1, id="1.2")),
    "a sub-task id twice": case_of(FIND, replace(MOVE, id="1")),
    "a sub-task id as a step id": case_of(FIND, with_action(MOVE, 0, id="1")),
    "an unknown action": case_of(FIND, with_action(MOVE, 1, name="Teleport")),
    "a VALUE not of the type": case_of(FIND, with_action(MOVE, 2, value="middle")),
    "an empty VALUE where a number is needed": case_of(subtask("1", "Wait", "Wait")),
    "an edge of another step": case_of(FIND, with_edge(MOVE, step="1.1")),
    "RETRYFROM not a sibling": case_of(FIND, with_edge(MOVE, retry_from="1.1")),
    "RETRYFROM after the step": case_of(FIND, with_edge(MOVE, step="2.1", retry_from="2.3")),
    "an unknown TRIGGER": case_of(FIND, with_edge(MOVE, trigger="SUCCESS")),
    "MAXATTEMPTS 0": case_of(FIND, with_edge(MOVE, max_attempts=0)),
    "neither RETRYFROM nor ALTERNATIVE": case_of(FIND, with_edge(MOVE, retry_from=None)),
    "both RETRYFROM and ALTERNATIVE": case_of(FIND, with_edge(
        MOVE, alternative=subtask("2.3a", "Ask_user", "AskUser=Where?"))),
    "crossing spans": case_of(subtask(
        "2", "Move_to_location", "InvokePathPlanner", "Navigation", "Stop", "Wait=1",
        recoveries=(Recovery("2.3", retry_from="2.1"), Recovery("2.4", retry_from="2.2")))),
    "a bad case-level edge": case_of(FIND, MOVE, recoveries=(Recovery("2", retry_from="3"),)),
    "an alternative with a bad step": case_of(FIND, with_edge(MOVE, retry_from=None,
                                                              alternative=subtask(
        "2.3a", "Ask_user", "Teleport"))),
}


@pytest.mark.parametrize("what", sorted(BAD))
def test_a_glance_never_passes_a_case_the_check_refuses(what):
    case = BAD[what]
    assert not _plainly_valid(case, NAMES, SPECS)
    with pytest.raises(CompileError):
        validate(case, registry.default(), Where(None, case.id))


def test_sound_cases_pass_at_a_glance_unless_they_have_what_it_leaves_to_the_check():
    assert _plainly_valid(case_of(FIND, MOVE), NAMES, SPECS)
    assert _plainly_valid(case_of(FIND, MOVE, recoveries=(Recovery("2", retry_from="1"),)),
                          NAMES, SPECS)
    nested = subtask("2", "Move_to_location", "InvokePathPlanner", "Navigation", "Stop",
                     recoveries=(Recovery("2.2", retry_from="2.1"),
                                 Recovery("2.3", retry_from="2.1")))
    alternative = with_edge(MOVE, retry_from=None,
                            alternative=subtask("2.3a", "Ask_user", "AskUser=Where?"))
    for case in (case_of(nested), case_of(FIND, alternative)):
        assert not _plainly_valid(case, NAMES, SPECS)
        validate(case, registry.default(), Where(None, case.id))  # sound all the same
    glanced = 0
    for case in LIBRARY.values():
        validate(case, registry.default(), Where(None, case.id))
        glanced += _plainly_valid(case, NAMES, SPECS)
    assert glanced >= len(LIBRARY) // 2  # the glance is what most compiles take


def test_the_wired_nodes_of_a_tree_share_its_wiring_and_a_node_set_up_alone_its_own():
    task = compile_case(LIBRARY["bring-glass-of-coke"], ScriptedRegistry())
    wired = [n for n in nodes(task.tree.root) if isinstance(n, Wired)]
    assert wired and any(isinstance(n, DefaultRecovery) for n in wired)
    board = Scope("/run/5")
    task.setup(robot="robot", emit=[].append, namespace=board.namespace)
    shared = task.tree.wiring
    assert all(n.wiring is shared for n in wired)
    assert (shared.robot, shared.namespace, shared.board) == ("robot", "/run/5", shared.board)
    assert shared.board.namespace == "/run/5"
    leaf = task.node_for("3.2")
    assert leaf.robot == "robot" and leaf.board.namespace == "/run/5"
    leaf.setup(robot="other")  # on its own: a copy of its own, the tree's stays
    assert leaf.robot == "other" and leaf.wiring is not shared and shared.robot == "robot"
    assert leaf.namespace == "/run/5"
    task.setup(robot="again")  # the tree's setup reaches it still
    assert leaf.robot == "again" and task.node_for("3.1").robot == "again"
    recovery = task.node_for("3.1").parent
    assert isinstance(recovery, DefaultRecovery) and recovery.handlers
    assert all(n.wiring is shared for h in recovery.handlers for n in nodes(h)
               if isinstance(n, Wired))
    task.insert_subtask(subtask("9", "Wait", "Wait=1"), after="6")
    task.tick()
    assert task.node_for("9.1").wiring is shared and task.node_for("9.1").robot == "again"
