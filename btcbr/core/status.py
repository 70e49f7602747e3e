"""The status vocabularies, as enums (each a `StrEnum`: its members compare equal to their words,
so traces and JSON keep the plain strings)."""

from __future__ import annotations

from enum import StrEnum


class State(StrEnum):
    """How a skill or a finished leaf stands; the same words as py_trees' `Status` values."""

    RUNNING = "RUNNING"
    SUCCESS = "SUCCESS"
    FAILURE = "FAILURE"


class RunState(StrEnum):
    """Where a `Run` of the manager is: planning, asking what the command leaves open (before
    retrieval), teaching an unknown task, running, done."""

    PLANNING = "planning"
    ASKING = "asking"
    TEACHING = "teaching"
    RUNNING = "running"
    DONE = "done"
