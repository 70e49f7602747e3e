"""The status bar: simulated time, ticks per second, pace, case id and the dashboard's one state
(`DashboardApp.task_status`: PAUSED replaces RUNNING while the clock is held), one line."""

from __future__ import annotations

from rich.text import Text
from textual.widgets import Static

from btcbr.tui import symbols


class StatusBar(Static):
    def show(self, *, sim_time: float, rate: float | None, pace: str, case: str | None,
             status: str, mode: str) -> None:
        text = Text.assemble(  # the state first: a narrow terminal cuts the end
            " ", (f"{symbols.symbol(status)} {status}", symbols.style(status)),
            ("  │  ", "dim"), ("case ", "dim"), case or "—",
            ("  │  ", "dim"), ("sim ", "dim"), f"{sim_time:7.1f} s",
            ("  │  ", "dim"), ("ticks/s ", "dim"), "—" if rate is None else f"{rate:6.1f}",
            ("  │  ", "dim"), ("pace ", "dim"), pace,
        )
        if mode != "live":
            text.append(f"  │  {mode}", style="bold magenta")
        self.update(text)
