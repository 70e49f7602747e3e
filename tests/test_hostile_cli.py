"""Hostile use of every sub-command: missing and odd arguments, unwritable outputs, bad trace
files, a full disk, a closed pipe, and Ctrl-C in the middle of a run."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from btcbr.casebase import CaseBase
from btcbr.cli import main
from btcbr.core.errors import BtcbrError
from btcbr.paths import CASES_DIR
from btcbr.trace import load

ROOT = Path(__file__).resolve().parents[1]
CASE = str(CASES_DIR / "bring-book.xml")


def btcbr(*args: str, stdout=subprocess.PIPE) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "btcbr.cli", *args], stdout=stdout,
                          stderr=subprocess.PIPE, text=True, timeout=120, cwd=ROOT)


def one_line(code: int, err: str, *says: str) -> str:
    assert "Traceback" not in err, err
    assert code == 2, (code, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and " — " in lines[0], err
    for fragment in says:
        assert fragment in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("args", [
    ["cases", "validate"], ["cases", "show"], ["cases", "import"],
    ["cases", "export"], ["cases", "remove"], ["cases", "search"], ["cases", "teach"],
    ["cases", "teach", "patrol"], ["cases", "frobnicate"], ["actions", "extra"], ["dot"],
    ["export"], ["tree"], ["run"], ["export", CASE, "--format", "groot"],
    ["cases", "search", "coke", "--k", "many"], ["run", "coke", "--seed", "1.5"], ["nonsense"],
])
def test_missing_or_odd_arguments_give_usage_and_exit_2(capsys, args):
    with pytest.raises(SystemExit) as done:
        main(args)
    assert done.value.code == 2


def test_no_command_and_no_subcommand_print_help_exit_2(capsys):
    assert main([]) == 2 and "usage: btcbr" in capsys.readouterr().out
    assert main(["cases"]) == 2 and "usage: btcbr cases" in capsys.readouterr().out


def test_the_same_through_a_subprocess():
    done = btcbr("cases", "show")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "the following arguments are required: FILE_OR_ID" in done.stderr


def test_search_k_must_be_positive(capsys):
    one_line(main(["cases", "search", "coke", "--k", "0"]), capsys.readouterr().err, "--k 0")


@pytest.mark.parametrize("name, says", [
    ("out", "has no suffix"), ("out.gif", "cannot draw a '.gif' file"),
    ("missing/out.svg", "cannot write the file"),
])
def test_dot_output_names(tmp_path, capsys, name, says):
    one_line(main(["dot", CASE, "-o", str(tmp_path / name)]), capsys.readouterr().err, says)


def test_export_and_dot_into_a_folder(tmp_path, capsys):
    folder = tmp_path / "pictures.svg"
    folder.mkdir()
    one_line(main(["dot", CASE, "-o", str(folder)]), capsys.readouterr().err, "Is a directory")
    one_line(main(["export", CASE, "-o", str(tmp_path)]), capsys.readouterr().err,
             "cannot write the file")


@pytest.mark.parametrize("command", ["tree", "dot", "export"])
def test_tree_commands_with_missing_or_broken_cases(tmp_path, capsys, command):
    broken = tmp_path / "broken.xml"
    broken.write_text("<CASE>")
    one_line(main([command, "no-such-case"]), capsys.readouterr().err, "no case file or case ID")
    one_line(main([command, ""]), capsys.readouterr().err, "no case file or case ID")
    one_line(main([command, str(broken)]), capsys.readouterr().err, "broken.xml:")


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_a_full_disk_is_one_line():
    with open("/dev/full", "w") as full:
        for args in (["tree", CASE], ["actions", "--json"]):
            done = btcbr(*args, stdout=full)
            one_line(done.returncode, done.stderr, "No space left on device")
    done = btcbr("run", "Bring me a book", "--quiet", "--trace", "/dev/full")
    one_line(done.returncode, done.stderr, "cannot write the trace", "/dev/full")


def test_a_closed_pipe_is_not_an_error():
    head = subprocess.Popen([sys.executable, "-m", "btcbr.cli", "actions"], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    head.stdout.readline()
    head.stdout.close()
    err = head.stderr.read().decode()
    assert head.wait(timeout=60) == 0 and err == ""


# ------------------------------------------------------------------ trace files (replay)

@pytest.mark.parametrize("content, says", [
    (b"", "has no records"),
    (b"\n \n", "has no records"),
    (b"\xff\xfe\x00junk", "not UTF-8"),
    (b"not json\n", ":1: not a JSON record"),
    (b"[" * 100_000 + b"\n", ":1: not a JSON record"),
    (b"[1, 2]\n", ":1: a record without `t` and `kind`"),
    (b'{"t": 0, "kind": "command", "text": "x"}\n{"t": "soon", "kind": "say", "text": "x"}\n',
     ":2: a record with a bad `t`"),
    (b'{"t": 0, "kind": "dance"}\n', ":1: a record with a bad `t` (0) or an unknown kind"),
    (b'{"t": 0, "kind": "action", "name": "Navigation"}\n', ":1: a 'action' record that lacks"),
    (b'{"t": 0, "kind": "retrieve", "case": "x", "distance": "near"}\n', "garbles a field"),
])
def test_bad_trace_files(tmp_path, content, says):
    path = tmp_path / "trace.jsonl"
    path.write_bytes(content)
    with pytest.raises(BtcbrError) as error:
        load(path)
    assert says in str(error.value) and str(path) in str(error.value)
    assert "\n" not in str(error.value)


def test_trace_that_is_a_folder_or_missing(tmp_path):
    for path, says in ((tmp_path, "Is a directory"), (tmp_path / "nope", "No such file")):
        with pytest.raises(BtcbrError, match=says):
            load(path)


def test_replay_of_a_bad_trace_fails_before_the_dashboard_starts(tmp_path):
    path = tmp_path / "trace.jsonl"
    path.write_text('{"t": 0, "kind": "command"}\n')
    done = btcbr("tui", "--replay", str(path), "--db", str(tmp_path / "c.db"))
    one_line(done.returncode, done.stderr, f"{path}:1:", "lacks or garbles")


def test_a_trace_written_by_run_loads_back(tmp_path):
    path = tmp_path / "t.jsonl"
    code = main(["run", "Bring me a book", "--quiet", "--trace", str(path),
                 "--db", str(tmp_path / "c.db")])
    assert code == 0
    records = load(path)
    assert records[0]["kind"] == "command" and records[-1]["kind"] == "done"
    assert records == [json.loads(line) for line in path.read_text().splitlines()]


# ------------------------------------------------------------------ Ctrl-C

def test_ctrl_c_during_run_exits_130_and_leaves_the_case_base_whole(tmp_path):
    """SIGINT while planning, while the robot drives and while it grasps: exit 130 with one
    line, never a traceback; the case base passes SQLite's integrity check and every stored
    case still loads (nothing half-written). The signal waits for the run's own progress line
    (a readiness signal), not for a delay that a loaded machine can outrun; Ctrl-C while the
    modules load is the next test."""
    db = tmp_path / "c.db"
    CaseBase.open(db).close()
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    interrupted = 0
    for ready in ("retrieved ", "3.2 Navigation", "GraspCylinder (coke)"):
        proc = subprocess.Popen(
            [sys.executable, "-m", "btcbr.cli", "run", "Bring me a coke", "--answer", "yes",
             "--faults", "vision_near=3x", "--seed", "3", "--db", str(db)],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for line in proc.stdout:
            if ready in line:
                proc.send_signal(signal.SIGINT)
                break
        out, err = proc.communicate(timeout=120)
        if "init_import_site" in err:  # the signal came before the interpreter ran any btcbr
            continue                   # code (a loaded machine): nothing of ours to check
        assert "Traceback" not in err, err
        if proc.returncode == 0:  # done before the signal came: fine, and nothing to check
            continue
        assert proc.returncode == 130, (proc.returncode, err)
        assert err.strip().splitlines()[-1] == "btcbr: interrupted"
        interrupted += 1
    assert interrupted, "no run was interrupted: each finished before its signal arrived"
    with sqlite3.connect(db) as conn:
        assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    with CaseBase.open(db) as cb:
        assert all(cb.get(case_id).id == case_id for case_id in cb.ids())


def test_ctrl_c_while_the_command_modules_load(monkeypatch, capsys):
    """The heavy imports (py_trees, PyBullet, lxml) happen while the parser is built."""
    def interrupted(name: str):
        raise KeyboardInterrupt

    monkeypatch.setattr("btcbr.cli.importlib.import_module", interrupted)
    assert main(["actions"]) == 130
    assert capsys.readouterr().err == "btcbr: interrupted\n"


def test_interactive_run_with_stdin_at_its_end_stops_politely(tmp_path):
    """Ctrl-D (or an empty pipe) at a question: nobody can answer, so the robot stops (exit 1)
    instead of an EOFError traceback; a demonstration cut short by EOF still counts."""
    db = str(tmp_path / "c.db")
    for command, says in (("Bring me a coke", "nobody answered"),
                          ("water the plants", "no demonstration was given")):
        done = subprocess.run([sys.executable, "-m", "btcbr.cli", "run", command, "--interactive",
                               "--quiet", "--db", db], input="", capture_output=True, text=True,
                              timeout=120, cwd=ROOT)
        assert done.returncode == 1 and "Traceback" not in done.stderr, done.stderr
        assert says in done.stderr
    done = subprocess.run([sys.executable, "-m", "btcbr.cli", "run", "water the plants",
                           "--interactive", "--quiet", "--db", db],
                          input="Move_to_location kitchen_table: InvokePathPlanner, Navigation",
                          capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert done.returncode == 0, done.stderr


def test_hostile_rtdl_files_are_one_line_each(tmp_path, capsys):
    files = {
        "deep.xml": "<a>" * 1000 + "</a>" * 1000,
        "bomb.xml": '<?xml version="1.0"?>\n<!DOCTYPE l [<!ENTITY a "aaaa">]>\n<CASE>&a;</CASE>',
        "empty.xml": "",
        "text.xml": "just words",
    }
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    code = main(["cases", "validate", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 4 and all(" — " in line for line in lines)
    deep = next(line for line in lines if "deep.xml" in line)
    assert "Excessive depth" in deep and "XML_PARSE_HUGE" not in deep


def test_a_file_named_twice_is_one_file(capsys):
    case = str(CASES_DIR / "push-box.xml")
    assert main(["cases", "validate", str(CASES_DIR), case]) == 0
    assert main(["cases", "validate", str(CASES_DIR / ".." / "cases" / "push-box.xml"),
                 case]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "ok 1 case"


def test_an_ascii_terminal_gets_question_marks_not_a_traceback(tmp_path):
    env = dict(os.environ, PYTHONIOENCODING="ascii", BTCBR_DB=str(tmp_path / "c.db"))
    for args in (["tree", CASE], ["cases", "show", CASE], ["cases", "search", "bring me a cöke"]):
        done = subprocess.run([sys.executable, "-m", "btcbr.cli", *args], env=env, cwd=ROOT,
                              capture_output=True, text=True, timeout=60)
        assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    done = subprocess.run([sys.executable, "-m", "btcbr.cli", "tree", "nope"], env=env, cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and done.stderr.startswith("btcbr: no case file or case ID 'nope'")
    assert len(done.stderr.splitlines()) == 1 and " ? give an RTDL file" in done.stderr


def test_an_empty_path_is_not_the_current_folder(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(CASES_DIR)  # a folder full of valid cases: "" must not mean it
    for args in (["cases", "validate", ""], ["cases", "import", " ", "--db",
                                             str(tmp_path / "c.db")]):
        assert main(args) == 2
        assert "'': an empty path — give an RTDL file or folder" in capsys.readouterr().err


def test_a_name_too_long_for_the_file_system(tmp_path, capsys):
    long = "a" * 300
    for args, says in ((["tree", long], "no case file or case ID"),
                       (["cases", "show", long, "--db", str(tmp_path / "c.db")], "no case"),
                       (["cases", "show", long + ".xml"], "cannot read the file"),
                       (["cases", "validate", long], "cannot use this path"),
                       (["cases", "list", "--db", long], "cannot use this path")):
        code = main(args)
        err = capsys.readouterr().err
        assert code == 2 and says in err and len(err.splitlines()) <= 2, (args, err)
