"""Storage: seeding, retain with novelty, teach, import/export/remove, bad files, and the
fault tests (SIGKILL mid-import and mid-retain, two processes retaining at once)."""

import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
from dataclasses import replace
from pathlib import Path

import pytest

from btcbr.casebase import CaseBase, CaseBaseError, Duplicate, Stored, parse
from btcbr.casebase.store import SCHEMA_VERSION
from btcbr.cli import main
from btcbr.core.errors import CommandError, RtdlError
from btcbr.paths import CASES_DIR
from btcbr.rtdl import dump
from btcbr.rtdl.model import AtomicAction, Source, SubTask

SHIPPED = len(list(CASES_DIR.glob("*.xml")))


@pytest.fixture(params=["sqlite", "postgresql"])
def db(request, case_db):
    """The same test on each backend: an SQLite file, a fresh PostgreSQL database."""
    return case_db if request.param == "sqlite" else request.getfixturevalue("pg_url")


def count(db) -> int:
    with CaseBase.open(db, seed_dir=None) as cb:
        return len(cb)


def integrity(db) -> str:
    """SQLite's own check of the file ("ok"); a PostgreSQL server checks itself."""
    if isinstance(db, str):
        return "ok"
    with sqlite3.connect(db) as conn:
        return conn.execute("PRAGMA integrity_check").fetchone()[0]


def variant(case, i: int, prefix: str = "v"):
    """A case novel by its action sequence (a Wait with its own duration at the end)."""
    wait = SubTask(str(case.num_subtasks + 1), "Wait",
                   actions=(AtomicAction(f"{case.num_subtasks + 1}.1", "Wait", str(i + 1)),))
    return replace(case, id=f"{prefix}-{i}", subtasks=case.subtasks + (wait,))


def test_first_open_creates_and_seeds_from_the_shipped_cases(case_db):
    with CaseBase.open(case_db) as cb:
        assert len(cb) == SHIPPED
        assert "bring-glass-of-coke" in cb.ids()
    with sqlite3.connect(case_db) as conn:
        assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        assert conn.execute("SELECT version FROM btcbr_schema").fetchone()[0] == SCHEMA_VERSION
    with CaseBase.open(case_db) as cb:  # reopening does not seed again
        assert len(cb) == SHIPPED


def test_default_path_is_btcbr_db(monkeypatch, tmp_path):
    monkeypatch.setenv("BTCBR_DB", str(tmp_path / "env.db"))
    with CaseBase.open() as cb:
        assert cb.location == str(tmp_path / "env.db")
    assert (tmp_path / "env.db").exists()


def test_the_stored_document_round_trips(db):
    from btcbr.rtdl import load

    with CaseBase.open(db) as cb:
        shipped = load(CASES_DIR / "bring-glass-of-coke.xml")
        assert cb.get("bring-glass-of-coke") == shipped


def test_retain_stores_novel_cases_and_counts_duplicates(db):
    with CaseBase.open(db) as cb:
        glass = cb.get("bring-glass-of-coke")
        result = cb.retain(glass)
        assert result == Duplicate("bring-glass-of-coke", 0.0)
        assert cb.get("bring-glass-of-coke").metadata.usage == 1
        later = replace(glass, id="coke-later", context=replace(glass.context, time="19:00"))
        assert isinstance(cb.retain(later), Duplicate)  # 1 h later: within the novelty threshold
        elsewhere = replace(glass, id="coke-bedroom",
                            context=replace(glass.context, location="bedroom"))
        assert cb.retain(elsewhere) == Stored("coke-bedroom")
        assert cb.get("coke-bedroom").metadata.created  # filled in on the way in
        assert len(cb) == SHIPPED + 1


def test_retain_is_sequence_aware(db):
    with CaseBase.open(db) as cb:
        glass = cb.get("bring-glass-of-coke")
        # the same features and sub-task count, another action in the last sub-task: novel
        last = glass.subtasks[-1]
        changed = replace(last, actions=last.actions[:1] + (AtomicAction("6.2", "PlaceObject",
                                                                         "kitchen_table"),))
        same_features = replace(glass, id="coke-placed", subtasks=glass.subtasks[:-1] + (changed,))
        assert cb.retain(same_features) == Stored("coke-placed")


def test_retain_keeps_an_id_free_and_validates(db):
    with CaseBase.open(db) as cb:
        glass = cb.get("bring-glass-of-coke")
        moved = replace(glass, context=replace(glass.context, location="bedroom"))
        assert cb.retain(moved) == Stored("bring-glass-of-coke-2")
        broken = replace(glass, id="broken", subtasks=(SubTask("1", "Not_a_subtask", actions=(
            AtomicAction("1.1", "Navigation"),)),))
        with pytest.raises(RtdlError):
            cb.retain(broken)
        assert "broken" not in cb


