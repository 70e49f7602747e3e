"""Goal conditions: what must hold in the world when a task is done, and the check of it.

A tree that ends SUCCESS has only run its steps; whether the user got what they asked for is a
question about the world. The conditions are data (`btcbr/data/goals.toml`, one per task
category, beside the taxonomy); this module turns a run into a `Request` (what the command
asked for, as the recorded adaptations amended it), and `verify` checks the request against the
robot's world state before and after the run (`Robot.world_state()`), returning a `Verdict` that
says what was done and what was asked. Nothing here runs the robot.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from btcbr import taxonomy
from btcbr.core.names import person_called

if TYPE_CHECKING:
    from btcbr.core.robot import WorldState
    from btcbr.rtdl.model import Case

GOALS_FILE = Path(__file__).parent / "data" / "goals.toml"
SOUNDS = ("doorbell", "knock", "call")
COVERAGE = "coverage"  # the case constraint that states a vacuum task's threshold

Knowledge = Mapping[str, Mapping[str, Any]]


class Said(Protocol):
    """The command's words by feature (a `btcbr.casebase.Query`; "" = not said)."""

    @property
    def category(self) -> str: ...
    @property
    def object(self) -> str: ...
    @property
    def container(self) -> str: ...
    @property
    def location(self) -> str: ...
    @property
    def destination(self) -> str: ...
    @property
    def user(self) -> str: ...


@dataclass(frozen=True)
class Condition:
    """One row of goals.toml: the check for a category and its parameters."""

    category: str
    check: str
    verified_by: str = ""
    state: str = ""
    threshold: float = 0.0
    distance: float = 0.0
    sound: str = ""
    to_place: Condition | None = None  # the check when the command says where it goes

    @property
    def sense(self) -> str:
        """How the robot knows: the verification kind of `verified_by`, else "world"."""
        return taxonomy.action(self.verified_by).verification if self.verified_by else "world"


@dataclass(frozen=True)
class Request:
    """What the command asked for: its words, amended where an adaptation changed the case."""

    category: str
    object: str = ""
    container: str = ""
    place: str = ""
    destination: str = ""  # where the thing goes ("to the kitchen"); "" = to a person
    person: str = ""  # whose hand (bring), a world name; "" = anyone's
    targets: tuple[str, ...] = ()  # the executed case's sub-task targets, in order (a hint)
    constraints: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class Verdict:
    """The outcome of a goal check. `holds` is None when the category has no condition."""

    holds: bool | None
    done: str
    asked: str
    check: str = ""
    sense: str = ""

    @property
    def reason(self) -> str:
        """'handed over book to user, but the command asked for coke in a can for user'."""
        return f"{self.done}, but the command asked for {self.asked}"


@cache
def conditions() -> dict[str, Condition]:
    """The goal condition of every listed category (goals.toml, checked once)."""
    with GOALS_FILE.open("rb") as f:
        raw = tomllib.load(f)
    return {category: _condition(category, row) for category, row in raw.items()}


def _condition(category: str, row: dict[str, Any]) -> Condition:
    known = set(Condition.__dataclass_fields__) - {"category"}
    assert set(row) <= known, f"goals.toml [{category}]: unknown keys {set(row) - known}"
    to_place = row.get("to_place")
    cond = Condition(category, **{**row, "to_place": to_place and _condition(category, to_place)})
    assert cond.check in CHECKS, f"goals.toml [{category}]: no check '{cond.check}'"
    assert not cond.verified_by or cond.verified_by in taxonomy.actions(), cond.verified_by
    return cond


def coverage_threshold(constraints: tuple[tuple[str, str], ...] = ()) -> float:
    """The fraction of a room's reachable floor a vacuum task must cover: the case's `coverage`
    constraint, else goals.toml's default."""
    for name, value in constraints:
        if name == COVERAGE:
            try:
                return min(1.0, max(0.0, float(value)))
            except ValueError:
                break
    return conditions()["vacuum"].threshold


