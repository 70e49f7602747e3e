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
    assert graph.to_string().isascii()  # plain labels: no glyph a bare machine's fonts lack


def test_dot_draws_case_level_alternatives_and_spans():
    book = compile_case(LIBRARY["bring-book"], resolve=LIBRARY.__getitem__)
    graph = dot.dot_graph(book.tree.root)
    dashed = edges(graph, dashed=True)
    assert ("2.3 Grasp_object", "2.1 Find_object") in dashed  # case-level retry span
    assert ("2.3.4 GraspBox", "2.3a Grasp_object") in dashed  # alternative


@pytest.mark.needs_dot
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
def test_btcpp_xml_uses_only_builtins_and_declared_nodes(case_id):
    case = LIBRARY[case_id]
    doc = etree.fromstring(to_xml(case, LIBRARY.__getitem__))
    assert doc.tag == "root" and doc.get("BTCPP_format") == "4"
    trees = doc.findall("BehaviorTree")
    refs = [st.case_ref for st in case.subtasks if st.case_ref]
    assert [t.get("ID") for t in trees] == [case_id, *refs]
    assert doc.get("main_tree_to_execute") == case_id
    model = doc.find("TreeNodesModel")
    declared = {el.get("ID"): el for el in model if el.tag in ("Action", "Condition")}
    assert {el.get("ID") for el in model.iter("SubTree")} == set(refs)
    used = {el.tag for t in trees for el in t.iter() if isinstance(el.tag, str)}
    assert used - {"BehaviorTree"} <= BUILTINS | set(declared)
    assert not set(declared) & BTCPP_OWN
    for el in (el for t in trees for el in t.iter() if el.tag in declared):
        ports = {p.get("name") for p in declared[el.tag]}
        attributes = {k for k in el.attrib if not k.startswith("_")} - {"name"}
        assert {"value", "target", "object", "reason"} <= attributes == ports
        assert el.get("reason") == "{failure_reason}"
        assert el.get("_onFailure").startswith(f"failed_step := '{el.get('name').split()[0]}'")
    for kind, el in ((el.tag, el) for el in declared.values()):
        checks = taxonomy.action(el.get("ID")).skill in ("verify_grasp", "inspect")
        assert (kind == "Condition") == checks
    expanded = compile_case(case, ScriptedRegistry(), resolve=LIBRARY.__getitem__)
    retries = [r.get("num_attempts") for r in doc.iter("RetryUntilSuccessful")]
    assert len([r for r in retries if r.startswith("{retry_")]) == len(expanded._retries)
    assert all(r.startswith(("{retry_", "{recover_")) for r in retries)  # edges, defaults


def test_btcpp_default_recovery_is_a_retry_over_the_step_and_its_policies():
    doc = etree.fromstring(to_xml(LIBRARY["bring-glass-of-coke"]))
    retry = next(r for r in doc.iter("RetryUntilSuccessful")
                 if r.get("num_attempts") == "{recover_2_2}")  # FindLocationFromVision
    step, *policies = retry.find("Fallback")
    assert step.tag == "FindLocationFromVision" and "recover_2_2 := 0" in step.get("_onFailure")
    assert [p.tag for p in policies] == ["ForceFailure"] * len(policies)
    assert [p[0].get("name") for p in policies] == [
        "2.2:open_door_to_look", "2.2:look_again", "2.2:back_off", "2.2:relook", "2.2:step_back"]
    assert "cause_2_2 == 'door'" in policies[0].get("_skipIf")
    assert "used_2_2_back_off >= 1" in policies[2].get("_skipIf")
    back_off = policies[2][0]  # best effort: a move that cannot be made is skipped
    assert [c.tag for c in back_off] == ["ForceSuccess"] * 3
    assert retry.find("Fallback").get("name") != retry.get("name")  # two nodes in Groot2
    plain = etree.fromstring(to_xml(LIBRARY["bring-glass-of-coke"], defaults=False))
    assert not [r for r in plain.iter("RetryUntilSuccessful")
                if r.get("num_attempts").startswith("{recover_")]


def test_btcpp_retry_counts_attempts_and_checks_step_and_reason():
    doc = etree.fromstring(to_xml(LIBRARY["bring-glass-of-coke"], defaults=False))
    retry = next(doc.iter("RetryUntilSuccessful"))
    assert retry.get("num_attempts") == "{retry_3_1_3_3}"
    script = doc.find("BehaviorTree")[0][0]
    assert script.tag == "Script" and "retry_3_1_3_3 := 4" in script.get("code")  # 3 + first
    assert retry.get("_post") == "retry_3_1_3_3 := 4"
    assert retry[0].get("_onFailure") == "retry_3_1_3_3 := (failed_step == '3.3') ? 4 : 0"
    assert doc.find("BehaviorTree")[0].tag == "SequenceWithMemory"
    assert doc.find(".//Navigation").get("value") == "coke"  # empty VALUE: the sub-task TARGET
    fallback = next(etree.fromstring(to_xml(LIBRARY["fetch-book"], defaults=False))
                    .iter("Fallback"))
    assert fallback.get("_onFailure") == "failed_step := '3.4'"
    assert fallback[1].get("_failureIf") == "!(failure_reason == 'slipped')"


def test_btcpp_subtree_takes_the_referring_target_and_shares_the_blackboard_data():
    doc = etree.fromstring(to_xml(LIBRARY["bring-book"], LIBRARY.__getitem__))
    (call,) = doc.find("BehaviorTree").iter("SubTree")
    assert (call.get("ID"), call.get("target"), call.get("object")) == ("fetch-book", "shelf",
                                                                        "book")
    assert call.get("failed_step") == "{failed_step}" and call.get("grasp_type") == "{grasp_type}"
    assert call.get("_onFailure").startswith("failed_step := '2.' .. failed_step")
    assert "(failed_step == '2.3')" in call.get("_onFailure")  # fetch-book's last sub-task
    sub = doc.findall("BehaviorTree")[1]
    assert sub[0].tag == "Sequence"  # a retried SubTree starts over


def test_btcpp_declares_the_data_flowing_through_the_blackboard():
    model = etree.fromstring(to_xml(LIBRARY["bring-glass-of-coke"])).find("TreeNodesModel")

    def port(action, name):
        (el,) = [p for p in model.find(f"*[@ID='{action}']") if p.get("name") == name]
        return el.tag

    assert port("CalculateGraspType", "grasp_type") in ("output_port", "inout_port")
    assert port("GraspCylinder", "grasp_type") == "input_port"
    assert port("ConsultUserProfile", "manner") in ("output_port", "inout_port")
    assert port("HandOver", "manner") == "input_port"
    assert port("Navigation", "path") == "inout_port"  # read, then used up
    assert port("InvokePathPlanner", "path") == "output_port"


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
