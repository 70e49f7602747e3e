"""RTDL load/dump: the exemplar loads to the expected model, and dump(load(x)) loses nothing."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from btcbr import taxonomy
from btcbr.core.errors import RtdlError
from btcbr.paths import CASES_DIR
from btcbr.rtdl import (
    AtomicAction,
    Case,
    Context,
    Metadata,
    Recovery,
    Source,
    SubTask,
    dump,
    load,
    load_with_source,
    schema,
)
from btcbr.rtdl.io import MAX_BYTES

COKE = CASES_DIR / "bring-glass-of-coke.xml"


def test_the_exemplar_loads_into_the_model():
    case = load(COKE)
    assert (case.id, case.category, case.object, case.object_state, case.container) == (
        "bring-glass-of-coke", "bring", "coke", "liquid", "glass")
    assert case.context == Context("kitchen", "user", "18:00", (("carry", "upright"),))
    assert case.metadata.source is Source.HAND_MADE and case.metadata.usage == 0
    assert [st.name for st in case.subtasks] == [
        "Get_command", "Find_object", "Move_to_location", "Grasp_object", "Move_to_location",
        "Handover_object"]
    move = case.subtask("3")
    assert [a.id for a in move.actions] == ["3.1", "3.2", "3.3"]
    assert move.actions[2] == AtomicAction("3.3", "FindLocationFromVision", "near")
    assert move.recoveries == (Recovery("3.3", retry_from="3.1", max_attempts=3),)


def test_the_source_map_knows_lines_and_declared_counts():
    _, where = load_with_source(COKE)
    assert where.line(()) == 3
    assert where.line(("st", 2)) == 31  # <SUBTASK ID="3" ...>
    assert where.line(("st", 2, "a", 1)) == 36
    assert where.line(("st", 2, "r", 0)) == 38
    assert where.declared[("st",)] == (6, 17)


@pytest.mark.parametrize("path", sorted(CASES_DIR.glob("*.xml")), ids=lambda p: p.stem)
def test_dump_of_load_is_stable_and_lossless(path: Path):
    case = load(path)
    text = dump(case)
    assert load(text) == case
    assert dump(load(text)) == text  # deterministic: a second trip changes no byte


def test_dump_is_pretty_utf8_with_the_namespace():
    text = dump(load(COKE)).decode("utf-8")
    assert text.startswith('<?xml version="1.0" encoding="UTF-8"?>\n<CASE xmlns="urn:btcbr:rtdl:1"')
    assert '\n  <NUMST>6</NUMST>\n' in text
    assert '\n    <ATOMICACTION ID="3.3" NAME="FindLocationFromVision" VALUE="near"/>\n' in text


def test_load_accepts_bytes_and_names_them_in_errors():
    case = load(COKE.read_bytes(), source_name="mem.xml")
    assert case.id == "bring-glass-of-coke"
    with pytest.raises(RtdlError, match=r"^mem\.xml:1: file is empty"):
        load(b"", source_name="mem.xml")


def test_load_refuses_a_file_over_the_size_limit(tmp_path: Path):
    big = tmp_path / "big.xml"
    body = COKE.read_bytes().replace(b"<NUMST>", b"<!--" + b"x" * MAX_BYTES + b"-->\n  <NUMST>")
    big.write_bytes(body)
    with pytest.raises(RtdlError, match="larger than 1024 KiB"):
        load(big)


def test_missing_file_and_folder_are_one_line_errors(tmp_path: Path):
    with pytest.raises(RtdlError, match="no such file"):
        load(tmp_path / "nope.xml")
    with pytest.raises(RtdlError, match="is a folder"):
        load(tmp_path)


def test_dump_refuses_text_xml_cannot_hold():
    with pytest.raises(RtdlError, match="control characters"):
        dump(Case("c", "bring\x00", subtasks=(SubTask("1", "Wait"),)))


def test_the_schema_is_built_once():
    assert schema() is schema()


def test_dump_writes_optional_parts_only_when_set():
    case = Case("c", "wait", subtasks=(SubTask("1", "Wait", "dock", "",
                                               (AtomicAction("1.1", "Wait", "2"),)),))
    text = dump(case).decode()
    assert "CREATED" not in text and "DESCRIPTION" not in text and "CASEREF" not in text
    assert load(dump(case)) == case


# ------------------------------------------------------------------ property: load(dump(c)) == c

_VALUES = {
    taxonomy.ParamType.NONE: st.just(""),
    taxonomy.ParamType.PLACE: st.sampled_from(["", "kitchen", "kitchen_table", "user"]),
    taxonomy.ParamType.PLACE_PAIR: st.just("sofa|shelf"),
    taxonomy.ParamType.OBJECT: st.sampled_from(["", "coke", "empty_can"]),
    taxonomy.ParamType.FIELD: st.sampled_from(["", "far", "near"]),
    taxonomy.ParamType.GRASP: st.sampled_from(["", "cylinder", "pinch"]),
    taxonomy.ParamType.MANNER: st.sampled_from(["", "politely"]),
    taxonomy.ParamType.ARM_POSE: st.sampled_from(["stow", "carry"]),
    taxonomy.ParamType.SOUND: st.sampled_from(["doorbell", "any"]),
    taxonomy.ParamType.CAPABILITY: st.sampled_from(["", "grippers"]),
    taxonomy.ParamType.SECONDS: st.sampled_from(["0", "2.5"]),
    taxonomy.ParamType.METERS: st.sampled_from(["0.5", "3"]),
    taxonomy.ParamType.DEGREES: st.sampled_from(["-90", "45"]),
}
_TEXT = st.text(st.characters(blacklist_categories=("Cs", "Cc", "Cn")), max_size=30).map(str.strip)
_NAMES = st.from_regex(r"[a-z][a-z0-9_]{0,11}", fullmatch=True)
_ACTION_NAMES = sorted(taxonomy.actions())
_SUBTASK_NAMES = sorted(taxonomy.subtasks())


@st.composite
def _actions(draw, prefix: str) -> tuple[AtomicAction, ...]:
    out = []
    for i in range(1, draw(st.integers(1, 4)) + 1):
        name = draw(st.sampled_from(_ACTION_NAMES))
        param = taxonomy.action(name).param
        value = draw(_TEXT if param is taxonomy.ParamType.TEXT else _VALUES[param])
        out.append(AtomicAction(f"{prefix}.{i}", name, value))
    return tuple(out)


@st.composite
def _recoveries(draw, steps: list[str], alt_prefix: str | None) -> tuple[Recovery, ...]:
    """At most one retry span and one alternative (on another step): always a valid shape."""
    out = []
    if draw(st.booleans()):
        end = draw(st.integers(0, len(steps) - 1))
        start = draw(st.integers(0, end))
        out.append(Recovery(steps[end], retry_from=steps[start],
                            reason=draw(st.none() | st.sampled_from(["no_path", "slipped"])),
                            max_attempts=draw(st.integers(1, 9))))
    if alt_prefix is not None and draw(st.booleans()):
        alt_id = f"{alt_prefix}a"
        alt = SubTask(alt_id, draw(st.sampled_from(_SUBTASK_NAMES)), draw(_TEXT), draw(_TEXT),
                      draw(_actions(alt_id)))
        out.append(Recovery(draw(st.sampled_from(steps)), reason="not_visible",
                            alternative=alt))
    return tuple(out)


@st.composite
def cases(draw) -> Case:
    subtasks = []
    for i in range(1, draw(st.integers(1, 4)) + 1):
        sid = str(i)
        name = draw(st.sampled_from(_SUBTASK_NAMES))
        if draw(st.integers(0, 5)) == 0:
            subtasks.append(SubTask(sid, name, draw(_TEXT), draw(_TEXT), case_ref="other-case"))
            continue
        actions = draw(_actions(sid))
        recs = draw(_recoveries([a.id for a in actions], sid))
        subtasks.append(SubTask(sid, name, draw(_TEXT), draw(_TEXT), actions, recs))
    case_recs = draw(_recoveries([s.id for s in subtasks], None))
    context = Context(draw(_TEXT), draw(_TEXT), draw(st.sampled_from(["", "07:05", "23:59"])),
                      tuple(draw(st.lists(st.tuples(_NAMES, _TEXT), max_size=3))))
    metadata = Metadata(draw(st.sampled_from(list(Source))), draw(st.integers(0, 10**6)),
                        draw(st.sampled_from(["", "2026-12-13T00:00:00Z"])), draw(_TEXT))
    return Case(draw(st.from_regex(r"[a-z][a-z0-9-]{0,20}", fullmatch=True)),
                draw(_NAMES), draw(_TEXT), draw(_TEXT), draw(_TEXT), context, tuple(subtasks),
                case_recs, metadata)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cases())
def test_load_of_dump_is_the_identity(case: Case):
    text = dump(case)
    assert load(text) == case  # with the semantic checks on: generated cases are valid
    assert dump(load(text)) == text
