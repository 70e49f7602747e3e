"""Interaction Model (Table 3): when to ask the user, what, and which answers to expect.

It asks when perception contradicts the case (a can where the case says a glass; nothing seen
at all), anticipates the answers from what was seen (the choices), understands the answer
leniently, asks again (rephrased) at most twice, and then takes the safe course and says so.
"""

from __future__ import annotations

from typing import Any

from experta import AS, MATCH, TEST, P, Rule

from btcbr.casebase.command import AT_HAND, names_a_thing_at_hand
from btcbr.casebase.vocabulary import load_vocabulary
from btcbr.cognition import ops
from btcbr.cognition.facts import (
    Answer,
    CaseFeatures,
    Guessed,
    Phase,
    Request,
    Result,
    Tie,
    Understood,
)
from btcbr.cognition.rulebase import (
    ABSENT,
    CHILD_AGE,
    DOOR_TASKS,
    HANDLING,
    MAX_ASKS,
    NOTHING,
    RuleBase,
    is_drink,
    served,
    spoken,
)
from btcbr.cognition.understand import asks_nothing, understand
from btcbr.core.names import person_called
from btcbr.dialogue import Question

M = "interaction"
REFUSE = "no, thanks"
DONT_KNOW = "I don't know"
# the words of a command that reads as throwing away without saying so, and those that say so
CLEARING_WORDS = frozenset({"tidy", "clean", "clear", "put", "place", "set", "leave"})
PUTTING = frozenset({"put", "place", "set"})
THROWING_WORDS = frozenset({"throw", "toss", "chuck", "discard", "dump", "rid", "bin", "trash"})
LATER = frozenset({"later", "tomorrow", "tonight", "minutes", "minute", "hours", "hour",
                   "afterwards", "soon", "weekend", "week"})  # a task for later, not now
WHOLE_HOUSE = frozenset({"everywhere", "whole", "entire", "house", "everything", "rooms",
                         "flat", "apartment", "home"})
SOMETHING = frozenset({"something", "anything", "nothing", "stuff", "thing", "things"})
# 'bring Bob a coke': a word between a verb of giving and a determiner names who receives it
GIVING = frozenset({"bring", "give", "hand", "fetch", "get", "pass", "take", "grab", "carry",
                    "serve", "deliver"})
DETERMINERS = frozenset({"a", "an", "the", "some", "my", "his", "her", "their", "our", "your",
                         "this", "that"})
PARTICLES = frozenset({"along", "around", "round", "forward", "together", "inside", "outside"})
QUESTION_WORDS = frozenset({"where", "what", "is", "are"})  # (no things a question names)
NONE_OF_THEM = "none"  # (a choice with key words of its own, "them", would tie with "the ...")


def listed(words: list[str], last: str = "or") -> str:
    """'the kitchen, the bedroom or the hallway'"""
    names = [f"the {spoken(w)}" for w in words]
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} {last} {names[-1]}"


def called(person: str) -> str:
    """A person as the robot says them: 'you' (the user), 'grandma', 'the guest'."""
    return "you" if person == "user" else person_called(person)


def task_phrase(r, to: str = "") -> str:
    """What the robot would do for a request fact, in words: 'bring you a can of coke' (`to`:
    the person it is for, when not the user: 'bring mia a teddy')."""
    category, obj, where = r["category"], r["object"], r["location"]
    if category == "bring":
        return f"bring {called(to or 'user')} {served(obj or 'something', r['container'])}"
    if category == "vacuum":
        return f"vacuum the {spoken(where)}" if where else "vacuum"
    if category == "guide":
        return f"take {called(obj or 'guest')} to the {spoken(where or 'room')}"
    if category in DOOR_TASKS and obj == "door" and where:
        return f"{category} the {spoken(where)} door"
    if category == "go":
        return f"go to the {spoken(where)}" if where else "come to you"
    return f"{category} the {spoken(obj)}" if obj else category


