"""Replay of a saved trace: the records come back in order, one step at a time or paced by their
simulated time, and feed the same panels a live run feeds."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from btcbr.core.errors import BtcbrError
from btcbr.taxonomy import action
from btcbr.trace import Action, Record, as_record

# skills whose result `pose` is the robot's base (x, y, yaw in degrees); perception results
# carry the seen object's pose and `place` the placed object's
BASE_POSE_SKILLS = frozenset({"follow_path", "go_toward", "go_between", "go_along", "drive",
                              "turn", "face", "stop", "guide", "handover", "push", "pull"})


def robot_pose(records: Iterable[Mapping[str, Any]]
               ) -> tuple[tuple[float, float, float], str] | None:
    """The robot's last pose in `records` (x, y, yaw in radians) and the step that left it
    there ("3.2 Navigation"), from the action records of base-moving skills; None if none."""
    for record in reversed([as_record(r) for r in records]):
        if not isinstance(record, Action) or not isinstance(record.result, dict):
            continue
        pose = record.result.get("pose")  # the skill's result: JSON, whatever the skill said
        try:
            skill = action(record.name).skill
        except (BtcbrError, KeyError):
            continue
        if skill not in BASE_POSE_SKILLS or not isinstance(pose, list | tuple) or len(pose) != 3:
            continue
        try:
            x, y, yaw = (float(v) for v in pose)
        except (TypeError, ValueError):
            continue
        if all(math.isfinite(v) for v in (x, y, yaw)):
            return (x, y, math.radians(yaw)), f"{record.step} {record.name}"
    return None


@dataclass
class Replay:
    records: list[Record]
    source: str = ""
    position: int = 0  # records shown so far
    clock: float = 0.0  # simulated seconds reached by paced play
    shown: list[Record] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.records = [as_record(r) for r in self.records]  # a trace's JSON reads as records

    @property
    def finished(self) -> bool:
        return self.position >= len(self.records)

    def next(self) -> Record | None:
        """The next record (one step), or None at the end."""
        if self.finished:
            return None
        record = self.records[self.position]
        self.position += 1
        self.clock = max(self.clock, record.t)
        self.shown.append(record)
        return record

    def until(self, sim_seconds: float) -> list[Record]:
        """Every record up to `sim_seconds` of simulated time (paced play)."""
        self.clock += sim_seconds
        out = []
        while not self.finished and self.records[self.position].t <= self.clock:
            record = self.next()
            assert record is not None
            out.append(record)
        return out

    def rest(self) -> list[Record]:
        out = []
        while (record := self.next()) is not None:
            out.append(record)
        return out
