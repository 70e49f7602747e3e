"""Interaction leaves: the Dialogue channel, the question syntax, commands and the profile."""

from __future__ import annotations

import py_trees
import pytest
from fakes.rig import Rig
from fakes.robot import FakeRobot
from py_trees.common import Status

from btcbr.dialogue import Channel
from btcbr.nodes import blackboard as keys
from btcbr.nodes.interaction import COMMAND_QUESTION, parse_question, yes_no

pytestmark = pytest.mark.usefixtures("clean_blackboard")

BB = py_trees.blackboard.Blackboard


def rig_with(*answers: str, live: bool = False, **robot) -> Rig:
    return Rig(FakeRobot(**robot), Channel(answers, live=live))


@pytest.mark.parametrize("value, text, choices", [
    ("Which drink? [coke|tea|water]", "Which drink?", ("coke", "tea", "water")),
    ("Which drink?[ coke | tea ]", "Which drink?", ("coke", "tea")),
    ("Is [this] odd? ok", "Is [this] odd? ok", ()),
    ("Pick one [a||b|]", "Pick one", ("a", "b")),
    ("Plain question?", "Plain question?", ()),
])
def test_question_syntax(value, text, choices):
    assert parse_question(value) == (text, choices)


@pytest.mark.parametrize("answer, meaning", [("Yes, please", True), ("no thanks", False),
                                             ("OK", True), ("maybe", None), ("", None)])
def test_yes_no(answer, meaning):
    assert yes_no(answer) is meaning


def test_ask_user_posts_choices_and_writes_the_answer():
    rig = rig_with(live=True)
    leaf = rig.leaf("AskUser", "Which drink? [coke|tea]", step_id="2.3")
    assert rig.tick(leaf) is Status.RUNNING
    question = rig.dialogue.pending
    assert (question.text, question.kind, question.choices) == ("Which drink?", "choice",
                                                               ("coke", "tea"))
    assert rig.tick(leaf) is Status.RUNNING
    rig.dialogue.post("tea")
    assert rig.tick(leaf) is Status.SUCCESS
    answer = BB.get(keys.ANSWER)
    assert answer["text"] == "tea" and answer["question"] == "Which drink?"
    assert rig.last().result["question_id"] == question.id
    assert rig.last().result["answer"] == "tea"


def test_ask_user_fails_when_nobody_will_answer():
    rig = rig_with()  # scripted, nothing left: exhausted
    assert rig.run(rig.leaf("AskUser", "Anyone?")) is Status.FAILURE
    assert rig.last().reason == "no_answer"
    assert not BB.exists(keys.ANSWER)


def test_ask_user_without_question_or_channel_fails():
    rig = rig_with("x")
    assert rig.run(rig.leaf("AskUser", "")) is Status.FAILURE
    assert rig.last().reason == "bad_parameter"
    rig = Rig(FakeRobot())
    rig.dialogue = None
    leaf = rig.leaf("AskUser", "Hello?")
    assert rig.run(leaf) is Status.FAILURE and rig.last().reason == "no_dialogue"


def test_confirmation_is_a_yes_no_question():
    rig = rig_with("yes, go ahead")
    assert rig.run(rig.leaf("GetConfirmationFromUser", "Is a can of {object} OK?",
                            object="coke")) is Status.SUCCESS
    question = rig.dialogue.log[0]
    assert question.text == "Is a can of coke OK?"
    assert BB.get(keys.ANSWER)["yes"] is True
    assert BB.get(keys.ANSWER)["choices"] == ["yes", "no"]


def test_demonstration_question_kind():
    rig = rig_with(live=True)
    leaf = rig.leaf("GetDemonstrationFromUser", "Show me how to water the plants")
    assert rig.tick(leaf) is Status.RUNNING
    assert rig.dialogue.pending.kind == "demonstration"


def test_command_from_the_blackboard_asks_nothing():
    rig = rig_with()
    BB.set(keys.COMMAND, "bring me a coke")
    assert rig.run(rig.leaf("GetVoiceCommandFromUser")) is Status.SUCCESS
    assert rig.last().result["command"] == "bring me a coke"
    assert rig.dialogue.log == []