class InteractionModel(RuleBase):
    def receiver(self) -> str:
        """The person of the house the command names (brings a thing to, looks for); '' for
        the user or nobody the house knows."""
        query = self.facts_in.query
        person = query.user if query else ""
        known = self.facts_in.knowledge.get(person, NOTHING).get("kind") == "person"
        return person if known and person != "user" else ""

    # -- before retrieval: settle what the command leaves open ------------------------------
    def settle(self, r, rule: str, ask: ops.Ask, reason: str, feature: str, refusal: str,
               change: bool = True) -> None:
        """Ask `ask` unless its topic is decided; then set `feature` to the chosen value (none
        for a confirmation), or stop politely when the user said no. `change` False: the
        record only (the rule changes the fact itself, once: a fact made in a firing cannot
        be retracted in it)."""
        decided = self.facts_in.decided
        if ask.topic not in decided:
            self.adapt(M, rule, ask, reason)
            return
        value = decided[ask.topic]
        if not value:
            self.adapt(M, rule, ops.Say("All right, I will not do it."), refusal)
            self.adapt(M, rule, ops.Stop(refusal), refusal)
            return
        if feature:
            self.adapt(M, rule, ops.SetQuery(feature, value),
                       f"the user chose the {spoken(value)}")
            if change and r[feature] != value:
                self.modify(r, **{feature: value})

    def requery(self, r, rule: str, reason: str, **changes: str) -> None:
        """Change the request: a record per feature, and the fact at once (one change per
        firing: a fact made in a firing cannot be retracted in it)."""
        for name, value in changes.items():
            self.adapt(M, rule, ops.SetQuery(name, value), reason)
        self.modify(r, **changes)

    @Rule(Phase(name="request"), Request(words=MATCH.words, category=MATCH.c), salience=90)
    def nothing_asked(self, words, c):
        """'don't vacuum the bedroom', 'never mind', 'thank you': the command asks for nothing
        to be done, and doing the task it names would be wrong."""
        kind = asks_nothing(words)
        if not kind:
            return
        said, reason = {
            "not": ("All right, I will not do that." if c else "All right.",
                    "the command says not to do it"),
            "off": ("All right.", "the command calls the task off"),
            "thanks": ("You're welcome!", "the user thanks the robot"),
            "greeting": ("Hello! What can I do for you?", "the user greets the robot"),
        }[kind]
        self.adapt(M, "NothingAsked", ops.Say(said), reason)
        self.adapt(M, "NothingAsked", ops.NothingToDo(reason), reason)

    @Rule(Phase(name="request"), AS.r << Request(words=MATCH.words, category=""), salience=91)
    def answers_a_question(self, r, words):
        """'where are my keys?', 'where is grandma?', 'what can you do?': a question the robot
        answers from what it knows; nothing is done (it is no task to teach it)."""
        if words[:1] == ("where",):
            said = self._where(r)
        elif words in HELP_QUESTIONS:
            said = CAN_DO
        elif words[:1] in (("is",), ("are",)) and r["location"]:
            said = self._is_there(r)
        elif words[:1] == ("what",) and r["location"] and not {"in", "on"}.isdisjoint(words):
            said = self._what_is_there(r["location"])
        else:
            return
        if not said:
            return
        reason = f"a question, answered: {said}"
        self.adapt(M, "AnswersAQuestion", ops.Say(said), reason)
        self.adapt(M, "AnswersAQuestion", ops.NothingToDo(reason), reason)

    def _whereabouts(self, name: str, info) -> str:
        """'The keys are on the hall shelf in the entrance.', 'Dad has the remote.'"""
        holder = str(info.get("held_by") or "")
        me = self.the_user()
        if holder:
            who, has = ("You", "have") if holder in ("user", me) else \
                (person_called(holder).capitalize(), "has")
            return f"{who} {has} the {spoken(name)}."
        room, on = spoken(str(info.get("room", ""))), str(info.get("on") or "")
        into = self.open_top(on)
        where = f"{'in' if into else 'on'} the {spoken(on)} in the {room}" if on else \
            f"in the {room}"
        return f"The {spoken(name)} {'are' if name.endswith('s') else 'is'} {where}."

    def _is_there(self, r) -> str:
        """'is the guest in the kitchen?', 'is the book on the shelf?': yes, or where it is
        ("" when the question names nobody and nothing the house has)."""
        knowledge, place = self.facts_in.knowledge, r["location"]
        things = self.objects_of(r["object"]) if r["object"] else []
        named = self.facts_in.query.user if self.facts_in.query else ""
        if things:
            there = [n for n, i in things if place in (i.get("room"), i.get("on"))]
            if there:
                said = self._whereabouts(there[0], knowledge[there[0]])
                return f"Yes, {said[0].lower()}{said[1:]}"
            return f"No. {' '.join(self._whereabouts(n, i) for n, i in things)}"
        if named in knowledge and knowledge[named].get("kind") == "person":
            room = str(knowledge[named].get("room", ""))
            who, be = ("you", "are") if named == "user" else (called(named), "is")
            if room == place:
                return f"Yes, {who} {be} in the {spoken(room)}."
            return f"No, {who} {be} in the {spoken(room)}." if room else \
                f"I do not know where {who} {be}."
        return self._not_known(r)

    def _what_is_there(self, place: str) -> str:
        """'what is in the kitchen?', 'what is on the shelf?': the things and people the
        robot knows of there."""
        knowledge = self.facts_in.knowledge
        kind = knowledge.get(place, NOTHING).get("kind")
        if kind not in ("room", "furniture"):
            return ""
        key = "room" if kind == "room" else "on"
        me = {"user", self.the_user()}  # (the user knows where they are)
        there = sorted(n for n, i in knowledge.items() if i.get(key) == place and n not in me
                       and i.get("kind") in ("object", "person"))
        into = "in" if kind == "room" or self.open_top(place) else "on"
        return f"{into.capitalize()} the {spoken(place)}: {listed(there, 'and')}." if there \
            else f"I know of nothing {into} the {spoken(place)}."

    def _where(self, r) -> str:
        """Where the house has the thing, person or room the request names, in words."""
        knowledge = self.facts_in.knowledge
        things = self.objects_of(r["object"]) if r["object"] else []
        if things:
            return " ".join(self._whereabouts(n, i) for n, i in things)
        named = self.facts_in.query.user if self.facts_in.query else ""
        if r["words"][1:] in (("am", "i"), ("are", "we")):
            named = "user"
        if named in knowledge:
            room = str(knowledge[named].get("room", ""))
            who, be = ("you", "are") if named == "user" else (called(named), "is")
            return f"{who.capitalize()} {be} in the {spoken(room)}." if room else \
                f"I do not know where {who} {be}."
        room = r["location"] if knowledge.get(r["location"], NOTHING).get("kind") == "room" \
            else ""
        if room:
            beside = sorted({str(o) for i in knowledge.values() if i.get("kind") == "door"
                             and room in i.get("rooms", ()) for o in i["rooms"] if o != room})
            return (f"The {spoken(room)} is off {listed(beside, 'and')}." if beside
                    else f"The {spoken(room)} is in this house.")
        return self._not_known(r) or "Sorry, I do not know where that is."

    def _not_known(self, r) -> str:
        """'Sorry, I do not know any mug in this house.': what a question names that the house
        does not have ("" when it names nothing)."""
        unknown = [w for w in r["unknown"] if w not in QUESTION_WORDS]
        word = r["object"] if r["object"] and not self.objects_of(r["object"]) else \
            (unknown[-1] if unknown else "")
        return f"Sorry, I do not know any {spoken(word)} in this house." if word else ""

    @Rule(Phase(name="request"), AS.r << Request(category="vacuum", location=MATCH.where & P(bool)),
          salience=74)
    def vacuum_floors_only(self, r, where):
        """'clean the dining table': the robot vacuums floors, not furniture (it drove into the
        table); it offers the floor of the furniture's room."""
        pieces = [i for _, i in self.things_of(where) if i.get("kind") == "furniture"]
        if not pieces or any(i.get("floor") for i in pieces):
            return  # (a room, or a dock: its floor)
        rooms = sorted({str(i.get("room", "")) for i in pieces})
        room = rooms[0] if len(rooms) == 1 else ""
        what = spoken(where)
        refusal = f"the {what} is furniture, and the robot vacuums floors"
        if not room:
            self.adapt(M, "VacuumFloorsOnly", ops.Say(f"Sorry, I can only vacuum floors, not "
                                                      f"the {what}."), refusal)
            self.adapt(M, "VacuumFloorsOnly", ops.Stop(refusal), refusal)
            return
        ask = ops.Ask(f"I can only vacuum the floor, not the {what}. Shall I vacuum the "
                      f"{spoken(room)}?", "yesno", (f"yes, the {spoken(room)}", "no"),
                      "vacuum:" + where, (room, ""))
        self.settle(r, "VacuumFloorsOnly", ask, refusal, "location", refusal)

    @Rule(Phase(name="request"), Request(category=MATCH.c & P(bool), object=MATCH.obj),
          salience=88)
    def nobody_there(self, c, obj):
        """'bring the keys to grandpa', 'take grandpa to the study' while grandpa is out (the
        house file: present = false): said at once, not found out by looking for him."""
        knowledge = self.facts_in.knowledge
        named = self.facts_in.query.user if self.facts_in.query else ""
        for who in (named, obj if c == "guide" else ""):
            info = knowledge.get(who, NOTHING)
            if info.get("kind") == "person" and info.get("present") is False:
                reason = f"{spoken(who)} is not in the house"
                self.adapt(M, "NobodyThere", ops.Say(f"Sorry, {called(who)} is not here."),
                           reason)
                self.adapt(M, "NobodyThere", ops.Stop(reason), reason)
                return

    @Rule(Phase(name="request"), Request(words=MATCH.said, category=MATCH.task), salience=89)
    def asked_not_told(self, said, task):
        """'is the bathroom door open?', 'has the bedroom been vacuumed?': a question that
        names a task is no command to do it: the robot offers to, and does it only on a yes."""
        if task and said[0] in ASKING and said[1:2] != ("you",):  # ("will you": a request)
            self.declare(Guessed(need="question", word=said[0]))

    @Rule(Phase(name="request"), AS.r << Request(category="find", object=MATCH.obj & P(bool)),
          salience=77)
    def find_for_the_user(self, r, obj):
        """'find my glasses': the user wants the thing; the robot offers to bring it."""
        self.adapt(M, "FindForTheUser", ops.SetQuery("category", "bring"),
                   f"the user looks for the {spoken(obj)}: bringing it is a guess to confirm")
        self.modify(r, category="bring")
        self.declare(Guessed(need="find", word="find"))

    @Rule(Phase(name="request"), AS.r << Request(category="find", object="", location=""),
          salience=77)
    def find_someone(self, r):
        """'find mia', 'look for grandma': the robot goes to them (a person is found where
        they are; it asked to be taught)."""
        person = self.receiver()
        if not person:
            return
        self.adapt(M, "FindSomeone", ops.SetQuery("category", "go"),
                   f"the user looks for {called(person)}: the robot goes to them")
        self.modify(r, category="go")

    @Rule(Phase(name="request"), AS.r << Request(category="vacuum", location="",
                                                 words=MATCH.words), salience=72)
    def vacuum_here(self, r, words):
        """'vacuum here', 'vacuum this room': the room the user is in (it asked which of the
        cases' rooms, or did not know a room called 'room')."""
        said = tuple(words)
        if "here" not in said and not any(a in AT_HAND and b == "room"
                                          for a, b in zip(said, said[1:], strict=False)):
            return
        room = self.facts_in.room_of(self.the_user())
        if not room:
            return
        self.adapt(M, "WhereTheUserIs", ops.SetQuery("location", room),
                   f"'here' is the room the user is in: the {spoken(room)}")
        self.modify(r, location=room, absent=tuple(w for w in r["absent"] if w != "room"),
                    unknown=tuple(w for w in r["unknown"] if w != "room"))

    @Rule(Phase(name="request"), AS.r << Request(category=MATCH.c, object=MATCH.obj & P(bool),
                                                 destination="", words=MATCH.words),
          salience=78)
    def put_away(self, r, c, obj, words):
        """'put the remote away', 'put the teddy back', 'tidy up the book': where the house
        keeps it (the house file's place for it; it offered to bring it to the user, or to
        throw the book away). Rubbish is still thrown away."""
        said = set(words)
        tidying = "tidy" in said or not said.isdisjoint(PUTTING) and \
            not said.isdisjoint({"away", "back"})
        things = self.objects_of(obj)
        if not tidying or c not in ("", "bring", "throw") or not things or \
                any(i.get("trash") for _, i in things) or not THROWING_WORDS.isdisjoint(said):
            return
        homes = sorted({str(i.get("home") or "") for _, i in things} - {""})
        if len(homes) == 1:
            self.requery(r, "PutAway", f"the {spoken(obj)} is kept on the {spoken(homes[0])}: "
                         f"put away, it goes back there", category="bring",
                         destination=homes[0])

    @Rule(Phase(name="request"), AS.r << Request(category=P(lambda c: c != "throw"),
                                                 destination=MATCH.where & P(bool)),
          salience=76)
    def put_in_the_bin(self, r, where):
        """'put the wrapper in the recycling bin', 'drop it into the compost': a thing put into
        a bin of the house (whatever the house calls it) is thrown away, not set down on it."""
        if not self.open_top(where):
            return
        self.requery(r, "PutInTheBin", f"the {spoken(where)} is open at the top: what is put "
                     f"into it is dropped in", category="throw")

    @Rule(Phase(name="request"), AS.r << Request(category="throw", location=MATCH.where & P(bool),
                                                 destination=""), salience=76)
    def thrown_into_the_named(self, r, where):
        """'throw the toy car in the laundry basket', 'toss the peel into the trash can': the
        named container is where the thing goes, not where it is."""
        if not self.open_top(where):
            return
        self.requery(r, "ThrownIntoTheNamed", f"the {spoken(where)} is what the thing goes "
                     f"into", destination=where, location="")

    @Rule(Phase(name="request"), AS.r << Request(object=MATCH.obj & P(bool), container=""),
          salience=75)
    def thing_by_its_container(self, r, obj):
        """'bring me the bottle', 'the mug', 'the carton': a thing named by what holds it (the
        house's water is in a bottle, its tea in a mug). What it holds is the object and the
        word its container; where things of several kinds are in one, the user says which."""
        knowledge = self.facts_in.knowledge
        if not knowledge or self.things_of(obj):
            return
        held = sorted({i["type"] for i in knowledge.values() if i.get("kind") == "object"
                       and i.get("container") == obj and i.get("type")})
        if not held:
            return
        reason = f"the house has no {spoken(obj)} but {listed(held)} in one"
        if len(held) == 1:
            self.requery(r, "ThingByItsContainer", reason, container=obj, object=held[0])
            return
        self.adapt(M, "ThingByItsContainer", ops.SetQuery("container", obj), reason)
        topic = "held_in_" + obj
        chosen = self.facts_in.decided.get(topic)
        if chosen:  # (one change of the request: a fact made in a firing is not retracted in it)
            self.adapt(M, "ThingByItsContainer", ops.SetQuery("object", chosen),
                       f"the user chose the {spoken(chosen)}")
            self.modify(r, object=chosen, container=obj)
            return
        ask = ops.Ask(f"Which {spoken(obj)} do you mean: {listed(held)}?", "choice",
                      tuple(spoken(h) for h in held), topic, tuple(held))
        self.settle(r, "ThingByItsContainer", ask, f"{reason}: only the user can say which", "",
                    f"the user named no {spoken(obj)}")

    @Rule(Phase(name="request"), AS.r << Request(absent=MATCH.absent & P(bool)), salience=70)
    def absent_place(self, r, absent):
        """'vacuum the pantry' in a house without one: did you mean the kitchen? ('take it to
        the trash' where the bin is a trash_can: that one, unasked.)"""
        chosen: dict[str, Any] = {}
        standing_in: list[str] = []
        for word in absent:
            topic = ABSENT + word
            door = word.endswith("_door")
            room = word.removesuffix("_door")
            what = spoken(word)
            if door:
                doors = self.doors_into("")
                near = self.like(room, self.rooms())
                into = self.doors_into(near) if near else []
                guess, options, feature = (into[0] if len(into) == 1 else ""), doors, "object"
            elif "furniture" in load_vocabulary().slot_of(word):
                names = sorted(n for n, i in self.facts_in.knowledge.items()
                               if i.get("kind") == "furniture")
                guess, options = self.like(word, names), []
                feature = "destination" if r["destination"] == word else "location"
                bin_ = self.house_bin(word) if load_vocabulary().serves_alike(
                    word, "wastebasket") else ""
                if bin_ or guess and load_vocabulary().serves_alike(word, guess):
                    # "to the trash" where the bin is a trash_can: a stand-in, not a guess
                    guess = bin_ or guess
                    self.adapt(M, "NoSuchPlace", ops.SetQuery(feature, guess),
                               f"this house has no {what}: the {spoken(guess)} serves alike")
                    chosen.setdefault(feature, guess)
                    standing_in.append(word)
                    continue
            else:
                guess = self.like(word, self.rooms()) or self.room_furnished_as(word)
                options, feature = self.rooms(), "location"
            refusal = f"there is no {what} in this house"
            if guess:
                ask = ops.Ask(f"There is no {what} here: did you mean the {spoken(guess)}?",
                              "yesno", (f"yes, the {spoken(guess)}", "no"), topic, (guess, ""))
            elif options:
                ask = ops.Ask(f"There is no {what} here. Which do you mean: "
                              f"{listed(options)}?", "choice",
                              (*[spoken(o) for o in options], NONE_OF_THEM), topic,
                              (*options, ""))
            else:
                self.adapt(M, "NoSuchPlace", ops.Say(f"Sorry, there is no {what} here."), refusal)
                self.adapt(M, "NoSuchPlace", ops.Stop(refusal), refusal)
                return
            if feature in chosen:
                continue  # a second place of one kind: the first is the task's
            self.settle(r, "NoSuchPlace", ask, f"the command names the {what}, which this house "
                        f"does not have: only the user can say what was meant", feature, refusal,
                        change=False)
            if not self.facts_in.decided.get(topic):
                return  # one question at a time (or the user said none)
            chosen[feature] = self.facts_in.decided[topic]
        if standing_in:  # (settled: not absent any more)
            chosen["absent"] = tuple(w for w in absent if w not in standing_in)
        if any(r[f] != v for f, v in chosen.items()):
            self.modify(r, **chosen)

    @Rule(Phase(name="request"),
          AS.r << Request(category=MATCH.c, object="", unknown=MATCH.unknown & P(bool),
                          absent=()), salience=65)
    def unknown_thing(self, r, c, unknown):
        """'bring me the stapler', 'open the window', 'take grandma to the kitchen': a thing or
        person no list and no house knows."""
        words = [w for w in unknown if w not in SOMETHING]  # ('bring me something': which,
        if not words:  # the cases' tie asks; it said "Sorry, I do not know any something")
            return
        if c in HANDLING or c in DOOR_TASKS or c == "guide":
            word = words[0]
            reason = f"the command names '{word}', which is nothing I know in this house"
            self.adapt(M, "UnknownThing", ops.Say(
                f"Sorry, I do not know any {word} in this house."), reason)
            self.adapt(M, "UnknownThing", ops.Stop(reason), reason)

    @Rule(Phase(name="request"),
          AS.r << Request(category=P(lambda c: c in ("bring", "fetch")),
                          unknown=MATCH.unknown & P(bool), absent=()), salience=66)
    def unknown_receiver(self, r, unknown):
        """'bring Bob a coke', 'bring a coke to Bob' where nobody is called Bob: the robot says
        so (the coke went to the user, and the goal - the user's hand - held)."""
        words = r["words"]
        me = str(self.facts_in.profile.get("name", "")).lower()
        for i, word in enumerate(words):
            before = words[i - 1] if i else ""
            after = words[i + 1] if i + 1 < len(words) else ""
            if (word in unknown and word != me and word.isalpha() and word not in PARTICLES
                    and (before in GIVING and after in DETERMINERS
                         or before == "to" and not after
                         and (i < 2 or words[i - 2] not in SOMETHING))):  # ("... to read")
                reason = f"the command gives the thing to '{word}', whom I do not know here"
                self.adapt(M, "UnknownReceiver", ops.Say(
                    f"Sorry, I do not know who or where '{word}' is in this house."), reason)
                self.adapt(M, "UnknownReceiver", ops.Stop(reason), reason)
                return

    @Rule(Phase(name="request"), AS.r << Request(unknown=MATCH.unknown & P(bool), absent=()),
          salience=40)
    def one_at_a_time(self, r, unknown):
        """'Vacuum the bedroom and the kitchen', 'bring me a coke and a book': a second place or
        thing like the one the command names. The robot does one task at a time; it says which
        it does now, so that nobody takes the other one for done."""
        knowledge = self.facts_in.knowledge
        for feature, kinds in (("location", ("room", "furniture")), ("object", ("object",))):
            first = r[feature]
            more = [w for w in unknown if knowledge.get(w, NOTHING).get("kind") in kinds
                    or feature == "object" and any(knowledge[n].get("kind") == "object"
                                                   for n in self.facts_in.of_type(w))]
            # ("my room is dirty": 'room' is the type of every room, no second thing)
            if first and more and r["category"]:
                reason = (f"the command names the {spoken(first)} and the {spoken(more[0])}: "
                          f"one task at a time, the {spoken(first)} now")
                self.adapt(M, "OneAtATime", ops.Say(
                    f"I can do one task at a time: I will {task_phrase(r, self.receiver())} "
                    f"now. Ask me again for the {spoken(more[0])}."), reason)
                return

    @Rule(Phase(name="request"), AS.r << Request(category=P(lambda c: c in ("bring", "throw")),
                                                 object=MATCH.obj & P(bool),
                                                 words=MATCH.words), salience=40)
    def one_thing_at_a_time(self, r, obj, words):
        """'bring me two cokes', 'throw away all the cans': the hand carries one thing; the
        robot says it takes one now, so nobody waits for the rest."""
        after = dict(zip(words, (*words[1:], ""), strict=True))
        many = next((w for w in words if w in MANY and (w != "all" or after[w]
                                                         in ("the", "my", "of", "these",
                                                             "those", "your"))), "")
        if not many:
            return  # ('bring me the coke, all right?': one)
        reason = f"the command asks for {many} of them, and the hand carries one at a time"
        self.adapt(M, "OneThingAtATime", ops.Say(
            f"I can carry one thing at a time: I will {task_phrase(r, self.receiver())} now. "
            f"Ask me again for the next one."), reason)

    @Rule(Phase(name="request"), AS.r << Request(then=MATCH.then & P(bool)), salience=40)
    def first_task_first(self, r, then):
        """'bring me a coke and then vacuum the lounge': the robot does one task at a time and
        says so, so that nobody takes the second for done."""
        if not r["category"]:
            return
        self.adapt(M, "OneAtATime", ops.Say(
            f"I can do one task at a time: I will {task_phrase(r, self.receiver())} now. Ask "
            f"me again to {_as_said_to_me(then)}."),
            f"the command asks for a second task ({then}): one task at a time, the first now")

    @Rule(Phase(name="request"),
          AS.r << Request(category=P(lambda c: c in ("vacuum", "guide", "go")), location="",
                          unknown=MATCH.unknown & P(bool), absent=()), salience=64)
    def unknown_place(self, r, unknown):
        """'vacuum the sunroom' in a house without one: which room is meant?"""
        rooms = self.rooms()
        if not rooms or (r["category"] == "guide" and not r["object"]):
            return
        word = unknown[0]
        text = (f"I can do one room at a time. Which room first: {listed(rooms)}?"
                if word in WHOLE_HOUSE else  # "vacuum the whole house", "everywhere"
                f"I do not know the {word}. Which room do you mean: {listed(rooms)}?")
        ask = ops.Ask(text, "choice", (*[spoken(o) for o in rooms], NONE_OF_THEM), ABSENT + word,
                      (*rooms, ""))
        self.settle(r, "NoSuchPlace", ask, f"'{word}' names no room of this house", "location",
                    f"there is no {word} in this house")

    @Rule(Phase(name="request"), Request(category=MATCH.c & P(lambda c: c in ("", "bring",
                                                                           "throw")),
                                         words=MATCH.words, object=MATCH.obj,
                                         location=MATCH.where, absent=()), salience=51)
    def cannot_carry(self, c, words, obj, where):
        """'take the table to the kitchen', 'throw away the sofa', 'bring me the door': the
        robot carries things, not furniture or doors (a piece of furniture read as where, when
        no thing is named and a verb of carrying comes right before it)."""
        knowledge = self.facts_in.knowledge
        if not c and CARRYING.isdisjoint(words):
            return
        heavy = obj if obj == "door" or knowledge.get(obj, NOTHING).get("kind") == "door" else ""
        if not obj and any(i.get("kind") == "furniture" and not i.get("floor")
                           for _, i in self.things_of(where)):
            at = next((i for i, w in enumerate(words) if where.startswith(w)), -1)
            before = [w for w in words[:at] if w not in ("the", "a", "an", "my", "away", "up")]
            if before and before[-1] in CARRYING:
                heavy = where
        if not heavy:
            return
        reason = f"the robot carries things, and the {spoken(heavy)} is no thing to carry"
        self.adapt(M, "CannotCarry", ops.Say(f"Sorry, I cannot carry the {spoken(heavy)}."),
                   reason)
        self.adapt(M, "CannotCarry", ops.Stop(reason), reason)

    @Rule(Phase(name="request"),
          AS.r << Request(category=P(lambda c: c in ("push", "pull")), object=MATCH.obj,
                          location=MATCH.where, absent=()), salience=50)
    def only_movable_things(self, r, obj, where):
        """'push the couch': the robot pushes and pulls what the house says moves (a box), not
        furniture (read as where, when no thing is named), people or things it knows do not
        slide."""
        knowledge = self.facts_in.knowledge
        if not obj and knowledge.get(where, NOTHING).get("kind") == "furniture":
            obj = where
        if not obj:  # 'push grandpa'
            obj = next((w for w in r["words"]
                        if knowledge.get(w, NOTHING).get("kind") == "person"), "")
        things = [i for _, i in self.things_of(obj)] if obj else []
        if not things or any(i.get("pushable", i.get("kind") == "object") for i in things):
            return
        what = spoken(obj) if things[0].get("kind") == "person" else f"the {spoken(obj)}"
        reason = f"{what} is not a thing the robot can {r['category']}"
        self.adapt(M, "OnlyMovableThings", ops.Say(
            f"Sorry, I cannot {r['category']} {what}."), reason)
        self.adapt(M, "OnlyMovableThings", ops.Stop(reason), reason)

    @Rule(Phase(name="request"),
          AS.r << Request(category=P(lambda c: c in DOOR_TASKS), object=MATCH.obj,
                          location=MATCH.where, absent=()), salience=50)
    def only_doors_open(self, r, obj, where):
        """'open the fridge', 'close the book': the robot opens and closes doors only; 'open the
        kitchen' means its door."""
        knowledge = self.facts_in.knowledge
        if not knowledge or obj == "door" or knowledge.get(obj, {}).get("kind") == "door":
            return
        if not obj and knowledge.get(where, {}).get("kind") == "room":
            self.modify(r, object="door")  # which_door finds the room's door
            return
        thing = spoken(obj or where)
        if not thing:
            return
        reason = f"the robot opens and closes doors, and the {thing} is not one"
        self.adapt(M, "OnlyDoors", ops.Say(
            f"Sorry, I can only {r['category']} doors, not the {thing}."), reason)
        self.adapt(M, "OnlyDoors", ops.Stop(reason), reason)

    @Rule(Phase(name="request"),
          AS.r << Request(category=P(lambda c: c in DOOR_TASKS), object=MATCH.obj,
                          location=MATCH.where, absent=()), salience=45)
    def which_door(self, r, obj, where):
        """'close the door' with three doors: which one? A door named: the room it leads to.
        Nothing named ('open it', 'close that'): a door as well (it took the case's)."""
        knowledge = self.facts_in.knowledge
        if not knowledge:
            return
        want = r["category"] == "open"
        if knowledge.get(obj, {}).get("kind") == "door":
            if not where:
                room = self.door_room(obj)
                self.adapt(M, "WhichDoor", ops.SetQuery("location", room),
                           f"the {spoken(obj)} leads into the {spoken(room)}")
                self.modify(r, location=room)
            return
        if obj not in ("door", ""):
            return
        room = self.facts_in.room_of(where) if where else ""
        doors = self.doors_into(room)
        place = f"to the {spoken(room)}" if room else "in this house"
        # of several, the ones it would change (as they stand)
        to_do = [d for d in doors if knowledge[d].get("open", not want) != want]
        if len(doors) > 1 and not to_do:
            said = f"All the doors {place} are {'open' if want else 'closed'} already."
            reason = f"every door {place} is {'open' if want else 'closed'}"
            self.adapt(M, "WhichDoor", ops.Say(said), reason)
            self.adapt(M, "WhichDoor", ops.NothingToDo(reason), reason)
            return
        if len(doors) > 1:
            doors, place = to_do, f"{place} that {'is' if len(to_do) == 1 else 'are'} " \
                                  f"{'closed' if want else 'open'}"
        if not doors:
            reason = f"there is no door {place}"
            self.adapt(M, "WhichDoor", ops.Say(f"Sorry, there is no door {place}."), reason)
            self.adapt(M, "WhichDoor", ops.Stop(reason), reason)
        elif len(doors) == 1:
            self.adapt(M, "WhichDoor", ops.SetQuery("object", doors[0]),
                       f"the {spoken(doors[0])} is the only door {place}")
            self.modify(r, object=doors[0])
        else:
            ask = ops.Ask(f"Which door shall I {r['category']}: {listed(doors)}?", "choice",
                          tuple(spoken(d) for d in doors), "door", tuple(doors))
            self.settle(r, "WhichDoor", ask, f"{len(doors)} doors lead {place}: the user "
                        f"says which", "object", "the user named no door")

    def door_room(self, door: str) -> str:
        """The room a door is named after ('hall_door' → hallway), else the last it joins."""
        rooms = list(self.facts_in.knowledge.get(door, {}).get("rooms", ()))
        prefix = door.removesuffix("_door")
        named = [room for room in rooms if room.startswith(prefix)]
        return named[0] if named else (rooms[-1] if rooms else "")

    @Rule(Phase(name="request"), AS.r << Request(), Tie(feature=MATCH.f, values=MATCH.values),
          salience=30)
    def ask_about_tie(self, r, f, values):
        """Equally near cases differ in what the command left open: the user says which."""
        if any(isinstance(x.change, ops.SetQuery) and x.change.name == f for x in self.records):
            return  # the profile settled it
        things = self.objects_of(r["object"]) if r["object"] else []
        if f == "container" and things and not self.in_house(f, r["object"]):
            return  # the keys come in no can or glass: either case serves them as they are
        where = [v for v in values if v in self.in_house(f, r["object"])] if things else []
        if f == "location" and things and not where:
            return  # where the thing is now decides, not the user: the case goes there
            # ('put the cup on the desk' asked 'the kitchen or the living room?')
        options = where or ([v for v in values if self.here(f, v, r["object"])]
                   or self.in_house(f, r["object"])
                   or (self.rooms() if f == "location" else [])  # ('vacuum' in a studio: its
                   or list(values))  # rooms, not the cases' bedroom and living room)
        if len(options) == 1:
            one = (served(r["object"], options[0]) if f == "container"
                   else f"the {spoken(options[0])}")
            self.adapt(M, "OnlyOneFits", ops.SetQuery(f, options[0]),
                       f"equally near cases differ in the {f} ({', '.join(values)}): only "
                       f"{one} is in this house")
            return
        noun = "room" if f == "location" else "one"
        ask = ops.Ask(f"Which {noun} do you mean: {listed(options)}?", "choice",
                      tuple(spoken(o) for o in options), "tie:" + f, tuple(options))
        self.settle(r, "AskAboutTie", ask, f"equally near cases differ in the {f} "
                    f"({', '.join(values)}): not broken by their names, the user says which",
                    f, f"the user named no {noun}")

    def in_house(self, feature: str, obj: str) -> list[str]:
        """What the house's things called `obj` have for a container or location feature (its
        containers, its rooms): the options when none of the tied cases' values is here (no
        'cup or glass?' where the water is in a bottle)."""
        key = {"container": "container", "location": "room"}.get(feature)
        if key is None or not obj:
            return []
        return sorted({i[key] for _, i in self.things_of(obj) if i.get(key)})

    def here(self, feature: str, value: str, obj: str) -> bool:
        """Whether the house has what a tied case's feature value names (no house: True)."""
        knowledge = self.facts_in.knowledge
        if not knowledge:
            return True
        if feature == "location":
            return value in knowledge
        if feature == "container":
            return any(i.get("container") == value for _, i in self.things_of(obj)) if obj \
                else any(i.get("container") == value for i in knowledge.values())
        return bool(self.things_of(value))

    @Rule(Phase(name="request"), AS.r << Request(category="bring", object="drink"), salience=45)
    def which_drink(self, r):
        """'bring me a drink' where the favourite (if the profile names one) is not in the
        house: its only drink, or the user says which of its drinks (not 'the cup or the
        glass?', which the cases differ in); none: the robot says so."""
        knowledge = self.facts_in.knowledge
        kinds = [(str(i["type"]), i.get("state") == "hot") for i in knowledge.values()
                 if is_drink(i)]

        def served_hot(hot: bool | None = None) -> list[str]:  # the drinks, hot, cold or any
            return sorted({t for t, is_hot in kinds if hot is None or is_hot == hot})

        drinks = served_hot()
        age = self.facts_in.profile.get("age")
        if isinstance(age, int) and age < CHILD_AGE:  # no hot drink for a child: not offered
            drinks = served_hot(False) or drinks
        state = r["object_state"]  # 'something cold to drink': not the hot tea
        if state in ("hot", "cold"):
            drinks = served_hot(state == "hot") or drinks
        if not drinks:
            if knowledge:  # (no house known: the cases decide)
                reason = "the house has nothing to drink that I know of"
                self.adapt(M, "WhichDrink", ops.Say(
                    "Sorry, I know of nothing to drink in this house."), reason)
                self.adapt(M, "WhichDrink", ops.Stop(reason), reason)
            return
        favourite = self.facts_in.profile.get("preferred_drink")
        why = (f"the user's favourite, {favourite}, is not in this house" if favourite
               else "the user's profile names no favourite")
        if len(drinks) == 1:
            self.adapt(M, "OnlyDrinkHere", ops.SetQuery("object", drinks[0]),
                       f"the command names no drink and {why}: {drinks[0]} is the only "
                       f"{state + ' ' if state in ('hot', 'cold') else ''}drink here")
            self.modify(r, object=drinks[0])
            return
        ask = ops.Ask(f"Which drink would you like: {listed(drinks)}?", "choice",
                      tuple(spoken(d) for d in drinks), "drink", tuple(drinks))
        self.settle(r, "WhichDrink", ask, f"the command names no drink and {why}: the user "
                    f"says which of its drinks", "object", "the user named no drink")

    @Rule(Phase(name="request"),
          AS.r << Request(category=P(lambda c: c in ("", "go")), object="",
                          location=MATCH.where & P(bool)), salience=60)
    def go_to_the_dock(self, r, where):
        """'go to the charger', 'back to your base': the house's dock, by its own name, is
        where the robot docks (no word list knows what a house calls it)."""
        if self.facts_in.knowledge.get(where, NOTHING).get("type") != "dock":
            return
        self.requery(r, "GoToTheDock", f"the {spoken(where)} is the robot's dock: going there "
                     f"is docking", category="dock", location="")

    @Rule(Phase(name="request"), AS.r << Request(category="go", location="", unknown=(),
                                                 absent=()), salience=59)
    def where_to_go(self, r):
        """'go', 'go away': neither a place nor a person to go to: the user says where."""
        query = self.facts_in.query
        rooms = self.rooms()
        if not rooms or query is not None and self.facts_in.knowledge.get(
                query.user, NOTHING).get("kind") == "person":
            return  # ("come here": to the user)
        ask = ops.Ask(f"Where shall I go: {listed(rooms)}?", "choice",
                      (*[spoken(o) for o in rooms], NONE_OF_THEM), "where_to_go", (*rooms, ""))
        self.settle(r, "WhereToGo", ask, "the command names no place to go to", "location",
                    "the user named no place to go to")

    @Rule(Phase(name="request"), AS.r << Request(category="vacuum", object=MATCH.obj & P(bool)),
          salience=60)
    def clear_away_a_thing(self, r, obj):
        """'clean up the can': a thing on the floor or a table is cleared away, not vacuumed (a
        room or its floor is vacuumed)."""
        if not self.objects_of(obj):
            return
        self.requery(r, "ClearAwayAThing", f"the command cleans up the {spoken(obj)}, a thing: "
                     f"it is thrown away, not vacuumed", category="throw")

    @Rule(Phase(name="request"), AS.r << Request(object="", words=MATCH.words),
          TEST(lambda words: names_a_thing_at_hand(words)), salience=80)
    def the_thing_in_hand(self, r, words):
        """'bring me the remote', then 'put it on the tv stand': a thing at hand is the one
        thing the user holds that the robot knows of (it asked which of the cases' things)."""
        me = self.the_user()
        held = sorted(n for n, i in self.facts_in.knowledge.items()
                      if i.get("kind") == "object" and i.get("held_by") in ("user", me))
        if len(held) == 1:
            self.requery(r, "TheThingInHand", f"the command names a thing at hand, and the "
                         f"user holds the {spoken(held[0])}", object=held[0])

    @Rule(Phase(name="request"), AS.r << Request(category="throw", object="", words=MATCH.words),
          TEST(lambda words: names_a_thing_at_hand(words)), salience=55)
    def thing_at_hand_thrown(self, r, words):
        """'throw this away', 'toss it': the robot cannot see what the user has at hand, so it
        names the rubbish it knows of, not yet in a bin, and asks (it threw the case's can
        away unasked); knowing of none, it says what to tell it."""
        knowledge = self.facts_in.knowledge
        if not knowledge:
            return
        rubbish = sorted(name for name, info in knowledge.items()
                         if info.get("trash") and not self.open_top(str(info.get("on") or "")))
        reason = "the command names a thing at hand, which the robot cannot see"
        if not rubbish:
            self.adapt(M, "ThingAtHand", ops.Say("Sorry, I cannot see what you mean: tell me "
                                                 "what to throw away."), reason)
            self.adapt(M, "ThingAtHand", ops.Stop(f"{reason}, and knows of no rubbish"), reason)
            return
        if len(rubbish) == 1:
            ask = ops.Ask(f"I cannot see what you have in mind. Shall I throw away the "
                          f"{spoken(rubbish[0])}?", "yesno", ("yes", "no"), "at_hand",
                          (rubbish[0], ""))
        else:
            ask = ops.Ask(f"I cannot see what you have in mind. Which shall I throw away: "
                          f"{listed(rubbish)}?", "choice", tuple(spoken(t) for t in rubbish),
                          "at_hand", tuple(rubbish))
        self.settle(r, "ThingAtHand", ask, f"{reason}: the user says which", "object",
                    "the user named nothing to throw away")

    @Rule(Phase(name="request"), AS.r << Request(category="throw", object=MATCH.obj & P(bool)),
          salience=-10)
    def confirm_throwing_away(self, r, obj):
        """'tidy up the book', 'clear the book away': what the house does not know as rubbish is
        thrown away only when the user confirms it (thrown away, it is gone) - unless they said
        to throw it ('throw the coke can in the trash') or what it goes into ('put the toy car
        in the laundry basket')."""
        things = [i for _, i in self.objects_of(obj)]
        words = set(r["words"])
        if (not things or any(i.get("trash") for i in things) or r["destination"]
                or words.isdisjoint(CLEARING_WORDS) or not words.isdisjoint(THROWING_WORDS)):
            return  # rubbish, or the user said to throw it or where it goes: done as said
        what = spoken(obj)
        ask = ops.Ask(f"The {what} is not rubbish. Shall I throw it away?", "yesno",
                      ("yes", "no"), "throw:" + obj, ("yes", ""))
        self.settle(r, "ConfirmThrowingAway", ask, f"the {what} is not rubbish: thrown away, "
                    f"it is gone, so the user confirms it", "",
                    f"the user does not want the {what} thrown away")

    @Rule(Phase(name="request"), AS.r << Request(category=MATCH.c & P(bool), words=MATCH.said),
          salience=-15)
    def not_later(self, r, c, said):
        """'vacuum the bedroom tomorrow', 'bring me a coke in ten minutes': the robot cannot
        keep a task for later; it does it now only if the user wants it now."""
        if LATER.isdisjoint(said):
            return
        phrase = task_phrase(r, self.receiver())
        ask = ops.Ask(f"I cannot keep a task for later. Shall I {phrase} now?", "yesno",
                      ("yes", "no"), "now", ("yes", ""))
        self.settle(r, "NotLater", ask, "the command asks for the task later, and the robot "
                    "does what it is asked at once", "", "the user does not want it done now")

    @Rule(Phase(name="request"), Request(category=MATCH.c & P(lambda c: c in DOOR_TASKS),
                                         object=MATCH.obj), Guessed(need="question"),
          salience=-10)
    def door_as_asked(self, c, obj):
        """'is the kids room door closed?' where it is: yes, and nothing to do (it offered to
        close it); where it is not, the offer stands."""
        info = self.facts_in.knowledge.get(obj, NOTHING)
        if info.get("kind") != "door" or "open" not in info or bool(info["open"]) != (c == "open"):
            return
        said = f"Yes, the {spoken(obj)} is {'open' if c == 'open' else 'closed'}."
        reason = f"a question, answered: {said}"
        self.adapt(M, "DoorAsAsked", ops.Say(said), reason)
        self.adapt(M, "DoorAsAsked", ops.NothingToDo(reason), reason)

    @Rule(Phase(name="request"), AS.r << Request(), Guessed(word=MATCH.word), salience=-20)
    def confirm_guess(self, r, word):
        """An indirect request was read as a task: a guess, so the user confirms it."""
        phrase = task_phrase(r, self.receiver())
        ask = ops.Ask(f"Shall I {phrase}?", "yesno", ("yes", "no"), "confirm", ("yes", ""))
        self.settle(r, "ConfirmGuess", ask, f"'{word}' was read as a request to {phrase}: a "
                    f"guess, so the user confirms it", "", f"the user does not want me to "
                    f"{phrase}")

    # -- asking -----------------------------------------------------------------------------
    @Rule(Phase(name="result"),
          Result(action="FindLocationFromVision", status="SUCCESS", found=True,
                 container=MATCH.seen, visible=MATCH.visible),
          CaseFeatures(object=MATCH.obj, container=MATCH.wanted),
          TEST(lambda seen, wanted: bool(seen) and bool(wanted) and seen != wanted))
    def ask_about_alternative(self, seen, visible, obj, wanted):
        if self.facts_in.attempts("container"):
            return  # already asked and settled; do not ask twice about the same thing
        alternatives = [seen]
        for name in visible:  # anticipate: every other container of this object in view
            info = self.facts_in.knowledge.get(name, {})
            other = str(info.get("container", ""))
            if info.get("type") == obj and other and other not in alternatives + [wanted]:
                alternatives.append(other)
        offers = [served(obj, c) for c in alternatives]
        found = " and ".join(offers)
        if len(offers) == 1:
            text = (f"I found {found}, not {served(obj, wanted)}. "
                    f"Is {offers[0]} OK?")
            ask = ops.Ask(text, "yesno", (f"yes, {offers[0]}", REFUSE), "container",
                          (seen, ""))
        else:
            text = f"I found {found}, not {served(obj, wanted)}. Which one would you like?"
            ask = ops.Ask(text, "choice", (*offers, REFUSE), "container",
                          (*alternatives, ""))
        self.adapt(M, "AskAboutAlternative", ask,
                   f"the case wants {served(obj, wanted)} but the robot saw {found}: "
                   f"the user's preference decides")

    @Rule(Phase(name="result"),
          AS.r << Result(action="FindLocationFromVision"),
          TEST(lambda r: r["status"] == "FAILURE" or not r["found"]),
          CaseFeatures(object=MATCH.obj, location=MATCH.loc))
    def ask_where_not_seen(self, r, obj, loc):
        if self.retried(r["step"]):
            return  # the case's own recovery edge tries again first
        thing = obj.replace("_", " ")
        if self.facts_in.attempts("where"):
            reason = f"the {thing} is not where I looked, even after asking"
            self.adapt(M, "NotFoundAgain", ops.Say(
                f"Sorry, I still cannot find the {thing}, so I will stop here."), reason)
            self.adapt(M, "NotFoundAgain", ops.Stop(reason), reason)
            return
        rooms = [n for n in sorted(self.facts_in.knowledge)
                 if self.facts_in.knowledge[n].get("kind") == "room" and n != loc]
        where = f" in the {loc.replace('_', ' ')}" if loc else ""
        ask = ops.Ask(f"I cannot see the {thing}{where}. Where is it?", "choice",
                      (*[room.replace("_", " ") for room in rooms], DONT_KNOW), "where",
                      (*rooms, ""))
        self.adapt(M, "AskWhereNotSeen", ask,
                   f"the robot saw no {thing}{where}: only the user can say where it is")

    @Rule(Phase(name="result"), Result(status="FAILURE", reason="no_answer"))
    def nobody_answers(self):
        reason = "nobody answered the robot's question: stopping is the safe course"
        self.adapt(M, "NobodyAnswers", ops.Say(
            "I got no answer, so I will stop here to be safe."), reason)
        self.adapt(M, "NobodyAnswers", ops.Stop(reason), reason)

    # -- understanding -----------------------------------------------------------------------
    @Rule(Phase(name="answer"), AS.answer << Answer(), salience=50)
    def understand_answer(self, answer):
        question = Question(0, answer["question"], answer["kind"], tuple(answer["choices"]))
        got = understand(answer["text"], question)
        values = tuple(answer["values"])
        offers = [c for c in question.choices if c.lower() not in ("yes", "no")]
        value = got.value
        if got.kind == "choice" and got.value in offers and len(values) == len(offers):
            value = values[offers.index(got.value)]
            if not value:  # the refusing choice ("no, thanks", "I don't know")
                self.declare(Understood(topic=answer["topic"], kind="no", value=""))
                return
        elif got.kind == "yes":
            accepting = [v for v in values if v]
            value = accepting[0] if len(accepting) == 1 else ""
        self.declare(Understood(topic=answer["topic"], kind=got.kind, value=value))

    @Rule(Phase(name="answer"), Understood(kind="unknown"),
          AS.answer << Answer(attempts=P(lambda n: n < MAX_ASKS)))
    def ask_again(self, answer):
        n = answer["attempts"]
        choices = tuple(answer["choices"])
        hint = " or ".join(f'"{c}"' for c in choices) if choices else "in a few words"
        core = answer["original"].split(". ")[-1]
        if n == 1:
            text = f"Sorry, I did not understand. {core} Please answer {hint}."
        else:
            text = f"Sorry, I still did not understand. Please just say {hint}: {core}"
        ask = ops.Ask(text, answer["kind"], choices, answer["topic"], tuple(answer["values"]),
                      answer["fallback"])
        self.adapt(M, "AskAgain", ask,
                   f'"{answer["text"]}" was not understood: asking again '
                   f"({n + 1} of {MAX_ASKS})")

    @Rule(Phase(name="answer"), Understood(kind="unknown"),
          AS.answer << Answer(attempts=P(lambda n: n >= MAX_ASKS), fallback="stop"))
    def give_up_and_stop(self, answer):
        reason = (f"the answer was not understood {MAX_ASKS} times: "
                  f"stopping is the safe course")
        self.adapt(M, "SafeCourseStop", ops.Say(
            "Sorry, I could not understand your answer, so I will stop here to be safe."), reason)
        self.adapt(M, "SafeCourseStop", ops.Stop(reason), reason)

    @Rule(Phase(name="answer"), Understood(kind="unknown"),
          AS.answer << Answer(attempts=P(lambda n: n >= MAX_ASKS), fallback="keep"))
    def give_up_and_keep(self, answer):
        reason = (f"the answer was not understood {MAX_ASKS} times: the original plan is "
                  f"safe, so it is kept")
        self.adapt(M, "SafeCourseKeep", ops.Say(
            "Sorry, I could not understand your answer; I will go on as planned."), reason)
        self.adapt(M, "SafeCourseKeep", ops.Note("original plan kept"), reason)

    # -- confirming ----------------------------------------------------------------------------
    @Rule(Phase(name="answer"),
          Understood(topic="container", kind=P(lambda k: k in ("yes", "choice")),
                     value=MATCH.new),
          CaseFeatures(object=MATCH.obj), TEST(lambda new: bool(new)), salience=-10)
    def confirm_accepted(self, new, obj):
        where = self.facts_in.query.destination if self.facts_in.query else ""
        said = (f"Fine, I will bring {served(obj, new)} to the {spoken(where)}." if where
                else f"Fine, I will bring you {served(obj, new)}.")
        self.adapt(M, "ConfirmChoice", ops.Say(said), "the user hears what the robot will do")

    @Rule(Phase(name="answer"), Understood(topic="container", kind="no"),
          CaseFeatures(object=MATCH.obj), salience=30)
    def confirm_refused(self, obj):
        self.adapt(M, "ConfirmRefusal", ops.Say(
            f"All right, I will not bring the {obj.replace('_', ' ')}."),
            "the user hears why the robot stops")


