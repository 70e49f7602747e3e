"""How a behaviour's status looks everywhere on the dashboard: one symbol, one colour."""

from __future__ import annotations

from rich.style import Style

SYMBOL = {"SUCCESS": "✔", "FAILURE": "✘", "RUNNING": "●", "INVALID": "·",
          "WAITING": "?", "TEACHING": "?", "REPLAY": "↻", "PAUSED": "‖"}
STYLE = {
    "SUCCESS": Style(color="green"),
    "FAILURE": Style(color="red", bold=True),
    "RUNNING": Style(color="yellow", bold=True),
    "INVALID": Style(dim=True),
    "WAITING": Style(color="cyan", bold=True),
    "TEACHING": Style(color="cyan", bold=True),
    "REPLAY": Style(color="magenta", bold=True),
    "PAUSED": Style(bold=True, reverse=True),
}


def symbol(status: str) -> str:
    return SYMBOL.get(status, "·")


def style(status: str) -> Style:
    return STYLE.get(status, STYLE["INVALID"])
