"""User Model (Table 3): adaptive behaviour for the individual user, from the profile.

The handover manner (Fig. 7 steps 18–19: polite for the elderly or on request, else normal),
and the preferred drink and container when the command leaves them open. A preference only fills
a gap: it never overrides what the user said, and the young adult's profile states no container,
so Fig. 7's can-or-glass question still comes up.
"""

from __future__ import annotations

from experta import AS, MATCH, NOT, TEST, P, Rule

from btcbr.casebase.command import names_a_thing_at_hand
from btcbr.cognition import ops
from btcbr.cognition.facts import (
    CaseFeatures,
    Changed,
    Phase,
    Profile,
    Request,
    Result,
    StepFact,
    Tie,
    Wanted,
)
from btcbr.cognition.rulebase import POLITE_AGE, SPILLABLE, RuleBase, article, served, spoken

M = "user"
OPEN_DRINK_WORDS = ("", "drink", "something", "beverage")


def receiver_manner(receiver: str, profile: dict) -> tuple[str, str]:
    """(manner, reason) of a handover to `receiver`: by the user's profile when it is the user
    (or nobody named), else polite: the profile is the user's, not theirs."""
    if receiver in ("", "user"):
        return manner_for(profile)
    return "politely", f"{receiver.replace('_', ' ')} is not the user, whose profile I know: " \
        "a polite handover"


def manner_for(profile: dict) -> tuple[str, str]:
    """(manner, reason) for a profile: the stated preference, else by age."""
    age = profile.get("age")
    if not isinstance(age, int) or age < 0:
        age = None
    stated = profile.get("handover", "")
    if stated == "politely":
        if isinstance(age, int) and age >= POLITE_AGE:
            return "politely", f"the user is {age} years old: polite manner"
        return "politely", "the user's profile asks for a polite handover"
    if stated == "normally":
        return "normally", "the user's profile asks for a normal handover"
    if isinstance(age, int) and age >= POLITE_AGE:
        return "politely", f"the user is {age} years old: polite manner"
    if isinstance(age, int):
        return "normally", f"the user is {age} years old: polite manner not required"
    return "normally", "the user's age is not known: normal manner"


