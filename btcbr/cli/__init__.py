"""The `btcbr` command. Each sub-command lives in its own module and registers itself here.

Errors a user can cause (`BtcbrError`) print as one line on stderr and exit 2; nothing else
is caught, so a real bug still shows its traceback.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import sys

from btcbr import __version__
from btcbr.core.errors import BtcbrError

# Modules with `register(subparsers)`; each sets `func` on its parsers.
COMMAND_MODULES = ("cases", "actions", "tree", "run", "tui", "camera")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="btcbr", description="Plan and run home-service robot tasks by case-based reasoning.")
    parser.add_argument("--version", action="version", version=f"btcbr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(f"btcbr.cli.{name}")
        except ModuleNotFoundError as missing:
            if missing.name != f"btcbr.cli.{name}":
                raise
            continue  # that command is not built yet
        module.register(sub)
    return parser


# Writing the output failed for a reason outside btcbr (a full disk, a dead terminal).
_OUTPUT_ERRNOS = {errno.ENOSPC, errno.EIO, errno.EDQUOT, errno.EROFS}


def main(argv: list[str] | None = None) -> int:
    _tolerant_stdout()
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        return int(args.func(args) or 0)
    except BtcbrError as error:
        print(f"btcbr: {error}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:  # Ctrl-C, also while the modules load: no traceback
        print("btcbr: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `btcbr actions | head`: the reader has what it wanted
        _quiet_stdout()
        return 0
    except OSError as error:
        if error.errno not in _OUTPUT_ERRNOS or error.filename is not None:
            raise  # a real bug keeps its traceback
        _quiet_stdout()
        print(f"btcbr: cannot write the output ({error.strerror}) — free some space or send "
              "it elsewhere", file=sys.stderr)
        return 2


def _tolerant_stdout() -> None:
    """On a terminal that cannot show '○', '—' or 'ö' (ASCII, cp1252), show '?' instead of
    failing with UnicodeEncodeError half-way through the output."""
    for stream in (sys.stdout, sys.stderr):
        if hasattr(stream, "reconfigure") and (stream.encoding or "").lower() not in (
                "utf-8", "utf8"):
            try:
                stream.reconfigure(errors="replace")
            except (AttributeError, ValueError, OSError):
                pass


def _quiet_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush cannot fail again."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):
        pass


if __name__ == "__main__":
    sys.exit(main())
