"""The status bar: simulated time, ticks per second, pace, case id and task status, one line."""

from __future__ import annotations

from rich.text import Text
from textual.widgets import Static

from btcbr.tui import symbols


class StatusBar(Static):
    def show(self, *, sim_time: float, rate: float | None, pace: str, case: str | None,
             status: str, mode: str, paused: bool) -> None:
        text = Text.assemble(
            (" sim ", "dim"), f"{sim_time:7.1f} s",
            ("  │  ", "dim"), ("ticks/s ", "dim"), "—" if rate is None else f"{rate:6.1f}",
            ("  │  ", "dim"), ("pace ", "dim"), pace,
            ("  │  ", "dim"), ("case ", "dim"), case or "—",
            ("  │  ", "dim"), ("task ", "dim"),
            (f"{symbols.symbol(status)} {status}", symbols.style(status)),
        )
        if mode != "live":
            text.append(f"  │  {mode}", style="bold magenta")
        if paused:
            text.append("  │  PAUSED", style="bold reverse")
        self.update(text)
