"""`btcbr cases validate|show` and `btcbr actions`: output, exit codes, one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from btcbr import taxonomy
from btcbr.cli import main
from btcbr.paths import CASES_DIR

BAD = Path(__file__).parent / "data" / "bad_rtdl"


@pytest.fixture(autouse=True)
def _private_case_base(tmp_path, monkeypatch):
    """`cases show ID` looks in the case base first: keep it out of the user's data dir."""
    monkeypatch.setenv("BTCBR_DB", str(tmp_path / "cases.db"))


def test_validate_the_library_prints_ok(capsys):
    assert main(["cases", "validate", str(CASES_DIR)]) == 0
    out, err = capsys.readouterr()
    n = len(list(CASES_DIR.glob("*.xml")))
    assert out == f"ok {n} cases\n" and err == ""


def test_validate_one_file(capsys):
    assert main(["cases", "validate", str(CASES_DIR / "bring-book.xml")]) == 0
    assert capsys.readouterr().out == "ok 1 case\n"


def test_validate_prints_one_line_per_error_and_exits_2(capsys):
    files = [BAD / "numst-mismatch.xml", BAD / "unknown-action-name.xml", BAD / "empty.xml"]
    assert main(["cases", "validate", *map(str, files)]) == 2
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert out == ""
    assert lines == [
        f"btcbr: {files[0]}:4: NUMST is 3 but the case has 2 sub-tasks — set NUMST to 2",
        f"btcbr: {files[1]}:17: action 2.2: NAME 'Navigaton' is not in the taxonomy — did you "
        "mean 'Navigation'?",
        f"btcbr: {files[2]}:1: file is empty — write a <CASE> document (see cases/)",
    ]
    assert "Traceback" not in err


def test_validate_the_bad_folder_lists_every_problem_without_traceback(capsys):
    assert main(["cases", "validate", str(BAD)]) == 2
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert len(lines) >= 50 and all(line.startswith(f"btcbr: {BAD}/") for line in lines)
    assert "Traceback" not in err and out == ""


def test_validate_a_missing_path(capsys):
    assert main(["cases", "validate", "no/such/dir"]) == 2
    assert capsys.readouterr().err == (
        "btcbr: no/such/dir: no such file or folder — check the path\n")


def test_show_by_id_prints_the_outline(capsys):
    assert main(["cases", "show", "bring-glass-of-coke"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("bring-glass-of-coke  (RTDL 1.0, ")
    assert "  task bring · object coke · state liquid · container glass\n" in out
    assert "  context: location kitchen · user user · time 18:00 · carry=upright\n" in out
    assert "  metadata: hand-made · used 0× · created 2026-12-13T00:00:00Z\n" in out
    assert "  3 Move_to_location → coke [coke]\n" in out
    assert "      3.3 FindLocationFromVision = near\n" in out
    assert "      ↺ on FAILURE of 3.3 back to 3.1 (≤3×)\n" in out
    assert "      6.2 HandOver\n" in out


def test_show_a_file_with_alternatives_and_case_refs(capsys):
    assert main(["cases", "show", str(CASES_DIR / "fetch-book.xml")]) == 0
    out = capsys.readouterr().out
    assert "      ⤳ on FAILURE (slipped) of 3.4 run 3a Grasp_object instead:\n" in out
    assert "          3a.3 PreshapeGripper = pinch\n" in out
    assert main(["cases", "show", "bring-book"]) == 0
    out = capsys.readouterr().out
    assert "  2 Grasp_object → shelf [book]  = case fetch-book\n" in out
    assert "  ↺ on FAILURE of 2 again (≤2×)\n" in out


def test_show_an_unknown_id_suggests_one(capsys):
    assert main(["cases", "show", "bring-glas-of-coke"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "did you mean 'bring-glass-of-coke'?" in err


def test_show_a_bad_file_is_one_line(capsys):
    assert main(["cases", "show", str(BAD / "xxe-external-entity.xml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and ":2: a DOCTYPE" in err and "passwd" not in err


def test_cases_without_a_sub_command_prints_help(capsys):
    assert main(["cases"]) == 2
    assert "validate" in capsys.readouterr().out


def test_actions_table_is_grouped_by_category(capsys):
    assert main(["actions"]) == 0
    out = capsys.readouterr().out
    headers = [line for line in out.splitlines() if line and not line.startswith(" ")]
    assert [h.split()[0] for h in headers[:4]] == list(taxonomy.CATEGORIES)
    nav = next(line for line in out.splitlines() if line.strip().startswith("Navigation "))
    assert nav.split()[:4] == ["Navigation", "vision", "place", "follow_path"]
    header = out.splitlines()[0]  # the columns are named, and each value sits under its name
    assert header.split() == ["ACTION", "VERIFICATION", "VALUE", "SKILL", "DESCRIPTION"]
    assert [header.index(h) for h in ("VERIFICATION", "VALUE", "SKILL")] == [
        nav.index(v) for v in ("vision", "place", "follow_path")]
    assert f"{len(taxonomy.actions())} actions" in out


def test_actions_json_lists_every_action(capsys):
    assert main(["actions", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) >= 45 and len(rows) == len(taxonomy.actions())
    assert set(rows[0]) == {"name", "category", "verification", "param", "skill", "description"}
    grasp = next(r for r in rows if r["name"] == "GraspCylinder")
    assert (grasp["category"], grasp["verification"], grasp["param"]) == (
        "grasping", "force_tactile", "object")
