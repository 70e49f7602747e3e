"""Seeded fault injection: make chosen skills fail at a rate, or exactly the first N times.

A spec is a comma-separated list of `name=rate` (0..1, e.g. `grasp=0.3`), `name=Nx` (fail the
first N attempts, e.g. `vision_near=1x`) or `name=@N` (fail the N-th attempt only, e.g.
`path_blocked=@2`: the second drive). Names and what they break:

| name         | skill        | reason         |
|--------------|--------------|----------------|
| vision_far   | look far     | not_visible    |
| vision_near  | look near    | not_visible    |
| grasp        | grasp        | slipped        |
| preshape     | preshape     | not_visible    |
| arm_plan     | arm_plan     | out_of_reach   |
| navigation   | plan_path    | no_path        |
| path_blocked | follow_path  | path_blocked   |
| handover     | handover     | person_absent  |
| door         | open_door    | out_of_reach   |
| throw        | throw        | missed         |
| listen       | listen       | not_heard      |

Each name draws from its own random stream seeded by (seed, name), so adding a fault for one
skill never shifts the outcomes of another; the same seed gives the same failures.
"""

from __future__ import annotations

import random
import zlib
from dataclasses import dataclass

from btcbr.core.errors import CommandError

FAULTS: dict[str, tuple[str, str]] = {
    "vision_far": ("look", "not_visible"),
    "vision_near": ("look", "not_visible"),
    "grasp": ("grasp", "slipped"),
    "preshape": ("preshape", "not_visible"),
    "arm_plan": ("arm_plan", "out_of_reach"),
    "navigation": ("plan_path", "no_path"),
    "path_blocked": ("follow_path", "path_blocked"),
    "handover": ("handover", "person_absent"),
    "door": ("open_door", "out_of_reach"),
    "throw": ("throw", "missed"),
    "listen": ("listen", "not_heard"),
}


@dataclass(frozen=True)
class Fault:
    name: str
    rate: float = 0.0  # probability per attempt
    count: int = 0  # or: fail exactly the first `count` attempts
    nth: int = 0  # or: fail the `nth` attempt only (1 = the first)


def parse_faults(spec: str) -> dict[str, Fault]:
    """`"grasp=0.3,vision_near=1x"` -> faults by name; CommandError says what is wrong."""
    out: dict[str, Fault] = {}
    for part in (p.strip() for p in (spec or "").split(",")):
        if not part:
            continue
        name, sep, value = part.partition("=")
        name, value = name.strip(), value.strip()
        names = f"use names from: {', '.join(FAULTS)} (e.g. grasp=0.3 or vision_near=1x)"
        if not sep:
            raise CommandError(f"fault '{part}' is not name=rate", names)
        if name not in FAULTS:
            from btcbr.core.names import did_you_mean

            hint = did_you_mean(name, FAULTS)
            raise CommandError(f"fault '{part}': no fault is called '{name}'"
                               + (f" ({hint})" if hint else ""), names)
        if name in out:
            raise CommandError(f"fault '{name}' is given twice ('{spec}')",
                               "give each fault once, e.g. grasp=2x")
        try:
            if value.startswith("@"):
                nth = int(value[1:])
                if nth < 1:
                    raise ValueError
                out[name] = Fault(name, nth=nth)
            elif value.endswith("x"):
                count = int(value[:-1])
                if count < 0:
                    raise ValueError
                out[name] = Fault(name, count=count)
            else:
                rate = float(value)
                if not 0.0 <= rate <= 1.0:
                    raise ValueError
                out[name] = Fault(name, rate=rate)
        except ValueError:
            raise CommandError(f"fault '{part}' has a bad value",
                               "give a rate 0..1 (grasp=0.3), a count (grasp=2x) or an attempt "
                               "(grasp=@2)") from None
    return out


class FaultInjector:
    """Decides, per attempt, whether an injected fault fires. Deterministic given the seed."""

    def __init__(self, spec: str = "", seed: int = 0) -> None:
        self.spec = spec
        self.faults = parse_faults(spec)
        self.reset(seed)

    def reset(self, seed: int) -> None:
        self.seed = seed
        self.attempts: dict[str, int] = {}
        self.fired: dict[str, int] = {}
        self._rng = {n: random.Random(seed * 1_000_003 + zlib.crc32(n.encode()))
                     for n in self.faults}

    def fires(self, name: str) -> bool:
        """One attempt of the faultable step `name`: True if it must fail now."""
        fault = self.faults.get(name)
        if fault is None:
            return False
        n = self.attempts.get(name, 0)
        self.attempts[name] = n + 1
        if fault.nth:
            hit = n + 1 == fault.nth
        else:
            hit = n < fault.count if fault.count else self._rng[name].random() < fault.rate
        if hit:
            self.fired[name] = self.fired.get(name, 0) + 1
        return hit

    def detail(self, name: str) -> str:
        f = self.faults[name]
        how = (f"attempt {f.nth} only" if f.nth else f"first {f.count} attempts" if f.count
               else f"rate {f.rate:g}")
        return f"injected fault '{name}' ({how}, attempt {self.attempts.get(name, 0)})"


def describe() -> str:
    """One line for `--help`: every fault name and what it breaks."""
    parts = [f"{name} ({skill}: {reason})" for name, (skill, reason) in FAULTS.items()]
    return ("comma-separated name=rate (0..1), name=Nx (fail the first N times) or name=@N "
            "(fail the N-th time); names: "
            + ", ".join(parts))
