"""The retrieval panel: the parsed query, the top-k cases with their distances, and for each
case the per-feature contributions to its distance (why this case and not another)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rich.console import Group
from rich.table import Table
from rich.text import Text
from textual.widgets import Static

from btcbr.trace import Retrieve, as_record

SHOWN_FEATURES = 4


def explain(contributions: dict[str, float], limit: int = SHOWN_FEATURES) -> str:
    """The features that weigh most in a distance, largest first ("object 0.300, …")."""
    ranked = sorted(contributions.items(), key=lambda item: (-abs(item[1]), item[0]))
    shown = [f"{name} {value:.3f}" for name, value in ranked[:limit] if value]
    return ", ".join(shown) if shown else "every feature matches"


class RetrievalPanel(Static):
    def __init__(self, **kwargs) -> None:
        super().__init__(Text("no command yet", style="dim"), **kwargs)
        self.border_title = "Retrieval"
        self.record: Retrieve | None = None

    def add(self, record: Mapping[str, Any]) -> None:
        record = as_record(record)
        if not isinstance(record, Retrieve):
            return
        self.record = record
        self.update(self.render_record(record))

    @staticmethod
    def render_record(retrieve: Mapping[str, Any]) -> Group:
        record = as_record(retrieve)
        assert isinstance(record, Retrieve), record
        query = record.query or {}
        head = Text.assemble(("query ", "dim"),
                             ", ".join(f"{k}={v}" for k, v in query.items()) or "—")
        table = Table(box=None, show_header=True, pad_edge=False, expand=True,
                      header_style="bold")
        table.add_column("#", width=2, justify="right")
        table.add_column("case", ratio=1, overflow="fold")
        table.add_column("dist", width=6, justify="right")
        best = record.case
        for rank, match in enumerate(record.top or [], 1):  # the JSON of casebase.Match
            chosen = match["case"] == best and record.similar
            style = "bold green" if chosen else ""
            table.add_row(str(rank), Text(match["case"], style=style),
                          f"{match['distance']:.3f}")
            table.add_row("", Text(explain(match.get("contributions") or {}), style="dim"), "")
        verdict = (Text("similar enough: adapt and run it", style="green")
                   if record.similar and best
                   else Text("no similar case: the robot asks for a demonstration",
                             style="yellow"))
        return Group(head, verdict, table)

    def reset(self) -> None:
        self.record = None
        self.update(Text("no command yet", style="dim"))
