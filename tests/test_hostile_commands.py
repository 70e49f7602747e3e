"""Hostile command text, demonstrations and ids: empty, whitespace, overlong, control
characters, non-ASCII. Bad text is one line and exit 2; odd but fair text (non-ASCII) works."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from btcbr.casebase import CaseBase, parse
from btcbr.casebase.command import MAX_COMMAND, check_command
from btcbr.casebase.teach import parse_steps
from btcbr.cli import main
from btcbr.core.errors import BtcbrError, CommandError, printable
from btcbr.trace import describe

ROOT = Path(__file__).resolve().parents[1]
GOOD_STEPS = "Move_to_location kitchen_table: InvokePathPlanner, Navigation"



def one_line(code: int, err: str, *says: str) -> str:
    assert "Traceback" not in err, err
    assert code == 2, (code, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and " — " in lines[0], err
    assert "\x1b" not in lines[0] and "\x00" not in lines[0]
    for fragment in says:
        assert fragment in lines[0], lines[0]
    return lines[0]


BAD_COMMANDS = [("", "empty"), ("   \t ", "empty"), ("coke " * 200, "characters long"),
                ("bring\x1b[2J me a coke", "control character (U+001B)"),
                ("bring me\na coke", "spans several lines"),
                ("bring me\x00 a coke", "control character (U+0000)")]


@pytest.mark.parametrize("text, says", BAD_COMMANDS)
def test_bad_command_text_is_refused_everywhere(fresh, capsys, text, says):
    for args in (("cases", "search", text), ("cases", "teach", text, GOOD_STEPS)):
        one_line(main([*args, "--db", str(fresh)]), capsys.readouterr().err, says)
    with CaseBase.open(fresh) as cb:
        assert len(cb) == 17  # nothing taught


def test_bad_command_text_fails_run_before_the_house_is_built(fresh):
    """In a subprocess, as a user meets it; the check comes before PyBullet starts."""
    for text, says in BAD_COMMANDS[:4:2] + BAD_COMMANDS[3:4]:  # argv cannot hold a NUL
        done = subprocess.run([sys.executable, "-m", "btcbr.cli", "run", text, "--db", str(fresh)],
                              capture_output=True, text=True, timeout=60, cwd=ROOT)
        one_line(done.returncode, done.stderr, says)
        assert done.stdout == ""


def test_check_command_passes_fair_text():
    for text in ("Bring me a coke", "bring\u00a0me a cup", "gieß die Blumen ☕",
                 "x" * MAX_COMMAND, "bring me\ta coke\n", " bring me a coke\r\n"):
        assert check_command(text) == text


def test_the_manager_refuses_bad_text_too():
    from btcbr.dialogue import Channel
    from btcbr.manager import Manager

    manager = Manager(casebase=None, robot=None, profiles={})  # never reached
    with pytest.raises(CommandError, match="empty"):
        manager.start("  ", user="young-adult", dialogue=Channel([]))


def test_non_ascii_words_stay_whole():
    """'cöke' was split into 'c' and 'ke'; now it is one word the user can recognise."""
    assert parse("bring me a cöke").unknown == ("cöke",)
    assert parse("gieß die Blumen").unknown == ("gieß", "die", "blumen")


def test_teach_a_non_ascii_command_and_find_it_again(fresh):
    with CaseBase.open(fresh) as cb:
        case = cb.teach("gieß die Blumen", GOOD_STEPS)
        assert case.id == "giess-die-taught" and case.category == "gieß"
        assert cb.retrieve(parse("gieß die Blumen"), k=1)[0].case.id == case.id


@pytest.mark.parametrize("steps, says", [
    ("Fly_away kitchen: Navigation", "line 1: 'Fly_away' is not a sub-task"),
    ("move_to_locaton kitchen: Navigation", "did you mean 'Move_to_location'"),
    ("Move_to_location kitchen: Teleport", "'Teleport' is not an atomic action"),
    ("Wait: Wait=2\nWait: Wait=forever", "line 2: Wait: VALUE 'forever' is not a number"),
    ("Wait: Wait=2: 3", "VALUE '2: 3'"),
    ("Move_to_location kit\x1bchen: Navigation", "line 1 holds a control character"),
    ("Wait: Wait=2\x07", "control character (U+0007)"),
    ("\n\n  \n", "no sub-tasks"),
    (";;;;", "no sub-tasks"),
    (":", "is not 'Sub_task [target] [object]'"),
    ("Move_to_location kitchen:", "has no actions"),
    ("Move_to_location kitchen: ,,,", "has no actions"),
    ("Move_to_location kitchen: =5", "'' is not an atomic action"),
    ("Move_to_location kitchen", "has no ':'"),
    ("Wait: Wait=1\n" * 101, "has 101 sub-tasks (at most 100)"),
])
def test_bad_demonstrations_name_their_line(steps, says):
    with pytest.raises(CommandError) as error:
        parse_steps(steps)
    assert says in str(error.value) and "\n" not in str(error.value)


def test_bad_demonstration_on_the_command_line_stores_nothing(fresh, capsys, tmp_path):
    steps = tmp_path / "steps.txt"
    steps.write_text("Move_to_location kitchen: InvokePathPlanner, Navigation\nWait: Wait=soon\n")
    one_line(main(["cases", "teach", "patrol the kitchen", f"@{steps}", "--db", str(fresh)]),
             capsys.readouterr().err, "line 2", "Wait")
    one_line(main(["cases", "teach", "patrol the kitchen", "@/nonexistent/steps.txt",
                   "--db", str(fresh)]), capsys.readouterr().err,
             "/nonexistent/steps.txt: cannot read the demonstration (No such file")
    one_line(main(["cases", "teach", "patrol the kitchen", "@", "--db", str(fresh)]),
             capsys.readouterr().err, "'@' names no file")
    steps.write_bytes(b"Wait: Wait=\xff")
    one_line(main(["cases", "teach", "patrol the kitchen", f"@{steps}", "--db", str(fresh)]),
             capsys.readouterr().err, "not UTF-8 text")
    with CaseBase.open(fresh) as cb:
        assert len(cb) == 17


def test_a_too_long_target_is_a_demonstration_error_not_a_line_of_xml(fresh):
    with CaseBase.open(fresh) as cb, pytest.raises(CommandError) as error:
        cb.teach("patrol the porch", "Move_to_location " + "k" * 300 + ": Navigation")
    message = str(error.value)
    assert message.startswith("the demonstration does not make a valid case")
    assert ":2" not in message


@pytest.mark.parametrize("case_id", ["", " ", "a/b", "../x", "x" * 101, "Ünï", "-x", "a\x07"])
def test_bad_case_ids_for_teach(fresh, capsys, case_id):
    one_line(main(["cases", "teach", "patrol the porch", "Wait: Wait=3", f"--id={case_id}",
                   "--db", str(fresh)]), capsys.readouterr().err, "is not a case id")


def test_a_command_without_words_names_no_task(fresh, capsys):
    one_line(main(["cases", "teach", "42 99 !!", "Wait: Wait=3", "--db", str(fresh)]),
             capsys.readouterr().err, "names no task")


def test_control_characters_never_reach_the_terminal():
    error = BtcbrError("no case '\x1b[2J\x00é☕\x9b'", "x", path="f.xml", line=3)
    assert str(error) == "f.xml:3: no case '\\x1b[2J\\x00é☕\\x9b' — x"
    assert printable("tab\tok") == "tab\tok"
    line = describe({"t": 0, "kind": "answer", "text": "yes\x1b[31m red\nsecond"})
    assert "\x1b" not in line and "\\x1b[31m" in line and "\n" not in line


@pytest.mark.parametrize("mark", ["\u202e", "\u202d", "\u2066", "\u2067", "\u2068", "\u2069",
                                  "\u200f", "\u061c"])
def test_bidirectional_overrides_are_escaped_in_the_log(mark):
    """A 'Trojan Source' command would print visually reordered: its marks are shown escaped."""
    line = describe({"t": 0, "kind": "command", "text": f"bring me a {mark}ekoc", "user": "u"})
    assert mark not in line and f"\\u{ord(mark):04x}ekoc" in line
    assert printable("café ☕ Ünï") == "café ☕ Ünï"  # ordinary non-ASCII text is left alone


def test_teaching_the_same_task_twice_says_it_was_not_stored(fresh, capsys):
    args = ["cases", "teach", "patrol the kitchen", GOOD_STEPS, "--db", str(fresh)]
    assert main(args) == 0
    assert capsys.readouterr().out.startswith("taught patrol-taught:")
    assert main(args) == 0
    assert capsys.readouterr().out.startswith("not stored: the case base already has this task "
                                              "as patrol-taught (its usage count is now 1)")


def test_teach_with_an_id_already_taken(fresh, capsys):
    one_line(main(["cases", "teach", "water the plants", GOOD_STEPS, "--id", "bring-book",
                   "--db", str(fresh)]), capsys.readouterr().err, "already in the case base")
    with CaseBase.open(fresh) as cb:
        assert len(cb) == 17 and cb.get("bring-book").metadata.source == "hand-made"


def test_an_empty_path_is_not_printed_as_a_place():
    assert str(CommandError("what", "todo", path="")) == "what — todo"
