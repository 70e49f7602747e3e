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
    """`text` with control characters (ESC, NUL, BEL …) shown as `\\x1b` escapes, so a hostile
    name or answer cannot clear, recolour or garble the user's terminal."""
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", text)


_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")  # C0/C1 controls but tab, newline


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
