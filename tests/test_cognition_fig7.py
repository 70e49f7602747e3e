"""Fig. 7 through the cognitive engine: the records for the young adult and the elder, the
re-ask and the safe course, and an engine reused across many calls."""

from __future__ import annotations

from dataclasses import replace

from test_cognition_support import SEEN_CAN, facts, fig2_case, result

from btcbr.cognition import Adaptation, CognitiveEngine, Facts, ops
from btcbr.dialogue import Question
from btcbr.rtdl.model import Case

ENGINE = CognitiveEngine()


def brief(records: list[Adaptation]) -> list[tuple[str, str, str]]:
    return [(r.model, r.rule, str(r.change)) for r in records]


def ask_of(records: list[Adaptation]) -> ops.Ask:
    asks = [r.change for r in records if isinstance(r.change, ops.Ask)]
    assert len(asks) == 1, records
    return asks[0]


def post(f: Facts, ask: ops.Ask, qid: int) -> tuple[Facts, Question]:
    question = Question(qid, ask.text, ask.kind, ask.choices)
    return f.after_ask(ask, question), question


def apply(case: Case, records: list[Adaptation]) -> Case:
    return ops.apply_all(case, [r.change for r in records])


def run_fig7(user: str, answer: str = "A can of coke is also OK", destination: str = ""):
    """Steps 2–19 of Fig. 7 as the manager would drive the engine; every record, by step."""
    f = facts(user)
    if destination:  # "bring the coke to the kitchen"
        f = replace(f, query=replace(f.query, destination=destination))
    log: dict[str, list[Adaptation]] = {}
    case, log["plan"] = ENGINE.plan(fig2_case(), f.query, f)
    r = result(case, "2.2", **SEEN_CAN)
    log["2.2"] = ENGINE.on_result(case, r, f)
    f = f.after_result(r)
    f, question = post(f, ask_of(log["2.2"]), 1)
    log["answer"] = ENGINE.on_answer(case, question, answer, f)
    case = apply(case, log["answer"])
    for step, data in (("3.3", SEEN_CAN | {"field": "near"}), ("4.1", {"grasp": "cylinder"}),
                       ("4.2", {"capability": "grippers", "grippers": 2}), ("6.1", {})):
        r = result(case, step, **data)
        log[step] = ENGINE.on_result(case, r, f)
        case = apply(case, log[step])
        f = f.after_result(r)
    return case, log


def test_fig7_young_adult_records_step_by_step():
    case, log = run_fig7("young-adult")
    assert brief(log["plan"]) == [("needs", "SlowForOpenLiquid", "speed limit = 0.25 m/s")]
    ask = ask_of(log["2.2"])  # step 5: the interaction model asks
    assert ask.text == "I found a can of coke, not a glass of coke. Is a can of coke OK?"
    assert ask.kind == "yesno" and ask.topic == "container" and ask.values == ("can", "")
    assert log["2.2"][0].model == "interaction"
    # step 7: ambiguity resolved by the task model, the needs model lifts the slow limit
    assert brief(log["answer"]) == [
        ("task", "AcceptAlternative", "case container = can"),
        ("task", "GraspForContainer", "note: GraspCylinder stays"),
        ("needs", "NormalSpeedClosed", "speed limit lifted"),
        ("interaction", "ConfirmChoice", 'say "Fine, I will bring you a can of coke."'),
    ]
    assert "ambiguity resolved" in log["answer"][0].reason
    assert log["3.3"] == []  # near field sees the can the case now expects: nothing to ask
    assert brief(log["4.1"]) == [("task", "SetGraspType", "PreshapeGripper 4.4 grasp = cylinder")]
    assert brief(log["4.2"]) == [
        ("needs", "GrippersSuffice", "note: two grippers available: two-finger cylinder grasp")]
    assert brief(log["6.1"]) == [("user", "HandoverManner", "HandOver 6.2 manner = normally")]
    assert log["6.1"][0].reason == "the user is 20 years old: polite manner not required"
    assert case.container == "can"
    steps = {a.id: a for _, a in case.steps()}
    assert steps["4.4"].value == "cylinder" and steps["4.5"].name == "GraspCylinder"
    assert steps["6.2"].value == "normally"


def test_fig7_elder_hands_over_politely():
    case, log = run_fig7("elder")
    assert ("user", "PreferredContainer", "note: glass kept") in brief(log["plan"])
    assert ask_of(log["2.2"]).text.startswith("I found a can of coke, not a glass of coke.")
    assert brief(log["6.1"]) == [("user", "HandoverManner", "HandOver 6.2 manner = politely")]
    assert log["6.1"][0].reason == "the user is 78 years old: polite manner"
    assert {a.id: a for _, a in case.steps()}["6.2"].value == "politely"


