"""Every malformed or hostile file under tests/data/bad_rtdl fails with its own message and line.

The table names each file's expected message fragment and line; a file without a row fails the
test, so the folder and the table cannot drift apart. No message may leak a file's content.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from btcbr.core.errors import RtdlError
from btcbr.rtdl import load, validate_paths
from btcbr.rtdl.multierror import flatten

BAD = Path(__file__).parent / "data" / "bad_rtdl"

# file stem -> (message fragment, line)
EXPECTED: dict[str, tuple[str, int]] = {
    # hostile
    "xxe-external-entity": ("DOCTYPE or ENTITY declaration is not allowed", 2),
    "xxe-parameter-entity": ("DOCTYPE or ENTITY declaration is not allowed", 2),
    "external-dtd": ("DOCTYPE or ENTITY declaration is not allowed", 2),
    "billion-laughs": ("DOCTYPE or ENTITY declaration is not allowed", 2),
    "doctype-only": ("DOCTYPE or ENTITY declaration is not allowed", 2),
    "undefined-entity": ("Entity 'secret' not defined", 6),
    "xinclude": ("Unexpected child with tag '{http://www.w3.org/2001/XInclude}include'", 9),
    # bytes, encodings, syntax
    "empty": ("file is empty", 1),
    "whitespace-only": ("file is empty", 1),
    "not-utf8": ("file is not UTF-8 text", 7),
    "utf16": ("file is not UTF-8 text", 1),
    "latin1-declared": ("names an encoding other than UTF-8", 1),
    "not-xml": ("not well-formed XML", 1),
    "truncated": ("not well-formed XML", 12),
    "mismatched-tag": ("not well-formed XML (Opening and ending tag mismatch", 13),
    "root-not-case": ("the root element is TASK, not CASE", 2),
    "wrong-namespace": ("CASE is in the wrong namespace (urn:btcbr:rtdl:0)", 2),
    "no-namespace": ("CASE is in the wrong namespace (no namespace)", 2),
    # schema
    "missing-numst": ("Unexpected child with tag 'SUBTASK' at position 2. Tag 'NUMST' expected", 4),
    "unknown-element": ("Unexpected child with tag 'COLOR'", 9),
    "bad-attribute": ("'SPEED' attribute not allowed", 17),
    "missing-subtask-id": ("missing required attribute 'ID'", 12),
    "missing-version": ("missing required attribute 'VERSION'", 2),
    "numst-not-a-number": ("/CASE/NUMST: 'two' is not a whole number", 4),
    "bad-time": ("/CASE/CONTEXTINFORMATION/TIME: value doesn't match any pattern", 5),
    "bad-trigger": ("attribute TRIGGER='SUCCESS': value must be one of ['FAILURE']", 19),
    "bad-version": ("attribute VERSION='2.0'", 2),
    "no-subtasks": ("Tag 'SUBTASK' expected", 2),
    "bad-metadata-source": ("attribute SOURCE='downloaded'", 4),
    # semantic checks, one each
    "numst-mismatch": ("NUMST is 3 but the case has 2 sub-tasks — set NUMST to 2", 4),
    "numat-mismatch": ("NUMAT of sub-task 2 is 2 but it has 3 atomic actions", 15),
    "duplicate-action-id": ("step id '2.2' is used twice", 18),
    "duplicate-subtask-id": ("step id '1' is used twice", 12),
    "action-id-prefix": ("action id 'x2.2' does not start with its sub-task id '2.'", 17),
    "unknown-subtask-name": ("NAME 'Move_to_locaton' is not in the sub-task catalogue — did you "
                             "mean 'Move_to_location'?", 12),
    "unknown-action-name": ("NAME 'Navigaton' is not in the taxonomy — did you mean "
                            "'Navigation'?", 17),
    "bad-field-value": ("action 1.2 FindLocationFromVision: VALUE 'middle' is not one of far, "
                        "near", 10),
    "value-on-none-action": ("action 2.2 Stop: takes no VALUE — remove the VALUE", 17),
    "recovery-unknown-step": ("RECOVERY STEP '2.9' is not one of the actions of sub-task 2", 19),
    "recovery-other-subtask": ("RECOVERY RETRYFROM '1.1' is not one of the actions of sub-task 2",
                               19),
    "recovery-forward": ("RECOVERY of step 2.1 retries from the later step 2.3", 19),
    "recovery-both": ("has both RETRYFROM and ALTERNATIVE", 19),
    "recovery-neither": ("has neither RETRYFROM nor ALTERNATIVE", 19),
    "recovery-duplicate": ("a second RECOVERY for step 2.3", 20),
    "maxattempts-zero": ("MAXATTEMPTS is 0 — give MAXATTEMPTS 1 or more", 19),
    "crossing-retry-spans": ("retry span 2.2..2.3 crosses the span 2.1..2.2", 20),
    "caseref-with-actions": ("refers to case bad-caseref-target (CASEREF) but also has its own "
                             "actions", 5),
    "missing-caseref": ("sub-task 1 refers to case 'no-such-case', which does not exist", 5),
    "alternative-caseref": ("ALTERNATIVE 2a has a CASEREF", 20),
    "alternative-replaces-caseref": ("an ALTERNATIVE cannot replace sub-task 1, which refers to "
                                     "another case", 19),
    "cycle-a": ("makes a cycle of case references (cycle-a → cycle-b → cycle-a)", 5),
    "cycle-b": ("makes a cycle of case references (cycle-b → cycle-a → cycle-b)", 5),
}

# what the hostile files point at or contain; none of it may reach a message
CONTENT = ("/etc/passwd", "evil.example", "lol", "café", "caf", "bring me a coke", "rtdl.dtd")


def _errors(path: Path) -> list[RtdlError]:
    with pytest.raises(RtdlError) as caught:
        validate_paths([path])
    return flatten(caught.value)


def test_the_folder_has_at_least_25_files_and_each_has_a_row():
    stems = {p.stem for p in BAD.glob("*.xml")}
    assert len(stems) >= 25
    assert stems == set(EXPECTED)


@pytest.mark.parametrize("stem", sorted(EXPECTED))
def test_bad_file_fails_with_its_message_and_line(stem: str):
    path = BAD / f"{stem}.xml"
    fragment, line = EXPECTED[stem]
    errors = _errors(path)
    assert any(fragment in e.what + " — " + e.todo and e.line == line for e in errors), (
        [str(e) for e in errors])
    for error in errors:
        text = str(error)
        assert "\n" not in text and text.startswith(f"{path}:")
        assert " — " in text  # what is wrong — what to do
        for secret in CONTENT:
            assert secret not in text


def test_load_alone_raises_the_same_first_error():
    with pytest.raises(RtdlError, match=r"bad-field-value\.xml:10: action 1\.2"):
        load(BAD / "bad-field-value.xml")


def test_an_xxe_never_reads_the_file_it_points_at(tmp_path: Path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET-4711\n")
    good = (BAD.parent.parent.parent / "btcbr" / "cases" / "bring-glass-of-coke.xml").read_text()
    for doctype in (f'<!DOCTYPE CASE [<!ENTITY xxe SYSTEM "file://{secret}">]>',
                    f'<!DOCTYPE CASE [<!ENTITY % p SYSTEM "file://{secret}"> %p;]>',
                    f'<!DOCTYPE CASE SYSTEM "file://{secret}">'):
        hostile = good.replace("<CASE ", doctype + "\n<CASE ", 1).replace(
            "<CTASKCATEGORY>bring", "<CTASKCATEGORY>&xxe;")
        path = tmp_path / "hostile.xml"
        path.write_text(hostile)
        for error in _errors(path):
            assert "TOP-SECRET" not in str(error) and str(secret) not in str(error)
            assert "DOCTYPE" in str(error)
    # and without a DTD an entity reference is just an error, still without the secret
    path.write_text(good.replace("<CTASKCATEGORY>bring", "<CTASKCATEGORY>&xxe;"))
    (error,) = _errors(path)
    assert "not defined" in str(error) and "TOP-SECRET" not in str(error)


def test_validating_the_whole_folder_reports_every_file():
    with pytest.raises(RtdlError) as caught:
        validate_paths([BAD])
    errors = flatten(caught.value)
    files = {Path(e.path).stem for e in errors}
    assert files == set(EXPECTED) - {"cycle-b"}  # one cycle, reported once, where it starts
    assert sum("makes a cycle" in e.what for e in errors) == 1


def test_two_files_with_one_case_id_clash(tmp_path: Path):
    good = (BAD.parent.parent.parent / "btcbr" / "cases" / "bring-cup.xml").read_bytes()
    (tmp_path / "a.xml").write_bytes(good)
    (tmp_path / "b.xml").write_bytes(good)
    (error,) = _errors(tmp_path)
    assert "b.xml:3: case id 'bring-cup' is also used by" in str(error)


def test_missing_paths_and_empty_folders_are_errors(tmp_path: Path):
    (error,) = _errors(tmp_path)
    assert "folder has no .xml files" in str(error)
    (error,) = _errors(tmp_path / "nope")
    assert "no such file or folder" in str(error)
