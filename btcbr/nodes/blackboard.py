"""Blackboard keys shared by the leaves, the manager and the dashboard (one place, no typos).

Everything lives under the `/btcbr` namespace of the py_trees blackboard.
"""

from __future__ import annotations

NAMESPACE = "/btcbr"

PERCEPTION = f"{NAMESPACE}/perception"  # last `look` result (dict: found, type, container, ...)
OBJECTS = f"{NAMESPACE}/objects"  # dict name -> last known {type, container, pose, room, how}
PATH = f"{NAMESPACE}/path"  # last planned path: list of (x, y)
PATH_TARGET = f"{NAMESPACE}/path_target"  # the world name the path leads to
GRASP_TYPE = f"{NAMESPACE}/grasp_type"  # computed grasp type (cylinder, box, ...)
ARM_PLAN = f"{NAMESPACE}/arm_plan"  # last arm motion plan result
HELD = f"{NAMESPACE}/held"  # name of the held object, or None
CAPABILITIES = f"{NAMESPACE}/capabilities"  # dict of the robot's capabilities, once introspected
USER_PROFILE = f"{NAMESPACE}/user_profile"  # dict, put there by the manager before the run
MANNER = f"{NAMESPACE}/manner"  # handover manner decided for this user (normally | politely)
SPEED_LIMIT = f"{NAMESPACE}/speed_limit"  # m/s cap on base motion set by the needs model, or None
ANSWER = f"{NAMESPACE}/answer"  # last answer from the user: {question, text}
COVERAGE_GOAL = f"{NAMESPACE}/coverage_goal"  # share of a room's floor to vacuum (the case's goal)
COMMAND = f"{NAMESPACE}/command"  # the command text being served
FAILURE = f"{NAMESPACE}/failure"  # last leaf failure: {step, action, reason, detail}
EVENTS = f"{NAMESPACE}/events"  # list of leaf results the manager drains each tick


def param_key(step_id: str) -> str:
    """Where a run-time parameter override for a step lives ("3.2" -> /btcbr/params/s3_2)."""
    return f"{NAMESPACE}/params/s{step_id.replace('.', '_')}"
