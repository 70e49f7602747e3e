"""Graphviz pictures of a compiled case, in two views.

- `tree` (default): the behaviour tree as it runs. `py_trees.display.dot_tree` draws it (solid
  arrows: parent to child; boxes are sequences, octagons selectors, white ellipses decorators,
  grey ellipses atomic actions), laid out left to right so a whole case reads at page width.
  (No clusters here: in a left-to-right layout Graphviz would flip the order of the children
  inside each one.)
- `flow`: the paper's Fig. 2 flow chart. Sub-tasks are boxes left to right, their atomic actions
  inside top to bottom, solid arrows the normal flow from action to action.

In both, each recovery edge is a dashed arrow from the step whose failure fires it: back to
RETRYFROM (labelled with MAXATTEMPTS), to its ALTERNATIVE, or — for the default recoveries the
compiler adds — to the recovery it runs. The default recoveries are drawn only when asked
(`defaults=True`, `btcbr dot --defaults`): every step has a few, so they would crowd out the
case; without them each wrapped step is drawn as the plain step it wraps. `recovery_edges`
finds the edges for both views; its `kind` picks the colour (`COLOURS`), so the case's own
edges and the compiler's stand apart.
Labels are plain text (py_trees' Ⓜ-style prefixes dropped): the fonts Graphviz finds on a bare
machine draw every glyph. SVG and PNG come from the Graphviz `dot` program; without it the .dot
file is still written and the error says so.
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pydot
from py_trees import behaviour, display

from btcbr.compile.recovery import expand_defaults
from btcbr.compile.structure import Fallback, RecoveryRetry, SubTaskSequence
from btcbr.core.errors import CompileError

FORMATS = ("dot", "svg", "png")
VIEWS = ("tree", "flow")
RECOVERY_COLOUR = "red3"
COLOURS = {"case": RECOVERY_COLOUR, "default": "darkorange3"}  # recovery edge kind -> colour
FONT = "Helvetica"  # fontconfig maps it to Liberation Sans / DejaVu Sans on a bare Linux
FONT_SIZE = 14
EDGE_FONT_SIZE = 11


class GraphvizMissing(CompileError):
    """The `dot` program is not installed, so only the .dot file could be written."""


@dataclass(frozen=True)
class Edge:
    """A dashed arrow: `source`'s failure sends the run to `target`."""

    source: behaviour.Behaviour  # the step (or sub-task) whose failure fires the edge
    target: behaviour.Behaviour  # RETRYFROM's first step, the alternative, a default recovery
    label: str
    kind: str = "case"  # "case": an RTDL edge; "default": a recovery the compiler added


def recovery_edges(root: behaviour.Behaviour) -> Iterator[Edge]:
    """Every recovery edge in the tree under `root`, in tree order."""
    expand_defaults(root)
    steps = {n.step.id: n for n in root.iterate() if hasattr(n, "step")}
    steps.update({n.subtask.id: n for n in root.iterate() if isinstance(n, SubTaskSequence)})
    for node in root.iterate():
        if isinstance(node, RecoveryRetry):
            r = node.recovery
            back = steps.get(r.retry_from or "") or _first_leaf(node.decorated)
            yield Edge(_step_node(node.trigger), back,
                       f"failure{_when(r.reason)}: retry up to {r.max_attempts}x")
        elif isinstance(node, Fallback):
            yield Edge(_step_node(node.children[0]), node.children[1],
                       f"failure{_when(node.recovery.reason)}: alternative")
        elif _is_default(node):
            # default recovery (the compiler's): a selector of (step, handler, handler, ...)
            step = getattr(node, "step_node", node.children[0])
            for handler in node.children[1:]:
                policy = getattr(handler, "policy", None)
                if policy is None:  # not a handler (a handler's own steps are no edges)
                    continue
                reasons = "|".join(sorted(getattr(policy, "reasons", ()) or ()))
                name = getattr(policy, "name", handler.name)
                yield Edge(step, handler, f"failure{_when(reasons)}: {name}", "default")


