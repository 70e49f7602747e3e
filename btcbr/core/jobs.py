"""`Jobs`: the skills a robot is running, each a generator resumed once per tick.

Every robot keeps its running skills here, so that starting, polling, cancelling and advancing
mean the same for the PyBullet robot as for the tests' kinematic one: `start` runs a skill up
to its first `yield` (checks and planning cost no simulated time); each `advance` resumes every
running skill once; a skill ends by returning its `SkillStatus` (returning nothing is success)
or by raising `Refused`; `cancel` closes it and it fails `timeout`.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass

from btcbr.core.robot import REASONS, SkillStatus, State

SkillGen = Generator[None, None, SkillStatus | None]


class Refused(Exception):
    """A skill that cannot go on as asked: it fails with `reason` (one of `REASONS`)."""

    def __init__(self, reason: str, detail: str = "") -> None:
        assert reason in REASONS, reason
        super().__init__(detail or REASONS[reason])
        self.reason = reason
        self.detail = detail or REASONS[reason]


@dataclass
class Job:
    skill: str
    gen: SkillGen | None
    status: SkillStatus


class Jobs:
    """Handle -> job, for one robot. Handles start at 1 and are never reused."""

    def __init__(self) -> None:
        self._jobs: dict[int, Job] = {}
        self._next = 1

    def start(self, skill: str, gen: SkillGen) -> int:
        """Register a started skill and run it up to its first yield."""
        job = Job(skill, gen, SkillStatus.running())
        handle = self._add(job)
        self._resume(job)
        return handle

    def failed(self, skill: str, status: SkillStatus) -> int:
        """Register a skill that failed before it could start (unknown name, bad arguments)."""
        return self._add(Job(skill, None, status))

    def _add(self, job: Job) -> int:
        handle = self._next
        self._next += 1
        self._jobs[handle] = job
        return handle

    def poll(self, handle: int) -> SkillStatus:
        job = self._jobs.get(handle)
        if job is None:
            return SkillStatus.failure("bad_parameter", f"no skill with handle {handle}")
        return job.status

    def skill(self, handle: int) -> str | None:
        job = self._jobs.get(handle)
        return job.skill if job is not None else None

    def cancel(self, handle: int) -> bool:
        """Stop a running skill (it fails `timeout`); False if it was not running."""
        job = self._jobs.get(handle)
        if job is None or job.status.state is not State.RUNNING:
            return False
        if job.gen is not None:
            job.gen.close()
            job.gen = None
        job.status = SkillStatus.failure("timeout", f"{job.skill} was cancelled")
        return True

    def cancel_all(self, skills: tuple[str, ...] | None = None, keep: int | None = None) -> None:
        """Cancel every running skill (of `skills`, when given) except `keep`."""
        for handle, job in list(self._jobs.items()):
            if handle != keep and (skills is None or job.skill in skills):
                self.cancel(handle)

    def running(self) -> tuple[str, ...]:
        return tuple(j.skill for j in self._jobs.values() if j.status.state is State.RUNNING)

    def advance(self) -> None:
        """One tick: every running skill makes one step."""
        for job in list(self._jobs.values()):
            if job.status.state is State.RUNNING:
                self._resume(job)

    def close(self) -> None:
        """Close every generator (a reset robot forgets its skills)."""
        for job in self._jobs.values():
            if job.gen is not None:
                job.gen.close()
                job.gen = None

    def _resume(self, job: Job) -> None:
        assert job.gen is not None
        try:
            next(job.gen)
        except StopIteration as stop:
            job.status = stop.value if isinstance(stop.value, SkillStatus) else (
                SkillStatus.success())
            job.gen = None
        except Refused as exc:
            job.status = SkillStatus.failure(exc.reason, f"{job.skill}: {exc.detail}")
            job.gen = None
