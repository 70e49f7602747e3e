"""The `btcbr` command. Each sub-command lives in its own module and registers itself here.

Errors a user can cause (`BtcbrError`) print as one line on stderr and exit 2; nothing else
is caught, so a real bug still shows its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from btcbr import __version__
from btcbr.errors import BtcbrError

# Modules with `register(subparsers)`; each sets `func` on its parsers.
COMMAND_MODULES = ("cases", "actions", "tree", "run", "tui")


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


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except BtcbrError as error:
        print(f"btcbr: {error}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print("btcbr: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
