"""Needs Model (Table 3): the boundaries the task model does not state.

Commonsense (an open glass of liquid is carried slowly), safety (no hot drink handed to a
child, no entering a forbidden zone) and the robot's own limits (grippers, battery).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

from experta import AS, MATCH, NOT, TEST, P, Rule

from btcbr.cognition import ops
from btcbr.cognition.facts import (
    CaseFeatures,
    Changed,
    Constraint,
    Guessed,
    Phase,
    PlainFact,
    Profile,
    Request,
    Result,
    Robot,
    StepFact,
    SubTaskFact,
    Understood,
)
from btcbr.cognition.rulebase import (
    CHILD_AGE,
    CRITICAL_BATTERY,
    GRASP_ACTIONS,
    GRIPPERS_NEEDED,
    LOW_BATTERY,
    NUMBERS,
    OPEN_CONTAINERS,
    SLOW_SPEED,
    SPILLABLE,
    RuleBase,
    served,
    spoken,
)
from btcbr.core.errors import BtcbrError
from btcbr.core.tomlfile import read_toml
from btcbr.rtdl.model import AtomicAction, SubTask

M = "needs"
FORBIDDEN_CONSTRAINTS = ("forbidden", "forbidden_zone", "forbidden_zones", "avoid")
CARRIED = ("bring", "fetch", "throw", "place")  # the tasks that lift their thing (not a push)
NEEDS_FILE = Path(__file__).resolve().parent.parent / "data" / "needs.toml"
Found = tuple[str, str, str, bool] | None  # beyond the arm: (rule, said, reason, put down?)


@dataclass(frozen=True)
class Need:
    """A need a command may state instead of a task (btcbr/data/needs.toml)."""

    name: str
    words: frozenset[str]
    task: str
    object: str
    place: str
    reason: str
    kinds: tuple[str, ...] = ()  # the things that meet it, in order ("food": an apple, ...)


@cache
def load_needs(path: Path = NEEDS_FILE) -> tuple[Need, ...]:
    raw, _ = read_toml(path, BtcbrError, "needs file", "restore btcbr/data/needs.toml")
    try:
        return tuple(Need(str(n["name"]), frozenset(n["words"]), str(n["task"]),
                          str(n.get("object", "")), str(n.get("place", "")), str(n["reason"]),
                          tuple(str(k) for k in n.get("kinds", ())))
                     for n in raw.get("need", ()))
    except (KeyError, TypeError) as error:
        raise BtcbrError(f"a [[need]] lacks a key or has the wrong type ({error})",
                         "give each need name, words, task and reason", path=str(path)) from None


def need_of(words: tuple[str, ...]) -> tuple[Need, str] | None:
    """The first need one of the command's words (or its singular) states, and that word."""
    for need in load_needs():
        for word in words:
            if word in need.words or (word.endswith("s") and word[:-1] in need.words):
                return need, word
    return None


def _need_words(r) -> tuple[str, ...]:
    """The command's words but those of a compound house name it names: 'take this to the tv
    stand' states no wish to watch tv (the remote was brought)."""
    named = {w for f in ("object", "container", "location", "destination")
             if "_" in str(r[f]) for w in str(r[f]).split("_")}
    return tuple(w for w in r["words"] if w not in named)


class Forbidden(PlainFact):
    """A room the plan enters that the user or the case forbids: room, why."""


def _spills(container: str, state: str) -> bool:
    return container in OPEN_CONTAINERS and state in SPILLABLE


def _count(n: int) -> str:
    return NUMBERS.get(n, str(n))


