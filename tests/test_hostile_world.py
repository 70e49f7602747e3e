"""Hostile --world, --users, --faults and --seed: every mistake is one line naming the file and
line where the text shows it, and what to do; none is a traceback, none builds a house."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from btcbr.cognition import load_profiles
from btcbr.core.errors import BtcbrError, CommandError, WorldError
from btcbr.sim import parse_faults
from btcbr.sim.world import WORLDS_DIR, load_world

ROOT = Path(__file__).resolve().parents[1]
ROOM = "[[room]]\nname = 'a'\nrect = [0, 0, 4, 4]\n"
TWO = ROOM + "[[room]]\nname = 'b'\nrect = [4, 0, 8, 4]\n"
START = "[robot]\nstart = [1, 1, 0]\n"

WORLDS = [  # (text, what the message says, its line or None)
    ("", "no rooms", None),
    ("  \n\n", "no rooms", None),
    ("not = toml = at all", "not valid TOML", 1),
    (ROOM + "[[room]]\nname = 'b'\nrect = [2, 2, 6, 6]\n" + START, "'b' overlaps room 'a'", 6),
    (ROOM + "[[room]]\nname = 'b'\nrect = [1, 1, 2, 2]\n" + START, "overlaps", 6),
    (ROOM + START + "[[door]]\nname = 'd'\nat = [2, 0]\n", "outer wall of 'a'", 8),
    (ROOM + "[[room]]\nname = 'b'\nrect = [6, 0, 8, 4]\n" + START
     + "[[door]]\nname = 'd'\nat = [4, 2]\n", "joins no other room", 11),
    (TWO + START + "[[door]]\nname = 'd'\nat = [4, 2]\nwidth = 9\n", "does not fit", 12),
    (TWO + START + "[[opening]]\nat = [8, 2]\n", "outer wall of 'b'", 10),
    (ROOM + START + "[[object]]\nname = 'o'\nsize = [0.1, 0.1, 0.1]\nat = [1, 1]\n"
     "on = 'table'\n", "on = 'table' is not a piece of furniture", 10),
    (ROOM + START + "[[furniture]]\nname = 'table'\ncenter = [1, 1]\nsize = [1, 1, 1]\n"
     "[[object]]\nname = 'o'\nsize = [0.1, 0.1, 0.1]\nat = [1, 1]\non = 'tabel'\n",
     "did you mean 'table'", 14),
    (ROOM + "[robot]\nstart = [9, 9, 0]\n", "outside every room", 5),
    (ROOM + "[robot]\nstart = 't'\n[[furniture]]\nname = 't'\ncenter = [1, 1]\n"
     "size = [1, 1, 1]\n", "inside 't'", 5),
    (ROOM, "[robot] has no 'start'", None),
    (ROOM + "[robot]\nstart = [1, 1]\n", "not 3 numbers", 5),
    (ROOM + "[robot]\nstart = 'a'\nyaw = 'north'\n", "'yaw' is 'north', not a number", 6),
    (ROOM + START + "battery = 1.5\n", "above 1.0", 6),
    ("[[room]]\nname = 'a'\nrect = [0, 0, nan, 4]\n" + START, "not 4 numbers", 3),
    ("[[room]]\nname = 'a'\nrect = [0, 0, inf, 4]\n" + START, "not 4 numbers", 3),
    ("[[room]]\nname = 'a'\nrect = [0, 0, 4e6, 4]\n" + START, "larger than 200 m", 3),
    ("[[room]]\nname = 'a'\nrect = '0 0 4 4'\n" + START, "not 4 numbers", 3),
    ("[[room]]\nname = 5\nrect = [0, 0, 4, 4]\n" + START, "'name' is 5, not text", 2),
    ("room = 'kitchen'\n", "must be an array of tables", 1),
    (ROOM + START + "[[furniture]]\nname = 't'\ncentre = [1, 1]\nsize = [1, 1, 1]\n",
     "unknown key 'centre' — did you mean 'center'?", 8),
    (TWO + START + "[[door]]\nname = 'd'\nat = [4, 2]\nopne = false\n", "unknown key 'opne'", 12),
    (ROOM + START + "[[rooms]]\nname = 'x'\n", "unknown key 'rooms'", 6),
    (TWO + START + "[[door]]\nname = 'd'\nat = [4, 2]\nswing_into = ['a']\n", "not text", 12),
    (ROOM + START + "[[sound]]\nkind = 'knock'\ntime = nan\n", "'time' is nan", 8),
    (ROOM + START + "[[sound]]\nkind = 'knock'\ntime = 1\nsource = 'nowhere'\n",
     "not a name in this world", 9),
    (ROOM + START + "[[forbidden]]\nname = 'f'\nrect = [3, 3, 1, 1]\n", "is empty", 8),
    ("[[room]]\nname = 'küche'\nrect = [0, 0, 4, 4]\n" + START, "lower_snake_case", 2),
]


@pytest.mark.parametrize("text, says, line", WORLDS)
def test_bad_world_files(tmp_path, text, says, line):
    path = tmp_path / "house.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(WorldError) as error:
        load_world(path)
    message = str(error.value)
    where = f"{path}:{line}: " if line is not None else f"{path}: "
    assert message.startswith(where) and says in message, message
    assert "\n" not in message and " — " in message


def test_the_shipped_worlds_still_load():
    assert {load_world(p).name for p in sorted(WORLDS_DIR.glob("*.toml"))} == {"home", "flat"}


def test_world_file_that_is_a_folder_or_not_utf8(tmp_path):
    with pytest.raises(WorldError, match="is a folder"):
        load_world(tmp_path)
    latin = tmp_path / "latin.toml"
    latin.write_bytes("name = 'Küche'\n".encode("latin-1"))
    with pytest.raises(WorldError, match="not UTF-8"):
        load_world(latin)


USERS = [
    ("[users.bob]\nage = '20'\n", "age missing or not a whole number of years (it is the text "
     "'20')", 1),
    ("# people\n\n[users.bob]\nname = 'Bob'\n", "(there is no age)", 3),
    ("[users.bob]\nage = 20.5\n", "(it is 20.5)", 1),
    ("[users.bob]\nage = 20\nname = 5\n", "name is not text", 1),
    ("[users.bob]\nage = 20\nlanguag = 'en'\n", "unknown key(s) languag", 1),
    ("[users.'']\nage = 20\n", "is not a usable user id", 1),
    ("[users]\nbob = 'x'\n", "is not a table", None),
    ("users = [1, 2]\n", "no [users.ID] tables", None),
    ("", "no [users.ID] tables", None),
    ("[users.bob\nage = 20\n", "not valid TOML", 1),
]


@pytest.mark.parametrize("text, says, line", USERS)
def test_bad_user_files(tmp_path, text, says, line):
    path = tmp_path / "users.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(BtcbrError) as error:
        load_profiles(path)
    message = str(error.value)
    where = f"{path}:{line}: " if line is not None else f"{path}: "
    assert message.startswith(where) and says in message, message


@pytest.mark.parametrize("spec, says", [
    ("GRASP=0.3", "did you mean 'grasp'"),
    ("vison_near=1x", "did you mean 'vision_near'"),
    ("grasp", "is not name=rate"),
    ("=1", "no fault is called ''"),
    ("grasp=1x,grasp=0x", "given twice"),
    ("grasp=", "bad value"),
    ("grasp=nan", "bad value"),
    ("grasp=inf", "bad value"),
    ("grasp=-1x", "bad value"),
    ("grasp=1.5x", "bad value"),
])
def test_bad_fault_specs(spec, says):
    with pytest.raises(CommandError) as error:
        parse_faults(spec)
    assert says in str(error.value) and " — " in str(error.value)


def test_fair_fault_specs():
    assert parse_faults(" , ,grasp = 0.3 ,") == parse_faults("grasp=0.3")
    assert parse_faults("grasp=0x")["grasp"].count == 0


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "btcbr.cli", "run", "Bring me a coke", *args],
                          capture_output=True, text=True, timeout=120, cwd=ROOT)


def test_run_with_bad_files_is_one_line_end_to_end(tmp_path):
    world = tmp_path / "house.toml"
    world.write_text(WORLDS[3][0], encoding="utf-8")
    users = tmp_path / "users.toml"
    users.write_text(USERS[0][0], encoding="utf-8")
    db = str(tmp_path / "c.db")
    for args, says in (((("--world", str(world))), f"{world}:6: room 'b' overlaps"),
                       (("--world", str(tmp_path)), "is a folder"),
                       (("--users", str(users)), f"{users}:1: user 'bob'"),
                       (("--faults", "grasp=1x,grasp=2x"), "given twice"),
                       (("--seed", "many"), "invalid int value")):
        done = _run(*args, "--db", db)
        assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
        assert says in done.stderr.strip().splitlines()[-1], done.stderr


def test_negative_and_huge_seeds_run(tmp_path):
    db = str(tmp_path / "c.db")
    for seed in ("-1", str(2**70)):
        done = _run("--seed", seed, "--answer", "yes", "--quiet", "--db", db)
        assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr


def test_a_task_that_cannot_be_done_here_says_which_action_and_why(tmp_path, capsys):
    """A valid house without the guest: exit 1 (a failed task, not bad input), and the reason
    names the step, its action and the robot's detail, not only a reason code."""
    from btcbr.cli import main

    world = tmp_path / "closet.toml"
    world.write_text("[robot]\nstart = [0.5, 0.5, 0]\n[[room]]\nname = 'closet'\n"
                     "rect = [0, 0, 1, 1]\n")
    code = main(["run", "take the guest to the closet", "--world", str(world), "--quiet",
                 "--db", str(tmp_path / "c.db")])
    err = capsys.readouterr().err
    assert code == 1
    assert err.strip() == ("btcbr: failed — 2.1 FindLocationFromKB failed: unknown_target "
                           "('guest' is not in the knowledge base)")
