"""What every skill set shares: the robot's parts, parameter parsing, blocked-path results.

A skill is a generator method `skill_<name>` the robot resumes once per tick (see
`btcbr.core.jobs`); it acts through the parts it is given, never on PyBullet state
of its own. Skills toward an object use the belief (what `look`/`locate_kb` recorded), never
the true pose.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Any

from btcbr.core.jobs import BadParam, Jobs, SkillGen
from btcbr.core.robot import SkillStatus
from btcbr.core.status import State
from btcbr.sim.components.arm import Arm
from btcbr.sim.components.base import Base, Failed
from btcbr.sim.components.belief import Belief
from btcbr.sim.components.body import Body
from btcbr.sim.components.house import House
from btcbr.sim.components.perception import Perception
from btcbr.sim.components.planner import Planner
from btcbr.sim.faults import FaultInjector

Gen = SkillGen


@dataclass(frozen=True)
class Parts:
    """The robot's parts, as one reset built them."""

    house: House
    body: Body
    belief: Belief
    planner: Planner
    base: Base
    arm: Arm
    perception: Perception
    jobs: Jobs
    faults: FaultInjector
    rng: random.Random  # the robot's seeded randomness (a throw's spread)


class SkillSet:
    """A group of skills, written against the parts."""

    def __init__(self, parts: Parts) -> None:
        self.house = parts.house
        self.world = parts.house.world
        self.scene = parts.house.scene
        self.body = parts.body
        self.belief = parts.belief
        self.planner = parts.planner
        self.base = parts.base
        self.arm = parts.arm
        self.perception = parts.perception
        self.jobs = parts.jobs
        self.faults = parts.faults
        self.rng = parts.rng


def unreachable(skills: SkillSet, target: str, why: str) -> SkillStatus:
    """An arm that cannot reach `target` from where the base stands: the planner keeps the
    spot (`Planner.unreachable_from`), so the next way planned to it ends elsewhere (the
    reposition policy planned the same spot five times, and the arm failed there five times)."""
    skills.planner.unreachable_from(target, skills.body.xy)
    return SkillStatus.failure("out_of_reach", why)


def number(value: Any, name: str, default: float | None = None) -> float:
    if value is None or value == "":
        if default is None:
            raise BadParam(f"missing {name}")
        return default
    try:
        return float(value)
    except (TypeError, ValueError):
        raise BadParam(f"{name} = {value!r} is not a number") from None


def blocked(failed: Failed, reason: str = "") -> SkillStatus:
    """A failure from `follow`'s (reason, detail, what blocked): the result names the door or
    the thing in the way, so recovery reads the cause from what the robot perceived."""
    why, detail, what = failed
    key = "door" if why == "door_closed" else "blocker"
    return SkillStatus(State.FAILURE, reason or why, detail, {key: what} if what else {})


__all__ = ["BadParam", "Gen", "Parts", "SkillSet", "blocked", "number"]
