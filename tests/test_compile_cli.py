"""`btcbr dot`, `btcbr export`, `btcbr tree` on case ids and files."""

from __future__ import annotations

import shutil

import pytest
from lxml import etree

from btcbr.cli import main
from btcbr.paths import CASES_DIR

pytestmark = pytest.mark.usefixtures("clean_blackboard")


def test_tree_prints_the_outline_of_a_case_id(capsys):
    assert main(["tree", "bring-glass-of-coke"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "○ bring-glass-of-coke"
    assert "│   └── ○ ⟲ 1.1 default recovery (0 used)" in out
    assert "│       ├── ○ 1.1 GetVoiceCommandFromUser" in out


def test_tree_expands_caserefs_from_the_library(capsys):
    assert main(["tree", "bring-book"]) == 0
    assert "2.1.1 FindLocationFromKB" in capsys.readouterr().out


def test_dot_to_stdout(capsys):
    assert main(["dot", str(CASES_DIR / "push-box.xml")]) == 0
    assert capsys.readouterr().out.startswith("digraph")


@pytest.mark.needs_dot
def test_dot_to_svg(tmp_path, capsys):
    out = tmp_path / "push.svg"
    assert main(["dot", "push-box", "-o", str(out)]) == 0
    assert out.exists() and (tmp_path / "push.dot").exists()
    assert str(out) in capsys.readouterr().out


def test_export_btcpp(tmp_path):
    out = tmp_path / "coke.xml"
    assert main(["export", "bring-glass-of-coke", "--format", "btcpp", "-o", str(out)]) == 0
    assert etree.parse(str(out)).getroot().get("BTCPP_format") == "4"
    assert "{recover_" in out.read_text()  # default recovery, as `btcbr run` has it
    assert main(["export", "bring-glass-of-coke", "--no-defaults", "-o", str(out)]) == 0
    assert "{recover_" not in out.read_text()


def test_unknown_case_is_one_line_and_exit_2(capsys):
    assert main(["tree", "bring-me-a-unicorn"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("btcbr: no case file or case ID 'bring-me-a-unicorn'")
    assert err.count("\n") == 1


def test_missing_graphviz_is_one_line_and_keeps_the_dot(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    out = tmp_path / "coke.png"
    assert main(["dot", "bring-glass-of-coke", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "Graphviz `dot` is not installed" in err and err.count("\n") == 1
    assert (tmp_path / "coke.dot").exists()


def test_unknown_picture_format(tmp_path, capsys):
    assert main(["dot", "bring-glass-of-coke", "-o", str(tmp_path / "x.gif")]) == 2
    assert "use .dot, .svg or .png" in capsys.readouterr().err


def test_a_learned_case_is_drawn_from_the_case_base(tmp_path, capsys):
    """tree/dot/export find the cases the robot learned (in the case base), not only cases/."""
    from btcbr.casebase import CaseBase
    from btcbr.rtdl import load

    db = tmp_path / "c.db"
    with CaseBase.open(db) as cb:
        glass = load(CASES_DIR / "bring-glass-of-coke.xml")
        cb.retain(glass.with_changes(id="bring-can-of-coke", container="can"))
    assert main(["tree", "bring-can-of-coke", "--db", str(db)]) == 0
    assert capsys.readouterr().out.startswith("○ bring-can-of-coke")
    assert main(["tree", "bring-can-of-coke"]) == 2  # not in cases/, not in the default base
    assert "did you mean 'bring-glass-of-coke'" in capsys.readouterr().err
