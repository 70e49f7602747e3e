"""The event log: the trace, one readable line per record (`btcbr.trace.describe`), numbered like
the paper's Fig. 7 and coloured by kind so failures, questions and adaptations stand out.

The panel shows whole records only: it follows the newest records and fills its height with as
many as fit, each wrapped under its own text, and the keys (↑/↓, PgUp/PgDn, Home/End) and the
mouse wheel move it a record at a time. A wrapped record is never cut at the top, by a resize,
a scroll or the trimming of old records (`MAX_RECORDS`, dropped whole, oldest first).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from typing import Any

from rich.console import Group, RenderableType
from rich.table import Table
from rich.text import Text
from textual import events
from textual.binding import Binding
from textual.widget import Widget

from btcbr.core.status import State
from btcbr.trace import Action, Done, Verify, as_record, describe

MAX_RECORDS = 5000  # a long session keeps this many (whole) records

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


class RecordView(Widget, can_focus=True):
    """Records (a prefix and a body each) shown whole, newest at the bottom (see the module
    docstring); the event log and the adaptations panel are two."""

    DEFAULT_CSS = """
    RecordView {
        height: 1fr;
    }
    """
    BINDINGS = [
        Binding("up", "older(1)", "Older", show=False),
        Binding("down", "newer(1)", "Newer", show=False),
        Binding("pageup", "older(5)", show=False),
        Binding("pagedown", "newer(5)", show=False),
        Binding("home", "oldest", show=False),
        Binding("end", "newest", show=False),
    ]

    def __init__(self, max_records: int = MAX_RECORDS, **kwargs) -> None:
        super().__init__(**kwargs)
        self.added = 0  # records ever added since the last reset
        self._entries: deque[tuple[Text, Text]] = deque(maxlen=max_records)
        self._heights: dict[tuple[int, int], int] = {}  # (record number, width) -> lines
        self.bottom: int | None = None  # the newest record shown; None: follow the end
        self.shown: list[int] = []  # the records drawn last, oldest first (positions)

    def append_entry(self, prefix: Text, body: Text) -> None:
        if self.bottom is not None and len(self._entries) == self._entries.maxlen:
            self.bottom = max(0, self.bottom - 1)  # the oldest goes: the view stays put
        self.added += 1
        self._entries.append((prefix, body))
        self.refresh()

    def reset(self) -> None:
        self.added = 0
        self._entries.clear()
        self._heights.clear()
        self.bottom = None
        self.shown = []
        self.refresh()

    # -- drawing -------------------------------------------------------------------------------
    def _number(self, position: int) -> int:
        """A record's number (stable while older ones are trimmed): the cache key."""
        return self.added - len(self._entries) + position

    def _height(self, position: int, width: int) -> int:
        key = (self._number(position), width)
        if key not in self._heights:
            options = self.app.console.options.update_width(width)
            self._heights[key] = len(self.app.console.render_lines(
                hanging(*self._entries[position]), options, pad=False))
        return self._heights[key]

    def fitting(self, width: int, height: int) -> tuple[list[int], int]:
        """The positions of the records that fit whole in `width`×`height` ending at the
        bottom one, oldest first, and how many older ones are not shown."""
        if not self._entries or width <= 0 or height <= 0:
            return [], 0
        last = len(self._entries) - 1 if self.bottom is None else min(self.bottom,
                                                                        len(self._entries) - 1)
        shown: list[int] = []
        used = 0
        for position in range(last, -1, -1):
            room = height - used - (1 if position > 0 else 0)  # a line says "N earlier"
            h = self._height(position, width)
            if h > room and shown:
                break
            shown.append(position)
            used += h
            if used >= height:
                break
        shown.reverse()
        return shown, shown[0]

    def render(self) -> RenderableType:
        width, height = self.content_size.width, self.content_size.height
        self.shown, earlier = self.fitting(width, height)
        parts: list[RenderableType] = []
        if earlier:
            later = len(self._entries) - 1 - self.shown[-1]
            parts.append(Text(f"↑ {earlier} earlier" + (f" · ↓ {later} later" if later else "")
                              + " (↑/↓, PgUp/PgDn, End)", "dim italic", no_wrap=True,
                              overflow="ellipsis"))
        parts += [hanging(*self._entries[p]) for p in self.shown]
        return Group(*parts)

    # -- moving --------------------------------------------------------------------------------
    def _move(self, by: int) -> None:
        if not self._entries:
            return
        last = len(self._entries) - 1
        at = (last if self.bottom is None else self.bottom) + by
        self.bottom = None if at >= last else max(0, at)
        self.refresh()

    def action_older(self, n: int) -> None:
        self._move(-n)

    def action_newer(self, n: int) -> None:
        self._move(n)

    def action_oldest(self) -> None:
        """The first records, as many as fit from the top."""
        width, height = self.content_size.width, self.content_size.height
        used, last = 0, 0
        for position in range(len(self._entries)):
            more = position + 1 < len(self._entries)
            used += self._height(position, width)
            if used + (1 if more else 0) > height and position > 0:
                break
            last = position
        self.bottom = last if last < len(self._entries) - 1 else None
        self.refresh()

    def action_newest(self) -> None:
        self.bottom = None
        self.refresh()

    def on_mouse_scroll_up(self, event: events.MouseScrollUp) -> None:
        event.stop()
        self._move(-1)

    def on_mouse_scroll_down(self, event: events.MouseScrollDown) -> None:
        event.stop()
        self._move(1)


class EventLog(RecordView):
    """The trace records, one numbered entry each."""

    def __init__(self, max_records: int = MAX_RECORDS, **kwargs) -> None:
        super().__init__(max_records, **kwargs)
        self.border_title = "Event log"
        self.count = 0
        self.lines_text: deque[str] = deque(maxlen=max_records)  # plain lines (tests, copy-out)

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
        self.append_entry(Text(f"{self.count:>3} {record.t:6.1f}s", "dim"), Text(line, style))

    def reset(self) -> None:
        self.count = 0
        self.lines_text.clear()
        super().reset()
