"""The atomic-action taxonomy (Table 2) and the sub-task catalogue (Table 1), as data.

The actions themselves are listed in `btcbr/data/taxonomy.toml`; this module loads them once and
knows how to check an action's `VALUE` against its parameter type. Nothing here executes.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from enum import StrEnum
from functools import cache
from pathlib import Path

TAXONOMY_FILE = Path(__file__).parent / "data" / "taxonomy.toml"

CATEGORIES = ("movement", "grasping", "interaction", "vision")
VERIFICATIONS = ("vision", "sound", "force_tactile", "internal")

_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")
_NUMBER = re.compile(r"^-?(\d+(\.\d*)?|\.\d+)$")


class ParamType(StrEnum):
    """The type of an atomic action's VALUE. `check` says what is wrong, or None when it fits."""

    NONE = "none"  # VALUE must be empty
    PLACE = "place"  # a world name (room, furniture, object, person, door); empty = sub-task TARGET
    PLACE_PAIR = "place_pair"  # "a|b"
    OBJECT = "object"  # an object name; empty = sub-task SHOBJECT
    FIELD = "field"  # far | near
    GRASP = "grasp"  # cylinder | box | sphere | pinch; empty = the computed grasp type
    MANNER = "manner"  # normally | politely; empty = from the user profile
    ARM_POSE = "arm_pose"  # stow | behind | ready | carry | present
    SOUND = "sound"  # doorbell | knock | call | any
    CAPABILITY = "capability"  # grippers | payload | sensors | battery | arm; empty = all
    SECONDS = "seconds"  # a number >= 0
    METERS = "meters"  # a number > 0
    DEGREES = "degrees"  # a number
    TEXT = "text"  # any text

    def check(self, value: str) -> str | None:
        # by the value's text: reading `ParamType.X` goes through the Enum metaclass's attribute
        # hook and hashing a member is a Python call, and every compile checks every step
        v = value.strip()
        kind = self._value_
        if kind == "none":
            return None if not v else "takes no VALUE"
        if kind == "text":
            return None
        choices = _CHOICES.get(kind)
        if choices is not None:
            if not v or v in choices:
                return None
            return f"VALUE '{v}' is not one of {', '.join(choices)}"
        if kind in ("place", "object"):
            return None if not v or _NAME.match(v) else (
                f"VALUE '{v}' is not a name (lower-case letters, digits, '_' or '-')")
        if kind == "place_pair":
            parts = v.split("|")
            if len(parts) == 2 and all(_NAME.match(p) for p in parts):
                return None
            return f"VALUE '{v}' is not two names separated by '|'"
        if not _NUMBER.match(v):
            return f"VALUE '{v}' is not a number ({kind})"
        number = float(v)
        if kind == "seconds" and number < 0:
            return f"VALUE '{v}' is negative (seconds)"
        if kind == "meters" and number <= 0:
            return f"VALUE '{v}' is not a positive distance (meters)"
        return None


_CHOICES: dict[str, tuple[str, ...]] = {  # by the type's value (see `check`)
    ParamType.FIELD.value: ("far", "near"),
    ParamType.GRASP.value: ("cylinder", "box", "sphere", "pinch"),
    ParamType.MANNER.value: ("normally", "politely"),
    ParamType.ARM_POSE.value: ("stow", "behind", "ready", "carry", "present"),
    ParamType.SOUND.value: ("doorbell", "knock", "call", "any"),
    ParamType.CAPABILITY.value: ("grippers", "payload", "sensors", "battery", "arm"),
}


@dataclass(frozen=True)
class ActionSpec:
    """One atomic action of the taxonomy."""

    name: str
    category: str
    verification: str
    param: ParamType
    skill: str
    description: str


@dataclass(frozen=True)
class SubTaskSpec:
    """One sub-task of the catalogue (Table 1 and what the household tasks need)."""

    name: str
    description: str


SUBTASKS: tuple[SubTaskSpec, ...] = (
    SubTaskSpec("Find_object", "Find the location of an object"),
    SubTaskSpec("Move_to_location", "Navigate to the location"),
    SubTaskSpec("Grasp_object", "Grasp an object"),
    SubTaskSpec("Throw_object", "Release an object while moving arm"),
    SubTaskSpec("Open_door", "Open a door"),
    SubTaskSpec("Close_door", "Close a door"),
    SubTaskSpec("Handover_object", "Hand over an object"),
    SubTaskSpec("Place_object", "Put an object down somewhere"),
    SubTaskSpec("Wait", "Wait for a moment"),
    SubTaskSpec("Get_command", "Get a command from the user"),
    SubTaskSpec("Push_object", "Push an object"),
    SubTaskSpec("Pull_object", "Pull an object"),
    SubTaskSpec("Vacuum_area", "Vacuum the floor of a room"),
    SubTaskSpec("Guide_person", "Lead a person to a place"),
    SubTaskSpec("Find_person", "Find where a person is"),
    SubTaskSpec("Ask_user", "Ask the user a question and take the answer"),
    SubTaskSpec("Check_object", "Inspect the state of an object"),
    SubTaskSpec("Dock", "Go back to the docking station"),
)


@cache
def actions() -> dict[str, ActionSpec]:
    """All atomic actions by name, in taxonomy order."""
    with TAXONOMY_FILE.open("rb") as f:
        raw = tomllib.load(f)
    specs = {}
    for row in raw["action"]:
        spec = ActionSpec(row["name"], row["category"], row["verification"],
                          ParamType(row["param"]), row["skill"], row["description"])
        assert spec.category in CATEGORIES and spec.verification in VERIFICATIONS, spec
        specs[spec.name] = spec
    return specs


def action(name: str) -> ActionSpec:
    return actions()[name]


@cache
def subtasks() -> dict[str, SubTaskSpec]:
    return {s.name: s for s in SUBTASKS}
