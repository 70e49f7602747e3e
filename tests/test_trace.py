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
