"""What every rule set shares: the record it emits, and helpers over the case and the world.

Each model is a `KnowledgeEngine` mixin; the engine combines all four, so rules of one model can
react to facts another declared. A rule's body calls `self.adapt(model, rule, change, reason)`.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from experta import Rule
from rapidfuzz import fuzz

from btcbr.casebase.vocabulary import load_vocabulary
from btcbr.cognition import ops
from btcbr.cognition.cycle import LeanEngine
from btcbr.cognition.facts import Facts
from btcbr.cognition.rete import DepthStrategy, LeanReteMatcher
from btcbr.rtdl.model import Case

MODELS = ("task", "interaction", "needs", "user")

# Commonsense vocabulary the rules share.
OPEN_CONTAINERS = frozenset({"glass", "cup", "mug", "bowl", "plate", "jug"})
SPILLABLE = frozenset({"liquid", "hot"})


def is_drink(info: Mapping[str, Any]) -> bool:
    """Whether a thing of the house is something to drink: liquid or hot, or of a drink's kind
    (synonyms.toml [related] drinks: the cold juice in its bottle)."""
    return info.get("kind") == "object" and (
        info.get("state") in SPILLABLE
        or load_vocabulary().serves_alike(str(info.get("type", "")), "drink"))
GRASP_ACTIONS = ("GraspCylinder", "GraspBox", "Grasp")
GRASP_FOR_SHAPE = {"cylinder": "GraspCylinder", "box": "GraspBox"}  # else the generic Grasp
GRIPPERS_NEEDED = {"cylinder": 2, "box": 2, "pinch": 2, "sphere": 2}
SLOW_SPEED = 0.25  # m/s: carrying an open container of liquid
POLITE_AGE = 65  # from this age the handover is polite
CHILD_AGE = 12  # under this age no hot drink is handed over
LOW_BATTERY = 0.3  # below this, dock after the task
CRITICAL_BATTERY = 0.1  # below this, do not start
HANDLING = frozenset({"bring", "fetch", "throw", "push", "pull", "place", "give", "carry"})
MAX_ASKS = 3  # a question is put at most three times (asked, then re-asked twice)
_NOT_SURFACES = frozenset({"bed", "seat", "dock", "appliance"})  # furniture nothing is put on
NOTHING: Mapping[str, Any] = {}  # what the house knows of a name it lacks (never changed)
NUMBERS = {0: "no", 1: "one", 2: "two", 3: "three", 4: "four"}
ABSENT = "absent:"  # question topic prefix: a place the command names that the house lacks
DOOR_TASKS = ("open", "close")
SPELLED_ALIKE = 75  # rapidfuzz ratio from which a house name may be what the user meant


@dataclass(frozen=True)
class Adaptation:
    """One decision of a cognitive model: which model and rule, what changes, and why."""

    model: str  # task | interaction | needs | user
    rule: str
    change: ops.Op
    reason: str

    def __str__(self) -> str:
        return f"[{self.model}] {self.rule}: {self.change} — {self.reason}"

    def as_dict(self) -> dict[str, str]:
        """The trace's `adapt` fields."""
        return {"model": self.model, "rule": self.rule, "change": str(self.change),
                "reason": self.reason}


_BIN_WORDS = frozenset({"bin", "trash", "rubbish", "waste", "garbage", "recycling", "compost",
                       "wastebasket", "dustbin", "trashcan"})  # a name that says it is a bin
_MASS = frozenset({"water", "tea", "coffee", "milk", "juice", "lemonade", "wine", "soup",
                   "food", "bread", "medicine", "cereal"})  # no 'a': "some water"


def article(word: str) -> str:
    """'a book', 'an apple', 'the glasses' (a plural takes no 'a'), 'some water'."""
    if word.endswith("s") and not word.endswith(("ss", "us", "is")):
        return f"the {word}"
    if word in _MASS:
        return f"some {word}"
    return f"an {word}" if word[:1] in "aeiou" else f"a {word}"


def spoken(word: str) -> str:
    """A name as said: 'living_room' -> 'living room'."""
    return word.replace("_", " ")


def served(obj: str, container: str) -> str:
    """ "a can of coke", "a book" """
    obj = obj.replace("_", " ")
    return f"{article(container)} of {obj}" if container else article(obj)


def grasp_action(shape: str) -> str:
    return GRASP_FOR_SHAPE.get(shape, "Grasp")


