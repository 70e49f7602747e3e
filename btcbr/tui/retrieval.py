"""The retrieval panel: the parsed query, the top-k cases with their distances, and for each
case the per-feature contributions to its distance (why this case and not another)."""

from __future__ import annotations

from rich.console import Group
from rich.table import Table
from rich.text import Text
from textual.widgets import Static

from btcbr.trace import Record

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
        self.record: Record | None = None

    def add(self, record: Record) -> None:
        if record["kind"] != "retrieve":
            return
        self.record = record
        self.update(self.render_record(record))

    @staticmethod
    def render_record(record: Record) -> Group:
        query = record.get("query") or {}
        head = Text.assemble(("query ", "dim"),
                             ", ".join(f"{k}={v}" for k, v in query.items()) or "—")
        table = Table(box=None, show_header=True, pad_edge=False, expand=True,
                      header_style="bold")
        table.add_column("#", width=2, justify="right")
        table.add_column("case", ratio=1, overflow="fold")
        table.add_column("dist", width=6, justify="right")
        best = record.get("case")
        for rank, match in enumerate(record.get("top") or [], 1):
            chosen = match["case"] == best and record.get("similar", True)
            style = "bold green" if chosen else ""
            table.add_row(str(rank), Text(match["case"], style=style),
                          f"{match['distance']:.3f}")
            table.add_row("", Text(explain(match.get("contributions") or {}), style="dim"), "")
        verdict = (Text("similar enough: adapt and run it", style="green")
                   if record.get("similar", True) and best
                   else Text("no similar case: the robot asks for a demonstration",
                             style="yellow"))
        return Group(head, verdict, table)

    def reset(self) -> None:
        self.record = None
        self.update(Text("no command yet", style="dim"))
