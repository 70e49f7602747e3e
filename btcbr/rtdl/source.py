"""Where each part of a loaded case sat in its file, so later checks can say `path:line`.

The model classes stay pure data (equal whatever file they came from); the lines live here,
keyed by the part's position in the model, which is unambiguous even when ids repeat:
`()` is the case, `("st", 2)` its third sub-task, `("st", 2, "a", 0)` that sub-task's first action,
`("st", 2, "r", 0)` its first recovery edge, `("r", 0)` the case's first recovery edge and
`("r", 0, "alt")` that edge's ALTERNATIVE sub-task (its own parts continue the same way).
"""

from __future__ import annotations

from dataclasses import dataclass, field

Key = tuple[object, ...]


@dataclass
class SourceMap:
    """Lines of the parts of one case, and the NUMST/NUMAT counts its file declared."""

    path: str | None = None
    lines: dict[Key, int] = field(default_factory=dict)
    declared: dict[Key, tuple[int, int]] = field(default_factory=dict)  # key -> (count, line)

    def line(self, key: Key) -> int | None:
        """The line of `key`, or of its nearest enclosing part that has one."""
        while True:
            if key in self.lines:
                return self.lines[key]
            if not key:
                return None
            key = key[:-1]
