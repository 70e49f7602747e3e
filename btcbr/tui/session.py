"""The dashboard's handle on the Robot Task Manager: start a command, advance it tick by tick,
post the user's answers. A thin driver (the same `Run.step()` loop `btcbr run` uses), so the UI
adds nothing to the pipeline and a headless caller (tests, the bench) can use it without Textual.

Each command starts in the house as its world file describes it (the robot is reset), unless the
operator chose to continue in the house the last command left (`keep_house`); each run writes a
trace of its own (`trace_path`, then `NAME-2.jsonl`, `NAME-3.jsonl` …).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from btcbr.core.errors import CommandError
from btcbr.core.status import RunState
from btcbr.dialogue import Channel, Question
from btcbr.manager import Manager, Run
from btcbr.trace import Record, Trace


class Session:
    """One manager, one user, a run at a time; every trace record goes to `on_record`."""

    def __init__(self, manager: Manager, user: str, on_record: Callable[[Record], None],
                 trace_path: Path | None = None, answers: tuple[str, ...] = (),
                 observers: tuple[Callable[[Run], None], ...] = (),
                 keep_house: bool = False) -> None:
        self.manager = manager
        self.observers = observers  # called after every tick (the Groot2 publisher)
        self.keep_house = keep_house
        self.runs = 0
        self.user = user
        self.on_record = on_record
        self.trace_path = trace_path
        self.run: Run | None = None
        self.dialogue = Channel(live=True)
        self.total_ticks = 0
        self._script = tuple(answers)  # answers given in advance (the bench), used by run one

    @property
    def active(self) -> bool:
        return self.run is not None and self.run.state is not RunState.DONE

    @property
    def pending(self) -> Question | None:
        return self.dialogue.pending if self.active else None

    def submit(self, command: str) -> Run:
        """Start serving `command` (planning happens now; ticking is up to the caller)."""
        command = command.strip()
        if not command:
            raise CommandError("empty command", 'type what the user says, e.g. "Bring me a coke"')
        if self.active:
            raise CommandError("a task is still running",
                               "wait for it to finish (or answer the robot's question)")
        if self.run is not None:
            self.run.trace.close()
        reset = getattr(self.manager.robot, "reset", None)
        if self.run is not None and not self.keep_house and reset is not None:
            reset()  # the house as its world file describes it (same seed, same faults)
        self.dialogue = Channel(self._script, live=True)
        self._script = ()
        trace = Trace(run_trace_path(self.trace_path, self.runs + 1))
        trace.listeners.append(self.on_record)
        try:
            self.run = self.manager.start(command, user=self.user, dialogue=self.dialogue,
                                          trace=trace)
        except BaseException:
            trace.close()
            raise
        self.runs += 1
        if not self.active:
            trace.close()
        return self.run

    def answer(self, text: str) -> bool:
        """The user answers the open question; False when there is none."""
        if self.pending is None or not text.strip():
            return False
        self.dialogue.post(text.strip())
        return True

    def step(self) -> bool:
        """One tick; False once the run is over (or when there is none)."""
        if not self.active:
            return False
        assert self.run is not None
        more = self.run.step()
        for observe in self.observers:
            observe(self.run)
        self.total_ticks += 1
        if not more:
            self.run.trace.close()
        return more

    def advance(self, ticks: int, budget: float = float("inf"),
                clock: Callable[[], float] = time.perf_counter, hold: bool = True) -> int:
        """Up to `ticks` ticks, stopping early after `budget` wall seconds or, with `hold`,
        when the robot asks (the world waits for the answer, as with scripted answers)."""
        start = clock()
        done = 0
        while done < ticks and self.active and not (hold and self.pending is not None):
            self.step()
            done += 1
            if clock() - start >= budget:
                break
        return done

    def close(self) -> None:
        if self.run is not None:
            self.run.trace.close()


def run_trace_path(path: Path | None, number: int) -> Path | None:
    """Where run `number` (from 1) writes its trace: `path` itself, then `NAME-2.jsonl` …"""
    if path is None or number == 1:
        return path
    return path.with_name(f"{path.stem}-{number}{path.suffix}")
