"""The "open a past trace" dialog: a path in, the loaded records (or a one-line error) out."""

from __future__ import annotations

from pathlib import Path

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Label

from btcbr.core.errors import BtcbrError
from btcbr.trace import load
from btcbr.tui.replay import Replay


class OpenTrace(ModalScreen[Replay | None]):
    BINDINGS = [Binding("escape", "dismiss_none", "Cancel")]

    def __init__(self, default: str = "") -> None:
        super().__init__()
        self.default = default
        self.error = Label("", id="open-error")

    def compose(self) -> ComposeResult:
        with Vertical(id="open-dialog"):
            yield Label("Replay a trace: the JSON-lines file written by --trace.\n"
                        "Type its path and press Enter (Esc cancels).")
            yield Input(value=self.default, placeholder="path/to/trace.jsonl", id="open-path")
            yield self.error

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        path = Path(event.value.strip()).expanduser()
        try:
            records = load(path)
        except BtcbrError as error:
            self.error.update(str(error))
            return
        if not records:
            self.error.update(f"{path}: the trace is empty — give a trace written by --trace")
            return
        self.dismiss(Replay(records, str(path)))

    def action_dismiss_none(self) -> None:
        self.dismiss(None)