@pytest.mark.parametrize("action", ["GetVoiceCommandFromUser", "GetTextCommandFromUser"])
def test_without_a_command_the_robot_asks_for_one(action):
    rig = rig_with("tidy up the kitchen")
    assert rig.run(rig.leaf(action)) is Status.SUCCESS
    assert rig.dialogue.log[0].text == COMMAND_QUESTION
    assert BB.get(keys.COMMAND) == "tidy up the kitchen"
    BB.unset(keys.COMMAND)
    rig = rig_with()
    assert rig.run(rig.leaf(action)) is Status.FAILURE
    assert rig.last().reason == "no_answer"


@pytest.mark.parametrize("action", ["PromptToUserVoice", "PromptToUserText"])
def test_prompts_say_their_text(action):
    rig = rig_with()
    assert rig.run(rig.leaf(action, "Here is the {target}", target="kitchen")) is Status.SUCCESS
    assert [(u.speaker, u.text) for u in rig.dialogue.log] == [("robot", "Here is the kitchen")]
    assert rig.run(rig.leaf(action, "")) is Status.FAILURE
    assert rig.last().reason == "bad_parameter"


def test_greet_person_says_hello_to_a_person_only():
    rig = rig_with()
    assert rig.run(rig.leaf("GreetPerson", "guest")) is Status.SUCCESS
    assert rig.dialogue.log[-1].text == "Hello, guest!"
    assert rig.run(rig.leaf("GreetPerson", target="user")) is Status.SUCCESS
    assert rig.dialogue.log[-1].text == "Hello, user!"
    assert rig.run(rig.leaf("GreetPerson", "sofa")) is Status.FAILURE
    assert rig.last().reason == "unknown_target"
    assert len(rig.dialogue.log) == 2


def test_consult_user_profile_reports_it_and_passes_on_the_manner():
    rig = rig_with()
    BB.set(keys.USER_PROFILE, {"id": "user", "age": 82, "manner": "politely"})
    assert rig.run(rig.leaf("ConsultUserProfile", "user")) is Status.SUCCESS
    assert rig.last().result["profile"]["age"] == 82
    assert BB.get(keys.MANNER) == "politely"


def test_greeting_the_user_uses_the_profile_name():
    rig = rig_with()
    BB.set(keys.USER_PROFILE, {"id": "elder", "name": "Margaret"})
    assert rig.run(rig.leaf("GreetPerson", "user")) is Status.SUCCESS
    assert rig.dialogue.log[-1].text == "Hello, Margaret!"
    assert rig.run(rig.leaf("GreetPerson", "guest")) is Status.SUCCESS
    assert rig.dialogue.log[-1].text == "Hello, guest!"


def test_consult_user_profile_takes_the_handover_preference():
    rig = rig_with()
    BB.set(keys.USER_PROFILE, {"id": "elder", "age": 78, "handover": "politely"})
    assert rig.run(rig.leaf("ConsultUserProfile", "user")) is Status.SUCCESS
    assert BB.get(keys.MANNER) == "politely"


def test_consult_user_profile_keeps_a_manner_already_decided():
    rig = rig_with()
    BB.set(keys.USER_PROFILE, {"id": "user", "manner": "politely"})
    BB.set(keys.MANNER, "normally")
    assert rig.run(rig.leaf("ConsultUserProfile", "user")) is Status.SUCCESS
    assert BB.get(keys.MANNER) == "normally" and rig.last().result["manner"] == "normally"


def test_consult_user_profile_without_profile_fails():
    rig = rig_with()
    assert rig.run(rig.leaf("ConsultUserProfile", "user")) is Status.FAILURE
    assert rig.last().reason == "no_profile"


def test_detect_sound_hears_what_is_there():
    rig = rig_with(sounds={"doorbell": "hallway"})
    assert rig.run(rig.leaf("DetectSound", "any")) is Status.SUCCESS
    assert rig.last().result["event"] == "doorbell"
    assert rig.last().result["direction"] == "hallway"
    assert rig.run(rig.leaf("DetectSound", "knock")) is Status.FAILURE
    assert rig.last().reason == "not_heard"