def test_teach_round_trip(db):
    steps = textwrap.dedent("""\
        Find_object kitchen coke: FindLocationFromKB, FindLocationFromVision=far
        Move_to_location coke: invokepathplanner, Navigation
        Grasp_object coke coke: CalculateGraspType, GraspCylinder
        # a comment
        Handover_object user coke: HandOver""")
    with CaseBase.open(db) as cb:
        case = cb.teach("bring me a coke in the bedroom", steps)
        assert case.metadata.source is Source.TAUGHT
        assert (case.category, case.object, case.context.location) == ("bring", "coke",
                                                                     "bedroom")
        assert [st.name for st in case.subtasks] == ["Find_object", "Move_to_location",
                                                    "Grasp_object", "Handover_object"]
        assert case.subtasks[1].actions[0].name == "InvokePathPlanner"
        assert case.subtasks[0].actions[1].value == "far"
        assert cb.get(case.id) == case
    with CaseBase.open(db) as cb:  # persisted
        assert cb.get(case.id).subtasks == case.subtasks


def test_a_taught_new_task_is_found_the_second_time(db):
    with CaseBase.open(db) as cb:
        assert not cb.similar_enough(cb.retrieve(parse("water the plants"), k=1)[0])
        case = cb.teach("water the plants",
                        "Move_to_location living_room: InvokePathPlanner, Navigation; "
                        "Wait: Wait=5")
        assert (case.category, case.object) == ("water", "plant")
    with CaseBase.open(db) as cb:
        best = cb.retrieve(parse("water the plants"), k=1)[0]
        assert best.case.id == case.id and cb.similar_enough(best)


@pytest.mark.parametrize("steps, message", [
    ("", "no sub-tasks"),
    ("Move_to_location kitchen InvokePathPlanner", "has no ':'"),
    ("Move_to_location kitchen: Teleport", "'Teleport' is not an atomic action"),
    ("Move_to_location kitchen:", "has no actions"),
])
def test_teach_rejects_bad_demonstrations(case_db, steps, message):
    with CaseBase.open(case_db) as cb, pytest.raises(CommandError, match=message):
        cb.teach("water the plants", steps)


def test_import_export_remove(db, tmp_path):
    out = tmp_path / "out"
    with CaseBase.open(db) as cb:
        assert cb.export(out) == SHIPPED
        report = cb.import_paths([out])
        assert (report.imported, report.skipped) == (0, SHIPPED)
        cb.remove("push-box")
        assert "push-box" not in cb
        with pytest.raises(CaseBaseError, match="sub-case of bring-book"):
            cb.remove("fetch-book")
        with pytest.raises(CaseBaseError, match="no case 'pull-bx'.*did you mean 'pull-box'"):
            cb.get("pull-bx")
        assert cb.import_paths([out / "push-box.xml"]).imported == 1
        assert cb.get("push-box") == cb.get("push-box")


def test_an_imported_file_is_stored_byte_for_byte_with_its_row(db, tmp_path):
    """The file's own bytes are the document (non-ASCII, CRLF, a comment kept), and the row's
    columns read back with their types (PostgreSQL: written by a binary COPY)."""
    with CaseBase.open(db) as cb:
        glass = cb.get("bring-glass-of-coke")
        case = replace(variant(glass, 3), category="bring", context=replace(
            glass.context, location="küche", user="grand-mère", time="07:45"),
            metadata=replace(glass.metadata, usage=5, created="2026-12-01T08:00:00Z"))
        data = dump(case).replace(b"\n", b"\r\n").replace(
            b"<NUMST>", "<!-- é -->\r\n<NUMST>".encode())
        (tmp_path / "odd.xml").write_bytes(data)
        assert cb.import_paths([tmp_path]).imported == 1
        record = cb.store.record(case.id)
        assert record.document == data
        assert record.values["location"] == "küche" and record.values["user"] == "grand-mère"
        assert record.values["time"] == "07:45"
        assert record.values["num_subtasks"] == case.num_subtasks == glass.num_subtasks + 1
        assert (record.usage, record.created) == (5, "2026-12-01T08:00:00Z")
        assert record.signature.endswith("Wait/Wait=4")
    with CaseBase.open(db, seed_dir=None) as cb:
        assert cb.get(case.id) == case


