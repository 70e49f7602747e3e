"""The behaviour-tree panel: the compiled tree, live.

Each node shows its status (symbol and colour); the running path is bold and the running leaf
reversed; sub-tasks fold (Enter / click); recovery edges (retry spans and alternatives) are
marked ↺ / ⤳ with their attempts; a sub-task the cognitive models substituted or inserted is
marked ★ / +, and a parameter changed at run time shows "old → new". There is no node limit:
the panel scrolls and follows the running leaf.

Structure changes (substitutions, inserted questions) rebuild the view, keeping what the
operator folded; otherwise only labels whose text changed are redrawn.

A replayed trace has no live tree: `show_steps` draws the executed steps from the records.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from typing import Any, Self

from py_trees.behaviour import Behaviour
from rich.style import Style
from rich.text import Text, TextType
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Static, Tree
from textual.widgets.tree import TreeNode

from btcbr.compile.recovery import expand_defaults
from btcbr.compile.structure import Fallback, RecoveryRetry, SubTaskSequence
from btcbr.core.status import State
from btcbr.nodes.base import ActionNode
from btcbr.rtdl.model import Case
from btcbr.trace import Action, Verify, as_record
from btcbr.tui import symbols


def _status(node: Behaviour) -> str:
    return node.status.value


def _kind(node: Behaviour) -> str:
    if isinstance(node, RecoveryRetry):
        return "retry"
    if isinstance(node, Fallback):
        return "fallback"
    if isinstance(node, SubTaskSequence):
        return "subtask"
    if isinstance(node, ActionNode):
        return "leaf"
    return "composite"


def label_for(node: Behaviour, original: Case | None = None, on_path: bool = False) -> Text:
    """The one-line label of a behaviour (pure: tests check it without a screen)."""
    status = _status(node)
    kind = _kind(node)
    style = symbols.style(status)
    text = Text()
    text.append(f"{symbols.symbol(status)} ", style)
    name_style: str | Style = style + Style(bold=True) if on_path else style
    if kind == "leaf" and status == "RUNNING":
        name_style = "bold reverse yellow"
    if isinstance(node, RecoveryRetry):
        recovery = node.recovery
        used = node.attempts
        text.append("↺ ", "bold yellow")
        text.append(f"{recovery.step} fails → redo from {recovery.retry_from}", name_style)
        text.append(f" {used}/{recovery.max_attempts}", "bold yellow" if used else "yellow")
    elif isinstance(node, Fallback):
        text.append("⤳ ", "bold yellow")
        text.append(node.name, name_style)
        if getattr(node, "fell_back", False):
            text.append("  fell back to the alternative", "yellow")
    elif isinstance(node, SubTaskSequence):
        subtask = node.subtask
        text.append(node.name, name_style)
        mark = _substitution_mark(subtask, original)
        if mark:  # before the target: what changed survives a narrow panel's "…"
            text.append(f"  {mark}", "bold magenta")
        where = ", ".join(dict.fromkeys(v for v in (subtask.target, subtask.object) if v))
        if where:
            text.append(f"  {where}", "dim")
        if getattr(node, "held", False):
            text.append("  held", "cyan")
    elif isinstance(node, ActionNode):
        text.append(node.name, name_style)
        value = _value(node)
        rtdl = node.step.value
        if node.subtask is not None:  # "Here is the {target}" as the robot says it
            value, rtdl = node.subtask.spoken(value), node.subtask.spoken(rtdl)
        if value and rtdl and value != rtdl:
            text.append("  ", "")
            text.append(rtdl, "dim strike")
            text.append(f" → {value}", "bold magenta")
        elif value:
            text.append(f"  {value}", "dim" if status == "INVALID" else "")
        if status == "FAILURE" and node.reason:
            text.append(f"  {node.reason}", "red")
    else:
        text.append(node.name, name_style)
    return text


def fit(label: Text, width: int) -> Text:
    """`label` in `width` cells: cut at the end with "…"; a word that would keep fewer than
    three letters goes whole ("Vision  ne" → "Vision …"), so no value reads as another."""
    if label.cell_len <= width:
        return label
    if width <= 1:
        return Text("…", "dim")
    keep = width - 1
    cut = label[:keep]
    plain, full = cut.plain, label.plain
    dropped = False
    if plain and plain[-1] != " " and full[keep:keep + 1] != " ":
        word = plain.rfind(" ") + 1
        if word > 0 and keep - word < 3:
            cut, dropped = label[:word], True
    spaced = dropped or plain.endswith(" ")
    cut.rstrip()
    cut.append(" …" if spaced and cut.cell_len + 2 <= width else "…", "dim")
    return cut


def detail_for(node: Behaviour, original: Case | None = None) -> Text:
    """The full label of a node plus what it reported (the tree's detail line)."""
    text = label_for(node, original)
    feedback = getattr(node, "detail", "") or getattr(node, "feedback_message", "")
    for quoted in re.findall(r"'([^']{12,})'", feedback):  # the question: once is enough
        if quoted in text.plain:
            feedback = feedback.replace(f"'{quoted}'", "it")
    if feedback and feedback not in text.plain:
        text.append(f" — {feedback}", "italic")
    return text


def _value(node: ActionNode) -> str:
    try:
        return str(node.value)
    except Exception:  # noqa: BLE001 - a leaf not wired yet has no blackboard value
        return str(getattr(node.step, "value", ""))


def _substitution_mark(subtask: Any, original: Case | None) -> str:
    if original is None:
        return ""
    before = {st.id: st for st in original.subtasks}
    old = before.get(subtask.id)
    if old is None:
        return "+ inserted"
    if old != subtask:
        return f"★ substituted (was {old.name})" if old.name != subtask.name else "★ adapted"
    return ""


FEATURES = ("category", "object", "object_state", "container")


def feature_changes(original: Case | None, current: Case | None) -> str:
    """The case features the models changed ("container glass → can"), for the root's label."""
    if original is None or current is None:
        return ""
    changes = [f"{name} {getattr(original, name) or '—'} → {getattr(current, name) or '—'}"
               for name in FEATURES if getattr(original, name) != getattr(current, name)]
    return ", ".join(changes)


def running_path(root: Behaviour) -> set[int]:
    """ids of the nodes from the root down to the running leaf."""
    path: set[int] = set()
    node: Behaviour | None = root
    while node is not None and node.status.value == "RUNNING":
        path.add(id(node))
        node = next((c for c in getattr(node, "children", ()) if c.status.value == "RUNNING"),
                    None)
    return path


class BehaviourTreeView(Tree[Any]):
    ICON_NODE = "▸ "
    ICON_NODE_EXPANDED = "▾ "

    def __init__(self, **kwargs) -> None:
        super().__init__("no task yet", **kwargs)
        self.border_title = "Behaviour tree"
        self.guide_depth = 2
        self.show_root = True
        self._bt_shape: tuple[int, ...] = ()
        self._bt_nodes: dict[int, tuple[Behaviour, TreeNode[Any]]] = {}
        self._bt_labels: dict[int, str] = {}
        self._bt_folded: set[str] = set()
        self._bt_running: int | None = None
        self._bt_original: Case | None = None
        self._bt_verdict: Text | None = None  # the goal check's outcome, on the root's label
        self.follow = True
        self.panel: TreePanel | None = None  # the frame with the title and the detail line

    # -- fitting labels to the panel -------------------------------------------------------------
    def render_label(self, node: TreeNode[Any], base_style: Style, style: Style) -> Text:
        """Labels end in "…" where the panel is too narrow (the detail line has them whole)."""
        text = super().render_label(node, base_style, style)
        depth, parent = 0, node.parent
        while parent is not None:
            depth, parent = depth + 1, parent.parent
        width = self.scrollable_content_region.width - depth * self.guide_depth
        return fit(text, width) if width > 4 else text

    def _frame(self) -> Any:
        return self.panel if self.panel is not None else self

    def _set_subtitle(self, text: str) -> None:
        self._frame().border_subtitle = text

    def _show_detail(self) -> None:
        """The detail line: the highlighted node (while the tree has the focus) or the running
        leaf, in full, with what it reported."""
        if self.panel is None:
            return
        node = self.get_node_at_line(self.cursor_line) if self.has_focus else None
        if node is None and self._bt_running is not None and self._bt_running in self._bt_nodes:
            node = self._bt_nodes[self._bt_running][1]
        if node is None:
            text = Text("")
        elif isinstance(node.data, Behaviour):
            text = detail_for(node.data, self._bt_original)
        else:
            text = node.label.copy() if isinstance(node.label, Text) else Text(node.label)
        self.panel.show_detail(text)

    def on_tree_node_highlighted(self, event: Tree.NodeHighlighted) -> None:
        self._show_detail()

    def on_focus(self) -> None:
        self._show_detail()

    def on_blur(self) -> None:
        self._show_detail()

    # -- live tree -----------------------------------------------------------------------------
    def show_tree(self, root: Behaviour | None, original: Case | None = None,
                  current: Case | None = None) -> None:
        """Draw (or update) the live py_trees tree under `root`; `original` is the case as
        retrieved, `current` the case the tree now represents (its changes are marked)."""
        if root is None:
            return
        changed = feature_changes(original, current)
        self._set_subtitle(f"★ {changed}" if changed else "")
        self._bt_original = original
        shape = tuple(id(n) for n in expand_defaults(root).iterate())
        if shape != self._bt_shape:
            self._rebuild(root, original)
            self._bt_shape = shape
        path = running_path(root)
        for key, (behaviour, tree_node) in self._bt_nodes.items():
            label = label_for(behaviour, original, key in path)
            if behaviour is root and changed:
                label.append(f"  ★ {changed}", "bold magenta")
            if behaviour is root and self._bt_verdict is not None:
                label.append_text(self._bt_verdict)
            plain = label.markup
            if self._bt_labels.get(key) != plain:
                self._bt_labels[key] = plain
                tree_node.set_label(label)
        leaf = next((k for k in path if not getattr(self._bt_nodes[k][0], "children", None)), None)
        if self.follow and leaf is not None and leaf != self._bt_running:
            self.scroll_to_node(self._bt_nodes[leaf][1], animate=False)
        moved = leaf != self._bt_running
        self._bt_running = leaf
        if moved or not self.has_focus:
            self._show_detail()

    def _rebuild(self, root: Behaviour, original: Case | None) -> None:
        for behaviour, tree_node in self._bt_nodes.values():
            if tree_node.allow_expand and not tree_node.is_expanded:
                self._bt_folded.add(behaviour.name)
        self.clear()
        self._bt_nodes.clear()
        self._bt_labels.clear()
        self.root.set_label(label_for(root, original))
        self.root.data = root
        self._bt_nodes[id(root)] = (root, self.root)
        self._add_tree_children(self.root, root, original)
        self.root.expand()

    def _add_tree_children(self, parent: TreeNode[Any], behaviour: Behaviour,
                      original: Case | None) -> None:
        for child in getattr(behaviour, "children", ()):
            grandchildren = getattr(child, "children", None)
            label = label_for(child, original)
            if grandchildren:
                node = parent.add(label, data=child, expand=child.name not in self._bt_folded)
                self._add_tree_children(node, child, original)
            else:
                node = parent.add_leaf(label, data=child)
            self._bt_nodes[id(child)] = (child, node)

    def show_verdict(self, record: Mapping[str, Any]) -> None:
        """A `verify` record: the goal check's outcome goes on the root's label (the tree can
        succeed while the goal does not hold)."""
        verdict = as_record(record)
        assert isinstance(verdict, Verify), verdict
        if verdict.holds is None:
            self._bt_verdict = Text("  · goal not checked", "dim")
        elif verdict.holds:
            self._bt_verdict = Text(f"  {symbols.symbol('SUCCESS')} goal holds",
                                    symbols.style("SUCCESS"))
        else:
            self._bt_verdict = Text(f"  {symbols.symbol('FAILURE')} goal not met: "
                                    f"{verdict.done}", symbols.style("FAILURE"))

    def reset(self, label: TextType = "no task yet", data: Any | None = None) -> Self:
        """Back to the empty panel (Tree.reset's signature: the app resets every panel)."""
        self._set_subtitle("")
        self._bt_verdict = None
        self._bt_original = None
        self._bt_shape = ()
        self._bt_nodes.clear()
        self._bt_labels.clear()
        self._bt_running = None
        self.clear()
        self.root.set_label(label)
        if data is not None:
            self.root.data = data
        self._show_detail()
        return self

    def show_waiting(self, text: str) -> None:
        """No tree yet (the robot waits for a demonstration): say so where the tree will be."""
        if self._bt_nodes or str(self.root.label) == text:
            return
        self.root.set_label(Text(text, style="italic cyan"))

    # -- replay ----------------------------------------------------------------------------------
    def show_steps(self, records: Iterable[Mapping[str, Any]],
                   title: str = "replayed steps") -> None:
        """The executed steps of a replayed trace, grouped by sub-task, last status each."""
        groups: dict[str, dict[str, tuple[str, str]]] = {}
        for record in map(as_record, records):
            if isinstance(record, Action):
                steps = groups.setdefault(record.subtask, {})
                line = f"{record.step} {record.name}"
                if record.value:
                    line += f"  {record.value}"
                if record.status != State.SUCCESS and record.reason:
                    line += f"  {record.reason}"
                steps[record.step] = (line, str(record.status))
        self.reset()
        self.root.set_label(Text(title, style="bold"))
        for sid, steps in groups.items():
            statuses = [status for _, status in steps.values()]
            status = "FAILURE" if statuses and statuses[-1] == "FAILURE" else "SUCCESS"
            node = self.root.add(Text.assemble((f"{symbols.symbol(status)} ", symbols.style(
                status)), f"sub-task {sid}"), expand=True)
            for line, leaf_status in steps.values():
                node.add_leaf(Text.assemble((f"{symbols.symbol(leaf_status)} ",
                                             symbols.style(leaf_status)),
                                            (line, symbols.style(leaf_status))))
        self.root.expand()


class TreePanel(Vertical):
    """The tree's frame: the tree, and under it one detail line (wrapped, at most three rows)
    with the highlighted or running node's label in full."""

    def __init__(self, tree: BehaviourTreeView, **kwargs) -> None:
        super().__init__(**kwargs)
        self.bt_tree = tree
        tree.panel = self
        self.border_title = "Behaviour tree"
        self.detail = Static("", id="tree-detail")
        self.detail.display = False

    def compose(self) -> ComposeResult:
        yield self.bt_tree
        yield self.detail

    def show_detail(self, text: Text) -> None:
        self.detail.display = bool(text.plain.strip())
        self.detail.update(text)
