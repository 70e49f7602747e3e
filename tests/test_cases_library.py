"""The shipped case library: every case validates, round-trips, and names real things.

Names are checked against the house file (btcbr/sim/worlds/home.toml) as plain TOML, so this
test needs no simulator: every TARGET, SHOBJECT and place/object VALUE is a world name or an
object type, as the `look`/`locate_kb` skills accept.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from btcbr import taxonomy
from btcbr.paths import CASES_DIR
from btcbr.rtdl import check_case, dump, expand, load, load_library, validate_paths

FILES = sorted(CASES_DIR.glob("*.xml"))
HOME = CASES_DIR.parent / "sim" / "worlds" / "home.toml"

REQUIRED = {
    "bring-glass-of-coke", "bring-cup-of-tea", "bring-book", "fetch-book", "bring-cup",
    "throw-can", "vacuum-living-room", "vacuum-bedroom", "guide-guest-to-kitchen",
    "guide-guest-to-living-room", "open-bedroom-door", "close-bedroom-door", "push-box",
    "pull-box", "wait-for-command", "go-to-dock",
}


@pytest.fixture(scope="module")
def library():
    return load_library(CASES_DIR)


def _world_names() -> set[str]:
    world = tomllib.loads(HOME.read_text())
    names = set()
    for kind in ("room", "door", "furniture", "object", "person"):
        for item in world.get(kind, []):
            names.add(item["name"])
            if kind == "object":
                names.add(item["type"])
    return names


def test_the_library_is_complete(library):
    assert len(library) >= 12
    assert REQUIRED <= set(library)
    goals = {case.category for case in library.values()}
    assert len(goals) >= 8
    assert not [c for c in library.values() if c.object == "coke" and c.container == "can"], (
        "the scenario adapts the glass case to a can; a can-of-coke case would short-cut it")


def test_each_file_is_named_after_its_case_id(library):
    assert {p.stem for p in FILES} == set(library)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_case_validates_and_round_trips(path: Path):
    (case,) = validate_paths([path])  # its references resolve among its siblings
    assert load(dump(case)) == case
    assert case.metadata.source.value == "hand-made" and case.metadata.description


def test_every_name_is_a_house_name_or_type(library):
    names = _world_names()
    places = (taxonomy.ParamType.PLACE, taxonomy.ParamType.OBJECT)
    for case in library.values():
        for st in case.subtasks:
            for text in (st.target, st.object):
                assert not text or text in names, (case.id, st.id, text)
            for a in st.actions:
                if taxonomy.action(a.name).param in places and a.value:
                    assert a.value in names, (case.id, a.id, a.value)
        assert case.context.location in names | {""}, case.id


def test_the_glass_of_coke_keeps_its_fig2_shape(library):
    case = library["bring-glass-of-coke"]
    assert [st.id for st in case.subtasks] == ["1", "2", "3", "4", "5", "6"]
    assert case.subtask("3").recoveries[0].retry_from == "3.1"
    assert [a.name for a in case.subtask("4").actions][-1] == "GraspCylinder"


def test_bring_book_is_multi_level_and_expands(library):
    book = library["bring-book"]
    assert book.subtask("2").case_ref == "fetch-book"
    flat = expand(book, library.__getitem__)
    assert [st.id for st in flat.subtasks] == ["1", "2.1", "2.2", "2.3", "3", "4"]
    assert check_case(flat) == []
    assert any(r.alternative for st in flat.subtasks for r in st.recoveries)


def test_the_bedroom_door_is_opened_before_entering(library):
    names = [(st.name, st.target) for st in library["vacuum-bedroom"].subtasks]
    opened = names.index(("Open_door", "bedroom_door"))
    entered = names.index(("Move_to_location", "bedroom"))
    assert opened < entered


def test_the_library_shows_every_recovery_kind(library):
    recoveries = [r for c in library.values() for st in c.subtasks for r in st.recoveries]
    recoveries += [r for c in library.values() for r in c.recoveries]
    assert any(r.alternative for r in recoveries)
    assert any(r.retry_from and r.reason for r in recoveries)
    assert any(r.retry_from == r.step for r in recoveries)
    case_level = [r for c in library.values() for r in c.recoveries]
    assert case_level, "at least one case-level (cross sub-task) edge"
    retried = {a.name for c in library.values() for st in c.subtasks for r in st.recoveries
               if r.retry_from for a in st.actions if a.id == r.retry_from}
    assert {"InvokePathPlanner", "InvokeArmMotionPlanner"} <= retried
