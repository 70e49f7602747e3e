"""`btcbr run` as a user meets it: other houses, the terminal dialogue, and bad input."""

from __future__ import annotations

import pytest

from btcbr.cli import main
from btcbr.sim.world import load_world

FLAT = "btcbr/sim/worlds/flat.toml"


def test_run_in_another_house(tmp_path, capsys):
    assert load_world(FLAT).name == "flat"
    code = main(["run", "Bring me a coke", "--world", FLAT, "--answer", "yes",
                 "--db", str(tmp_path / "c.db"), "--quiet"])
    assert code == 0, capsys.readouterr().err


def test_interactive_answers_come_from_the_terminal(tmp_path, capsys, monkeypatch):
    asked = []
    monkeypatch.setattr("builtins.input", lambda prompt="": asked.append(prompt) or "sure")
    code = main(["run", "Bring me a coke", "--interactive", "--db", str(tmp_path / "c.db")])
    out = capsys.readouterr().out
    assert code == 0
    assert asked and "robot: I found a can of coke" in out


def test_a_refused_alternative_fails_politely_with_exit_1(tmp_path, capsys):
    code = main(["run", "Bring me a coke", "--answer", "no, I want a glass",
                 "--db", str(tmp_path / "c.db")])
    captured = capsys.readouterr()
    assert code == 1
    assert "robot says" in captured.out and "failed" in captured.err
    assert "Traceback" not in captured.err


@pytest.mark.parametrize("args, fragment", [
    (["--world", "/nonexistent.toml"], "no such world file"),
    (["--faults", "grasp=2.5"], "bad value"),
    (["--faults", "bogus=0.1"], "use names from"),
    (["--user", "nobody"], "use one of"),
    (["--trace", "/nonexistent/dir/t.jsonl"], "cannot write the trace"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, fragment):
    code = main(["run", "Bring me a coke", "--db", str(tmp_path / "c.db"), *args])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and fragment in err


def test_bad_user_file_is_one_line(tmp_path, capsys):
    users = tmp_path / "users.toml"
    users.write_text("[young-adult\nage = 20\n")
    code = main(["run", "Bring me a coke", "--users", str(users),
                 "--db", str(tmp_path / "c.db")])
    err = capsys.readouterr().err
    assert code == 2 and str(users) in err and len(err.strip().splitlines()) == 1


def test_no_answer_at_all_stops_politely(tmp_path, capsys):
    code = main(["run", "Bring me a coke", "--db", str(tmp_path / "c.db")])
    out = capsys.readouterr().out
    assert code == 1
    assert 'robot says: "I got no answer, so I will stop here to be safe."' in out


def test_no_hot_drink_for_a_child_stops_before_moving(tmp_path, capsys):
    code = main(["run", "Bring me a cup of tea", "--user", "child",
                 "--db", str(tmp_path / "c.db")])
    out = capsys.readouterr().out
    assert code == 1
    assert "needs model" in out and "hot" in out and "Navigation" not in out


def test_cases_teach_then_run_retrieves_the_taught_case(tmp_path, capsys):
    db = str(tmp_path / "c.db")
    steps = tmp_path / "steps.txt"
    steps.write_text("Move_to_location kitchen_table: InvokePathPlanner, Navigation\n"
                     "Wait: Wait=2\n")
    assert main(["cases", "teach", "patrol the kitchen", f"@{steps}", "--db", db]) == 0
    taught = capsys.readouterr().out.split()[1].rstrip(":")
    assert main(["run", "patrol the kitchen", "--db", db]) == 0
    assert f"retrieved {taught}" in capsys.readouterr().out


def test_cases_teach_rejects_an_unknown_action_in_one_line(tmp_path, capsys):
    code = main(["cases", "teach", "dance", "Wait: Boogie", "--db", str(tmp_path / "c.db")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Boogie" in err


def test_a_session_freezes_what_it_loaded(tmp_path):
    """`btcbr run` freezes the house, case base and rule networks it loaded: the cycle
    collector then skips them for the rest of the process (they live as long as it)."""
    import gc

    from btcbr.cli import build_parser
    from btcbr.cli.run import open_session

    gc.unfreeze()
    args = build_parser().parse_args(["run", "Bring me a coke", "--db", str(tmp_path / "c.db")])
    manager = open_session(args)
    try:
        assert gc.get_freeze_count() > 1000
        assert not any(o is manager for g in (0, 1, 2) for o in gc.get_objects(generation=g))
    finally:
        manager.robot.close()
