"""The two pictures of a compiled case: the tree view (left to right, plain labels) and the
flow view (the paper's Fig. 2: sub-tasks left to right, their actions inside, dashed recovery
edges back to their step), and the recovery-edge kinds that colour them."""

from __future__ import annotations

import json
import subprocess

import pytest
from py_trees import behaviours, composites
from test_compile_helpers import ScriptedRegistry

from btcbr.cli import main
from btcbr.compile import compile_case, dot
from btcbr.paths import CASES_DIR
from btcbr.rtdl import load

pytestmark = pytest.mark.usefixtures("clean_blackboard")

LIBRARY = {c.id: c for c in (load(p) for p in sorted(CASES_DIR.glob("*.xml")))}


def compiled(case_id: str):
    return compile_case(LIBRARY[case_id], ScriptedRegistry(), resolve=LIBRARY.__getitem__)


def labels(graph) -> dict[str, str]:
    """Node name -> label, from `graph` and every subgraph in it."""
    out = {}
    for node in graph.get_nodes():
        if node.get("label"):
            out[node.get_name()] = node.get("label").strip('"')
    for sub in graph.get_subgraphs():
        out.update(labels(sub))
    return out


def flow_edges(graph, dashed: bool) -> list[tuple[str, str]]:
    """(tail label, head label) of the flow view's edges, in the order they were added."""
    name = labels(graph)
    return [(name[e.get_source()].split("\n")[0], name[e.get_destination()].split("\n")[0])
            for e in graph.get_edges()
            if e.get("color") != dot.COLOURS["default"]  # the case's own edges and flow only
            and (e.get("style") == "dashed") == dashed]


def test_flow_view_is_fig_2_sub_tasks_in_order_actions_inside():
    graph = dot.flow_graph(compiled("bring-glass-of-coke").tree.root)
    clusters = [g.get("label").strip('"') for g in graph.get_subgraphs() if g.get("label")]
    assert clusters == ["1 Get_command", "2 Find_object", "3 Move_to_location",
                        "4 Grasp_object", "5 Move_to_location", "6 Handover_object"]
    third = next(g for g in graph.get_subgraphs() if g.get("label") == '"3 Move_to_location"')
    assert [labels(third)[n.get_name()].split("\n")[0] for n in third.get_nodes()
            if n.get_name() not in ("node", "edge", "graph")
            and n.get("color") != dot.COLOURS["default"]] == [  # (default recoveries beside)
        "3.1 InvokePathPlanner", "3.2 Navigation", "3.3 FindLocationFromVision"]
    solid = flow_edges(graph, dashed=False)
    assert ("3.1 InvokePathPlanner", "3.2 Navigation") in solid
    assert ("3.1 InvokePathPlanner", "4.1 CalculateGraspType") in solid  # box to box
    assert sorted(flow_edges(graph, dashed=True)) == [
        ("3.3 FindLocationFromVision", "3.1 InvokePathPlanner"),
        ("4.4 PreshapeGripper", "4.3 InvokeArmMotionPlanner"),
        ("5.2 Navigation", "5.1 InvokePathPlanner")]
    assert graph.to_string().isascii()


def test_flow_view_draws_alternatives_spans_and_filled_placeholders():
    graph = dot.flow_graph(compiled("bring-book").tree.root)
    dashed = flow_edges(graph, dashed=True)
    assert ("2.3.4 GraspBox", "2.3a.1 MoveArm") in dashed  # the alternative, in its own box
    assert ("2.3.1 CalculateGraspType", "2.1.1 FindLocationFromKB") in dashed  # span 2.3 -> 2.1
    assert ("2.3a.4 Grasp", "2.3.5 VerifyGrasp") in flow_edges(graph, dashed=False)
    guide = dot.flow_graph(compiled("guide-guest-to-kitchen").tree.root)
    shown = "\n".join(labels(guide).values())
    assert "Here is the kitchen" in shown and "{target}" not in shown


