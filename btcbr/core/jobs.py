"""`Jobs`: the skills running now, by handle. A skill is a generator: `start` runs it up to its
first `yield` (checks and planning, no simulated time), `step` resumes each running one once
per tick, and its return value is its final `SkillStatus`.

Every robot keeps its running skills here (`PyBulletRobot`, and the tests' kinematic
`FakeRobot`), so starting, polling, cancelling and advancing mean the same for both.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import dataclass
from typing import Any

from btcbr.core.robot import SkillStatus
from btcbr.core.status import State

SkillGen = Generator[None, None, SkillStatus]
Skill = Callable[..., SkillGen]


class BadParam(Exception):
    """A skill parameter that cannot be used (becomes reason bad_parameter)."""


@dataclass
class _Task:
    skill: str
    gen: SkillGen | None
    status: SkillStatus


class Jobs:
    """Handles are small ints, unique per robot run (they restart on reset)."""

    def __init__(self) -> None:
        self._tasks: dict[int, _Task] = {}
        self._next_handle = 1

    def start(self, skill: str, run: Skill | None, params: dict[str, Any]) -> int:
        """Begin `run(**params)` as `skill`; None: no such skill. Never blocks."""
        handle = self._next_handle
        self._next_handle += 1
        if run is None:
            status = SkillStatus.failure("bad_parameter", f"no skill '{skill}'")
            self._tasks[handle] = _Task(skill, None, status)
            return handle
        try:
            gen = run(**params)
        except TypeError as exc:
            status = SkillStatus.failure("bad_parameter", f"{skill}: {exc}")
            self._tasks[handle] = _Task(skill, None, status)
            return handle
        task = _Task(skill, gen, SkillStatus.running())
        self._tasks[handle] = task
        self._resume(task)
        return handle

    def poll(self, handle: int) -> SkillStatus:
        task = self._tasks.get(handle)
        if task is None:
            return SkillStatus.failure("bad_parameter", f"no skill with handle {handle}")
        return task.status

    def cancel(self, handle: int) -> None:
        task = self._tasks.get(handle)
        if task is None or task.status.state is not State.RUNNING:
            return
        if task.gen is not None:
            task.gen.close()
            task.gen = None
        task.status = SkillStatus.failure("timeout", f"{task.skill} was cancelled")

    def cancel_all(self, skills: tuple[str, ...] | None = None, keep: int | None = None) -> None:
        for h, task in self._tasks.items():
            if h != keep and (skills is None or task.skill in skills):
                self.cancel(h)

    def running(self) -> tuple[str, ...]:
        return tuple(t.skill for t in self._tasks.values() if t.status.state is State.RUNNING)

    def step(self) -> None:
        """Every running skill makes one step."""
        for task in list(self._tasks.values()):
            if task.status.state is State.RUNNING:
                self._resume(task)

    def close(self) -> None:
        """Drop every skill (on reset): their generators' cleanup runs now."""
        for task in self._tasks.values():
            if task.gen is not None:
                task.gen.close()

    def _resume(self, task: _Task) -> None:
        assert task.gen is not None
        try:
            next(task.gen)
        except StopIteration as stop:
            task.status = stop.value if isinstance(stop.value, SkillStatus) else (
                SkillStatus.success())
            task.gen = None
        except BadParam as exc:
            task.status = SkillStatus.failure("bad_parameter", f"{task.skill}: {exc}")
            task.gen = None
