"""Each run owns its state: two managers with two robots, interleaved tick by tick in one
process, produce the same traces (and houses) as each run alone."""

from __future__ import annotations

import shutil

import pytest

from btcbr.casebase import CaseBase
from btcbr.cognition import load_profiles
from btcbr.dialogue import Channel
from btcbr.manager import Manager
from btcbr.sim import PyBulletRobot
from btcbr.trace import Trace

COKE = ("Bring me a coke", ("A can of coke is also OK",), "young-adult", 1)
CUP = ("bring me a cup", (), "elder", 2)


@pytest.fixture(scope="module")
def second_robot():
    robot = PyBulletRobot(seed=0)
    yield robot
    robot.close()


def start(robot, seeded, tmp_path, name, job):
    command, answers, user, seed = job
    robot.reset(seed=seed)
    db = tmp_path / f"{name}.db"
    shutil.copy(seeded, db)
    manager = Manager(CaseBase.open(db), robot, load_profiles())
    return manager.start(command, user=user, dialogue=Channel(answers), trace=Trace())


def test_two_interleaved_runs_match_each_run_alone(pybullet_robot, second_robot, seeded,
                                                   tmp_path):
    robots = (pybullet_robot, second_robot)
    alone = []
    for i, (robot, job) in enumerate(zip(robots, (COKE, CUP), strict=True)):
        run = start(robot, seeded, tmp_path, f"alone{i}", job)
        while run.step():
            pass
        alone.append((run.trace.records, robot.given.copy(), robot.held))

    runs = [start(robot, seeded, tmp_path, f"both{i}", job)
            for i, (robot, job) in enumerate(zip(robots, (COKE, CUP), strict=True))]
    going = [True, True]
    while any(going):
        going = [going[i] and runs[i].step() for i in range(2)]
    together = [(run.trace.records, robot.given.copy(), robot.held)
                for run, robot in zip(runs, robots, strict=True)]

    for run in runs:
        assert run.outcome.status == "SUCCESS", run.outcome.reason
    assert together[0][1] == {"coke_can": "user"} and together[1][1] == {"cup": "user"}
    assert together == alone


def test_the_dashboard_starts_each_command_in_a_fresh_house_and_writes_a_trace_each(
        pybullet_robot, fresh, tmp_path):
    from btcbr.trace import load
    from btcbr.tui.session import Session

    pybullet_robot.reset(seed=1)
    start_pose = list(pybullet_robot.pose)
    manager = Manager(CaseBase.open(fresh), pybullet_robot, load_profiles())
    session = Session(manager, "young-adult", lambda record: None, tmp_path / "run.jsonl",
                      answers=COKE[1])
    for _ in range(2):
        run = session.submit("Bring me a coke")
        assert pybullet_robot.given == {} and pybullet_robot.pose == start_pose  # fresh house
        while session.step():
            pass
        assert run.outcome.status == "SUCCESS", run.outcome.reason
        assert pybullet_robot.given == {"coke_can": "user"}
    first, second = load(tmp_path / "run.jsonl"), load(tmp_path / "run-2.jsonl")
    assert [r["kind"] for r in (first[0], first[-1], second[0], second[-1])] == [
        "command", "done", "command", "done"]
    assert any(r["kind"] == "ask" for r in first) and not any(r["kind"] == "ask" for r in second)

    session.keep_house = True  # the explicit choice: continue in this house
    session.submit("Bring me a coke")
    assert pybullet_robot.given == {"coke_can": "user"}
    session.close()
    manager.casebase.close()
