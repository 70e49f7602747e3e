"""The blackboard / world-state panel: what the run's leaves share (perception,
grasp type, held object, speed limit, run-time parameters …) and the robot's world facts
(pose, room, held object, doors) from the simulator's snapshot."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rich.console import Group
from rich.table import Table
from rich.text import Text
from textual.widgets import Static

from btcbr.nodes import blackboard as keys

SKIP = {keys.EVENTS, keys.USER_PROFILE, keys.COMMAND}
MAX_VALUE = 60


def short(value: Any, limit: int = MAX_VALUE) -> str:
    """A value in a few characters (dicts as k=v, long lists cut)."""
    if isinstance(value, Mapping) and value and all(isinstance(v, Mapping)
                                                    for v in value.values()):
        # name → record (the objects the robot knows): the name and the record's words
        text = ", ".join(f"{k} ({' '.join(str(w) for w in v.values() if isinstance(w, str))})"
                         for k, v in value.items())
    elif isinstance(value, Mapping):
        text = ", ".join(f"{k}={short(v, 16)}" for k, v in value.items() if k != "path")
    elif isinstance(value, list | tuple):
        if value and all(isinstance(v, list | tuple) for v in value):
            text = f"{len(value)} points"
        else:
            text = ", ".join(short(v, 12) for v in value)
    elif isinstance(value, float):
        text = f"{value:.2f}"
    else:
        text = str(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def blackboard_items(scope: keys.Scope | None) -> list[tuple[str, Any]]:
    """The entries of a run's part of the blackboard (`Run.blackboard`), by their names in
    `/btcbr`, in key order; none before the first run."""
    if scope is None:
        return []
    prefix = keys.NAMESPACE + "/"
    return [(k[len(prefix):], v) for k, v in scope.items() if k not in SKIP]


class BlackboardPanel(Static):
    def __init__(self, **kwargs) -> None:
        super().__init__(Text("empty", style="dim"), **kwargs)
        self.border_title = "Blackboard / world"
        self._shown = ""

    def show(self, world: Mapping[str, Any], items: list[tuple[str, Any]]) -> None:
        """Two tables, each with its own key column: the world's short keys (robot, hand,
        doors) leave their values the width the long blackboard keys would take."""
        signature = repr((list(world.items()), [(k, short(v)) for k, v in items]))
        if signature == self._shown:
            return
        self._shown = signature
        parts = [_table([(Text(k, style="bold cyan"), short(v)) for k, v in world.items()]),
                 _table([(Text(k, style="bold"), short(v)) for k, v in items])]
        self.update(Group(*[part for part in parts if part.row_count]))


def _table(rows: list[tuple[Text, str]]) -> Table:
    table = Table(box=None, show_header=False, pad_edge=False, expand=True)
    table.add_column("key", style="bold", no_wrap=True, max_width=12)
    table.add_column("value", overflow="fold", ratio=1)
    for key, value in rows:
        table.add_row(key, value)
    return table
