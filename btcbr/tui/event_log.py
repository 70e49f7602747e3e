"""The event log: the trace, one readable line per record (`btcbr.trace.describe`), numbered like
the paper's Fig. 7 and coloured by kind so failures, questions and adaptations stand out."""

from __future__ import annotations

from rich.text import Text
from textual.widgets import RichLog

from btcbr.trace import Record, describe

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


class EventLog(RichLog):
    """Append-only view of the trace records."""

    def __init__(self, **kwargs) -> None:
        super().__init__(wrap=True, markup=False, highlight=False, min_width=20, **kwargs)
        self.border_title = "Event log"
        self.count = 0
        self.lines_text: list[str] = []  # the plain lines, for tests and copy-out

    def add(self, record: Record) -> None:
        self.count += 1
        line = describe(record)
        self.lines_text.append(line)
        style = KIND_STYLE.get(record["kind"], "")
        if record["kind"] == "action":
            style = "" if record.get("status") == "SUCCESS" else "bold red"
        elif record["kind"] == "done":
            style = "bold green" if record.get("status") == "SUCCESS" else "bold red"
        text = Text.assemble((f"{self.count:>3} ", "dim"), (f"{record['t']:7.1f}s ", "dim"),
                             (line, style))
        self.write(text)

    def reset(self) -> None:
        self.count = 0
        self.lines_text.clear()
        self.clear()