def test_refusal_stops_politely():
    _, log = run_fig7("young-adult", answer="no, I want a glass")
    kinds = [type(r.change) for r in log["answer"]]
    assert kinds == [ops.Say, ops.Stop]
    assert log["answer"][0].change.text == "All right, I will not bring the coke."
    assert log["answer"][1].model == "task" and log["answer"][1].rule == "RefuseAlternative"


def test_nonsense_is_asked_again_twice_then_the_safe_course():
    f = facts()
    case, _ = ENGINE.plan(fig2_case(), f.query, f)
    ask = ask_of(ENGINE.on_result(case, result(case, "2.2", **SEEN_CAN), f))
    texts = [ask.text]
    for attempt in (1, 2):
        f, q = post(f, ask, attempt)
        records = ENGINE.on_answer(case, q, "purple elephants", f)
        assert brief(records)[0][:2] == ("interaction", "AskAgain")
        ask = ask_of(records)
        assert ask.topic == "container" and ask.values == ("can", "")
        texts.append(ask.text)
    assert len(set(texts)) == 3  # each re-ask is rephrased
    assert "Is a can of coke OK?" in texts[1] and "Is a can of coke OK?" in texts[2]
    f, q = post(f, ask, 3)
    records = ENGINE.on_answer(case, q, "purple elephants", f)
    assert [type(r.change) for r in records] == [ops.Say, ops.Stop]
    assert "stop here" in records[0].change.text
    assert "not understood 3 times" in records[1].reason


def test_understood_on_the_second_try_goes_on():
    f = facts()
    case, _ = ENGINE.plan(fig2_case(), f.query, f)
    ask = ask_of(ENGINE.on_result(case, result(case, "2.2", **SEEN_CAN), f))
    f, q = post(f, ask, 1)
    ask = ask_of(ENGINE.on_answer(case, q, "hmm?", f))
    f, q = post(f, ask, 2)
    records = ENGINE.on_answer(case, q, "sure, a can is fine", f)
    assert brief(records)[0] == ("task", "AcceptAlternative", "case container = can")


def test_keep_fallback_keeps_the_plan():
    f = facts()
    case = fig2_case()
    ask = ops.Ask("Shall I hurry?", "yesno", ("yes", "no"), "hurry", fallback="keep")
    for attempt in (1, 2, 3):
        f, q = post(f, ask, attempt)
    records = ENGINE.on_answer(case, q, "zzz", f)
    assert [type(r.change) for r in records] == [ops.Say, ops.Note]
    assert records[1].rule == "SafeCourseKeep"


def test_engine_reused_across_many_calls_gives_identical_results():
    first = run_fig7("young-adult")
    other = run_fig7("elder")
    for _ in range(5):
        again = run_fig7("young-adult")
        assert again == first
    assert run_fig7("elder") == other
    fresh = CognitiveEngine()
    f = facts()
    assert fresh.plan(fig2_case(), f.query, f) == ENGINE.plan(fig2_case(), f.query, f)


def test_every_record_reads_well():
    _, log = run_fig7("young-adult")
    for records in log.values():
        for r in records:
            assert r.model in ("task", "interaction", "needs", "user")
            assert r.rule and r.rule[0].isupper()
            assert r.reason and "\n" not in r.reason and not r.reason.endswith(".")
            assert str(r.change) and "(" not in str(r.change).split(" ")[0]
            assert set(r.as_dict()) == {"model", "rule", "change", "reason"}


def test_records_do_not_depend_on_the_hash_seed():
    """experta keeps facts and activations in dicts and sets: the order rules fire in (and so
    the records) must not change with Python's string hashing."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    code = ("import sys; sys.path.insert(0, 'tests')\n"
            "from test_cognition_fig7 import run_fig7\n"
            "for u in ('young-adult', 'elder'):\n"
            "    case, log = run_fig7(u)\n"
            "    print(case)\n"
            "    print({k: [str(r) for r in v] for k, v in log.items()})\n")
    root = Path(__file__).resolve().parent.parent
    outs = {subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True,
                           text=True, check=True,
                           env={**os.environ, "PYTHONHASHSEED": seed}).stdout
            for seed in ("1", "2", "77")}
    assert len(outs) == 1 and "HandOver 6.2 manner = politely" in outs.pop()


def test_the_confirmation_says_where_the_coke_goes_when_the_command_does():
    case, log = run_fig7("young-adult", destination="bedroom")
    assert ("interaction", "ConfirmChoice",
            'say "Fine, I will bring a can of coke to the bedroom."') in brief(log["answer"])
    assert [st.name for st in case.subtasks][-1] == "Place_object"