class NeedsModel(RuleBase):
    # -- an indirect request: a need or a state of the house --------------------------------
    @Rule(Phase(name="request"), AS.r << Request(category=""), salience=60)
    def need_to_task(self, r):
        found = need_of(_need_words(r))
        if found is None:
            return
        need, word = found
        if self._not_here(need):
            return
        changes = {"category": need.task}
        if need.object and r["object"] in ("", "drink"):
            changes["object"] = self._meeting(need)
        if need.place == "named":
            room = self.facts_in.room_of(r["location"]) or self.facts_in.room_of("user")
            if room:
                changes["location"] = room
        for name, value in changes.items():
            self.adapt(M, "NeedToTask", ops.SetQuery(name, value),
                       f"'{word}' states a need, not a task: {need.reason}")
        self.declare(Guessed(need=need.name, word=word))
        self.modify(r, **changes)

    @Rule(Phase(name="request"), AS.r << Request(category=MATCH.c & P(bool), object=""),
          salience=68)
    def need_names_the_thing(self, r, c):
        """'get me something to read': the task is said, the need says what it handles."""
        found = need_of(_need_words(r))
        if found is None or found[0].task != c or not found[0].object or \
                self._not_here(found[0]):
            return
        need, word = found
        thing = self._meeting(need)
        self.adapt(M, "NeedNamesTheThing", ops.SetQuery("object", thing),
                   f"'{word}' says what is wanted: {need.reason}")
        self.modify(r, object=thing)

    def _meeting(self, need: Need) -> str:
        """What meets the need here: the house's first of its kinds, else its object."""
        return next((k for k in need.kinds if self._here(k)), need.object)

    def _here(self, word: str) -> bool:
        return bool(self.objects_of(word))

    def _not_here(self, need: Need) -> bool:
        """Nothing in this house meets the need (no food): the robot says so and stops, rather
        than offer it. A drink is the user model's to choose, so never this."""
        knowledge = self.facts_in.knowledge
        if not knowledge or need.task != "bring" or not need.object or need.object == "drink" \
                or self._here(self._meeting(need)):
            return False  # (a floor to vacuum, a door to close: the house's, not a thing)
        what = spoken(need.object)
        reason = f"{need.reason}, but the house has no {what} that I know of"
        self.adapt(M, "NeedNotMet", ops.Say(f"Sorry, I know of no {what} in this house."), reason)
        self.adapt(M, "NeedNotMet", ops.Stop(reason), reason)
        return True

    @Rule(Phase(name="request"), AS.r << Request(category="", object=MATCH.obj & P(bool)),
          salience=55)
    def wants_a_thing(self, r, obj):
        """'I'd like a cup of tea', 'the book, please': a thing the house has, and no task.
        'move the box' (one that slides, named nowhere to go): pushing it, unasked."""
        things = self.objects_of(obj)
        if not things:
            return
        if "move" in r["words"] and all(i.get("pushable") for _, i in things):
            self.adapt(M, "MoveWhatSlides", ops.SetQuery("category", "push"),
                       f"the {spoken(obj)} slides on the floor and goes nowhere named: moving "
                       f"it is pushing it")
            self.modify(r, category="push")
            return
        self.adapt(M, "WantsAThing", ops.SetQuery("category", "bring"),
                   f"the command names {obj.replace('_', ' ')} and no task: wanting a thing "
                   f"means bringing it")
        self.declare(Guessed(need="thing", word=obj))
        self.modify(r, category="bring")

    # -- carrying -------------------------------------------------------------------------------
    @Rule(Phase(name="plan"),
          CaseFeatures(category="bring", container=MATCH.c, object_state=MATCH.s,
                       object=MATCH.obj),
          TEST(lambda c, s: _spills(c, s)), salience=-10)
    def slow_for_open_liquid(self, c, s, obj):
        self.adapt(M, "SlowForOpenLiquid", ops.SetLimit("speed", SLOW_SPEED),
                   f"{served(obj, c)} is open and {s}: carry it slowly so it does not spill")

    @Rule(Phase(name="answer"), Changed(name="container", old=MATCH.old, new=MATCH.new),
          CaseFeatures(category="bring", object_state=MATCH.s, object=MATCH.obj),
          TEST(lambda old, new, s: _spills(old, s) != _spills(new, s)), salience=-10)
    def speed_for_new_container(self, old, new, s, obj):
        if _spills(new, s):
            self.adapt(M, "SlowForOpenLiquid", ops.SetLimit("speed", SLOW_SPEED),
                       f"{served(obj, new)} is open and {s}: carry it slowly")
        else:
            self.adapt(M, "NormalSpeedClosed", ops.SetLimit("speed", None),
                       f"{served(obj, new)} is closed: no need to carry it slowly")

    # -- children and hot drinks -------------------------------------------------------------
    @Rule(Phase(name="plan"), Profile(age=MATCH.age), CaseFeatures(object=MATCH.obj,
                                                                   object_state=MATCH.s),
          TEST(lambda age: 0 <= age < CHILD_AGE), salience=-5)
    def no_hot_drink_for_child_plan(self, age, obj, s):
        hot = s == "hot" or any(i.get("state") == "hot" for _, i in self.things_of(obj))
        if hot:
            self._refuse_hot(age, obj)

    @Rule(Phase(name="result"), Profile(age=MATCH.age),
          Result(action="FindLocationFromVision", status="SUCCESS", state="hot", type=MATCH.t),
          TEST(lambda age: 0 <= age < CHILD_AGE))
    def no_hot_drink_for_child_seen(self, age, t):
        self._refuse_hot(age, t)

    def _refuse_hot(self, age: int, obj: str) -> None:
        reason = f"the user is {age} years old: no hot drink is handed to a child"
        self.adapt(M, "NoHotDrinkForChild", ops.Say(
            f"The {obj.replace('_', ' ')} is hot, so I will not bring it to you. "
            f"Please ask a grown-up, or ask me for a cold drink."), reason)
        self.adapt(M, "NoHotDrinkForChild", ops.Stop(reason), reason)

    # -- the robot's own limits --------------------------------------------------------------
    @Rule(Phase(name="result"),
          AS.r << Result(action="IntrospectCapabilities", status="SUCCESS"))
    def grippers_for_grasp(self, r):
        grippers = r["grippers"] if r["grippers"] >= 0 else self.facts_in.capabilities.grippers
        grasp = self.computed_grasp() or "cylinder"
        need = GRIPPERS_NEEDED.get(grasp, 2)
        if grippers >= need:
            self.adapt(M, "GrippersSuffice", ops.Note(
                f"{_count(grippers)} grippers available: {_count(need)}-finger {grasp} grasp"),
                f"a {grasp} grasp needs {need} grippers and the robot has {grippers}")
        else:
            reason = f"a {grasp} grasp needs {need} grippers but the robot has {grippers}"
            self.adapt(M, "TooFewGrippers", ops.Say(
                "Sorry, I cannot grasp this with my hand, so I will stop here."), reason)
            self.adapt(M, "TooFewGrippers", ops.Stop(reason), reason)

    @Rule(Phase(name="result"),
          Result(action="IntrospectCapabilities", status="FAILURE", reason="incapable",
                 detail=MATCH.detail))
    def incapable(self, detail):
        reason = f"the robot is not fit for this task: {detail or 'a capability is missing'}"
        self.adapt(M, "Incapable", ops.Say(
            "Sorry, I am not able to do this task, so I will stop here."), reason)
        self.adapt(M, "Incapable", ops.Stop(reason), reason)

    @Rule(Phase(name="plan"), CaseFeatures(category=P(lambda c: c in CARRIED),
                                           object=MATCH.obj & P(bool)), salience=15)
    def beyond_the_arm(self, obj):
        """What the arm cannot take is said at once, rather than found out at the grasp after
        five tries to reach it: too heavy ('throw away the box', 2 kg, the arm carries 1 kg),
        too low on the floor ('throw away the sock', 2 cm high), too high up ('bring me the
        vase' from a 1.5 m shelf, 'put the soda on the fridge', 1.8 m; after the delivery is
        fitted to the command: the plan as adapted puts it down). One rule, one firing a plan."""
        assert self.case is not None
        things = self.objects_of(obj)
        if not things:
            return
        caps = self.facts_in.capabilities
        found = (self._too_heavy(obj, things, caps.payload_kg)
                 or self._inside(obj, things)
                 or self._too_low(obj, things, caps.lowest_top_m)
                 or self._too_high(obj, things, caps.highest_m))
        if found and (found[0] == "TooHighToReach" and found[3] or any(
                a.name in GRASP_ACTIONS for _, a in self.case.steps())):
            rule, said, reason, _ = found
            self.adapt(M, rule, ops.Say(said), reason)
            self.adapt(M, rule, ops.Stop(reason), reason)

    @staticmethod
    def _too_heavy(obj: str, things: list, cap: float) -> Found:
        masses = [float(i["mass"]) for _, i in things if isinstance(i.get("mass"), int | float)]
        if not masses or min(masses) <= cap:
            return None
        what = spoken(obj)
        return ("TooHeavyToCarry", f"Sorry, the {what} is too heavy for me to carry "
                f"({min(masses):g} kg; I can carry {cap:g} kg).",
                f"the {what} weighs {min(masses):g} kg and the arm carries {cap:g} kg", False)

    def _inside(self, obj: str, things: list) -> Found:
        """Each of them lies in an open container (a ball in the toy box): the hand does not
        reach down into one, nor the camera see in (it looked and asked, and gave up)."""
        holders = {str(i.get("on") or "") for _, i in things}
        if "" in holders or not all(map(self.open_top, holders)):
            return None
        what, where = spoken(obj), spoken(sorted(holders)[0])
        return ("InsideAContainer", f"Sorry, the {what} is inside the {where}: I cannot take "
                f"things out of it.", f"the {what} lies in the {where}, open at the top: the hand "
                f"does not reach into it", False)

    @staticmethod
    def _too_low(obj: str, things: list, lowest: float) -> Found:
        if not lowest or any(i.get("on") or i.get("held_by") for _, i in things):
            return None  # (one of them stands on furniture, or is in someone's hand)
        tops = [float(i["size"][2]) if isinstance(i.get("size"), tuple | list) else lowest
                for _, i in things]
        if max(tops) >= lowest:
            return None
        what = spoken(obj)
        return ("TooLowToPickUp", f"Sorry, the {what} lies too low on the floor for my hand to "
                f"pick up.", f"the {what} lies on the floor {max(tops) * 100:.0f} cm high, and "
                f"the hand grasps from {lowest * 100:.0f} cm up", False)

    def _too_high(self, obj: str, things: list, highest: float) -> Found:
        if not highest:
            return None
        knowledge = self.facts_in.knowledge

        def top(name: str) -> float:
            size = knowledge.get(name, {}).get("size")
            return float(size[2]) if isinstance(size, tuple | list) else 0.0

        tall = max((float(i["size"][2]) for _, i in things
                    if isinstance(i.get("size"), tuple | list)), default=0.0)
        stands = [top(str(i["on"])) + tall / 2 for _, i in things if i.get("on")]
        what = spoken(obj)
        if len(stands) == len(things) and min(stands) > highest:
            on = spoken(str(things[0][1]["on"]))
            return ("TooHighToReach", f"Sorry, the {what} is too high up on the {on} for my "
                    f"hand to reach.", f"the {what} stands {min(stands):.2f} m up, the hand "
                    f"reaches {highest} m", False)
        query = self.facts_in.query
        onto = query.destination if query else ""
        info = knowledge.get(onto, {})
        if info.get("kind") != "furniture" or info.get("container") or \
                top(onto) + tall / 2 <= highest or "PlaceObject" not in {
                    a.name for _, a in self.adapted().steps()}:
            return None
        return ("TooHighToReach", f"Sorry, the {spoken(onto)} is too high for me to put the "
                f"{what} there.", f"the {spoken(onto)} is {top(onto):.2f} m high, the hand "
                f"reaches {highest} m", True)

    @Rule(Phase(name="plan"), Robot(grippers=MATCH.g & P(lambda g: g < 2)),
          StepFact(name=MATCH.name & P(lambda n: n in GRASP_ACTIONS)), salience=-5)
    def cannot_grasp_at_all(self, g, name):
        reason = f"the plan grasps ({name}) but the robot has {g} gripper(s)"
        self.adapt(M, "TooFewGrippers", ops.Stop(reason), reason)

    @Rule(Phase(name="plan"), Robot(battery=MATCH.b),
          TEST(lambda b: b < CRITICAL_BATTERY), salience=-5)
    def battery_critical(self, b):
        reason = f"the battery is at {b:.0%}: too low to start a task"
        self.adapt(M, "BatteryCritical", ops.Say(
            "My battery is almost empty; I have to charge before I can do this."), reason)
        self.adapt(M, "BatteryCritical", ops.Stop(reason), reason)

    @Rule(Phase(name="plan"), Robot(battery=MATCH.b),
          TEST(lambda b: CRITICAL_BATTERY <= b < LOW_BATTERY),
          NOT(SubTaskFact(name="Dock")), salience=-5)
    def battery_low_dock_after(self, b):
        assert self.case is not None
        if self.facts_in.knowledge and not self.has_a("dock"):
            reason = f"the battery is at {b:.0%} and this house has no dock to charge on"
            self.adapt(M, "DockWhenLow", ops.Say(
                f"My battery is at {b:.0%}, and there is no dock here to charge on."), reason)
            return  # (the Dock it inserted failed the task once it was done)
        dock = SubTask("0", "Dock", target="dock", actions=(AtomicAction("0.1", "Dock", ""),))
        after = self.case.subtasks[-1].id if self.case.subtasks else None
        self.adapt(M, "DockWhenLow", ops.InsertSubTask(dock, after=after),
                   f"the battery is at {b:.0%}: the robot docks to charge after the task")

    # -- forbidden zones --------------------------------------------------------------------
    @Rule(Phase(name="plan"), Profile(forbidden=MATCH.zones & P(bool)), salience=-50)
    def enters_zone_forbidden_by_user(self, zones):
        """The plan as adapted so far (after every other rule: 'take me to the bathroom'
        retargets a guide case's living room) goes where the user's profile forbids."""
        for st in self.adapted().subtasks:
            room = self.facts_in.room_of(st.target) or st.target
            if room in zones:
                self.declare(Forbidden(room=room, why="the user's profile forbids it"))
                return

    @Rule(Phase(name="plan"),
          Constraint(name=P(lambda n: n in FORBIDDEN_CONSTRAINTS), value=MATCH.v),
          SubTaskFact(target=MATCH.t), salience=-5)
    def enters_zone_forbidden_by_case(self, t, v):
        room = self.facts_in.room_of(t) or t
        if room in [z.strip() for z in v.split(",")]:
            self.declare(Forbidden(room=room, why="the case's context forbids it"))

    @Rule(Phase(name="answer"), Understood(topic="where", kind="choice", value=MATCH.room),
          Profile(forbidden=MATCH.zones), TEST(lambda room, zones: room in zones), salience=40)
    def told_to_enter_forbidden_zone(self, room, zones):
        self.declare(Forbidden(room=room, why="the user's profile forbids it"))

    @Rule(Phase(name="answer"), Forbidden(room=MATCH.room, why=MATCH.why), salience=45)
    def stop_before_told_forbidden_zone(self, room, why):
        self._stop_forbidden(room, why)

    @Rule(Phase(name="plan"), Forbidden(room=MATCH.room, why=MATCH.why), salience=45)
    def stop_before_forbidden_zone(self, room, why):
        self._stop_forbidden(room, why)

    def _stop_forbidden(self, room: str, why: str) -> None:
        reason = f"the plan enters the {room.replace('_', ' ')}, a forbidden zone: {why}"
        self.adapt(M, "ForbiddenZone", ops.Say(
            f"I am not allowed to go into the {room.replace('_', ' ')}, so I will not do this."),
            reason)
        self.adapt(M, "ForbiddenZone", ops.Stop(reason), reason)
