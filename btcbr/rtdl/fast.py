"""The import's fast path: one walk over a schema-valid tree that vouches for a good case.

`cases import` checks a million files; building each case's dataclasses and `SourceMap` costs
more than parsing and validating it. `vouch` walks the lxml tree once and applies the rules of
`check_case` to the usual shape (sub-tasks with their atomic actions; recovery edges are built
as the model and checked by `checks.recoveries_pass`, the same code `check_case` runs), reading
what a case base row needs. It never explains a problem: on a broken rule, a CASEREF (the
references between files need the model) or a missing CREATED time, it returns None and the
file takes the full path (`io.load_with_source` + `check_case`), whose message the user reads.
tests/test_rtdl_fast.py shows the two agree on every shipped case and on a broken file per rule.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache
from typing import NamedTuple

from lxml import etree

from btcbr import taxonomy
from btcbr.core.errors import RtdlError
from btcbr.rtdl import io
from btcbr.rtdl.checks import recoveries_pass
from btcbr.rtdl.model import RTDL_NAMESPACE, Recovery
from btcbr.rtdl.source import Key, SourceMap

_NS = f"{{{RTDL_NAMESPACE}}}"
_SUBTASK, _ACTION, _NUMAT, _RECOVERY = (f"{_NS}{t}" for t in (
    "SUBTASK", "ATOMICACTION", "NUMAT", "RECOVERY"))
_NUMST, _METADATA, _CONTEXT = (f"{_NS}{t}" for t in ("NUMST", "METADATA",
                                                     "CONTEXTINFORMATION"))
# the case's and its context's text features, by tag (as `io._case` reads them: first one)
_TEXTS = {f"{_NS}{t}": f for t, f in (
    ("CTASKCATEGORY", "category"), ("CHANDLINGOBJECT", "object"),
    ("OBJECTSTATE", "object_state"), ("CONTAINER", "container"),
    ("LOCATION", "location"), ("USER", "user"), ("TIME", "time"))}


class Vouched(NamedTuple):
    """What a case base row needs of a case that passes every check of `check_case`."""

    id: str
    line: int  # of its CASE element
    values: dict[str, str | int]  # `features.case_values` of the case
    steps: list[tuple[str, str, str]]  # (sub-task NAME, action NAME, VALUE): the signature
    source: str
    usage: int
    created: str


def vouch(data: bytes, name: str) -> Vouched | None:
    """The row's parts of the document `data` when the full path (`io.load_with_source`, then
    `check_case`) would accept it; None when it would not, or when it needs the full path."""
    try:
        root = io.parse(data, name)
    except RtdlError:
        return None
    if not io.schema_accepts(root):
        return None
    try:
        return _vouch(root)
    except (ValueError, TypeError):  # a count int() refuses: the full path says what
        return None


def _vouch(root: etree._Element) -> Vouched | None:
    values: dict[str, str | int] = dict.fromkeys(_TEXTS.values(), "")
    steps: list[tuple[str, str, str]] = []
    seen: dict[str, Key] = {}  # every step id of the case (check_case: each once)
    where = SourceMap()  # for recovery edges only (their ALTERNATIVEs' NUMAT counts)
    subtasks: list[str] = []
    recoveries: list[Recovery] = []
    declared = source = created = None
    usage = 0
    names, specs = taxonomy.subtasks(), taxonomy.actions()
    for child in root:
        tag = child.tag
        if tag == _SUBTASK:
            if not _subtask(child, ("st", len(subtasks)), seen, steps, where, names, specs):
                return None
            subtasks.append(child.get("ID"))
        elif tag == _RECOVERY:
            recoveries.append(io._recovery(child, ("r", len(recoveries)), where))
        elif tag == _NUMST:
            declared = int(child.text)
        elif tag == _CONTEXT:  # (the schema allows each element once: no first one to pick)
            for item in child:
                feature = _TEXTS.get(item.tag)
                if feature is not None:
                    values[feature] = (item.text or "").strip()
        elif tag == _METADATA:
            source = child.get("SOURCE", "hand-made")
            usage = int(child.get("USAGE", "0"))
            created = child.get("CREATED")
        else:
            feature = _TEXTS.get(tag)
            if feature is not None:
                values[feature] = (child.text or "").strip()
    if not created or declared != len(subtasks) or source is None:
        return None
    if recoveries and not recoveries_pass(recoveries, subtasks, ("r",), seen, where):
        return None
    values["num_subtasks"] = len(subtasks)
    return Vouched(root.get("ID"), root.sourceline, values, steps, source, usage, created)


@lru_cache(maxsize=4096)
def _fits(param: taxonomy.ParamType, value: str) -> bool:
    """`param.check(value)` finds nothing wrong (remembered: it costs more than the walk of
    an element, and an import meets the same few values a million times)."""
    return param.check(value) is None


def _subtask(el: etree._Element, key: Key, seen: dict[str, Key],
             steps: list[tuple[str, str, str]], where: SourceMap,
             names: Mapping[str, object], specs: Mapping[str, taxonomy.ActionSpec]) -> bool:
    """Whether one top-level SUBTASK passes `check_case`'s sub-task rules (`names`: the
    sub-task catalogue, `specs`: the actions); its steps added."""
    step_id, name = el.get("ID"), el.get("NAME")
    if step_id in seen or el.get("CASEREF") is not None or name not in names:
        return False
    seen[step_id] = key
    prefix = f"{step_id}."
    actions: list[str] = []
    recoveries: list[Recovery] = []
    declared = None
    for child in el:
        tag = child.tag
        if tag == _ACTION:
            action_id, action, value = child.get("ID"), child.get("NAME"), child.get("VALUE", "")
            spec = specs.get(action)
            if (action_id in seen or spec is None or action_id == prefix
                    or not action_id.startswith(prefix) or not _fits(spec.param, value)):
                return False
            seen[action_id] = key  # (which key is never read: only that the id was seen)
            actions.append(action_id)
            steps.append((name, action, value))
        elif tag == _NUMAT:
            declared = int(child.text)
        elif tag == _RECOVERY:
            recoveries.append(io._recovery(child, (*key, "r", len(recoveries)), where))
    if declared != len(actions):
        return False
    return not recoveries or recoveries_pass(recoveries, actions, (*key, "r"), seen, where)
