"""Blackboard keys shared by the leaves, the manager and the dashboard (one place, no typos),
and `Scope`: one run's own part of the py_trees blackboard.

The keys below are written in the default namespace `/btcbr` (what a leaf uses when nobody gives
it another, e.g. in a unit test). Each `Run` of the manager has its own namespace (`/run/3`):
its tree's leaves, its parameters and its command live there (`scoped(key, namespace)`), so two
runs in one process never see each other's state.
"""

from __future__ import annotations

from typing import Any

import py_trees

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
GREETED = f"{NAMESPACE}/greeted"  # the people greeted in this run (a retry does not greet again)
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


def scoped(key: str, namespace: str) -> str:
    """`key` (one of the names above, in `/btcbr`) in `namespace`: '/btcbr/held' → '/run/3/held'."""
    return key if namespace == NAMESPACE else namespace + key[len(NAMESPACE):]


class Scope:
    """A namespace of the py_trees blackboard, read and written in place (its storage): the
    namespace is the run's own, so no client's access control has anything to guard there (a
    leaf's own keys are checked by the leaf), and a client with its registrations cost more
    than a first tick's other writes. Keys are given and listed by their default names (`HELD`,
    `param_key("3.2")`)."""

    def __init__(self, namespace: str = NAMESPACE) -> None:
        self.namespace = namespace

    def key(self, key: str) -> str:
        return scoped(key, self.namespace)

    def set(self, key: str, value: Any) -> None:
        py_trees.blackboard.Blackboard.storage[scoped(key, self.namespace)] = value

    def get(self, key: str, default: Any = None) -> Any:
        return py_trees.blackboard.Blackboard.storage.get(scoped(key, self.namespace), default)

    def unset(self, key: str) -> None:
        py_trees.blackboard.Blackboard.storage.pop(self.key(key), None)

    def items(self) -> list[tuple[str, Any]]:
        """Every entry of this namespace as (default name, value), in key order."""
        prefix = self.namespace + "/"
        return sorted((NAMESPACE + "/" + k[len(prefix):], v)
                      for k, v in py_trees.blackboard.Blackboard.storage.items()
                      if k.startswith(prefix))

    def clear(self) -> None:
        """Forget every entry of this namespace (a run ends, or starts afresh)."""
        storage = py_trees.blackboard.Blackboard.storage
        for name in [k for k in storage if k.startswith(self.namespace + "/")]:
            del storage[name]
