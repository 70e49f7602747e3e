"""Errors a user can cause. Each carries a one-line message: `where: what is wrong — what to do`.

The CLI prints `str(error)` and exits 2, never a traceback.
"""

from __future__ import annotations

import re


class BtcbrError(Exception):
    """Base of every error caused by user input (files, commands, answers, options)."""

    exit_code = 2

    def __init__(self, what: str, todo: str = "", *, path: str | None = None,
                 line: int | None = None) -> None:
        self.what, self.todo, self.path, self.line = what, todo, path, line
        super().__init__(self.message)

    @property
    def message(self) -> str:
        where = ""
        if self.path:  # None or "": no place to name
            where = f"{self.path}:{self.line}: " if self.line is not None else f"{self.path}: "
        text = f"{where}{self.what}"
        if self.todo:
            text += f" — {self.todo}"
        return printable(" ".join(text.split()))  # always one line, safe on a terminal


def printable(text: str) -> str:
    """`text` with control characters (ESC, NUL, BEL …) shown as `\\x1b` escapes and
    bidirectional overrides as `\\u202e`, so a hostile name or answer cannot clear, recolour,
    garble or visually reorder the user's terminal."""
    return _CONTROL.sub(_escaped, text)


def _escaped(match: re.Match[str]) -> str:
    code = ord(match.group())
    return f"\\x{code:02x}" if code <= 0xFF else f"\\u{code:04x}"


# C0/C1 controls but tab and newline; the Unicode bidirectional marks, embeddings, overrides and
# isolates (a "Trojan Source" command would otherwise print reordered)
_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200e\u200f\u202a-\u202e"
                      r"\u2066-\u2069]")


class RtdlError(BtcbrError):
    """A malformed, hostile or semantically wrong RTDL document."""


class CaseBaseError(BtcbrError):
    """A case base that cannot be opened, read or written."""


class CompileError(BtcbrError):
    """A case that cannot become a behaviour tree (unknown action, bad value)."""


class WorldError(BtcbrError):
    """A world (house) file that cannot be loaded."""


class CommandError(BtcbrError):
    """A command-line option or command text that makes no sense."""
