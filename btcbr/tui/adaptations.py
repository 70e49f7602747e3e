"""The adaptations panel: each record of the cognitive models (model, rule, change, reason) as
it fires, at plan time and at run time, so the operator sees what changed in the case and why."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rich.text import Text

from btcbr.trace import Adapt, as_record
from btcbr.tui.event_log import RecordView

MODEL_STYLE = {"task": "magenta", "interaction": "cyan", "needs": "yellow", "user": "green"}


class AdaptationsPanel(RecordView):
    """Whole records only, like the event log."""

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.border_title = "Adaptations"
        self.records: list[Adapt] = []

    def add(self, record: Mapping[str, Any]) -> None:
        record = as_record(record)
        if not isinstance(record, Adapt):
            return
        self.records.append(record)
        model = record.model
        style = MODEL_STYLE.get(model.lower().split()[0] if model else "", "bold")
        self.append_entry(Text(f"{record.t:5.1f}s", "dim"), Text.assemble(
            (model, style), " ", (record.rule, "bold"), ": ", record.change,
            (f" — {record.reason}", "italic")))
        self.border_subtitle = f"{len(self.records)}"

    def reset(self) -> None:
        self.records.clear()
        self.border_subtitle = ""
        super().reset()
