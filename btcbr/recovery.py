"""The default recovery repertoire (`btcbr/data/recovery.toml`) as data: policies and limits.

Beside the taxonomy because it is about atomic actions: which failures of which actions the
robot knows how to recover from, and with which steps. The compiler (`btcbr.compile.recovery`)
turns it into tree nodes; nothing here executes. A file with a mistake is refused with a
one-line error naming the file, the policy and what to do.
"""

from __future__ import annotations

import re
import string
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache, cached_property
from pathlib import Path
from typing import Any

from btcbr import taxonomy
from btcbr.core.errors import BtcbrError

RECOVERY_FILE = Path(__file__).parent / "data" / "recovery.toml"

#: What a diagnosis may name as a failure's cause (see the data file's header).
CAUSES = ("door", "person", "obstacle", "unknown", "reach", "slip", "absent", "unseen",
          "unheard")
#: The names a step's VALUE template may use.
TEMPLATE_NAMES = ("target", "object", "person", "door", "blocker", "place")

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


class RecoveryDataError(BtcbrError):
    """A recovery file that cannot be used."""


@dataclass(frozen=True)
class Limits:
    """Bounds on default recovery: attempts and simulated seconds, per step and per task."""

    step_attempts: int = 3
    task_attempts: int = 10
    step_seconds: float = 150.0
    task_seconds: float = 360.0
    nest: int = 0
    recovery_step_retries: int = 2


@dataclass(frozen=True)
class Policy:
    """One default recovery: when (actions, reasons, causes), what (steps), how often."""

    name: str
    doc: str
    actions: frozenset[str]
    reasons: frozenset[str]
    causes: frozenset[str]  # empty: any cause
    steps: tuple[tuple[str, str], ...]  # (atomic action, VALUE template)
    attempts: int
    learn: bool = False  # keep its steps in the executed case (a standing state of the house)
    object: str = ""  # SHOBJECT of its steps (a template, e.g. "{blocker}"); "" the step's own
    best_effort: frozenset[str] = frozenset()  # the actions of its steps that are skipped
    #   when they cannot be done (a move for a better view, backing off after a pull)

    def matches(self, action: str, reason: str, cause: str) -> bool:
        return (action in self.actions and reason in self.reasons
                and (not self.causes or cause in self.causes))

    def values(self, bindings: Mapping[str, str]) -> tuple[str, ...]:
        """The steps' VALUEs with the templates filled in (a missing name becomes '')."""
        return tuple(fill(v, bindings) for _, v in self.steps)


def fill(template: str, bindings: Mapping[str, str]) -> str:
    """`template` with its {names} filled in (a missing name becomes '')."""
    return string.Formatter().vformat(template, (), _Blank(bindings))


class _Blank(dict):
    def __init__(self, values: Mapping[str, str]) -> None:
        super().__init__(values)

    def __missing__(self, key: str) -> str:
        return ""


@dataclass(frozen=True)
class Repertoire:
    """The policies in priority order and the limits."""

    policies: tuple[Policy, ...]
    limits: Limits

    def for_action(self, action: str) -> tuple[Policy, ...]:
        """The policies that can fire for `action`, in priority order."""
        return self.by_action.get(action, ())

    @cached_property
    def by_action(self) -> dict[str, tuple[Policy, ...]]:
        """Action -> its policies: built once per repertoire (its data never changes), as the
        compiler asks for every step it builds."""
        table: dict[str, list[Policy]] = {}
        for p in self.policies:
            for action in p.actions:
                table.setdefault(action, []).append(p)
        return {action: tuple(ps) for action, ps in table.items()}


NONE = Repertoire((), Limits())  # no default recovery: a case runs with its own edges only


@cache
def default() -> Repertoire:
    """The shipped repertoire."""
    return load(RECOVERY_FILE)


def load(path: str | Path) -> Repertoire:
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as error:
        raise RecoveryDataError(f"cannot read the recovery file: {error}",
                                "give a readable TOML file", path=str(path)) from None
    except tomllib.TOMLDecodeError as error:
        raise RecoveryDataError(f"not TOML: {error}", "fix the syntax", path=str(path)) from None
    return parse(raw, str(path))


