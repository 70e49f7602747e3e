"""`btcbr tui`: the operator dashboard in this terminal (see btcbr.tui)."""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from btcbr.cli.run import add_session_options, groot2_observers, open_session


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "tui", help="the operator dashboard: run commands and watch them live",
        description="Type a command and watch the pipeline live: behaviour tree, dialogue, "
                    "retrieval, adaptations, map, blackboard and event log. Keys are in the "
                    "footer (F1 back to the command box, F2 pause, F3 step, F4/F5 "
                    "slower/faster, F6 export the tree, F7 replay a trace, F8 fresh house / "
                    "continue in this house, F9 save the camera frames, F10 next panel, Ctrl+Q "
                    "quit). Every panel at 120x40 and up; from 80x24, one panel group at a "
                    "time under tabs. Each command starts in the house as its world file "
                    "describes it unless you choose to continue in the one the last command "
                    "left.")
    add_session_options(parser)
    parser.add_argument("--trace", type=Path,
                        help="write each run's trace as JSON lines: the first here, the next "
                             "ones as NAME-2.jsonl, NAME-3.jsonl …")
    parser.add_argument("--keep-house", action="store_true",
                        help="start each command in the house the last one left (F8 toggles)")
    parser.add_argument("--replay", type=Path, metavar="TRACE",
                        help="open a saved trace (btcbr run --trace) for replay")
    parser.add_argument("--paused", action="store_true", help="start with the clock paused")
    parser.add_argument("--export-dir", type=Path, default=Path("."),
                        help="where F6 writes the tree (.dot and .svg) and F9 the camera "
                             "frames; default: here")
    parser.set_defaults(func=tui)


def tui(args: argparse.Namespace) -> int:
    from btcbr.trace import load
    from btcbr.tui.app import DashboardApp
    from btcbr.tui.replay import Replay

    replay = Replay(load(args.replay), str(args.replay)) if args.replay else None
    with contextlib.ExitStack() as stack:
        observers = groot2_observers(args, stack)
        manager = open_session(args)
        try:
            app = DashboardApp(manager, args.user, paused=args.paused, trace_path=args.trace,
                               export_dir=args.export_dir, replay=replay, observers=observers,
                               keep_house=args.keep_house)
            app.run()
        finally:
            manager.robot.close()
            manager.casebase.close()
    return 0
