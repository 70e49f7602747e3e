"""A unicode outline of a compiled tree with statuses, for terminals and logs.

    ⋯ bring-glass-of-coke
    ├── ✔ 1 Get_command
    │   └── ✔ 1.1 GetVoiceCommandFromUser
    ├── ⋯ 3 Move_to_location
    │   └── ↺ on failure of 3.3 back to 3.1, at most 3 times (1 used)
    │       ├── ✔ 3.1 InvokePathPlanner
    ...

✔ success, ✘ failure, ⋯ running, ○ not run (or waiting); ↺ marks a retry edge and ⤷ the
alternative of a step; ⟲ a step's default recovery and ⤷ ⟲ each policy it may run. Sub-tasks
that are done show ✔ even after a parent restarted.
"""

from __future__ import annotations

from py_trees import behaviour
from py_trees.common import Status

from btcbr.compile.recovery import DefaultRecovery, RecoveryHandler, expand_defaults
from btcbr.compile.structure import Fallback, RecoveryRetry, SubTaskSequence

SYMBOLS = {Status.SUCCESS: "✔", Status.FAILURE: "✘", Status.RUNNING: "⋯", Status.INVALID: "○"}


def symbol(node: behaviour.Behaviour) -> str:
    if isinstance(node, SubTaskSequence):
        if node.done:
            return SYMBOLS[Status.SUCCESS]
        if node.held:
            return SYMBOLS[Status.INVALID]
    return SYMBOLS[node.status]


def label(node: behaviour.Behaviour, values: bool = True) -> str:
    if isinstance(node, RecoveryRetry):
        r = node.recovery
        when = f" ({r.reason})" if r.reason else ""
        return (f"↺ on failure{when} of {r.step} back to {r.retry_from}, at most "
                f"{r.max_attempts} times ({node.attempts} used)")
    if isinstance(node, Fallback):
        r = node.recovery
        when = f" ({r.reason})" if r.reason else ""
        alt = r.alternative.id if r.alternative is not None else "?"
        return f"{symbol(node)} {r.step}, or on its failure{when} {alt} instead"
    if isinstance(node, DefaultRecovery):
        step_id = node.step_node.name.split(" ", 1)[0]
        return f"{symbol(node)} ⟲ {step_id} default recovery ({node.attempts} used)"
    if isinstance(node, RecoveryHandler):
        return f"{symbol(node)} ⟲ {node.policy.name}: {node.policy.doc}"
    text = f"{symbol(node)} {node.name}"
    step = getattr(node, "step", None)
    if values and step is not None:
        value = getattr(node, "value", "") or step.value
        if value:
            text += f" [{value}]"
    reason = getattr(node, "reason", "")
    if node.status is Status.FAILURE and reason:
        text += f" — {reason}"
    return text


def outline(root: behaviour.Behaviour, values: bool = True) -> str:
    """The tree under `root` (a `TaskTree`'s `tree.root`) as indented unicode lines."""
    expand_defaults(root)
    lines = [label(root, values)]

    def walk(node: behaviour.Behaviour, prefix: str) -> None:
        kids = list(node.children)
        for i, child in enumerate(kids):
            last = i == len(kids) - 1
            mark = "⤷ " if (isinstance(node, Fallback) and i == 1) or (
                isinstance(node, DefaultRecovery) and i > 0) else ""
            lines.append(f"{prefix}{'└── ' if last else '├── '}{mark}{label(child, values)}")
            walk(child, prefix + ("    " if last else "│   "))

    walk(root, "")
    return "\n".join(lines)

