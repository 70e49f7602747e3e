"""What a finished leaf reports: the manager turns it into trace records and run-time facts."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from btcbr.core.status import State


@dataclass(frozen=True)
class ActionResult:
    """One finished execution of a leaf."""

    step_id: str
    action: str
    value: str
    subtask_id: str
    subtask_name: str
    status: State  # SUCCESS or FAILURE
    reason: str = ""
    detail: str = ""
    result: Mapping[str, Any] = field(default_factory=dict)