def request(query: Said, retrieved: Case, final: Case, knowledge: Knowledge) -> Request:
    """What was asked. Per feature: the final case's value where an adaptation changed it from
    the retrieved case (the models decided it, with a recorded reason), else the command's word,
    else the case's. The task category is the command's verb when it has one."""

    def feature(name: str, of: Callable[[Case], str]) -> str:
        said = getattr(query, name)
        if of(final) != of(retrieved):
            return of(final)
        return said or of(final)

    person = next((p for p in (query.user, final.context.user)
                   if knowledge.get(p, {}).get("kind") == "person"), "")
    def named(word: str) -> str:  # "user": the house's name for them
        return str(knowledge.get(word, {}).get("alias_of", word))

    person = named(person)
    targets = tuple(n for st in final.subtasks for n in (st.target, st.object) if n)
    destination = query.destination
    if destination and destination not in knowledge:  # a kind ("on the table"): the piece of
        # furniture the models chose for it, the last of that kind the case works at
        destination = next((t for t in reversed(targets)
                            if knowledge.get(t, {}).get("type") == destination), destination)
    return Request(
        category=query.category or final.category,
        object=named(feature("object", lambda c: c.object)),
        container=feature("container", lambda c: c.container),
        place=feature("location", lambda c: c.context.location),
        destination=destination, person="" if destination else person,
        targets=targets, constraints=final.context.constraints)


def verify(req: Request, knowledge: Knowledge, before: WorldState,
           after: WorldState) -> Verdict:
    """Does the request hold in `after` (the world at the end; `before` at the start)?"""
    cond = _condition_of(req)
    if cond is None:
        return Verdict(None, "ran every step", f"a {req.category or 'task'} "
                       "(no goal condition is known for it: only its steps were checked)")
    holds, done, asked = CHECKS[cond.check](_Facts(req, cond, knowledge, before, after))
    return Verdict(holds, done, asked, cond.check, cond.sense)


def already(req: Request, knowledge: Knowledge, now: WorldState) -> str | None:
    """What the robot says when the request holds before it acts ("The towel is already in the
    bathroom.", "You already have the remote."): its goal is a state - where a thing is, in
    whose hand, a door, a person's room, the robot's own place - that the world is in now.
    None when it is not, and when the goal is a change (a push, a floor vacuumed, a sound
    heard): only the task makes it."""
    cond = _condition_of(req)
    say = ALREADY.get(cond.check) if cond is not None else None
    return None if cond is None or say is None else say(_Facts(req, cond, knowledge, now, now))


def _condition_of(req: Request) -> Condition | None:
    cond = conditions().get(req.category)
    if cond is not None and req.destination and cond.to_place is not None:
        return cond.to_place
    return cond


# -- the checks ------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Facts:
    req: Request
    cond: Condition
    kb: Knowledge
    before: WorldState
    after: WorldState

    def matches(self, name: str) -> bool:
        """Is `name` an object the request means (its name or type, and its container)?"""
        info = self.kb.get(name, {})
        if info.get("kind") != "object":
            return False
        obj, container = self.req.object, self.req.container
        typed = any(i.get("type") == obj for i in self.kb.values() if i.get("kind") == "object")
        if obj and obj not in (name, info.get("type")) and (typed or info.get("container") != obj):
            return False
        return not container or obj == container or info.get("container") == container

    def is_user(self, person: str) -> bool:
        """Whether `person` is the one who gave the command (the house may call them by name)."""
        return person == "user" or self.kb.get("user", {}).get("alias_of") == person

    def wanted(self) -> str:
        """The requested object in words: 'coke in a can', 'book', 'anything'."""
        obj, container = self.req.object, self.req.container
        if obj and container and obj != container:
            return f"{obj} in a {container}"
        return obj or container or "anything"

    def room(self) -> str:
        """The named place as a room (a furniture's room when the command named furniture)."""
        info = self.kb.get(self.req.place, {})
        return self.req.place if info.get("kind") == "room" else str(info.get("room", ""))

    def candidates(self) -> list[str]:
        """The world's things the request means, the one moved furthest first (then by name):
        what a check that failed names."""
        return sorted((o for o in self.after.positions if self.matches(o)),
                      key=lambda o: (-self.moved(o), o))

    def moved(self, name: str) -> float:
        a, b = self.before.positions.get(name), self.after.positions.get(name)
        return math.dist(a[:2], b[:2]) if a and b else 0.0

    def whereabouts(self, name: str) -> str:
        after = self.after
        if name in after.in_hand:
            return f"in {after.in_hand[name]}'s hand"
        if name == after.held:
            return "in the robot's gripper"
        if name in after.inside:
            return f"in the {after.inside[name]}"
        if name in after.on:
            return f"on the {after.on[name]}"
        return f"in the {after.rooms.get(name) or 'house'}"


