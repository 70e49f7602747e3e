"""A fleet's case base on a real PostgreSQL server (the session's throwaway cluster): robots
writing at once, following each other without a restart, the server going away mid-run (the
outbox), passwords never shown, copying cases between bases, and migrating a version-1 file."""

from __future__ import annotations

import os
import sqlite3
import subprocess
import sys
from dataclasses import replace

import pytest

from btcbr.casebase import CaseBase, CaseBaseError, Queued, Stored, parse
from btcbr.casebase.store import SCHEMA_VERSION
from btcbr.cli import main
from btcbr.paths import CASES_DIR
from btcbr.rtdl.model import AtomicAction, SubTask

SHIPPED = len(list(CASES_DIR.glob("*.xml")))

_ROBOT = """
import sys, os, time
from dataclasses import replace
from btcbr.casebase import CaseBase, Duplicate
from btcbr.rtdl.model import AtomicAction, SubTask
url, name, n, barrier = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
while not os.path.exists(barrier):
    time.sleep(0.01)
with CaseBase.open(url, outbox=sys.argv[5]) as cb:
    glass = cb.get("bring-glass-of-coke")
    for i in range(n):
        # the same id for every robot: allocation must give each its own
        wait = SubTask("7", "Wait", actions=(AtomicAction("7.1", "Wait", f"{i + 1}"),))
        case = replace(glass, id="coke-fleet", object=f"{name}_thing_{i}",
                       subtasks=glass.subtasks + (wait,))
        print("retained", cb.retain(case).case_id, flush=True)
        # the same command taught by every robot, each its own way: ids patrol-*-taught-N
        taught = cb.teach("patrol the hallway", f"Wait: Wait={ord(name) * 100 + i}")
        print("taught", taught.id, flush=True)
        result = cb.retain(glass)  # a use of the same case by everyone at once
        assert isinstance(result, Duplicate), result
"""


def _robot(url: str, name: str, n: int, barrier, outbox) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", _ROBOT, url, name, str(n), str(barrier),
                             str(outbox)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=dict(os.environ, PYTHONUNBUFFERED="1"))


def test_four_robots_retaining_and_teaching_at_once_lose_nothing(pg_url, tmp_path):
    CaseBase.open(pg_url).close()
    barrier, n = tmp_path / "go", 6
    robots = [_robot(pg_url, name, n, barrier, tmp_path / f"{name}.outbox")
              for name in ("a", "b", "c", "d")]
    barrier.touch()
    ids = []
    for robot in robots:
        out, err = robot.communicate(timeout=300)
        assert robot.returncode == 0, err
        ids += [line.split()[1] for line in out.splitlines()]
    assert len(ids) == 4 * 2 * n
    assert len(set(ids)) == len(ids)  # no two writes got one id
    with CaseBase.open(pg_url) as cb:
        assert set(ids) <= set(cb.ids())  # no write lost
        assert len(cb) == SHIPPED + len(ids)
        assert cb.get("bring-glass-of-coke").metadata.usage == 4 * n  # every use counted


def test_a_robot_follows_what_another_wrote_without_a_restart(pg_url):
    with CaseBase.open(pg_url) as a, CaseBase.open(pg_url) as b:
        assert not b.similar_enough(b.retrieve(parse("water the plants"), k=1)[0])
        taught = a.teach("water the plants", "Move_to_location living_room: "
                                             "InvokePathPlanner, Navigation; Wait: Wait=5")
        best = b.retrieve(parse("water the plants"), k=1)[0]
        assert best.case.id == taught.id and b.similar_enough(best)
        a.retain(a.get(taught.id))
        assert b.get(taught.id).metadata.usage == 1
        b.retain(b.get(taught.id))
        a.remove(taught.id)
        assert taught.id not in b
        assert b.retrieve(parse("water the plants"), k=1)[0].case.id != taught.id


def test_the_server_going_away_mid_run_does_not_fail_the_task(pybullet_robot, tmp_path):
    """Stopped after the plan, the run still succeeds (the goal holds in the house); its
    retain waits in the outbox and is stored once the server is back."""
    from btcbr.casebase.pgcluster import Cluster
    from btcbr.cognition import load_profiles
    from btcbr.dialogue import Channel
    from btcbr.manager import Manager
    from btcbr.trace import Trace

    with Cluster() as pg:
        url = pg.create()
        with CaseBase.open(url, outbox=tmp_path / "outbox.db") as cb:
            pybullet_robot.reset(seed=1)  # the kitchen: adapted from another room, retained
            trace = Trace()
            run = Manager(cb, pybullet_robot, load_profiles()).start(
                "vacuum the kitchen", user="young-adult", dialogue=Channel(()), trace=trace)
            while run.step() and run.ticks < 3:
                pass
            pg.stop()
            while run.step():
                pass
            assert run.outcome.status == "SUCCESS", run.outcome.reason
            assert pybullet_robot.covered.get("kitchen")  # the floor the robot swept
            retain = [r for r in trace.records if r["kind"] == "retain"]
            assert retain and retain[0]["result"] == "queued", retain
            assert len(cb.outbox) == 1
            pg.start()
            cb.retrieve(parse("vacuum the kitchen"), k=1)  # reaches the server: sends it
            assert len(cb.outbox) == 0
        with CaseBase.open(url, outbox=tmp_path / "other.db") as other:
            assert run.outcome.retained in other


