"""Interaction Model (Table 3): when to ask the user, what, and which answers to expect.

It asks when perception contradicts the case (a can where the case says a glass; nothing seen
at all), anticipates the answers from what was seen (the choices), understands the answer
leniently, asks again (rephrased) at most twice, and then takes the safe course and says so.
"""

from __future__ import annotations

from experta import AS, MATCH, TEST, P, Rule

from btcbr.cognition import ops
from btcbr.cognition.facts import Answer, CaseFeatures, Phase, Result, Understood
from btcbr.cognition.rulebase import MAX_ASKS, RuleBase, served
from btcbr.cognition.understand import understand
from btcbr.dialogue import Question

M = "interaction"
REFUSE = "no, thanks"
DONT_KNOW = "I don't know"


class InteractionModel(RuleBase):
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
          AS.r << Result(action="FindLocationFromVision", value="far"),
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
        self.adapt(M, "ConfirmChoice", ops.Say(f"Fine, I will bring you {served(obj, new)}."),
                   "the user hears what the robot will do")

    @Rule(Phase(name="answer"), Understood(topic="container", kind="no"),
          CaseFeatures(object=MATCH.obj), salience=30)
    def confirm_refused(self, obj):
        self.adapt(M, "ConfirmRefusal", ops.Say(
            f"All right, I will not bring the {obj.replace('_', ' ')}."),
            "the user hears why the robot stops")