def test_import_is_all_or_nothing_on_a_bad_file(db, tmp_path):
    with CaseBase.open(db) as cb:
        glass = cb.get("bring-glass-of-coke")
        (tmp_path / "good.xml").write_bytes(dump(variant(glass, 1)))
        (tmp_path / "bad.xml").write_text("<CASE>not rtdl</CASE>")
        with pytest.raises(RtdlError):
            cb.import_paths([tmp_path])
        assert len(cb) == SHIPPED
        clash = replace(glass, context=replace(glass.context, location="hallway"))
        (tmp_path / "bad.xml").write_bytes(dump(clash))  # the same id, other content
        with pytest.raises(CaseBaseError, match="already stored with other content"):
            cb.import_paths([tmp_path])
        assert len(cb) == SHIPPED


def test_import_skips_duplicates_and_keeps_the_first_file_of_a_content(db, tmp_path):
    """Skipped: a stored case's own file, another id with a stored case's content, and a later
    file with the content of an earlier one: the first in file order is stored (whatever its
    id sorts as), and a fresh process sees the same."""
    with CaseBase.open(db) as cb:
        glass = cb.get("bring-glass-of-coke")
        new = variant(glass, 7)
        (tmp_path / "a.xml").write_bytes(dump(glass))
        (tmp_path / "b.xml").write_bytes(dump(replace(glass, id="glass-again")))
        (tmp_path / "c.xml").write_bytes(dump(replace(new, id="z-first")))
        (tmp_path / "d.xml").write_bytes(dump(replace(new, id="a-second")))
        report = cb.import_paths([tmp_path])
        assert (report.imported, report.skipped) == (1, 3)
        assert "z-first" in cb and "a-second" not in cb and "glass-again" not in cb
        assert cb.import_paths([tmp_path]).skipped == 4  # all of it is stored now
    with CaseBase.open(db, seed_dir=None) as cb:
        assert len(cb) == SHIPPED + 1 and cb.get("z-first").subtasks == new.subtasks


def test_an_import_blocks_no_writer_while_it_checks(db, tmp_path, monkeypatch):
    """The rows staged while the files are checked take no lock: another robot retains in
    the middle of an import's checking (half the files staged), and both land."""
    from btcbr.casebase import importing

    monkeypatch.setattr(importing, "CHUNK", 5)
    with CaseBase.open(db) as cb, CaseBase.open(db) as other:
        glass = cb.get("bring-glass-of-coke")
        for i in range(20):
            (tmp_path / f"v-{i:02d}.xml").write_bytes(dump(variant(glass, i)))
        retained = []

        def progress(stage: str, n: int, total: int) -> None:
            if stage == "validate" and n >= 10 and not retained:  # half checked
                retained.append(other.retain(variant(glass, 99, "w")))

        assert cb.import_paths([tmp_path], progress=progress).imported == 20
        assert isinstance(retained[0], Stored) and retained[0].case_id == "w-99"
    assert count(db) == SHIPPED + 21


def test_the_merge_begins_while_the_last_files_are_checked(db, tmp_path, monkeypatch):
    """Chunks of 5 (fewer near the end): the write transaction begins once a sixth of the
    staged files are left, merging chunk after chunk. A file of the last chunk with the
    content of one merged before is skipped; a bad file in the last chunk, after the merge
    began, still means nothing is written."""
    from btcbr.casebase import importing, store

    monkeypatch.setattr(importing, "CHUNK", 5)
    merges: list[int] = []
    merge = store._SqlTransaction.merge_staged
    monkeypatch.setattr(store._SqlTransaction, "merge_staged",
                        lambda tx: merges.append(merge(tx)) or merges[-1])
    with CaseBase.open(db) as cb:
        glass = cb.get("bring-glass-of-coke")
        for i in range(35):
            (tmp_path / f"v-{i:02d}.xml").write_bytes(dump(variant(glass, i)))
        (tmp_path / "z-bad.xml").write_text("<CASE>not rtdl</CASE>")
        with pytest.raises(RtdlError, match="z-bad.xml"):
            cb.import_paths([tmp_path])
        assert sum(merges) >= 30 and len(cb) == SHIPPED  # merged, then rolled back
        (tmp_path / "z-bad.xml").write_bytes(dump(replace(variant(glass, 3), id="z-again")))
        (tmp_path / "z-new.xml").write_bytes(dump(variant(glass, 40, "z")))
        merges.clear()
        report = cb.import_paths([tmp_path])
        assert (report.imported, report.skipped) == (36, 1)
        merged = [m for m in merges if m]
        assert len(merged) > 1 and sum(merged) == 36  # chunk after chunk, as they were staged
        assert "z-again" not in cb and "z-40" in cb and "v-34" in cb
    assert count(db) == SHIPPED + 36