def _in_hand(f: _Facts) -> tuple[bool, str, str]:
    given = {o: p for o, p in f.after.in_hand.items() if f.before.in_hand.get(o) != p}
    hits = [o for o, p in given.items() if f.matches(o) and (not f.req.person or p == f.req.person)]
    if given:
        done = "handed over " + ", ".join(f"{o} to {p}" for o, p in sorted(given.items()))
    elif f.after.held:
        done = f"kept {f.after.held} in the gripper"
    else:
        done = "handed nothing over"
    return bool(hits), done, f"{f.wanted()} for {f.req.person or 'someone'}"


def _placed(f: _Facts) -> tuple[bool, str, str]:
    """The requested object is where the command took it, out of every hand: in the named
    room, or on the named furniture."""
    candidates, hits = _put_there(f)
    asked = f"{f.wanted()} {_on_or_in(f)} the {f.req.destination}"
    if not candidates:
        return False, f"found no {f.wanted()}", asked
    best = hits[0] if hits else candidates[0]
    return bool(hits), f"{best} is {f.whereabouts(best)}", asked


def _put_there(f: _Facts) -> tuple[list[str], list[str]]:
    """(the things the request means, those of them in the room or on the furniture the
    command takes them to, out of every hand)."""
    where = f.req.destination
    room = where if _on_or_in(f) == "in" else str(f.kb.get(where, {}).get("room", ""))
    candidates = f.candidates()
    return candidates, [o for o in candidates if o not in f.after.in_hand and o != f.after.held
                        and room and f.after.rooms.get(o) == room
                        and (room == where or f.after.on.get(o) == where)]


def _on_or_in(f: _Facts) -> str:
    return "in" if f.kb.get(f.req.destination, {}).get("kind") == "room" else "on"


def _inside(f: _Facts) -> tuple[bool, str, str]:
    """The requested object came to rest inside a container: the one the command named
    ("in the laundry basket"), else any."""
    into = f.req.destination
    put = [o for o, c in f.after.inside.items() if f.matches(o) and f.before.inside.get(o) != c]
    hits = [o for o in put if not into or f.after.inside[o] == into]
    asked = f"{f.wanted()} inside {f'the {into}' if into else 'a container'}"
    if put:
        shown = (hits or put)[0]
        return bool(hits), f"put {shown} in the {f.after.inside[shown]}", asked
    candidates = f.candidates()
    if not candidates:
        return False, f"found no {f.wanted()}", asked
    return False, f"{candidates[0]} is {f.whereabouts(candidates[0])}", asked


def _door(f: _Facts) -> tuple[bool, str, str]:
    door = _named_door(f)
    want = f.cond.state
    if not door:
        return False, "no door was named", f"a door {want}"
    state = f.after.doors.get(door, "unknown")
    return state == want, f"the {door} is {state}", f"the {door} {want}"


def _named_door(f: _Facts) -> str:
    """The command's door: a door it names, else the one door of the named room (the one named
    after the room when several), else the last door the executed case worked on."""
    doors = [n for n, i in f.kb.items() if i.get("kind") == "door"]
    if f.req.object in doors:
        return f.req.object
    place = f.req.place
    near = [d for d in doors if place and (place in f.kb[d].get("rooms", ()) or
                                            f.kb[d].get("room") == place)]
    if len(near) > 1:
        near = [d for d in near if d.startswith(place)] or near
    if len(near) == 1:
        return near[0]
    worked = [t for t in f.req.targets if t in doors]
    return worked[-1] if worked else (doors[0] if len(doors) == 1 else "")


def _coverage(f: _Facts) -> tuple[bool, str, str]:
    room = f.room()
    need = coverage_threshold(f.req.constraints)
    asked = f"at least {need:.0%} of the {room or 'named room'} vacuumed"
    got = f.after.coverage.get(room, 0.0) if room else 0.0
    if got > 0 or not f.after.coverage:
        return got >= need, f"vacuumed {got:.0%} of the {room or 'named room'}", asked
    other, share = max(f.after.coverage.items(), key=lambda kv: kv[1])
    return False, f"vacuumed {share:.0%} of the {other}, none of the {room}", asked


def _in_room(f: _Facts) -> tuple[bool, str, str]:
    people = [n for n in (f.req.object, f.req.person)
              if f.kb.get(n, {}).get("kind") == "person"]
    room = f.room()
    if not people:
        return False, "nobody was named", f"someone in the {room}"
    person = people[0]
    now = f.after.rooms.get(person, "")
    return bool(room) and now == room, f"{person} is in the {now or 'house'}", (
        f"{person} in the {room or 'named room'}")