MANY = frozenset({"two", "three", "four", "five", "six", "several", "both", "all", "every",
                  "2", "3", "4", "5", "6"})  # words that ask for more than one thing
CARRYING = frozenset({"bring", "take", "carry", "fetch", "get", "grab", "throw", "toss",
                      "chuck", "bin", "put", "place", "move", "give", "hand", "lift",
                      "pick"})  # verbs whose next word is a thing carried
# a command starting so asks about the house, not for a task ("is the door open?")
ASKING = {"is", "are", "was", "were", "has", "have", "had", "does", "did", "isn", "aren"}
HELP_QUESTIONS = {("help",), ("what", "can", "you", "do"), ("what", "do", "you", "do"),
                  ("what", "are", "you", "able", "to", "do"), ("what", "can", "i", "ask"),
                  ("what", "can", "i", "ask", "you"), ("what", "can", "you", "do", "for", "me")}
CAN_DO = ("I can bring you things or take them to someone or somewhere, put things down or "
          "away, throw things away, open and close doors, vacuum a room, show someone the way, "
          "go to a room, push or pull a box and wait for the doorbell.")
_TO_ME = {"me": "you", "my": "your", "i": "you", "myself": "yourself", "us": "you"}


def _as_said_to_me(words: str) -> str:
    """The user's words as the robot repeats them: 'bring me a coke' -> 'bring you a coke'."""
    return " ".join(_TO_ME.get(w, w) for w in words.replace("_", " ").split())