def test_a_clash_found_by_an_early_merge_waits_for_the_files_errors(db, tmp_path, monkeypatch):
    """A stored id with other content, met by the merge that began early, is reported after
    the checking: a bad file later in the folder is what the import says first (as when
    nothing is merged early); once it is fixed, the clash; nothing is written either time."""
    from btcbr.casebase import importing

    monkeypatch.setattr(importing, "CHUNK", 5)
    with CaseBase.open(db) as cb:
        glass = cb.get("bring-glass-of-coke")
        for i in range(35):
            (tmp_path / f"v-{i:02d}.xml").write_bytes(dump(variant(glass, i)))
        other = replace(glass, context=replace(glass.context, location="hallway"))
        (tmp_path / "v-01.xml").write_bytes(dump(other))  # its id is stored, its content not
        (tmp_path / "z-bad.xml").write_text("<CASE>not rtdl</CASE>")
        with pytest.raises(RtdlError, match="z-bad.xml"):
            cb.import_paths([tmp_path])
        (tmp_path / "z-bad.xml").unlink()
        with pytest.raises(CaseBaseError, match="'bring-glass-of-coke' is already stored"):
            cb.import_paths([tmp_path])
        assert len(cb) == SHIPPED
    assert count(db) == SHIPPED


def test_import_in_worker_processes_checks_across_chunks(db, tmp_path, monkeypatch):
    """Chunks of 5 files, checked by forked workers: an id used twice and a broken file in
    different chunks are both reported (nothing written); once fixed, every case is stored as
    its file says, a CASEREF to a case of another chunk resolves."""
    from btcbr.casebase import importing
    from btcbr.rtdl import load

    monkeypatch.setattr(importing, "CHUNK", 5)
    monkeypatch.setattr(importing, "PARALLEL", 10)
    with CaseBase.open(db) as cb:
        glass = cb.get("bring-glass-of-coke")
        book = cb.get("bring-book")  # refers to fetch-book
    folder = tmp_path / "many"
    folder.mkdir()
    for i in range(23):
        (folder / f"v-{i:02d}.xml").write_bytes(dump(variant(glass, i)))
    ref = replace(book, id="w-uses-sub", subtasks=tuple(  # its sub-case is in the first chunk
        replace(st, case_ref="fetch-99") if st.case_ref else st for st in book.subtasks))
    (folder / "a-sub.xml").write_bytes(dump(variant(glass, 99, "fetch")))
    (folder / "w-uses-sub.xml").write_bytes(dump(ref))
    (folder / "v-20.xml").write_bytes(dump(variant(glass, 3)))  # v-3 again, two chunks later
    (folder / "v-07.xml").write_text("<CASE>not rtdl</CASE>")
    with pytest.raises(RtdlError) as error:
        with CaseBase.open(db) as cb:
            cb.import_paths([folder])
    found = [str(e) for e in error.value.errors]
    assert any("v-07.xml" in e for e in found)
    assert any("v-20.xml" in e and "'v-3' is also used by" in e and "v-03.xml" in e
               for e in found)
    assert count(db) == SHIPPED
    (folder / "v-20.xml").write_bytes(dump(variant(glass, 20)))
    (folder / "v-07.xml").write_bytes(dump(variant(glass, 7)))
    with CaseBase.open(db) as cb:
        assert cb.import_paths([folder]).imported == 25
        assert cb.get("v-20") == load(folder / "v-20.xml")
        assert cb.get("w-uses-sub").subtasks == ref.subtasks
    assert count(db) == SHIPPED + 25


def test_sqlite_sees_every_commit_at_once(case_db):
    """The revision is read again only after a commit (SQLite's `data_version`: another
    process's or connection's; `total_changes`: this connection's own): what another process
    stores or uses, or this robot retains, the very next read sees."""
    other = textwrap.dedent(f"""
        import sys
        from btcbr.casebase import CaseBase
        with CaseBase.open({str(case_db)!r}) as cb:
            if sys.argv[1] == "teach":
                print(cb.teach("water the plants", "Move_to_location living_room: "
                               "InvokePathPlanner, Navigation; Wait: Wait=5").id)
            else:
                cb.retain(cb.get(sys.argv[1]))
        """)

    def another_process(arg: str) -> str:
        return subprocess.run([sys.executable, "-c", other, arg], check=True, text=True,
                              capture_output=True).stdout.strip()

    with CaseBase.open(case_db) as cb:
        assert not cb.similar_enough(cb.retrieve(parse("water the plants"), k=1)[0])
        taught = another_process("teach")
        best = cb.retrieve(parse("water the plants"), k=1)[0]
        assert best.case.id == taught and cb.similar_enough(best)
        cb.retain(cb.get(taught))  # this robot's own write
        assert cb.get(taught).metadata.usage == 1
        with sqlite3.connect(case_db) as conn:
            stored = conn.execute("SELECT value FROM meta WHERE key = 'revision'").fetchone()
        assert cb.store.revision() == int(stored[0])
        another_process(taught)
        assert cb.retrieve(parse("water the plants"), k=1)[0].case.metadata.usage == 2
        with sqlite3.connect(case_db) as conn:  # another connection, by hand: a write's rows
            conn.execute("UPDATE meta SET value = value + 1 WHERE key = 'revision'")
            conn.execute("UPDATE cases SET usage = 7, rev = (SELECT value FROM meta WHERE "
                         "key = 'revision') WHERE id = ?", (taught,))
        assert cb.get(taught).metadata.usage == 7