def _moved(f: _Facts) -> tuple[bool, str, str]:
    need = f.cond.distance
    asked = f"{f.wanted()} moved at least {need:g} m"
    candidates = f.candidates()
    if not candidates:
        return False, f"found no {f.wanted()}", asked
    best = candidates[0]
    return f.moved(best) >= need, f"moved {best} {f.moved(best):.2f} m", asked


def _heard(f: _Facts) -> tuple[bool, str, str]:
    sound = next((w for w in (f.req.object, *f.req.targets) if w in SOUNDS), f.cond.sound)
    new = f.after.heard[len(f.before.heard):]
    done = "heard " + ", ".join(new) if new else "heard nothing"
    return sound in new, done, f"the {sound} heard"


def _docked(f: _Facts) -> tuple[bool, str, str]:
    return f.after.docked, "on the dock" if f.after.docked else "not on the dock", \
        "the robot on its dock"


def _arrived(f: _Facts) -> tuple[bool, str, str]:
    """The robot is in the named room (a named piece of furniture: its room), or, with no
    place named, near the person the command names ('come here')."""
    room, here = f.room(), f.after.base_room or "house"
    if room:
        return f.after.base_room == room, f"the robot is in the {here}", f"the robot in the {room}"
    person = f.req.person
    at, base = f.after.positions.get(person), f.after.base
    if not person or at is None or base is None:
        return False, f"the robot is in the {here}", f"the robot near {person or 'someone'}"
    gap = math.dist(at[:2], base)
    return gap <= f.cond.distance, f"the robot is {gap:.1f} m from {person}", (
        f"the robot within {f.cond.distance:g} m of {person}")


def _said(name: str) -> str:
    return name.replace("_", " ")


def _subject(f: _Facts, person: str, you: str, they: str) -> str:
    """'You are' to the user, 'Mia is', 'The guest is' of another person."""
    if f.is_user(person):
        return f"You {you}"
    called = person_called(person)
    return f"{called[:1].upper()}{called[1:]} {they}"


def _already_placed(f: _Facts) -> str | None:
    """Each thing the request means is there already (when another is elsewhere, that one is
    meant)."""
    candidates, hits = _put_there(f)
    if not hits or len(hits) < len(candidates):
        return None
    return f"The {_said(hits[0] if len(hits) == 1 else f.wanted())} is already " \
        f"{_on_or_in(f)} the {_said(f.req.destination)}."


def _already_inside(f: _Facts) -> str | None:
    """Each thing the request means lies in a container already (the one named, if any):
    'throw away the empty can' once it is in the wastebasket."""
    into = f.req.destination
    candidates = f.candidates()
    inside = [o for o in candidates if f.after.inside.get(o) and
              (not into or f.after.inside[o] == into)]
    if not inside or len(inside) < len(candidates):
        return None
    return f"The {_said(inside[0])} is already in the {_said(f.after.inside[inside[0]])}."


def _already_in_hand(f: _Facts) -> str | None:
    """The person it is for holds one already ('bring me the remote' twice)."""
    person = f.req.person
    held = sorted(o for o, p in f.after.in_hand.items() if p == person and f.matches(o))
    if not person or not held:
        return None
    return f"{_subject(f, person, 'already have', 'already has')} the {_said(held[0])}."


def _already_in_room(f: _Facts) -> str | None:
    if not _in_room(f)[0]:
        return None
    person = next(n for n in (f.req.object, f.req.person)
                  if f.kb.get(n, {}).get("kind") == "person")
    return f"{_subject(f, person, 'are', 'is')} already in the {_said(f.room())}."


def _already_arrived(f: _Facts) -> str | None:
    room = f.room()
    if not _arrived(f)[0]:
        return None
    if room:
        return f"I am already in the {_said(room)}."
    return "I am already here." if f.is_user(f.req.person) else \
        f"I am already with {_said(f.req.person)}."


ALREADY: dict[str, Callable[[_Facts], str | None]] = {  # what holds already, in words
    "placed": _already_placed,
    "in_hand": _already_in_hand,
    "inside": _already_inside,
    "door": lambda f: f"The {_said(_named_door(f))} is already {f.cond.state}."
    if _door(f)[0] else None,
    "in_room": _already_in_room,
    "arrived": _already_arrived,
    "docked": lambda f: "I am already on my dock." if f.after.docked else None,
}

CHECKS: dict[str, Callable[[_Facts], tuple[bool, str, str]]] = {
    "in_hand": _in_hand,
    "placed": _placed,
    "inside": _inside,
    "door": _door,
    "coverage": _coverage,
    "in_room": _in_room,
    "moved": _moved,
    "heard": _heard,
    "docked": _docked,
    "arrived": _arrived,
}