class UserModel(RuleBase):
    # -- before retrieval: what the command leaves open, from the profile -----------------------
    @Rule(Phase(name="request"), AS.r << Request(category="bring", object="drink"),
          Profile(preferred_drink=MATCH.drink), TEST(lambda drink: bool(drink)), salience=50)
    def preferred_drink_request(self, r, drink):
        if self.facts_in.knowledge and not self.things_of(drink):
            return  # not in this house: the interaction model asks which drink (`which_drink`)
        self.adapt(M, "PreferredDrink", ops.SetQuery("object", drink),
                   f"the command names no drink: the user's favourite is {drink}")
        self.modify(r, object=drink)

    @Rule(Phase(name="request"), Tie(feature="object", values=MATCH.values),
          Profile(preferred_drink=MATCH.drink), Request(words=MATCH.words),
          TEST(lambda drink, values, words: drink in values and not names_a_thing_at_hand(words)),
          salience=40)
    def preferred_drink_breaks_tie(self, values, drink, words):
        self.adapt(M, "PreferredDrink", ops.SetQuery("object", drink),
                   f"equally near cases serve {', '.join(values)}: the user's favourite is "
                   f"{drink}")

    @Rule(Phase(name="request"), Tie(feature="container", values=MATCH.values),
          Profile(preferred_container=MATCH.pref), TEST(lambda pref, values: pref in values),
          Request(object=MATCH.obj), salience=40)
    def preferred_container_breaks_tie(self, values, pref, obj):
        held = self.containers_of(obj) if obj and self.facts_in.knowledge else set()
        if held and pref not in held:
            return  # the keys come in no glass: the house's own decides (they were asked for
            # "in a glass", and handed over, the goal did not hold)
        self.adapt(M, "PreferredContainer", ops.SetQuery("container", pref),
                   f"equally near cases serve it in {' or '.join(values)}: the user prefers "
                   f"{article(pref)}")

    @Rule(Phase(name="result"),
          Result(action="ConsultUserProfile", status="SUCCESS", order=MATCH.at),
          AS.p << Profile())
    def handover_manner(self, at, p):
        assert self.case is not None
        steps = [(i, st, a) for i, (st, a) in enumerate(self.case.steps())
                 if a.name == "HandOver" and i > at and a.id not in self.facts_in.done]
        if not steps:
            return
        _, st, step = steps[0]
        manner, reason = receiver_manner(st.target, dict(p))
        self.adapt(M, "HandoverManner", ops.SetParameter(step.id, manner, "HandOver"), reason)

    @Rule(Phase(name="plan"), CaseFeatures(), salience=-100)
    def the_user_by_name(self):
        """The case's "user" is the house's name for the one who commands ('alex'): the robot
        goes to and hands over to that person. Last, after every rule that names the user."""
        if any(r.rule == "TheUserByName" for r in self.records):
            return  # (once: after every other rule, whichever case fact it last met)
        plan = self.adapted()  # (a rule may have added a hand-over to the user)
        named = {n for st in plan.subtasks for n in (st.target, st.object)}
        if "user" not in named | {plan.context.user}:
            return
        me = self.facts_in.knowledge.get("user", {}).get("alias_of")
        if me:
            reason = f"the user is {me} in this house"
            self.adapt(M, "TheUserByName", ops.RetargetObject("user", me), reason)
            if plan.context.user == "user":
                self.adapt(M, "TheUserByName", ops.SetFeature("user", me), reason)
        elif self.facts_in.knowledge and "user" not in self.facts_in.knowledge and any(
                "user" in (st.target, st.object) for st in plan.subtasks
                if st.name != "Get_command"):  # (hearing the command needs no place)
            reason = "the task goes to the user, and none of the people here is known as them"
            self.adapt(M, "TheUserByName", ops.Say(
                "Sorry, I do not know which of the people in this house you are."), reason)
            self.adapt(M, "TheUserByName", ops.Stop(reason), reason)

    @Rule(Phase(name="plan"), StepFact(name="HandOver", value="", id=MATCH.step),
          NOT(StepFact(name="ConsultUserProfile")), AS.p << Profile())
    def handover_manner_unconsulted(self, step, p):
        assert self.case is not None
        target = next((st.target for st, a in self.case.steps() if a.id == step), "user")
        manner, reason = receiver_manner(target, dict(p))
        self.adapt(M, "HandoverManner", ops.SetParameter(step, manner, "HandOver"), reason)

    @Rule(Phase(name="plan"), AS.w << Wanted(category="bring",
                                             object=P(lambda o: o in OPEN_DRINK_WORDS)),
          Profile(preferred_drink=MATCH.drink), TEST(lambda drink: bool(drink)), salience=50)
    def preferred_drink(self, w, drink):
        known = any(n == drink or i.get("type") == drink
                    for n, i in self.facts_in.knowledge.items())
        self.adapt(M, "PreferredDrink", ops.Note(f"the drink is {drink}"),
                   f"the command names no drink: the user's favourite is {drink}")
        self.modify(w, object=drink, known=known if self.facts_in.knowledge else None)

    @Rule(Phase(name="plan"), Wanted(container=""),
          AS.case << CaseFeatures(container=MATCH.c, object=MATCH.obj, object_state=MATCH.s),
          Profile(preferred_container=MATCH.pref), NOT(Changed(name="container")),
          TEST(lambda c, s, pref: bool(c) and bool(pref) and s in SPILLABLE), salience=15)
    def preferred_container(self, case, c, obj, s, pref):
        if pref == c:
            self.adapt(M, "PreferredContainer", ops.Note(f"{c} kept"),
                       f"the user prefers {served(obj, pref)}, as the case does")
            return
        held = self.containers_of(obj)
        if held and pref not in held:  # the house's tea is in a cup: wanting it in a glass
            # asked a needless question, and the tea in the user's hand was not "already" theirs
            self.adapt(M, "PreferredContainer", ops.Note(f"{c} kept"),
                       f"the user prefers {served(obj, pref)}, but this house has "
                       f"{' or '.join(served(obj, h) if h else spoken(obj) for h in sorted(held))}"
                       f" only")
            return
        self.adapt(M, "PreferredContainer", ops.SetFeature("container", pref),
                   f"the command names no container: the user prefers {served(obj, pref)}")
        self.declare(Changed(name="container", old=c, new=pref))
        self.modify(case, container=pref, shape=self.shape_of(obj, pref) or case["shape"])
