"""Teach by demonstration: the text a user types to show a task, turned into RTDL sub-tasks.

One sub-task per line (or separated by ";"), its actions after a colon:

    Find_object kitchen coke: FindLocationFromKB, FindLocationFromVision=far
    Move_to_location coke: InvokePathPlanner, Navigation
    Grasp_object coke coke: CalculateGraspType, GraspCylinder

The words before the colon are the sub-task name, then its TARGET, then its SHOBJECT (both
optional); each action is a taxonomy name with an optional `=VALUE`. Names are matched without
regard to case, so `navigation` works. Blank lines and lines starting with "#" are skipped.
Sub-task names, action names and VALUEs are checked here, so an error names the demonstration
line; the RTDL checks then run on the built case.
"""

from __future__ import annotations

import re

from btcbr import taxonomy
from btcbr.core.errors import CommandError
from btcbr.rtdl.model import AtomicAction, SubTask

FORMAT_HELP = ('one sub-task per line (or separated by ";") as "Sub_task [target] [object]: '
               'Action, Action=value, ...", e.g. "Move_to_location kitchen: InvokePathPlanner, '
               'Navigation; Grasp_object coke coke: CalculateGraspType, GraspCylinder"')

MAX_SUBTASKS = 100  # a household task shown by hand; the shipped cases have at most 6
_NUMBERING = re.compile(r"^\s*(\d+[.)]|[-*])\s+")
_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")


def parse_steps(text: str) -> tuple[SubTask, ...]:
    """The demonstrated sub-tasks, numbered 1, 2, … with actions 1.1, 1.2, …"""
    subtasks: list[SubTask] = []
    lines = [part for line in text.splitlines() for part in line.split(";")]
    for n, raw in enumerate(lines, start=1):
        line = _NUMBERING.sub("", raw).strip()
        if not line or line.startswith("#"):
            continue
        bad = _CONTROL.search(line)
        if bad is not None:
            raise CommandError(f"demonstration line {n} holds a control character "
                               f"(U+{ord(bad.group()):04X})", "type the steps as plain text")
        head, colon, tail = line.partition(":")
        if not colon:
            raise CommandError(f"demonstration line {n} has no ':' before its actions",
                               f"write it as {FORMAT_HELP}")
        words = head.split()
        if not words or len(words) > 3:
            raise CommandError(f"demonstration line {n}: '{head.strip()}' is not "
                               "'Sub_task [target] [object]'", f"write it as {FORMAT_HELP}")
        sid = str(len(subtasks) + 1)
        name = _subtask_name(words[0], n)
        actions: list[AtomicAction] = []
        for item in (a.strip() for a in tail.split(",")):
            if not item:
                continue
            action, _, value = item.partition("=")
            spec = taxonomy.action(_action_name(action, n))
            problem = spec.param.check(value.strip())
            if problem is not None:
                raise CommandError(f"demonstration line {n}: {spec.name}: {problem}",
                                   f"give a {spec.param.value} VALUE (see `btcbr actions`) or "
                                   "leave it out")
            actions.append(AtomicAction(f"{sid}.{len(actions) + 1}", spec.name, value.strip()))
        if not actions:
            raise CommandError(f"demonstration line {n} ({name}) has no actions",
                               "list its atomic actions after the ':'")
        subtasks.append(SubTask(sid, name, target=words[1] if len(words) > 1 else "",
                                object=words[2] if len(words) > 2 else "",
                                actions=tuple(actions)))
    if not subtasks:
        raise CommandError("the demonstration has no sub-tasks", f"give {FORMAT_HELP}")
    if len(subtasks) > MAX_SUBTASKS:
        raise CommandError(f"the demonstration has {len(subtasks)} sub-tasks (at most "
                           f"{MAX_SUBTASKS})", "teach the parts as tasks of their own first")
    return tuple(subtasks)


def _subtask_name(word: str, line: int) -> str:
    names = {name.lower(): name for name in taxonomy.subtasks()}
    if word.lower() in names:
        return names[word.lower()]
    from btcbr.core.names import did_you_mean

    hint = did_you_mean(word, taxonomy.subtasks())
    raise CommandError(f"demonstration line {line}: '{word}' is not a sub-task",
                       hint or "use a name from the sub-task catalogue (e.g. Move_to_location)")


def _action_name(word: str, line: int) -> str:
    word = word.strip().replace(" ", "")
    names = {name.lower(): name for name in taxonomy.actions()}
    if word.lower() in names:
        return names[word.lower()]
    from btcbr.core.names import did_you_mean

    hint = did_you_mean(word, taxonomy.actions())
    raise CommandError(f"demonstration line {line}: '{word}' is not an atomic action",
                       hint or "see `btcbr actions` for the names")