def test_a_robot_follows_a_large_import_by_reloading(db, monkeypatch):
    """Many rows written by another robot: the packed features it wrote are reloaded (one
    read) instead of each row added; small changes are applied row by row."""
    from btcbr.casebase import casebase

    monkeypatch.setattr(casebase, "BULK", 4)
    with CaseBase.open(db) as a, CaseBase.open(db) as b:
        glass = a.get("bring-glass-of-coke")
        assert len(b) == SHIPPED  # b's index is loaded (on first use)
        reloads = []
        original = b._reload
        monkeypatch.setattr(b, "_reload", lambda *x: (reloads.append(1), original(*x)))
        a.retain(variant(glass, 0))
        assert "v-0" in b and not reloads  # one row: applied
        a.store_records([casebase._record(variant(glass, i), 0) for i in range(1, 40)])
        assert "v-39" in b and len(b) == SHIPPED + 40 and reloads == [1]
        assert b.retrieve(parse("bring me a glass of coke"), k=1)[0].case.category == "bring"


def test_a_re_pack_reads_only_the_rows_changed_since_the_kept_one(db, tmp_path, monkeypatch):
    """After retains, a removal, a removed case imported again and an import of new cases,
    the features are re-packed from the kept pack and the changed rows alone (no read of every
    row), and hold what a pack of every row holds."""
    from btcbr.casebase import casebase
    from btcbr.casebase.packed import build
    from btcbr.casebase.store import _ENTRY

    monkeypatch.setattr(casebase, "BULK", 4)
    with CaseBase.open(db) as cb:
        glass = cb.get("bring-glass-of-coke")
        out = tmp_path / "out"
        cb.export(out)
        for i in range(3):
            cb.retain(variant(glass, i))
        cb.remove("push-box")
        folder = tmp_path / "new"
        folder.mkdir()
        for i in range(3, 12):
            (folder / f"v-{i}.xml").write_bytes(dump(variant(glass, i)))
        reads = []
        stream = cb.store._stream
        monkeypatch.setattr(cb.store, "_stream", lambda sql, *a: (reads.append(sql),
                                                                 stream(sql, *a))[1])
        assert cb.import_paths([folder, out / "push-box.xml"]).imported == 10
        assert reads and all("WHERE rev >" in sql for sql in reads)  # re-packed: changes only
        packed = cb.store.features()
        every = build(packed.revision, cb.store._execute(f"SELECT {_ENTRY} FROM cases").fetchall())
        assert _decoded(packed) == _decoded(every) and len(packed) == SHIPPED + 12
        assert cb.retrieve(parse("bring me a glass of coke"), k=1)[0].case.category == "bring"


def test_an_import_keeps_the_features_it_packed_as_it_staged(db, tmp_path, monkeypatch):
    """An import of new cases into a base whose snapshot is current keeps the features it
    packed from the staged rows in its own transaction: nothing is read back after it, and
    they are exactly what a pack of every row gives (rows, words and codes in the same
    order). When the snapshot misses another write, the import re-packs after its commit from
    the rows changed since, as before."""
    import numpy as np

    from btcbr.casebase import casebase
    from btcbr.casebase.packed import build
    from btcbr.casebase.store import _ENTRY

    monkeypatch.setattr(casebase, "BULK", 4)
    with CaseBase.open(db) as cb:
        glass = cb.get("bring-glass-of-coke")
        reads = []
        stream = cb.store._stream
        monkeypatch.setattr(cb.store, "_stream", lambda sql, *a: (reads.append(sql),
                                                                 stream(sql, *a))[1])
        for n, (first, last) in enumerate(((0, 12), (12, 20))):
            folder = tmp_path / f"new{n}"
            folder.mkdir()
            for i in range(first, last):
                (folder / f"v-{i}.xml").write_bytes(dump(variant(glass, i, prefix=f"w{n}")))
            if n == 1:
                cb.retain(variant(glass, 99))  # after the snapshot: it misses this write
            assert cb.import_paths([folder]).imported == last - first
            kept = cb.store._kept()
            every = build(cb.store.revision(),
                          cb.store._execute(f"SELECT {_ENTRY} FROM cases").fetchall())
            if n == 0:
                assert reads == []
                assert kept.revision == every.revision and kept.ids == every.ids
                assert kept.terms == every.terms
                for a, b in zip([*kept.codes, kept.minutes, kept.num_subtasks, kept.usage],
                                [*every.codes, every.minutes, every.num_subtasks,
                                 every.usage], strict=True):
                    assert a.dtype == b.dtype and np.array_equal(a, b)
            else:
                assert reads and all("WHERE rev >" in sql for sql in reads)
            assert _decoded(kept) == _decoded(every) and len(kept) == SHIPPED + (12, 21)[n]
        assert cb.retrieve(parse("bring me a glass of coke"), k=1)[0].case.category == "bring"