def test_retains_while_the_server_is_down_are_sent_when_it_is_back(tmp_path):
    from btcbr.casebase.pgcluster import Cluster

    with Cluster() as pg:
        url = pg.create()
        with CaseBase.open(url, outbox=tmp_path / "outbox.db") as cb:
            glass = cb.get("bring-glass-of-coke")
            pg.stop()
            assert cb.retrieve(parse("bring me a coke"), k=1)[0].case.id == glass.id
            moved = replace(glass, id="coke-in-the-hall",
                            context=replace(glass.context, location="hallway"))
            assert cb.retain(moved) == Queued("coke-in-the-hall")
            assert cb.retain(glass) == Queued(glass.id)
            assert len(cb.outbox) == 2
        pg.start()
        with CaseBase.open(url, outbox=tmp_path / "outbox.db") as cb:  # a restarted robot too
            cb.retrieve(parse("bring me a coke"), k=1)
            assert len(cb.outbox) == 0
            assert "coke-in-the-hall" in cb
            assert cb.get(glass.id).metadata.usage == 1


def test_connection_errors_are_one_line_and_never_show_the_password(tmp_path, capsys):
    url = f"postgresql://robot:s3cr%40t@/fleet?host={tmp_path}&password=hunter2"
    with pytest.raises(CaseBaseError) as error:
        CaseBase.open(url)
    text = str(error.value)
    assert "\n" not in text and "cannot connect" in text
    for secret in ("s3cr", "hunter2"):
        assert secret not in text
    assert "robot:***@" in text
    assert main(["cases", "list", "--db", url]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "s3cr" not in err and "hunter2" not in err


def test_cases_sync_copies_learned_cases_both_ways(pg_url, case_db, capsys):
    with CaseBase.open(case_db) as robot:
        taught = robot.teach("water the plants", "Wait: Wait=5")
    assert main(["cases", "sync", pg_url, "--db", str(case_db)]) == 0
    assert capsys.readouterr().out.strip() == f"copied 1, skipped {SHIPPED} duplicates"
    assert main(["cases", "sync", pg_url, "--db", str(case_db)]) == 0
    assert capsys.readouterr().out.strip() == f"copied 0, skipped {SHIPPED + 1} duplicates"
    with CaseBase.open(pg_url) as fleet:
        assert fleet.get(taught.id) == taught
        fleet.teach("patrol the hallway", "Wait: Wait=7")
    assert main(["cases", "sync", str(case_db), "--db", pg_url]) == 0
    assert "copied 1," in capsys.readouterr().out
    with CaseBase.open(case_db) as robot:
        other = robot.get("bring-glass-of-coke")
        clash = replace(other, context=replace(other.context, location="hallway"))
        robot.remove(other.id)
        assert isinstance(robot.retain(clash), Stored)
    assert main(["cases", "sync", pg_url, "--db", str(case_db)]) == 2  # same id, other content
    assert "already stored with other content" in capsys.readouterr().err
    with CaseBase.open(pg_url) as fleet:
        assert len(fleet) == SHIPPED + 2  # all or nothing: nothing of that sync


def test_a_version_1_file_is_migrated_in_place(case_db):
    with CaseBase.open(case_db) as cb:
        ids = cb.ids()
    with sqlite3.connect(case_db) as conn:  # back to version 1's tables
        for statement in ("DROP INDEX cases_rev", "DROP INDEX cases_content",
                          "ALTER TABLE cases DROP COLUMN rev",
                          "ALTER TABLE cases DROP COLUMN content", "DROP TABLE removed",
                          "DROP TABLE snapshot", "UPDATE btcbr_schema SET version = 1"):
            conn.execute(statement)
    with CaseBase.open(case_db) as cb:
        assert cb.ids() == ids
        assert cb.retrieve(parse("bring me a coke"), k=1)[0].case.id == "bring-glass-of-coke"
        assert cb.import_paths([CASES_DIR]).skipped == SHIPPED  # content keys filled in
        glass = cb.get("bring-glass-of-coke")
        wait = SubTask("7", "Wait", actions=(AtomicAction("7.1", "Wait", "3"),))
        assert isinstance(cb.retain(replace(glass, subtasks=glass.subtasks + (wait,))), Stored)
    with sqlite3.connect(case_db) as conn:
        assert conn.execute("SELECT version FROM btcbr_schema").fetchone()[0] == SCHEMA_VERSION


def test_packed_features_round_trip_and_refuse_damage():
    """Codes as wide as their words need (1, 2 bytes here), views of the blob; a blob of the
    old format or a cut one unpacks as None (the store rebuilds it from the rows)."""
    import numpy as np

    from btcbr.casebase.packed import build, pack, unpack

    rows = [(f"c-{i}", "bring", f"thing{i % 300}", "", "", "kitchen", "user",
             "" if i % 3 else "18:30", i % 7, i) for i in range(1000)]
    features = build(5, iter(rows))
    blob = pack(features)
    back = unpack(blob)
    assert back.revision == 5 and back.ids == features.ids and back.terms == features.terms
    assert [c.dtype.itemsize for c in back.codes] == [1, 2, 1, 1, 1, 1]
    for mine, theirs in zip(features.codes, back.codes, strict=True):
        assert np.array_equal(mine, theirs)
    assert back.minutes[0] == 18 * 60 + 30 and back.minutes[1] == -1
    assert back.usage.tolist() == list(range(1000))
    assert back.terms[1][back.codes[1][299]] == "thing299"
    assert unpack(blob[:len(blob) // 2]) is None
    assert unpack(b"btcbrF1\n" + blob[8:]) is None

