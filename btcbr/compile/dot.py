"""Graphviz pictures of a compiled case, drawn like the paper's Fig. 2.

`py_trees.display.dot_tree` draws the tree (solid arrows: the normal flow); on top of it each
sub-task becomes a cluster and each RTDL recovery edge a dashed arrow — from the failing step back
to RETRYFROM (labelled with MAXATTEMPTS), or to its ALTERNATIVE; a step's default recoveries
(the repertoire's, not the case's) are dashed arrows in another colour to each policy's steps.
SVG and PNG come from the
Graphviz `dot` program; without it the .dot file is still written and the error says so.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pydot
from py_trees import behaviour, display

from btcbr.compile.recovery import DefaultRecovery
from btcbr.compile.structure import Fallback, RecoveryRetry, SubTaskSequence
from btcbr.core.errors import CompileError

FORMATS = ("dot", "svg", "png")
RECOVERY_COLOUR = "red3"
DEFAULT_RECOVERY_COLOUR = "darkorange3"


class GraphvizMissing(CompileError):
    """The `dot` program is not installed, so only the .dot file could be written."""


def dot_names(root: behaviour.Behaviour) -> dict[int, str]:
    """id(node) -> the node's name in `dot_tree`'s graph (it appends '*' to repeated names,
    visiting children depth-first in order, just like this)."""
    names = {id(root): root.name}
    taken = {root.name}

    def walk(node: behaviour.Behaviour) -> None:
        for child in node.children:
            name = child.name
            while name in taken:
                name += "*"
            taken.add(name)
            names[id(child)] = name
            walk(child)

    walk(root)
    return names


def _quote(name: str) -> str:
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _first_leaf(node: behaviour.Behaviour) -> behaviour.Behaviour:
    """Where a dashed arrow into a span lands: its first step (a sub-task node stays itself)."""
    while node.children and not isinstance(node, SubTaskSequence) and not hasattr(node, "step"):
        node = node.children[0]
    return node


def dot_graph(root: behaviour.Behaviour) -> pydot.Dot:
    """The tree under `root` (a `TaskTree`'s `tree.root`) as a pydot graph, Fig. 2 style."""
    graph = display.dot_tree(root)
    graph.set_name(root.name.replace("-", "_"))
    graph.set("label", root.name)
    graph.set("labelloc", "t")
    names = dot_names(root)
    steps = {n.step.id: n for n in root.iterate() if hasattr(n, "step")}
    steps.update({n.subtask.id: n for n in root.iterate() if isinstance(n, SubTaskSequence)})
    for node in root.iterate():
        if isinstance(node, RecoveryRetry):
            r = node.recovery
            back = steps.get(r.retry_from or "") or _first_leaf(node.decorated)
            when = f" ({r.reason})" if r.reason else ""
            graph.add_edge(pydot.Edge(
                _quote(names[id(_step_node(node.trigger))]), _quote(names[id(back)]),
                style="dashed", color=RECOVERY_COLOUR, fontcolor=RECOVERY_COLOUR,
                constraint="false", fontsize=8,
                label=f"failure{when}: retry ≤{r.max_attempts}"))
        elif isinstance(node, Fallback):
            r = node.recovery
            when = f" ({r.reason})" if r.reason else ""
            graph.add_edge(pydot.Edge(
                _quote(names[id(_step_node(node.children[0]))]),
                _quote(names[id(node.children[1])]), style="dashed", color=RECOVERY_COLOUR,
                fontcolor=RECOVERY_COLOUR, constraint="false", fontsize=8,
                label=f"failure{when}: alternative"))
        elif isinstance(node, DefaultRecovery):
            for handler in node.children[1:]:
                reasons = "|".join(sorted(handler.policy.reasons))
                graph.add_edge(pydot.Edge(
                    _quote(names[id(node.step_node)]), _quote(names[id(handler)]),
                    style="dashed", color=DEFAULT_RECOVERY_COLOUR,
                    fontcolor=DEFAULT_RECOVERY_COLOUR, fontsize=8,
                    label=f"failure ({reasons}): {handler.policy.name}"))
    _clusters(graph, graph, root, names, [0])
    return graph


def _clusters(graph: pydot.Dot, container: pydot.Graph, node: behaviour.Behaviour,
              names: dict[int, str], serial: list[int]) -> None:
    """Each sub-task a cluster; a case-level Fallback or retry span a cluster around its
    sub-tasks (without one, Graphviz moves it after its clustered siblings)."""
    label = None
    if isinstance(node, SubTaskSequence):
        label = f"{node.subtask.id} {node.subtask.name}"
    elif isinstance(node, Fallback) and isinstance(node.children[0], SubTaskSequence):
        label = f"{node.recovery.step} or {node.children[1].name}"
    elif isinstance(node, RecoveryRetry) and node.parent is not None and node.parent.parent is None:
        label = f"sub-tasks {node.recovery.retry_from}..{node.recovery.step}"
    if label is not None:
        serial[0] += 1
        cluster = pydot.Cluster(f"st_{serial[0]}", label=label, style="rounded,dashed",
                                color="gray50", fontsize=9)
        container.add_subgraph(cluster)
        container = cluster
    if container is not graph:
        container.add_node(pydot.Node(_quote(names[id(node)])))
    for child in node.children:
        _clusters(graph, container, child, names, serial)


def _step_node(node: behaviour.Behaviour) -> behaviour.Behaviour:
    """The node that stands for a step: a Fallback's primary, else the node itself."""
    while isinstance(node, Fallback):
        node = node.children[0]
    return node


def write(root: behaviour.Behaviour, out: str | Path) -> list[Path]:
    """Write `out` (.dot, .svg or .png); SVG/PNG also leave the .dot beside them.

    Returns the files written. Raises `GraphvizMissing` (after writing the .dot) when `dot` is
    not installed, `CompileError` for an unknown suffix or a failed render.
    """
    out = Path(out)
    fmt = out.suffix.lstrip(".").lower()
    if not fmt:
        raise CompileError("the file name has no suffix, so the picture format is unknown",
                           "end it in .dot, .svg or .png", path=str(out))
    if fmt not in FORMATS:
        raise CompileError(f"cannot draw a '.{fmt}' file", "use .dot, .svg or .png",
                           path=str(out))
    if out.is_dir():
        raise CompileError("Is a directory, not a file name", "give a file name such as "
                           f"{out / 'tree'}.{fmt}", path=str(out))
    source = out if fmt == "dot" else out.with_suffix(".dot")
    source.write_text(dot_graph(root).to_string(), encoding="utf-8")
    if fmt == "dot":
        return [source]
    program = shutil.which("dot")
    if program is None:
        raise GraphvizMissing(f"Graphviz `dot` is not installed, so {out.name} was not drawn",
                              f"install it (apt install graphviz); the graph is in {source}",
                              path=str(out))
    done = subprocess.run([program, f"-T{fmt}", str(source), "-o", str(out)],
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise CompileError(f"Graphviz `dot` failed: {done.stderr.strip()[:200]}",
                           f"the graph is in {source}", path=str(out))
    return [source, out]