def test_default_recovery_edges_have_their_own_kind_and_colour():
    """A node marked `default = True` (the compiler's default recovery: a selector of the
    step and one handler per policy) gives edges of kind "default", drawn in their colour."""

    class Policy:
        name, reasons = "relook", ("not_visible",)

    step, handler = behaviours.Failure(name="3.3 Look"), behaviours.Success(name="relook")
    handler.policy = Policy()
    wrapper = composites.Selector(name="3.3 with defaults", memory=True,
                                  children=[step, handler])
    wrapper.default = True
    root = composites.Sequence(name="case", memory=True, children=[wrapper])
    [edge] = dot.recovery_edges(root)
    assert (edge.source, edge.target, edge.kind) == (step, handler, "default")
    assert edge.label == "failure (not_visible): relook"
    drawn = [e for e in dot.dot_graph(root, defaults=True).get_edges()
             if e.get("style") == "dashed"]
    assert [e.get("color") for e in drawn] == [dot.COLOURS["default"]]
    assert dot.COLOURS["default"] != dot.COLOURS["case"]
    plain = dot.dot_graph(root)  # unless asked: the step alone, where its wrapper was
    assert sorted(labels(plain).values()) == ["3.3 Look", "case"]
    assert [(e.get_source(), e.get_destination()) for e in plain.get_edges()] == [
        ("case", "3.3 Look")]


def test_pictures_leave_the_default_recoveries_out_unless_asked(tmp_path, capsys):
    """The shipped repertoire wraps most steps: without --defaults both views show the case's
    own steps and edges only, each wrapped step drawn once as itself."""
    task = compiled("bring-glass-of-coke")
    root = task.tree.root
    wrapped = [n.step_node.name for n in root.iterate() if getattr(n, "policies", None)]
    assert "3.2 Navigation" in wrapped and len(wrapped) >= 5
    for view in dot.VIEWS:
        plain, full = (labels(dot.graph_for(root, view, defaults)) for defaults in (False, True))
        shown = [label.split("\n")[0] for label in plain.values()]
        assert all(shown.count(step) == 1 for step in wrapped), view
        assert not any("/" in label or label.startswith("Recover") for label in shown), shown
        assert any("/relook" in label for label in full.values()), view
        edges = dot.graph_for(root, view).get_edges()
        assert not any(e.get("color") == dot.COLOURS["default"] for e in edges), view
    case_edges = [e for e in dot.recovery_edges(root) if e.kind == "case"]
    drawn = [e for e in dot.dot_graph(root).get_edges() if e.get("style") == "dashed"]
    assert len(drawn) == len(case_edges) == 3
    assert main(["dot", "bring-glass-of-coke"]) == 0
    assert "relook" not in capsys.readouterr().out
    assert main(["dot", "bring-glass-of-coke", "--defaults"]) == 0
    assert "relook" in capsys.readouterr().out


def positions(path) -> dict[str, tuple[float, float]]:
    """Node label (first line) -> (x, y) as Graphviz lays it out (y grows upwards)."""
    laid_out = json.loads(subprocess.run(["dot", "-Tjson", str(path)], capture_output=True,
                                         text=True, check=True).stdout)
    return {o["label"].split("\n")[0]: tuple(map(float, o["pos"].split(",")))
            for o in laid_out.get("objects", []) if "pos" in o and "label" in o}


@pytest.mark.needs_dot
def test_the_pictures_read_in_case_order(tmp_path, capsys):
    """Flow: sub-tasks left to right, actions top to bottom; tree: children top to bottom."""
    assert main(["dot", "bring-book", "--view", "flow", "-o", str(tmp_path / "f.png")]) == 0
    at = positions(tmp_path / "f.dot")
    firsts = ["1.1 GetVoiceCommandFromUser", "2.1.1 FindLocationFromKB",
              "2.2.1 InvokePathPlanner", "2.3.1 CalculateGraspType", "3.1 InvokePathPlanner",
              "4.1 ConsultUserProfile"]
    assert [at[n][0] for n in firsts] == sorted(at[n][0] for n in firsts)
    column = ["2.3.1 CalculateGraspType", "2.3.2 InvokeArmMotionPlanner",
              "2.3.3 PreshapeGripper", "2.3.4 GraspBox", "2.3.5 VerifyGrasp"]
    assert [at[n][1] for n in column] == sorted((at[n][1] for n in column), reverse=True)
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["dot", "bring-glass-of-coke", "-o", str(tmp_path / "t.svg")]) == 0
    at = positions(tmp_path / "t.dot")
    leaves = ["4.1 CalculateGraspType", "4.2 IntrospectCapabilities", "4.5 GraspCylinder"]
    assert [at[n][1] for n in leaves] == sorted((at[n][1] for n in leaves), reverse=True)
    subtasks = [f"{i} {n}" for i, n in enumerate(
        ["Get_command", "Find_object", "Move_to_location"], 1)]
    assert [at[n][1] for n in subtasks] == sorted((at[n][1] for n in subtasks), reverse=True)


def test_unknown_view_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as done:
        main(["dot", "bring-book", "--view", "sideways"])
    assert done.value.code == 2 and "invalid choice: 'sideways'" in capsys.readouterr().err
