"""The event log: the trace, one readable line per record (`btcbr.trace.describe`), numbered like
the paper's Fig. 7 and coloured by kind so failures, questions and adaptations stand out."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rich.console import RenderableType
from rich.table import Table
from rich.text import Text
from textual.widgets import RichLog

from btcbr.core.status import State
from btcbr.trace import Action, Done, Verify, as_record, describe

KIND_STYLE = {
    "command": "bold",
    "retrieve": "blue",
    "adapt": "magenta",
    "ask": "cyan",
    "answer": "bold cyan",
    "say": "cyan",
    "recover": "yellow",
    "teach": "bold magenta",
    "retain": "blue",
}


def hanging(prefix: Text, body: Text) -> RenderableType:
    """`prefix` then `body`, the body's continuation lines indented under its first (a record
    that wraps still reads as one record)."""
    grid = Table.grid(padding=(0, 1, 0, 0), expand=True)
    grid.add_column(no_wrap=True, width=prefix.cell_len, style=prefix.style or "dim")
    grid.add_column(ratio=1, overflow="fold")
    grid.add_row(prefix, body)
    return grid


class EventLog(RichLog):
    """Append-only view of the trace records."""

    def __init__(self, **kwargs) -> None:
        super().__init__(wrap=True, markup=False, highlight=False, min_width=20, **kwargs)
        self.border_title = "Event log"
        self.count = 0
        self.lines_text: list[str] = []  # the plain lines, for tests and copy-out

    def add(self, record: Mapping[str, Any]) -> None:
        record = as_record(record)
        self.count += 1
        line = describe(record)
        self.lines_text.append(line)
        style = KIND_STYLE.get(record.kind, "")
        if isinstance(record, Action):
            style = "" if record.status == State.SUCCESS else "bold red"
        elif isinstance(record, Done):
            style = "bold green" if record.status == State.SUCCESS else "bold red"
        elif isinstance(record, Verify) and record.holds is not None:
            style = "green" if record.holds else "bold red"
        self.write(hanging(Text(f"{self.count:>3} {record.t:6.1f}s", "dim"),
                           Text(line, style)))

    def reset(self) -> None:
        self.count = 0
        self.lines_text.clear()
        self.clear()
