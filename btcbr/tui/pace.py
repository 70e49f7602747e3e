"""How fast simulated time runs against the wall clock: slow motion, real time, … as fast as
possible. The dashboard's timer asks `Pace` how many ticks are due; the simulation itself never
looks at the wall clock, so any pace gives the same run."""

from __future__ import annotations

import math
from dataclasses import dataclass

from btcbr.core.robot import TICK_SECONDS

#: multiples of real time; `inf` = as fast as the CPU allows
LEVELS: tuple[float, ...] = (0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, math.inf)
REAL_TIME = LEVELS.index(1.0)


@dataclass
class Pace:
    level: int = REAL_TIME
    _owed: float = 0.0  # ticks due but not run yet (fractions carry over)

    @property
    def factor(self) -> float:
        return LEVELS[self.level]

    @property
    def unlimited(self) -> bool:
        return math.isinf(self.factor)

    def faster(self) -> None:
        self.level = min(self.level + 1, len(LEVELS) - 1)
        self._owed = 0.0

    def slower(self) -> None:
        self.level = max(self.level - 1, 0)
        self._owed = 0.0

    def set_max(self) -> None:
        self.level = len(LEVELS) - 1

    def due(self, wall_seconds: float) -> int:
        """Ticks to run for `wall_seconds` of wall time (unlimited: a large number; the caller
        stops at its time budget). A stall never turns into a burst: at most one second owed."""
        if self.unlimited:
            return 1_000_000
        per_second = self.factor / TICK_SECONDS
        self._owed = min(self._owed + wall_seconds * per_second, max(per_second, 1.0))
        ticks = int(self._owed)
        self._owed -= ticks
        return ticks

    def label(self) -> str:
        if self.unlimited:
            return "max"
        if self.factor == 1.0:
            return "×1 real time"
        return f"×{self.factor:g}"