def _is_default(node: behaviour.Behaviour) -> bool:
    """A default-recovery wrapper (the compiler's): (step, handler, handler, ...); a handler
    (marked too, with its `policy`) is not one."""
    return (getattr(node, "default", False) is True and not hasattr(node, "policy")
            and len(node.children) > 1)


def _when(reason: str | None) -> str:
    return f" ({reason})" if reason else ""


def _first_leaf(node: behaviour.Behaviour) -> behaviour.Behaviour:
    """Where a dashed arrow into a span lands: its first step (a sub-task node stays itself)."""
    while node.children and not isinstance(node, SubTaskSequence) and not hasattr(node, "step"):
        node = node.children[0]
    return node


def _step_node(node: behaviour.Behaviour) -> behaviour.Behaviour:
    """The node that stands for a step: a Fallback's primary or a default recovery's step,
    else the node itself."""
    while isinstance(node, Fallback) or getattr(node, "step_node", None) is not None:
        node = node.children[0]
    return node


def _quote(name: str) -> str:
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _style(graph: pydot.Dot, root: behaviour.Behaviour, **attrs: str) -> None:
    graph.set_name(root.name.replace("-", "_"))
    graph.set("label", root.name)
    graph.set("labelloc", "t")
    for key, value in {"fontname": FONT, "fontsize": str(FONT_SIZE + 4), "forcelabels": "true",
                       **attrs}.items():
        graph.set(key, value)
    _defaults(graph, "graph", fontname=FONT)
    _defaults(graph, "node", fontname=FONT, fontsize=str(FONT_SIZE))
    _defaults(graph, "edge", fontname=FONT, fontsize=str(EDGE_FONT_SIZE))


def _defaults(graph: pydot.Dot, kind: str, **attrs: Any) -> None:
    """Set `kind` ("graph", "node", "edge") defaults, updating the statement that is there
    (py_trees writes its own; pydot prints only one per kind)."""
    existing = graph.get_node(kind)
    if existing:
        for key, value in attrs.items():
            existing[0].set(key, value)
    else:
        graph.add_node(pydot.Node(kind, **attrs))


def _dashed(edge: Edge, tail: str, head: str, **attrs: Any) -> pydot.Edge:
    colour = COLOURS.get(edge.kind, RECOVERY_COLOUR)
    # xlabel: placed after the layout, beside the arrow (a label would move the arrow about)
    return pydot.Edge(tail, head, style="dashed", color=colour, fontcolor=colour,
                      constraint="false", xlabel=_quote(edge.label), **attrs)


# ------------------------------------------------------------------ tree view

def dot_names(root: behaviour.Behaviour) -> dict[int, str]:
    """id(node) -> the node's name in `dot_tree`'s graph (it appends '*' to repeated names,
    visiting children depth-first in order, just like this)."""
    expand_defaults(root)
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


def dot_graph(root: behaviour.Behaviour, defaults: bool = False) -> pydot.Dot:
    """The tree under `root` (a `TaskTree`'s `tree.root`) as a pydot graph; `defaults`: with
    the compiler's default recoveries."""
    graph = display.dot_tree(expand_defaults(root))
    _style(graph, root, rankdir="LR", nodesep="0.15", ranksep="0.4")
    names = dot_names(root)
    by_name = {names[id(n)]: n for n in root.iterate()}
    for node in graph.get_nodes():
        behaviour_ = by_name.get(node.get_name().strip('"'))
        if behaviour_ is not None:  # plain labels, fonts set once on the graph
            node.set("label", _quote(behaviour_.name))
            for key in ("fontsize", "fontname"):
                node.get_attributes().pop(key, None)
    gone = set() if defaults else _fold_defaults(graph, root, names)
    for edge in recovery_edges(root):
        tail, head = names[id(edge.source)], names[id(edge.target)]
        if tail not in gone and head not in gone:
            graph.add_edge(_dashed(edge, _quote(tail), _quote(head)))
    return graph


