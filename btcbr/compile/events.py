"""Recovery events a compiled tree reports to `TaskTree.listeners` (for traces and the dashboard).

Plain dataclasses (no slots) so a listener can turn them into trace fields with `vars(event)`.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Recover:
    """A retry edge fired: step `from_step` failed, the span from `back_to` runs again.

    `attempt` counts the re-runs so far (1 = the first retry), up to `max_attempts` (the RTDL
    MAXATTEMPTS: re-runs allowed after the first failure).
    """

    from_step: str
    back_to: str
    attempt: int
    max_attempts: int
    reason: str
    detail: str = ""


@dataclass(frozen=True)
class Alternative:
    """An alternative edge fired: `step` failed, sub-task `alternative_id` runs instead."""

    step: str
    alternative_id: str
    reason: str
    detail: str = ""



@dataclass(frozen=True)
class DefaultRecover:
    """A default recovery fired (no edge of the case handles this failure of `step`): `policy`
    runs its steps for the diagnosed `cause` (`subject`: the door, person or obstacle the robot
    perceived), then `step` runs again. `attempt` of `max_attempts` counts this policy's uses."""

    step: str
    policy: str
    cause: str
    subject: str
    attempt: int
    max_attempts: int
    reason: str
    detail: str = ""
    default: bool = True


@dataclass(frozen=True)
class GaveUp:
    """Default recovery of `step` ran out (attempts, time or policies): `why` says which."""

    step: str
    reason: str
    why: str
    default: bool = True
