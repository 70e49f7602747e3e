"""Names as the robot says them, and the did-you-mean hint every "no such name" error gives."""

from __future__ import annotations

from collections.abc import Iterable


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """"did you mean 'X'?" for the closest choice, or '' when none is close."""
    from rapidfuzz import fuzz, process, utils  # only when a name is wrong

    best = process.extractOne(name, list(choices), scorer=fuzz.ratio,
                              processor=utils.default_process, score_cutoff=70)
    return f"did you mean '{best[0]}'?" if best else ""


ROLES = frozenset({"guest", "visitor", "elder", "child", "kid", "baby", "nurse", "carer",
                   "caregiver", "cleaner", "neighbour", "neighbor", "delivery_person"})


def person_called(person: str) -> str:
    """A person of the house as the robot names them: 'the guest' (a role), 'grandma', 'mia'
    (what they are called by, with no 'the')."""
    who = person.replace("_", " ")
    return f"the {who}" if person in ROLES else who