def _fold_defaults(graph: pydot.Dot, root: behaviour.Behaviour,
                   names: dict[int, str]) -> set[str]:
    """Draw each default-recovery wrapper as the step it wraps: the parent's arrow to the
    wrapper now ends at the step (in its place among the siblings: pydot writes edges in the
    order they were made); the wrapper and its handlers go. Returns the names that went."""
    edges = graph.obj_dict["edges"]
    gone: set[str] = set()
    for node in root.iterate():  # children first: a handler's own wrappers go with it
        if not _is_default(node):
            continue
        wrapper, step = names[id(node)], names[id(node.children[0])]
        for key in [k for k in edges if k[1] == wrapper]:
            for edge in edges[key]:
                edge["points"] = (key[0], step)
            edges.setdefault((key[0], step), []).extend(edges.pop(key))
        gone.add(wrapper)
        for handler in node.children[1:]:
            gone.update(names[id(n)] for n in handler.iterate())
    for name in gone:
        graph.del_node(name)
    for key in [k for k in edges if k[0] in gone or k[1] in gone]:
        del edges[key]
    return gone


# ------------------------------------------------------------------ flow view (Fig. 2)

class _Flow:
    """Builds the flow chart: one pydot node per atomic action, one cluster per sub-task."""

    def __init__(self, root: behaviour.Behaviour, defaults: bool = False) -> None:
        self.defaults = defaults
        self.graph = pydot.Dot(graph_type="digraph")
        _style(self.graph, root, compound="true", newrank="true", nodesep="0.35",
               ranksep="0.35")
        _defaults(self.graph, "node", shape="box", style="rounded,filled", fillcolor="gray95")
        self.ids: dict[int, str] = {}  # id(behaviour) -> pydot node name
        self.clusters: dict[int, tuple[str, str]] = {}  # id(sub-task) -> (cluster, first action)
        self.serial = 0
        self.tops: list[str] = []  # the first action of each top-level sub-task, in order
        self.top_cluster: dict[str, str] = {}  # a top-level first action -> its sub-task's cluster
        self.joins: list[tuple[str, int]] = []  # (an alternative's last action, flow index)

    def draw(self, root: behaviour.Behaviour) -> pydot.Dot:
        flow: list[str] = []
        self._walk(root, self.graph, flow, top=True)
        self._chain(flow)
        for last, index in self.joins:  # after an alternative, the flow goes on
            if index < len(flow):
                self.graph.add_edge(pydot.Edge(last, flow[index], constraint="false"))
        for edge in recovery_edges(root):
            if edge.kind != "default" or self.defaults:
                self._recovery(edge)
        if len(self.tops) > 1:  # sub-tasks side by side, in case order, tops aligned
            same = pydot.Subgraph(rank="same")
            for name in self.tops:
                same.add_node(pydot.Node(name))
            self.graph.add_subgraph(same)
        return self.graph

    def _node(self, node: behaviour.Behaviour, container: pydot.Graph, **attrs: Any) -> str:
        name = f"n{len(self.ids)}"
        self.ids[id(node)] = name
        container.add_node(pydot.Node(name, label=_quote(_action_label(node)), **attrs))
        return name

    def _walk(self, node: behaviour.Behaviour, container: pydot.Graph, flow: list[str],
              top: bool = False) -> None:
        if hasattr(node, "step"):
            flow.append(self._node(node, container))
            return
        if isinstance(node, SubTaskSequence):
            self.serial += 1
            cluster = pydot.Cluster(f"st_{self.serial}", style="rounded", color="gray30",
                                    label=_quote(f"{node.subtask.id} {node.subtask.name}"))
            container.add_subgraph(cluster)  # type: ignore[arg-type]  # pydot takes any graph
            start = len(flow)
            for child in node.children:
                self._walk(child, cluster, flow)
            if len(flow) > start:
                self.clusters[id(node)] = (cluster.get_name() or "", flow[start])
            if top and len(flow) > start:
                self.tops.append(flow[start])
                self.top_cluster[flow[start]] = cluster.get_name() or ""
            return
        if isinstance(node, Fallback):  # the alternative beside its step, then back in line
            self._walk(node.children[0], container, flow, top)
            alternative: list[str] = []
            other = node.children[1]
            if other.children and not isinstance(other, SubTaskSequence):  # actions: a box
                self.serial += 1
                box = pydot.Cluster(f"st_{self.serial}", style="rounded,dashed", color="gray30",
                                    label=_quote(other.name))
                container.add_subgraph(box)  # type: ignore[arg-type]  # (see above)
                for child in other.children:  # (its arrow ends at the first action: Graphviz
                    self._walk(child, box, alternative)  # misplaces labels of clipped ones)
            else:
                self._walk(other, container, alternative, top=False)
            self._chain(alternative)
            if alternative:
                self.joins.append((alternative[-1], len(flow)))
            return
        if _is_default(node):
            self._walk(node.children[0], container, flow, top)
            if not self.defaults:
                return
            for handler in node.children[1:]:  # one box per default recovery
                self._node(handler, container, fillcolor="white", style="rounded,dashed",
                           color=COLOURS["default"])
            return
        for child in node.children:
            self._walk(child, container, flow, top)

    def _chain(self, flow: list[str]) -> None:
        """Solid arrows along `flow`; from one top-level sub-task to the next, box to box."""
        for a, b in zip(flow, flow[1:], strict=False):
            if b in self.tops[1:]:
                before = self.tops[self.tops.index(b) - 1]
                self.graph.add_edge(pydot.Edge(before, b, ltail=self.top_cluster[before],
                                               lhead=self.top_cluster[b]))
            else:
                self.graph.add_edge(pydot.Edge(a, b))

    def _recovery(self, edge: Edge) -> None:
        tail, ltail = self._end(edge.source)
        head, lhead = self._end(edge.target)
        if tail and head:
            clip = {k: v for k, v in (("ltail", ltail), ("lhead", lhead)) if v}
            self.graph.add_edge(_dashed(edge, tail, head, **clip))

    def _end(self, node: behaviour.Behaviour) -> tuple[str | None, str | None]:
        """Where an arrow from/to `node` attaches: an action's box, or a sub-task's border at
        its first action (from its last one, Graphviz would reorder the sub-tasks)."""
        if id(node) in self.ids:
            return self.ids[id(node)], None
        if id(node) in self.clusters:
            cluster, first = self.clusters[id(node)]
            return first, cluster
        return self.ids.get(id(_first_leaf(node))), None