def test_a_postgresql_import_leaves_the_planner_statistics_of_its_rows(pg_url, tmp_path,
                                                                      monkeypatch):
    """The import analyses the rows it wrote inside its own write (the next open's `rev > ?`
    reads are planned from them, not from an empty table's guess): the server's row count and
    the columns queries pick rows by have statistics once it commits."""
    from btcbr.casebase import casebase

    monkeypatch.setattr(casebase, "BULK", 4)
    with CaseBase.open(pg_url) as cb:
        glass = cb.get("bring-glass-of-coke")
        for i in range(30):
            (tmp_path / f"v-{i}.xml").write_bytes(dump(variant(glass, i)))
        assert cb.import_paths([tmp_path]).imported == 30
        conn = cb.store._live()
        assert conn.execute("SELECT reltuples FROM pg_class WHERE relname = 'cases'"
                            ).fetchone() == (SHIPPED + 30,)
        assert sorted(r[0] for r in conn.execute(
            "SELECT attname FROM pg_stats WHERE tablename = 'cases'")) == ["content", "id",
                                                                           "rev"]


def _decoded(features) -> dict:
    """Each id's feature row as its values: two packs compared whatever their row order."""
    return {case_id: (*(terms[int(codes[k])] for terms, codes in
                        zip(features.terms, features.codes, strict=True)),
                      int(features.minutes[k]), int(features.num_subtasks[k]),
                      int(features.usage[k]))
            for k, case_id in enumerate(features.ids)}


def test_updated_features_are_those_a_full_pack_of_the_rows_gives():
    """`packed.updated` (the kept pack plus the rows changed since) holds exactly what `build`
    gives from every row: removed ids gone, rewritten rows (new usage) in place of the old,
    a removed id written again back, new rows in, and an object's codes widened past 256
    words."""
    import random

    from btcbr.casebase.packed import build, pack, unpack, updated

    rng = random.Random(3)

    def row(i: int, usage: int = 0) -> tuple:
        return (f"c-{i}", rng.choice(("bring", "throw", "")), f"thing{i % 200}", "", "",
                "kitchen", "user", rng.choice(("", "07:15", "late")), i % 5, usage)

    rows = {f"c-{i}": row(i) for i in range(300)}
    kept = unpack(pack(build(4, iter(rows.values()))))
    assert kept.codes[1].dtype.itemsize == 1
    removed = [f"c-{i}" for i in range(0, 300, 7)]
    for case_id in removed:
        del rows[case_id]
    used = [row(i, usage=9) for i in range(1, 300, 11) if f"c-{i}" in rows]
    back = [row(14)]  # removed, then written again
    new = [row(1000 + i) for i in range(20)]
    new_words = [(f"n-{i}", "bring", f"word{i}", "", "", "hall", "user", "", 1, 0)
                 for i in range(100)]
    changed = used + back + new + new_words
    rows.update({r[0]: r for r in changed})
    fresh = updated(kept, 6, removed, changed)
    assert fresh.revision == 6 and len(fresh) == len(rows)
    assert fresh.codes[1].dtype.itemsize == 2
    assert _decoded(fresh) == _decoded(build(6, iter(rows.values())))
    assert _decoded(unpack(pack(fresh))) == _decoded(fresh)