def definition_order(engine: type) -> dict:
    """Each rule's function -> its place among the engine's rules as written: a class's own
    rules in source order, before those of the classes after it in the MRO (so `_Models`' first
    model's before the next one's). Ties of salience go to the rule written first."""
    order: dict = {}
    seen: set[str] = set()
    for cls in engine.__mro__:
        for name, member in vars(cls).items():
            if name not in seen:
                seen.add(name)
                if isinstance(member, Rule):
                    order[member._wrapped] = len(order)
    return order


class RuleBase(LeanEngine):
    """The state one run of the engine works on, and the record sink."""

    __matcher__ = LeanReteMatcher
    __strategy__ = DepthStrategy

    def __init__(self) -> None:
        super().__init__()
        self.strategy.first = definition_order(type(self))
        self.records: list[Adaptation] = []
        self.case: Case | None = None
        self.facts_in: Facts = Facts()
        self.stopped = False

    def begin(self, case: Case | None, facts: Facts) -> None:
        self.records, self.case, self.facts_in = [], case, facts
        self.stopped = False

    def adapt(self, model: str, rule: str, change: ops.Op, reason: str) -> None:
        assert model in MODELS, model
        self.records.append(Adaptation(model, rule, change, reason))
        if isinstance(change, ops.Stop | ops.NothingToDo):
            self.stopped = True
            self.halt()  # the reasoning ends: nothing to adapt for a task that does not run

    # -- helpers the rules use ----------------------------------------------------------------
    def adapted(self) -> Case:
        """The case as this run's records have changed it so far (a rule that must see the
        plan as it will run, after the others: its places, who it goes to)."""
        assert self.case is not None
        return ops.apply_all(self.case, [r.change for r in self.records
                                         if isinstance(r.change, ops.CASE_OPS)])

    def shape_of(self, obj: str, container: str = "") -> str:
        """The shape of the world thing `obj` names (preferring one in `container`)."""
        for _, info in self.things_of(obj):
            if not container or info.get("container") == container:
                return str(info.get("shape", ""))
        found = self.facts_in.thing(obj)
        return str(found[1].get("shape", "")) if found else ""

    def things_of(self, word: str) -> list[tuple[str, Mapping[str, Any]]]:
        """World things called `word` or of type `word`, by name."""
        knowledge = self.facts_in.knowledge
        names = self.facts_in.of_type(word)
        if word in knowledge and word not in names:
            names = tuple(sorted((*names, word)))
        return [(n, knowledge[n]) for n in names]

    def has_a(self, kind: str) -> bool:
        """Whether the house has something of that kind (a dock, by whatever name)."""
        return any(i.get("type") == kind for i in self.facts_in.knowledge.values())

    def containers_of(self, word: str) -> set[str]:
        """What the house's things called `word` come in ("" for one in none)."""
        return {str(i.get("container") or "") for _, i in self.objects_of(word)}

    def objects_of(self, word: str) -> list[tuple[str, Mapping[str, Any]]]:
        """`things_of` but only the movable things (no room, furniture or person)."""
        return [(n, i) for n, i in self.things_of(word) if i.get("kind") == "object"]

    def open_top(self, name: str) -> bool:
        """Whether the house's `name` is open at the top (a bin, a toy box): what goes there goes
        in, and the hand does not reach down into it."""
        return self.facts_in.knowledge.get(name, NOTHING).get("container") == "bin"

    def the_user(self) -> str:
        """The house's name for the one who commands ('dad'), else "user"."""
        return str(self.facts_in.knowledge.get("user", NOTHING).get("alias_of", "user"))

    def rooms(self) -> list[str]:
        knowledge = self.facts_in.knowledge
        return sorted(n for n, i in knowledge.items() if i.get("kind") == "room")

    def doors_into(self, room: str) -> list[str]:
        """The house's doors that open into `room` (all doors when `room` is empty)."""
        knowledge = self.facts_in.knowledge
        return sorted(n for n, i in knowledge.items() if i.get("kind") == "door" and (
            not room or room in i.get("rooms", ()) or i.get("room") == room))

    def surface_for(self, place: str, obj: str = "") -> str:
        """The furniture a carried thing is put down on when it is brought to `place`: that
        furniture (of several of that type, the one in the room of `obj`, else the first), or,
        for a room, its table, else a surface something already rests on, else another piece
        of its furniture that is no bin, bed, seat, dock or appliance; '' when there is none."""
        knowledge = self.facts_in.knowledge
        furniture = {n: i for n, i in knowledge.items() if i.get("kind") == "furniture"}
        if place in furniture:
            return place
        typed = sorted(n for n, i in furniture.items() if i.get("type") == place)
        if typed:
            here = {str(i.get("room", "")) for _, i in self.things_of(obj)}
            return next((n for n in typed if furniture[n].get("room") in here), typed[0])
        if knowledge.get(place, NOTHING).get("kind") != "room":
            return ""
        rests = {i.get("on") for i in knowledge.values() if i.get("kind") == "object"}
        usable = [n for n, i in furniture.items() if i.get("room") == place
                  and not i.get("container") and i.get("type") not in _NOT_SURFACES]
        ranked = sorted(usable, key=lambda n: (furniture[n].get("type") != "table",
                                               n not in rests, n))
        return ranked[0] if ranked else ""

    def like(self, word: str, names: list[str]) -> str:
        """The house name the user may have meant: one that serves alike (synonyms.toml
        [related]), else one spelled alike; '' when none is."""
        vocabulary = load_vocabulary()
        related = [n for n in names if vocabulary.serves_alike(word, n)]
        if related:
            return related[0]
        scored = sorted((-fuzz.ratio(word, n), n) for n in names)
        return scored[0][1] if scored and -scored[0][0] >= SPELLED_ALIKE else ""

    def room_furnished_as(self, word: str) -> str:
        """The room furnished as a `word` is: 'the kitchen' of an open-plan great room with a
        kitchen_island and a fridge, 'the living room' of one with the sofa (its furniture
        named for the word, or by a name found near it: synonyms.toml [near]): the room with
        the most such furniture, two at least (one shelf makes no living room); '' when none
        has, or two have as many."""
        knowledge, vocabulary = self.facts_in.knowledge, load_vocabulary()
        rooms = Counter(str(i.get("room", "")) for n, i in knowledge.items()
                        if i.get("kind") == "furniture" and (
                            any(part.startswith(word) for part in n.split("_"))  # kitchenette
                            or vocabulary.is_related(word, n)))
        ranked = [*rooms.most_common(2), ("", 0)]
        return ranked[0][0] if ranked[0][1] >= 2 and ranked[0][1] > ranked[1][1] else ""

    def house_bin(self, word: str = "wastebasket") -> str:
        """The house's bin for `word` (a wastebasket, the trash): of its open containers, one
        that serves alike or is called a bin ('recycling_bin', 'compost_bin'), else the only
        one; '' when none is (a laundry basket is open at the top too, but no bin)."""
        knowledge = self.facts_in.knowledge
        open_top = sorted(n for n, i in knowledge.items()
                          if i.get("kind") == "furniture" and i.get("container") == "bin")
        vocabulary = load_vocabulary()
        called = [n for n in open_top if vocabulary.serves_alike(word, n)
                  or not _BIN_WORDS.isdisjoint(n.split("_"))]
        return called[0] if called else open_top[0] if len(open_top) == 1 else ""

    def step_name(self, step_id: str) -> str:
        assert self.case is not None
        return next((a.name for _, a in self.case.steps() if a.id == step_id), "")

    def retried(self, step_id: str) -> bool:
        """Whether a recovery edge of the case covers this step, so the tree itself tries again
        (a step-level edge on it, or a case-level retry span over its sub-task)."""
        assert self.case is not None
        order = [st.id for st in self.case.subtasks]
        for st in self.case.subtasks:
            if any(a.id == step_id for a in st.actions):
                if any(r.step == step_id for r in st.recoveries):
                    return True
                here = order.index(st.id)
                for r in self.case.recoveries:
                    if r.step not in order:
                        continue
                    start = order.index(r.retry_from) if r.retry_from in order else \
                        order.index(r.step)
                    if start <= here <= order.index(r.step):
                        return True
        return False

    def computed_grasp(self) -> str:
        """The grasp type CalculateGraspType found in this run, else the one the case implies."""
        for step_id, result in reversed(list(self.facts_in.results.items())):
            if self.step_name(step_id) == "CalculateGraspType" and result.get("grasp"):
                return str(result["grasp"])
        assert self.case is not None
        for _, a in self.case.steps():
            if a.name == "PreshapeGripper" and a.value:
                return a.value
            if a.name in ("GraspCylinder", "GraspBox"):
                return "cylinder" if a.name == "GraspCylinder" else "box"
        return ""
