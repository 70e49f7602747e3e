"""Several RTDL errors at once, so one run of `validate` reports every problem, not the first.

`RtdlErrors` is itself an `RtdlError` (callers that catch one catch both); its own message is the
first problem plus a count, and `errors` holds every one-line error for the CLI to print.
"""

from __future__ import annotations

from collections.abc import Sequence

from btcbr.core.errors import RtdlError


class RtdlErrors(RtdlError):
    """One or more `RtdlError`s found together (in one file or across many)."""

    def __init__(self, errors: Sequence[RtdlError]) -> None:
        self.errors: list[RtdlError] = [e for err in errors for e in flatten(err)]
        if not self.errors:
            raise ValueError("RtdlErrors needs at least one error")
        first = self.errors[0]
        more = len(self.errors) - 1
        todo = first.todo + (f" (and {more} more problem{'s' * (more > 1)})" if more else "")
        super().__init__(first.what, todo, path=first.path, line=first.line)


def flatten(error: RtdlError) -> list[RtdlError]:
    """The single errors inside `error` (itself, unless it bundles several)."""
    return list(error.errors) if isinstance(error, RtdlErrors) else [error]
