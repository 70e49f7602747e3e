"""Default recovery without a simulator: the data, the diagnosis, the wrapper's budgets."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from py_trees.common import Status
from test_compile_helpers import ScriptedRegistry, run, subtask

from btcbr.compile import DefaultRecover, compile_case
from btcbr.compile.recovery import Cause, Learned, diagnose, with_learned
from btcbr.recovery import RecoveryDataError, default, parse
from btcbr.rtdl.checks import check_case
from btcbr.rtdl.model import Case, Recovery

pytestmark = pytest.mark.usefixtures("clean_blackboard")

KB = {"bedroom_door": {"kind": "door"}, "guest": {"kind": "person"},
      "box": {"kind": "object", "type": "box"}, "coke_can": {"kind": "object", "type": "coke",
                                                              "on": "kitchen_table"}}


def move(*edges: Recovery) -> Case:
    return Case("t", "bring", "coke", subtasks=(
        subtask("1", "Move_to_location", "InvokePathPlanner", "Navigation",
                recoveries=edges),))


def test_the_shipped_repertoire_loads_and_names_only_taxonomy_actions():
    rep = default()
    assert rep.limits.step_attempts >= 1 and rep.limits.task_attempts >= rep.limits.step_attempts
    names = [p.name for p in rep.policies]
    assert len(names) == len(set(names))
    assert {"replan", "open_door", "wait_for_person", "reposition", "regrasp", "find_person",
            "relook", "ask_again"} <= set(names)


@pytest.mark.parametrize(("raw", "says"), [
    ({"policy": [{"name": "x", "actions": ["Fly"], "reasons": ["no_path"]}]},
     "unknown atomic action 'Fly'"),
    ({"policy": [{"name": "x", "actions": ["Navigation"], "steps": [["Wait", "{when}"]]}]},
     "uses {when}"),
    ({"policy": [{"name": "x", "actions": ["Navigation"], "causes": ["gremlins"]}]},
     "unknown cause 'gremlins'"),
    ({"policy": [{"name": "x", "steps": [["Wait", "soon"]]}]}, "is not a number"),
    ({"limits": {"step_attempts": -1}}, "is not a number >= 0"),
    ({"policy": [{"name": "x"}, {"name": "x"}]}, "own name"),
    ({"policy": [{"name": "x", "steps": [["Wait", "1"]], "best_effort": ["GoBackward"]}]},
     "best_effort = ['GoBackward']"),
])
def test_a_bad_recovery_file_is_refused_in_one_line(raw, says):
    with pytest.raises(RecoveryDataError) as error:
        parse(raw, "r.toml")
    assert says in str(error.value) and str(error.value).startswith("r.toml: ")
    assert "\n" not in str(error.value)


def leaf(reason, **result):
    return SimpleNamespace(reason=reason, result=result)


def test_the_cause_is_what_the_robot_perceived_never_a_guess():
    assert diagnose(leaf("no_path", door="bedroom_door"), KB) == Cause("door", "bedroom_door")
    assert diagnose(leaf("path_blocked", blocker="guest"), KB) == Cause("person", "guest")
    assert diagnose(leaf("path_blocked", blocker="box"), KB) == Cause("obstacle", "box")
    assert diagnose(leaf("path_blocked", blocker="a wall"), KB) == Cause("obstacle", "a wall")
    # a failure that names nothing (an injected fault, no path) blames nothing
    assert diagnose(leaf("no_path", target="bedroom"), KB) == Cause("unknown")
    assert diagnose(leaf("slipped"), KB) == Cause("slip")
    assert diagnose(leaf("out_of_reach"), KB) == Cause("reach")


def test_a_failed_step_runs_the_policy_then_itself_again():
    reg = ScriptedRegistry(failures={"1.2": ["path_blocked"]})
    task = compile_case(move(), reg)
    events = []
    task.listeners.append(events.append)
    run(task)
    assert task.status is Status.SUCCESS
    assert reg.order == ["1.1", "1.2", "1.2/replan.1", "1.2"]
    (fired,) = events
    assert isinstance(fired, DefaultRecover)
    assert (fired.step, fired.policy, fired.cause, fired.default) == ("1.2", "replan", "unknown",
                                                                       True)
    assert ("1.2/replan.1", "kitchen") in reg.started  # {target}: the step's place


def test_a_recovery_step_that_fails_is_tried_again_in_place():
    reg = ScriptedRegistry(failures={"1.2": ["path_blocked"], "1.2/replan.1": ["no_path"]})
    task = compile_case(move(), reg)
    run(task)
    assert task.status is Status.SUCCESS
    assert reg.order == ["1.1", "1.2", "1.2/replan.1", "1.2/replan.1", "1.2"]


def test_a_recovery_step_stopped_by_the_world_is_not_tried_again_in_place():
    """The same move meets the same box: the recovery has failed, the next one starts."""
    reg = ScriptedRegistry(failures={"1.2": ["path_blocked"],
                                     "1.2/replan.1": ["no_path:obstacle:box"]})
    task = compile_case(move(), reg)
    events = []
    task.listeners.append(events.append)
    run(task)
    assert task.status is Status.SUCCESS
    assert [(e.policy, e.attempt) for e in events] == [("replan", 1), ("replan", 2)]


def test_a_best_effort_move_that_cannot_be_made_is_skipped_and_the_look_runs_again():
    case = Case("t", "bring", "coke", subtasks=(
        subtask("1", "Find_object", "FindLocationFromVision=far"),))
    reg = ScriptedRegistry(failures={"1.1": ["not_visible"] * 3,
                                     "1.1/back_off.3": ["path_blocked:obstacle:a wall"] * 5})
    task = compile_case(case, reg)
    events = []
    task.listeners.append(events.append)
    run(task)
    assert task.status is Status.SUCCESS
    assert [e.policy for e in events] == ["look_again", "look_again", "back_off"]
    assert reg.order[-5:] == ["1.1", "1.1/back_off.1", "1.1/back_off.2", "1.1/back_off.3", "1.1"]


def test_only_the_best_effort_steps_of_a_policy_are_skipped():
    """move_blocker: backing off after the pull may meet the sofa (the box is moved: plan from
    here); a pull that cannot be made is the policy failing, and the next one tries."""
    policy = next(p for p in default().policies if p.name == "move_blocker")
    assert policy.best_effort == {"GoBackward"}
    everything = parse({"policy": [{"name": "x", "steps": [["Wait", "1"], ["GoLeft", "0.2"]],
                                    "best_effort": True}]}).policies[0]
    assert everything.best_effort == {"Wait", "GoLeft"}
    assert parse({"policy": [{"name": "x", "steps": [["Wait", "1"]]}]}).policies[0] \
        .best_effort == frozenset()
    reg = ScriptedRegistry(failures={"1.1": ["no_path:obstacle:box"],
                                     "1.1/move_blocker.6": ["path_blocked:obstacle:sofa"] * 3})
    task = compile_case(move(), reg)
    events = []
    task.listeners.append(events.append)
    run(task)
    assert task.status is Status.SUCCESS
    assert [e.policy for e in events] == ["move_blocker"]
    assert reg.order[-3:] == ["1.1/move_blocker.6", "1.1", "1.2"]
    reg = ScriptedRegistry(failures={"1.1": ["no_path:obstacle:box"] * 2,
                                     "1.1/move_blocker.5": ["path_blocked:obstacle:sofa"]})
    task = compile_case(move(), reg)
    events = []
    task.listeners.append(events.append)
    run(task)
    assert [getattr(e, "policy", "") for e in events][:2] == ["move_blocker", "move_blocker_left"]


def test_a_best_effort_way_that_cannot_be_planned_is_not_driven():
    """relook: the way to where the object should be is blocked; its Navigation is skipped
    with it (it would fail for want of a path, in place, again and again), the look runs."""
    case = Case("t", "bring", "coke", subtasks=(
        subtask("1", "Find_object", "FindLocationFromVision=far"),))
    reg = ScriptedRegistry(failures={"1.1": ["not_visible"] * 4,
                                     "1.1/back_off.3": ["path_blocked:obstacle:a wall"] * 5,
                                     "1.1/relook.2": ["no_path:obstacle:box"] * 5})
    task = compile_case(case, reg)
    run(task)
    assert task.status is Status.SUCCESS
    assert reg.order[-4:] == ["1.1", "1.1/relook.1", "1.1/relook.2", "1.1"]


def test_attempts_run_out_with_a_clear_final_reason():
    reg = ScriptedRegistry(failures={"1.2": ["path_blocked"] * 50})
    task = compile_case(move(), reg)
    events = []
    task.listeners.append(events.append)
    run(task, limit=2000)
    assert task.status is Status.FAILURE
    assert task.failure.step == "1.2" and task.failure.reason == "path_blocked"
    fired = [e for e in events if isinstance(e, DefaultRecover)]
    replan = next(p for p in default().policies if p.name == "replan")
    assert len(fired) == min(replan.attempts, default().limits.step_attempts)
    assert "gave up" in events[-1].why and "replan" in events[-1].why


@pytest.mark.parametrize("edge, failures", [
    # an edge for a reason: that reason goes to the edge; other reasons to the defaults
    (Recovery("1.2", reason="path_blocked", retry_from="1.1", max_attempts=1),
     ["path_blocked", "no_path"]),
    # an edge for every reason with one retry: the second failure is the defaults'
    (Recovery("1.2", retry_from="1.1", max_attempts=1), ["path_blocked", "path_blocked"]),
], ids=["edge-for-its-reason-first", "defaults-once-the-edge-gives-up"])
def test_the_cases_own_edge_comes_first_then_the_defaults(edge, failures):
    """The case's own edge takes the failure it is for first; the defaults take the rest."""
    reg = ScriptedRegistry(failures={"1.2": failures})
    task = compile_case(move(edge), reg)
    events = []
    task.listeners.append(events.append)
    run(task)
    assert [type(e).__name__ for e in events] == ["Recover", "DefaultRecover"]
    assert reg.order == ["1.1", "1.2", "1.1", "1.2", "1.2/replan.1", "1.2"]
    assert task.status is Status.SUCCESS


def test_learned_steps_go_before_the_step_that_needed_them():
    case = move(Recovery("1.2", reason="path_blocked", retry_from="1.1", max_attempts=1))
    learned = with_learned(case, [Learned("1.2", (("InvokePathPlanner", "bedroom_door"),
                                                   ("Navigation", "bedroom_door"),
                                                   ("OpenDoor", "bedroom_door")))])
    (st,) = learned.subtasks
    assert [(a.id, a.name) for a in st.actions] == [
        ("1.1", "InvokePathPlanner"), ("1.2", "InvokePathPlanner"), ("1.3", "Navigation"),
        ("1.4", "OpenDoor"), ("1.5", "Navigation")]
    assert (st.recoveries[0].step, st.recoveries[0].retry_from) == ("1.5", "1.1")
    check_case(learned)
