"""Trace records: JSON lines out, the same records back, one readable line per record."""

from __future__ import annotations

import pytest

from btcbr.core.errors import BtcbrError
from btcbr.trace import KINDS, Trace, describe, load, readable

RECORDS = [
    ("command", {"text": "Bring me a coke", "user": "young-adult"}),
    ("retrieve", {"case": "bring-glass-of-coke", "distance": 0.0, "similar": True}),
    ("plan", {"case": "bring-glass-of-coke", "subtasks": 6, "actions": 15}),
    ("adapt", {"model": "task", "rule": "AcceptAlternative", "change": "case container = can",
               "reason": "the user accepts a can of coke"}),
    ("compile", {"case": "bring-glass-of-coke", "nodes": 28}),
    ("ask", {"question": "Is a can of coke OK?"}),
    ("answer", {"text": "Move_to_location sofa: Navigation\nWait: Wait=3"}),
    ("say", {"text": "Fine."}),
    ("action", {"step": "3.3", "name": "FindLocationFromVision", "value": "near",
                "status": "FAILURE", "reason": "not_visible", "detail": "not in view"}),
    ("recover", {"from_step": "3.3", "back_to": "3.1", "attempt": 1, "max_attempts": 3,
                 "reason": "not_visible"}),
    ("recover", {"step": "3.4", "alternative_id": "3a", "reason": "slipped"}),
    ("teach", {"case": "patrol-taught"}),
    ("verify", {"holds": False, "sense": "force_tactile", "done": "handed over book to user",
                "asked": "coke in a can for user"}),
    ("retain", {"result": "stored", "case": "bring-can-of-coke"}),
    ("done", {"status": "SUCCESS", "reason": ""}),
]


def test_every_kind_reads_as_one_line():
    lines = [describe({"t": 0.0, "kind": kind, **fields}) for kind, fields in RECORDS]
    assert all("\n" not in line for line in lines)
    assert lines[3] == ("task model, AcceptAlternative: case container = can — "
                        "the user accepts a can of coke")
    assert "back to 3.1, attempt 1 of 3" in lines[9]
    assert "alternative 3a" in lines[10]
    assert {kind for kind, _ in RECORDS} == set(KINDS)


def test_json_lines_round_trip_and_number_the_steps(tmp_path):
    path = tmp_path / "trace.jsonl"
    trace = Trace(path)
    seen = []
    trace.listeners.append(seen.append)
    for t, (kind, fields) in enumerate(RECORDS):
        trace.add(t * 0.1, kind, **fields)
    trace.close()
    assert load(path) == trace.records == seen
    assert readable(trace.records)[0] == ' 1) [    0.0s] command "Bring me a coke" from young-adult'


@pytest.mark.parametrize("text, fragment", [
    ('{"t": 0, "kind": "command"}\nnot json\n', ":2: not a JSON record"),
    ('{"kind": "command"}\n', ":1: a record without `t` and `kind`"),
])
def test_a_bad_trace_file_is_one_line_with_its_line(tmp_path, text, fragment):
    path = tmp_path / "bad.jsonl"
    path.write_text(text)
    with pytest.raises(BtcbrError) as error:
        load(path)
    assert fragment in str(error.value) and "\n" not in str(error.value)


def test_records_are_typed_and_the_first_carries_the_schema(tmp_path):
    from btcbr.trace import SCHEMA, Action, Command

    path = tmp_path / "trace.jsonl"
    trace = Trace(path)
    first = trace.add(0.0, "command", text="Bring me a coke", user="young-adult")
    step = trace.add(0.1, "action", step="1.1", name="Navigation", status="SUCCESS")
    trace.close()
    assert isinstance(first, Command) and first.text == "Bring me a coke"
    assert isinstance(step, Action) and step.reason == "" and "schema" not in step
    assert first["schema"] == SCHEMA == load(path)[0].schema


def test_an_old_trace_without_a_schema_loads(tmp_path):
    path = tmp_path / "old.jsonl"
    path.write_text('{"t": 0.0, "kind": "command", "text": "Bring me a coke", "user": "u"}\n'
                    '{"t": 1.0, "kind": "recover", "from_step": "3.3", "back_to": "3.1", '
                    '"attempt": 1, "max_attempts": 3, "reason": "not_visible", "detail": ""}\n')
    records = load(path)
    assert records[0].schema is None and records[1].back_to == "3.1"
    assert "alternative_id" not in records[1]


def test_unknown_kinds_are_refused_not_dropped(tmp_path):
    from btcbr.trace import SCHEMA, UnknownKind

    with pytest.raises(UnknownKind, match="no trace record kind 'dance'"):
        Trace().add(0.0, "dance", steps=3)
    path = tmp_path / "newer.jsonl"
    path.write_text(f'{{"t": 0, "kind": "command", "text": "x", "schema": {SCHEMA + 1}}}\n')
    with pytest.raises(BtcbrError, match="newer than this btcbr reads"):
        load(path)