def test_bad_database_files_give_one_line_errors(tmp_path):
    with pytest.raises(CaseBaseError, match="folder does not exist"):
        CaseBase.open(tmp_path / "nowhere" / "cases.db")
    with pytest.raises(CaseBaseError, match="is a folder"):
        CaseBase.open(tmp_path)
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"this is not a database at all" * 100)
    with pytest.raises(CaseBaseError, match="not a btcbr case base"):
        CaseBase.open(junk)
    other = tmp_path / "other.db"
    with sqlite3.connect(other) as conn:
        conn.execute("CREATE TABLE songs (title TEXT)")
    with pytest.raises(CaseBaseError, match="not a btcbr case base"):
        CaseBase.open(other)
    newer = tmp_path / "newer.db"
    CaseBase.open(newer).close()
    with sqlite3.connect(newer) as conn:
        conn.execute("UPDATE btcbr_schema SET version = 99")
    with pytest.raises(CaseBaseError, match="newer btcbr") as error:
        CaseBase.open(newer)
    assert "\n" not in str(error.value)


def test_cli_errors_are_one_line(tmp_path, capsys):
    assert main(["cases", "list", "--db", str(tmp_path / "no" / "x.db")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "folder does not exist" in err


def test_cli_search_explain_shows_the_ranked_terms(db, capsys):
    assert main(["cases", "search", "Bring me a coke", "--explain", "--db", str(db)]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0] == "query: category bring, object coke"
    assert lines[1].split() == ["#", "CASE", "DISTANCE", "CATEGORY", "OBJECT"]
    assert lines[2].split()[:3] == ["1", "bring-glass-of-coke", "0.000"]
    assert "similar enough" in out
    assert main(["cases", "search", "water the plants", "--json", "--db", str(db)]) == 0
    import json

    data = json.loads(capsys.readouterr().out)
    assert data["similar"] is False
    first = data["matches"][0]
    assert sum(first["contributions"].values()) == pytest.approx(first["distance"], abs=1e-5)


def test_cli_search_ranks_with_a_houses_names(db, capsys):
    """`--world`: the house's names are words of the command, a thing named by its house name
    compared by its type, as `btcbr run --world` does (without it 'old' is an unknown word)."""
    cabin = Path(__file__).parent / "data" / "cabin.toml"
    command = ["cases", "search", "bring me the old newspaper", "--json", "--db", str(db)]
    assert main([*command, "--world", str(cabin)]) == 0
    import json

    data = json.loads(capsys.readouterr().out)
    assert data["query"] == {"category": "bring", "object": "newspaper"}
    assert data["matches"][0]["case"] in ("bring-book", "fetch-book") and data["similar"]
    assert main(command) == 0
    assert json.loads(capsys.readouterr().out)["query"]["unknown"] == ["old"]
    assert main([*command, "--world", str(cabin.with_name("nowhere.toml"))]) == 2
    assert "no such world file" in capsys.readouterr().err


def test_cli_import_list_show_remove(db, tmp_path, capsys):
    on = ["--db", str(db)]
    assert main(["cases", "export", str(tmp_path / "out"), *on]) == 0
    assert main(["cases", "remove", "push-box", *on]) == 0
    assert main(["cases", "import", str(tmp_path / "out"), *on]) == 0
    assert f"imported 1, skipped {SHIPPED - 1} duplicates" in capsys.readouterr().out
    assert main(["cases", "list", *on]) == 0
    assert "push-box" in capsys.readouterr().out
    with CaseBase.open(db) as cb:
        cb.retain(replace(cb.get("push-box"), id="push-box-taught", object="crate"))
    assert main(["cases", "show", "push-box-taught", *on]) == 0
    assert "crate" in capsys.readouterr().out


# ---------------------------------------------------------------------- faults
_IMPORT_AND_STALL = """
import sys, time
from btcbr.casebase import CaseBase
def progress(stage, n, total):
    if stage == "store" and n >= total // 2:  # a batch of rows written, not committed
        print("halfway", flush=True)
        time.sleep(60)  # the test kills us here, inside the import's transaction
with CaseBase.open(sys.argv[1]) as cb:
    cb.import_paths([sys.argv[2]], progress=progress)
    print("done", flush=True)
"""

_RETAIN_LOOP = """
import sys
from dataclasses import replace
from btcbr.casebase import CaseBase
from btcbr.rtdl.model import AtomicAction, SubTask
prefix, n, barrier = sys.argv[2], int(sys.argv[3]), sys.argv[4]
import os, time
while barrier != "-" and not os.path.exists(barrier):
    time.sleep(0.01)
with CaseBase.open(sys.argv[1]) as cb:
    glass = cb.get("bring-glass-of-coke")
    for i in range(n):
        wait = SubTask("7", "Wait", actions=(AtomicAction("7.1", "Wait", str(i + 1)),))
        case = replace(glass, id=f"{prefix}-{i}", object=f"{prefix}_thing_{i}",
                       subtasks=glass.subtasks + (wait,))
        print(cb.retain(case).case_id, flush=True)
"""


def _python(code: str, *args: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, "-c", code, *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)


def test_sigkill_during_import_leaves_all_or_nothing(db, tmp_path):
    with CaseBase.open(db) as cb:
        glass = cb.get("bring-glass-of-coke")
    folder = tmp_path / "many"
    folder.mkdir()
    for i in range(200):
        (folder / f"v-{i:03d}.xml").write_bytes(dump(variant(glass, i)))
    proc = _python(_IMPORT_AND_STALL, str(db), str(folder))
    try:
        assert proc.stdout.readline().strip() == "halfway", proc.stderr.read()
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        proc.kill()
    assert integrity(db) == "ok"
    assert count(db) == SHIPPED  # none of it
    with CaseBase.open(db) as cb:
        assert cb.import_paths([folder]).imported == 200  # and the whole of it after
    assert integrity(db) == "ok" and count(db) == SHIPPED + 200


def test_sigkill_during_retains_loses_no_committed_case(db):
    CaseBase.open(db).close()
    proc = _python(_RETAIN_LOOP, str(db), "k", "500", "-")
    stored = []
    try:
        for _ in range(5):
            stored.append(proc.stdout.readline().strip())
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        proc.kill()
    assert integrity(db) == "ok"
    with CaseBase.open(db) as cb:
        assert set(stored) <= set(cb.ids())
        assert SHIPPED + 5 <= len(cb) < SHIPPED + 500


def test_two_processes_retaining_at_once_lose_no_case(db, tmp_path):
    CaseBase.open(db).close()
    barrier = tmp_path / "go"
    procs = [_python(_RETAIN_LOOP, str(db), p, "25", str(barrier)) for p in ("a", "b")]
    barrier.touch()
    outs = []
    for proc in procs:
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
        outs += out.split()
    assert len(outs) == 50
    assert integrity(db) == "ok"
    with CaseBase.open(db) as cb:
        assert set(outs) <= set(cb.ids())
        assert len(cb) == SHIPPED + 50


def test_content_keys_are_the_sha1_of_the_json_text():
    """`content_key` writes the JSON text itself (strings and ints; other values by the
    encoder; the usual feature columns by its template): on random values, quotes, escapes
    and non-ASCII included, the same key as the JSON encoder's text gives (stored keys must
    not change)."""
    import hashlib
    import json
    import random

    from btcbr.casebase.packed import FEATURE_COLUMNS
    from btcbr.casebase.store import content_key

    encode = json.JSONEncoder(ensure_ascii=False).encode
    rng = random.Random(5)
    alphabet = ["a", "é", '"', "\\", "\n", "\x01", "\u2028", "😀", " ", "/", "\t", "\x7f"]
    texts = [c for c in FEATURE_COLUMNS if c != "num_subtasks"]
    for _ in range(3000):
        keys = (texts if rng.random() < 0.5 else
                rng.sample([*texts[:3], '"q'], rng.randrange(5)))
        values = {k: "".join(rng.choice(alphabet) for _ in range(rng.randrange(5)))
                  for k in keys}
        if rng.random() < 0.75:
            values["num_subtasks"] = rng.choice([0, 7, -3, 10**20, True, 2.5, None])
        sig = "".join(rng.choice(alphabet) for _ in range(rng.randrange(8)))
        text = encode([sorted(values.items()), sig])
        assert content_key(values, sig) == hashlib.sha1(text.encode()).hexdigest()


def test_an_import_leaves_the_sqlite_wal_checkpointed(case_db, tmp_path):
    """An import's commits are copied from the WAL into the file by a thread of their own (the
    import does not wait on the disk for it; `settle`, and so `close`, does), and the
    connection checkpoints as before afterwards; the staging database is gone."""
    with CaseBase.open(case_db) as cb:
        glass = cb.get("bring-glass-of-coke")
        for i in range(30):
            (tmp_path / f"v-{i:02d}.xml").write_bytes(dump(variant(glass, i)))
        (before,) = cb.store._conn.execute("PRAGMA wal_autocheckpoint").fetchone()
        assert cb.import_paths([tmp_path]).imported == 30
        assert cb.store._conn.execute("PRAGMA wal_autocheckpoint").fetchone() == (before,)
        assert [d[1] for d in cb.store._conn.execute("PRAGMA database_list")] == ["main"]
        cb.store.settle()
        # the database file itself (read as it is, without its WAL) holds the import
        file = sqlite3.connect(f"{Path(case_db).resolve().as_uri()}?immutable=1", uri=True)
        assert file.execute("SELECT count(*) FROM cases").fetchone() == (SHIPPED + 30,)
        file.close()
