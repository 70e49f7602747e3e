"""The four cognitive models (Task, Interaction, Needs, User) as experta rule sets.

    engine = CognitiveEngine()                                  # build once
    case, records = engine.plan(case, query, facts)             # before compile
    records = engine.on_result(case, action_result, facts)      # a leaf finished
    records = engine.on_answer(case, question, text, facts)     # the user answered
    facts = facts.after_result(action_result) / facts.after_ask(ask_op, question)

Each record is an `Adaptation(model, rule, change, reason)`; `change` is an operator of `ops`
(case changes go through `ops.apply`; SetLimit/Ask/Say/Stop/Note are for the manager; a
`SetLimit` value of None lifts the limit). `load_profiles()` reads `btcbr/cases/users.toml`;
`understand(text, question)` is the lenient answer reader the interaction model uses.
"""

import collections
import collections.abc

# experta 1.9.4 pins frozendict==1.2, which uses `collections.Mapping` (removed in Python 3.10).
# pip cannot override that pin, so put the alias back before experta is first imported.
vars(collections).setdefault("Mapping", collections.abc.Mapping)

import experta  # noqa: E402,F401  (imported here so the shim above always runs first)

from btcbr.cognition import ops  # noqa: E402
from btcbr.cognition.engine import CognitiveEngine  # noqa: E402
from btcbr.cognition.facts import AskedQuestion, Facts  # noqa: E402
from btcbr.cognition.profiles import Profiles, load_profiles  # noqa: E402
from btcbr.cognition.rulebase import Adaptation  # noqa: E402
from btcbr.cognition.understand import Understood, understand  # noqa: E402

__all__ = ["Adaptation", "AskedQuestion", "CognitiveEngine", "Facts", "Profiles", "Understood",
           "load_profiles", "ops", "understand"]
