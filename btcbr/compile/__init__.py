"""RTDL case → running py_trees behaviour tree, plus exporters (dot/SVG/PNG, BT.CPP XML, outline).

    task = compile_case(case, resolve=casebase.get)   # CompileError before anything runs
    task.setup(robot=robot, dialogue=dialogue, emit=on_result)
    while task.status in (Status.INVALID, Status.RUNNING): task.tick(); robot.advance()

See `btcbr.compile.task.TaskTree` for recovery events and run-time changes.
"""

from __future__ import annotations

from typing import Any

from btcbr.compile.builder import Registry, Resolve, default_registry
from btcbr.compile.events import Alternative, DefaultRecover, GaveUp, Recover
from btcbr.compile.task import Failure, TaskTree
from btcbr.core.errors import CompileError
from btcbr.recovery import Repertoire
from btcbr.rtdl.expand import expand
from btcbr.rtdl.model import Case

__all__ = ["Alternative", "CompileError", "DefaultRecover", "Failure", "GaveUp", "Recover",
           "TaskTree", "compile_case"]


def compile_case(case: Case, registry: Registry | None = None, resolve: Resolve | None = None,
                 *, source: Any = None, recovery: Repertoire | None = None) -> TaskTree:
    """Compile `case` (CASEREF sub-tasks expanded through `resolve(case_id) -> Case`).

    `source` is the `SourceMap` from `btcbr.rtdl.load_with_source`, so errors name file:line.
    `recovery` is the default-recovery repertoire (None: the shipped one; `btcbr.recovery.NONE`
    compiles the case's own edges only).
    """
    registry = registry if registry is not None else default_registry()
    refs = [(i, st) for i, st in enumerate(case.subtasks) if st.case_ref]
    if refs and resolve is None:
        i, st = refs[0]
        path = getattr(source, "path", None) or f"case {case.id}"
        raise CompileError(f"sub-task {st.id} refers to case '{st.case_ref}' but no case base "
                           "was given to look it up", "compile with resolve=", path=path,
                           line=source.line(("st", i)) if source is not None else None)
    # RtdlError on a missing case or a cycle
    expanded = expand(case, resolve) if refs and resolve is not None else case
    return TaskTree(expanded, registry, source if expanded is case else None, recovery)
