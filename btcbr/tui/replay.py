"""Replay of a saved trace: the records come back in order, one step at a time or paced by their
simulated time, and feed the same panels a live run feeds."""

from __future__ import annotations

from dataclasses import dataclass, field

from btcbr.trace import Record


@dataclass
class Replay:
    records: list[Record]
    source: str = ""
    position: int = 0  # records shown so far
    clock: float = 0.0  # simulated seconds reached by paced play
    shown: list[Record] = field(default_factory=list)

    @property
    def finished(self) -> bool:
        return self.position >= len(self.records)

    def next(self) -> Record | None:
        """The next record (one step), or None at the end."""
        if self.finished:
            return None
        record = self.records[self.position]
        self.position += 1
        self.clock = max(self.clock, float(record.get("t", 0.0)))
        self.shown.append(record)
        return record

    def until(self, sim_seconds: float) -> list[Record]:
        """Every record up to `sim_seconds` of simulated time (paced play)."""
        self.clock += sim_seconds
        out = []
        while not self.finished and float(self.records[self.position].get("t", 0.0)) <= self.clock:
            record = self.next()
            assert record is not None
            out.append(record)
        return out

    def rest(self) -> list[Record]:
        out = []
        while (record := self.next()) is not None:
            out.append(record)
        return out
