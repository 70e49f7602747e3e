"""Exporters: dot with dashed recovery edges and sub-task clusters, SVG/PNG through Graphviz,
BehaviorTree.CPP v4 XML, the unicode outline."""

from __future__ import annotations

import shutil

import pytest
from lxml import etree
from py_trees.common import Status
from test_compile_helpers import ScriptedRegistry

from btcbr import taxonomy
from btcbr.compile import compile_case, dot
from btcbr.compile.btcpp import BUILTINS, to_xml
from btcbr.compile.outline import outline
from btcbr.paths import CASES_DIR
from btcbr.recovery import NONE
from btcbr.rtdl import load

pytestmark = pytest.mark.usefixtures("clean_blackboard")

LIBRARY = {c.id: c for c in (load(p) for p in sorted(CASES_DIR.glob("*.xml")))}

# BT.CPP v4's own node IDs (builtin_nodes + controls + decorators): an action must not clash.
BTCPP_OWN = {
    "AlwaysSuccess", "AlwaysFailure", "Script", "ScriptCondition", "SetBlackboard",
    "UnsetBlackboard", "Sleep", "SubTree", "Sequence", "SequenceWithMemory", "ReactiveSequence",
    "Fallback", "ReactiveFallback", "Parallel", "ParallelAll", "IfThenElse", "WhileDoElse",
    "Switch2", "Switch3", "Switch4", "Switch5", "Switch6", "Inverter", "ForceSuccess",
    "ForceFailure", "Repeat", "RetryUntilSuccessful", "KeepRunningUntilFailure", "Delay",
    "RunOnce", "Timeout", "Precondition", "LoopInt", "LoopDouble", "LoopString", "LoopBool",
    "WasEntryUpdated", "SkipUnlessUpdated", "WaitValueUpdate", "TryCatch",
}


def coke():
    return compile_case(LIBRARY["bring-glass-of-coke"], ScriptedRegistry(), recovery=NONE)


def edges(graph, dashed: bool):
    return [(e.get_source().strip('"'), e.get_destination().strip('"'))
            for e in graph.get_edges() if (e.get("style") == "dashed") == dashed]


def test_dot_has_one_dashed_arrow_per_recovery_edge_from_the_step_back():
    graph = dot.dot_graph(coke().tree.root)
    assert sorted(edges(graph, dashed=True)) == [
        ("3.3 FindLocationFromVision", "3.1 InvokePathPlanner"),
        ("4.4 PreshapeGripper", "4.3 InvokeArmMotionPlanner"),
        ("5.2 Navigation", "5.1 InvokePathPlanner")]
    solid = edges(graph, dashed=False)
    assert ("bring-glass-of-coke", "1 Get_command") in solid  # py_trees' dot_tree underneath
    clusters = [g.get("label") for g in graph.get_subgraphs()]
    assert clusters == ["1 Get_command", "2 Find_object", "3 Move_to_location",
                        "4 Grasp_object", "5 Move_to_location", "6 Handover_object"]


def test_dot_draws_case_level_alternatives_and_spans():
    book = compile_case(LIBRARY["bring-book"], resolve=LIBRARY.__getitem__)
    graph = dot.dot_graph(book.tree.root)
    dashed = edges(graph, dashed=True)
    assert ("2.3 Grasp_object", "2.1 Find_object") in dashed  # case-level retry span
    assert ("2.3.4 GraspBox", "2.3a Grasp_object") in dashed  # alternative


def test_svg_and_png_render(tmp_path):
    root = coke().tree.root
    svg, png = tmp_path / "coke.svg", tmp_path / "coke.png"
    assert dot.write(root, svg) == [tmp_path / "coke.dot", svg]
    assert etree.parse(str(svg)).getroot().tag == "{http://www.w3.org/2000/svg}svg"
    assert "stroke-dasharray" in svg.read_text()  # the dashed recovery arrows
    dot.write(root, png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_without_graphviz_the_dot_file_is_still_written(tmp_path, monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    out = tmp_path / "coke.svg"
    with pytest.raises(dot.GraphvizMissing) as error:
        dot.write(coke().tree.root, out)
    assert "Graphviz `dot` is not installed" in str(error.value) and "\n" not in str(error.value)
    assert (tmp_path / "coke.dot").read_text().startswith("digraph")
    assert not out.exists()


@pytest.mark.parametrize("case_id", sorted(LIBRARY))
def test_btcpp_xml_uses_only_builtins_and_declared_actions(case_id):
    task = compile_case(LIBRARY[case_id], resolve=LIBRARY.__getitem__)
    doc = etree.fromstring(to_xml(task.tree.root))
    assert doc.tag == "root" and doc.get("BTCPP_format") == "4"
    (tree,) = doc.findall("BehaviorTree")
    assert doc.get("main_tree_to_execute") == tree.get("ID") == case_id
    declared = {a.get("ID"): a for a in doc.find("TreeNodesModel").findall("Action")}
    used = {el.tag for el in tree.iter() if isinstance(el.tag, str)} - {"BehaviorTree"}
    assert used <= BUILTINS | set(declared)
    assert not set(declared) & BTCPP_OWN
    actions = [el for el in tree.iter() if el.tag in declared]
    leaves = [n.name for n in task.tree.root.iterate() if hasattr(n, "step")]
    assert [el.get("name") for el in actions] == leaves
    assert {a.id for st in task.case.subtasks for a in st.actions} <= {
        name.split()[0] for name in leaves}
    for el in actions:
        assert set(el.attrib) == {"name", "value"}
        (port,) = declared[el.tag].findall("input_port")
        assert port.get("name") == "value"
    for retry in tree.iter("RetryUntilSuccessful"):
        assert int(retry.get("num_attempts")) >= 1


def test_btcpp_retry_counts_attempts_not_retries():
    doc = etree.fromstring(to_xml(coke().tree.root))
    retry = next(doc.iter("RetryUntilSuccessful"))
    assert retry.get("num_attempts") == "4"  # MAXATTEMPTS 3 re-runs + the first run
    assert doc.find("BehaviorTree")[0].tag == "SequenceWithMemory"
    assert {el.tag for el in doc.iter("Sequence")} == {"Sequence"}
    assert doc.find(".//Navigation").get("value") == "coke"  # empty VALUE: the sub-task TARGET


def test_outline_shows_statuses_and_recovery_edges():
    reg = ScriptedRegistry(failures={"3.3": ["not_visible"], "4.5": ["slipped"]})
    task = compile_case(LIBRARY["bring-glass-of-coke"], reg, recovery=NONE)
    task.setup()
    before = outline(task.tree.root)
    assert before.splitlines()[1] == "├── ○ 1 Get_command"
    for _ in range(100):
        task.tick()
        if task.status is Status.FAILURE:
            break
    text = outline(task.tree.root)
    assert "├── ✔ 1 Get_command" in text
    assert "↺ on failure of 3.3 back to 3.1, at most 3 times (1 used)" in text
    assert "✘ 4.5 GraspCylinder [coke] — slipped" in text
    assert "○ 6 Handover_object" in text and text.startswith("✘ bring-glass-of-coke")


def test_taxonomy_names_are_valid_xml_names_for_btcpp():
    for name in taxonomy.actions():
        etree.Element(name)  # raises on a name BT.CPP could not use as a tag
