"""Seeded fault injection: parsing, rates, the count form, determinism, and real skills failing."""

from __future__ import annotations

import pytest

from btcbr.core.errors import CommandError
from btcbr.core.robot import State
from btcbr.sim import FAULTS, FaultInjector, parse_faults


@pytest.fixture
def robot(pybullet_robot):
    yield pybullet_robot
    pybullet_robot.reset(seed=0, faults="")


def test_parse_rates_and_counts():
    faults = parse_faults("grasp=0.3, vision_near=1x")
    assert faults["grasp"].rate == 0.3 and faults["vision_near"].count == 1
    assert parse_faults("") == {}
    for bad in ("grasp", "flying=0.2", "grasp=2", "grasp=-1x", "grasp=lots"):
        with pytest.raises(CommandError):
            parse_faults(bad)
    assert set(FAULTS) >= {"vision_far", "vision_near", "grasp", "preshape", "path_blocked",
                           "navigation", "handover", "arm_plan", "door"}


def test_rates_are_met_and_deterministic():
    draws = [FaultInjector("grasp=0.3", seed=4) for _ in range(2)]
    seqs = [[f.fires("grasp") for _ in range(2000)] for f in draws]
    assert seqs[0] == seqs[1]
    assert 0.26 < sum(seqs[0]) / 2000 < 0.34
    other = FaultInjector("grasp=0.3", seed=5)
    assert [other.fires("grasp") for _ in range(2000)] != seqs[0]
    # streams are per name: adding another fault does not shift this one
    both = FaultInjector("grasp=0.3,navigation=0.5", seed=4)
    mixed = []
    for _ in range(2000):
        both.fires("navigation")
        mixed.append(both.fires("grasp"))
    assert mixed == seqs[0]
    assert not FaultInjector("", 4).fires("grasp")


def test_count_form_fails_exactly_the_first_n():
    f = FaultInjector("vision_near=2x", seed=9)
    assert [f.fires("vision_near") for _ in range(5)] == [True, True, False, False, False]
    assert "injected" in f.detail("vision_near")


def test_navigation_faults_at_the_expected_rate(robot):
    robot.reset(seed=11, faults="navigation=0.3")
    robot.run("locate_kb", target="coke")
    outcomes = [robot.run("plan_path", target="coke") for _ in range(300)]
    failed = [s for s in outcomes if s.state is State.FAILURE]
    assert all(s.reason == "no_path" and "injected" in s.detail for s in failed)
    assert 0.22 < len(failed) / 300 < 0.38
    robot.reset(seed=11, faults="navigation=0.3")
    robot.run("locate_kb", target="coke")
    again = [robot.run("plan_path", target="coke").state for _ in range(300)]
    assert again == [s.state for s in outcomes]


def test_near_vision_fails_exactly_once(robot):
    robot.reset(seed=3, faults="vision_near=1x")
    robot.run("locate_kb", target="coke")
    robot.run("follow_path", path=robot.run("plan_path", target="coke").result["path"])
    first = robot.run("look", target="coke", field="near")
    assert first.state is State.FAILURE and first.reason == "not_visible"
    assert "injected" in first.detail
    second = robot.run("look", target="coke", field="near")
    assert second.state is State.SUCCESS and second.result["found"] == "coke_can"


def test_grasp_fault_really_drops_the_object(robot):
    robot.reset(seed=0, faults="grasp=1x")
    robot.run("locate_kb", target="coke")
    robot.run("follow_path", path=robot.run("plan_path", target="coke").result["path"])
    robot.run("look", target="coke", field="near")
    st = robot.run("grasp", object="coke")
    assert st.state is State.FAILURE and st.reason == "slipped" and "injected" in st.detail
    assert robot.held is None
    assert robot.run("look", target="coke", field="near").state is State.SUCCESS
    assert robot.run("grasp", object="coke").result["held"] == "coke_can"


@pytest.mark.parametrize("spec, skill, params, reason", [
    ("path_blocked=1x", "follow_path", None, "path_blocked"),
    ("arm_plan=1x", "arm_plan", {"object": "coke"}, "out_of_reach"),
    ("vision_far=1x", "look", {"target": "coke", "field": "far"}, "not_visible"),
    ("door=1x", "open_door", {"door": "bedroom_door"}, "out_of_reach"),
    ("listen=1x", "listen", {"sound": "any", "timeout": 1}, "not_heard"),
])
def test_each_fault_fails_its_skill(robot, spec, skill, params, reason):
    robot.reset(seed=0, faults=spec)
    robot.run("locate_kb", target="coke")
    if params is None:
        params = {"path": robot.run("plan_path", target="coke").result["path"]}
    st = robot.run(skill, **params)
    assert st.state is State.FAILURE and st.reason == reason and "injected" in st.detail