def parse(raw: Mapping[str, Any], where: str = "recovery data") -> Repertoire:
    def bad(what: str, todo: str) -> RecoveryDataError:
        return RecoveryDataError(what, todo, path=where)

    extra = set(raw) - {"limits", "policy"}
    if extra:
        raise bad(f"unknown table '{sorted(extra)[0]}'", "use [limits] and [[policy]]")
    lim = dict(raw.get("limits", {}))
    fields = Limits.__dataclass_fields__
    for key, value in lim.items():
        if key not in fields:
            raise bad(f"[limits] has no '{key}'", f"use {', '.join(fields)}")
        if not isinstance(value, int | float) or isinstance(value, bool) or value < 0:
            raise bad(f"[limits] {key} = {value!r} is not a number >= 0", "give a number")
    limits = Limits(**{k: type(getattr(Limits, k))(v) for k, v in lim.items()})
    actions = taxonomy.actions()
    policies: list[Policy] = []
    seen: set[str] = set()
    for i, row in enumerate(raw.get("policy", [])):
        name = row.get("name", "")
        label = f"policy #{i + 1} ({name or 'no name'})"
        if not isinstance(name, str) or not _NAME.match(name) or name in seen:
            raise bad(f"{label}: name must be a new lower_case word", "give it its own name")
        seen.add(name)
        unknown = set(row) - {"name", "doc", "actions", "reasons", "causes", "steps", "attempts",
                              "learn", "object", "best_effort"}
        if unknown:
            raise bad(f"{label}: unknown key '{sorted(unknown)[0]}'",
                      "use name, doc, actions, reasons, causes, steps, attempts, learn, object, "
                      "best_effort")
        if not isinstance(row.get("learn", False), bool):
            raise bad(f"{label}: learn = {row['learn']!r}", "write learn = true or false")
        for key in ("actions", "reasons", "causes"):
            if not isinstance(row.get(key, []), list):
                raise bad(f"{label}: {key} must be a list", f"write {key} = [\"...\"]")
        for action in row.get("actions", []):
            if action not in actions:
                raise bad(f"{label}: unknown atomic action '{action}'",
                          "use a name from `btcbr actions`")
        for cause in row.get("causes", []):
            if cause not in CAUSES:
                raise bad(f"{label}: unknown cause '{cause}'", f"use {', '.join(CAUSES)}")
        obj = row.get("object", "")
        if not isinstance(obj, str) or _template_problem(obj):
            raise bad(f"{label}: object = {obj!r}: {_template_problem(str(obj)) or 'not text'}",
                      f"write a name or {', '.join('{' + n + '}' for n in TEMPLATE_NAMES)}")
        steps = []
        for step in row.get("steps", []):
            if (not isinstance(step, list) or len(step) != 2
                    or not all(isinstance(s, str) for s in step)):
                raise bad(f"{label}: a step must be [\"Action\", \"VALUE\"]", "fix the step")
            action, value = step
            if action not in actions:
                raise bad(f"{label}: unknown atomic action '{action}' in steps",
                          "use a name from `btcbr actions`")
            problem = _template_problem(value)
            if problem:
                raise bad(f"{label}: VALUE '{value}' {problem}",
                          f"write {', '.join('{' + n + '}' for n in TEMPLATE_NAMES)} placeholders")
            if "{" not in value:
                wrong = actions[action].param.check(value)
                if wrong:
                    raise bad(f"{label}: {action}: {wrong}", "fix the VALUE")
            steps.append((action, value))
        best_effort = row.get("best_effort", False)
        if best_effort is True:
            best_effort = [a for a, _ in steps]
        if best_effort is False:
            best_effort = []
        if not isinstance(best_effort, list) or not set(best_effort) <= {a for a, _ in steps}:
            raise bad(f"{label}: best_effort = {row['best_effort']!r}",
                      "write best_effort = true (every step) or a list of its steps' actions")
        attempts = row.get("attempts", 1)
        if not isinstance(attempts, int) or isinstance(attempts, bool) or attempts < 1:
            raise bad(f"{label}: attempts = {attempts!r}", "give a whole number >= 1")
        policies.append(Policy(name, str(row.get("doc", "")), frozenset(row.get("actions", [])),
                               frozenset(row.get("reasons", [])),
                               frozenset(row.get("causes", [])), tuple(steps), attempts,
                               row.get("learn", False), obj, frozenset(best_effort)))
    return Repertoire(tuple(policies), limits)


def _template_problem(text: str) -> str:
    """What is wrong with a template's {names}, or ''."""
    try:
        used = [f for _, f, _, _ in string.Formatter().parse(text) if f is not None]
    except ValueError:
        return "has an unpaired brace"
    wrong = [f for f in used if f not in TEMPLATE_NAMES]
    return f"uses {{{wrong[0]}}}" if wrong else ""