def _action_label(node: behaviour.Behaviour) -> str:
    """"3.3 FindLocationFromVision" and, under it, a short VALUE as the step will use it."""
    step = getattr(node, "step", None)
    if step is None:
        return node.name
    value = step.value or ""
    subtask = getattr(node, "subtask", None)
    if subtask is not None:
        value = subtask.spoken(value)
    return f"{step.id} {step.name}" + (f"\n{value}" if value and len(value) <= 28 else "")


def flow_graph(root: behaviour.Behaviour, defaults: bool = False) -> pydot.Dot:
    """The case under `root` as the paper's Fig. 2 flow chart."""
    return _Flow(expand_defaults(root), defaults).draw(root)


def graph_for(root: behaviour.Behaviour, view: str = "tree",
              defaults: bool = False) -> pydot.Dot:
    if view not in VIEWS:
        raise CompileError(f"unknown view '{view}'", f"use one of {', '.join(VIEWS)}")
    return flow_graph(root, defaults) if view == "flow" else dot_graph(root, defaults)


# ------------------------------------------------------------------ files

def write(root: behaviour.Behaviour, out: str | Path, view: str = "tree",
          defaults: bool = False) -> list[Path]:
    """Write `out` (.dot, .svg or .png) in `view` (`defaults`: with the default recoveries);
    SVG/PNG also leave the .dot beside them.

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
    source.write_text(graph_for(root, view, defaults).to_string(), encoding="utf-8")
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
