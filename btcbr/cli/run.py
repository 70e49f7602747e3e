"""`btcbr run COMMAND`: serve one command headless in the PyBullet house, print the log."""

from __future__ import annotations

import argparse
import contextlib
import gc
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from btcbr.cli.cases import db_option

if TYPE_CHECKING:
    from btcbr.dialogue import Question
    from btcbr.trace import Record


def add_session_options(parser: argparse.ArgumentParser) -> None:
    """Options shared by `run` and `tui`: who the user is, which house, which case base."""
    parser.add_argument("--user", default="young-adult",
                        help="user profile id (btcbr/cases/users.toml)")
    parser.add_argument("--users", type=Path, help="another user profile file (TOML)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (same seed, same trace)")
    from btcbr.sim.faults import describe as describe_faults

    parser.add_argument("--faults", default="", metavar="SPEC",
                        help=f"fault injection, e.g. 'vision_near=1x,grasp=0.3': "
                             f"{describe_faults()}")
    parser.add_argument("--world", type=Path, help="another house file (TOML)")
    parser.add_argument("--groot2", nargs="?", const="1667", metavar="[HOST:]PORT",
                        help="publish the running tree to Groot2 (or btview) on this port "
                             "(default 1667, and PORT+1; host 127.0.0.1)")
    db_option(parser)


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("run", help="serve one command in the simulated house",
                            description="Parse, retrieve, adapt, compile and execute a command; "
                                        "exit 0 on success, 1 on failure, 2 on bad input.")
    parser.add_argument("command", help='what the user says, e.g. "Bring me a coke"')
    add_session_options(parser)
    parser.add_argument("--answer", action="append", default=[], metavar="TEXT",
                        help="scripted answer to the robot's next question (repeatable)")
    parser.add_argument("--interactive", action="store_true",
                        help="ask the robot's questions on this terminal")
    parser.add_argument("--trace", type=Path, help="write the trace as JSON lines here")
    parser.add_argument("--trace-frames", action="store_true",
                        help="with --trace run.jsonl: keep every camera frame the looks used, as "
                             "PNG (RGB, depth, segmentation) in run.frames/ beside it")
    parser.add_argument("--quiet", action="store_true", help="print only the outcome")
    parser.set_defaults(func=run)


def open_session(args: argparse.Namespace):
    """Case base, robot, profiles and manager for `run` and `tui` (bad input → BtcbrError)."""
    from btcbr.casebase import CaseBase
    from btcbr.cognition import load_profiles
    from btcbr.core.errors import CommandError
    from btcbr.manager import Manager
    from btcbr.sim import PyBulletRobot

    profiles = load_profiles(args.users)
    if args.user not in profiles:
        raise CommandError(f"unknown user '{args.user}'",
                           f"use one of {', '.join(sorted(profiles))} or give --users FILE")
    casebase = CaseBase.open(args.db)
    robot = PyBulletRobot(args.world, seed=args.seed, faults=args.faults)
    manager = Manager(casebase, robot, profiles)
    # What a session loads (house, case base, rule networks) lives as long as the process:
    # frozen, the cycle collector no longer walks it on every older-generation collection
    # (~0.1-0.3 ms of a 3 ms plan, bench/plan.py does the same); today's garbage goes first
    gc.collect()
    gc.freeze()
    return manager


def _ask_on_terminal(question: Question) -> str | None:
    """Ask on stdin; None once stdin has ended (Ctrl-D, a used-up pipe): nobody can answer."""
    choices = f" [{'/'.join(question.choices)}]" if question.choices else ""
    print(f"robot: {question.text}{choices}")
    try:
        if question.kind == "demonstration":
            print("(one sub-task per line; an empty line ends)")
            lines: list[str] = []
            try:
                while (line := input("> ")).strip():
                    lines.append(line)
            except EOFError:
                if not lines:
                    raise
            return "\n".join(lines)
        return input("you: ")
    except EOFError:
        print()
        return None


def groot2_observers(args: argparse.Namespace, stack: contextlib.ExitStack) -> tuple:
    """The Groot2 publisher's observer, if --groot2 asks for one (closed with `stack`)."""
    if args.groot2 is None:
        return ()
    from btcbr.groot2 import Groot2Publisher, parse_address

    host, port = parse_address(args.groot2)
    publisher = stack.enter_context(Groot2Publisher(port, host))
    print(f"btcbr: Groot2 can watch the tree at {publisher.address}", flush=True)
    return (publisher.after_step,)


def run(args: argparse.Namespace) -> int:
    from btcbr.casebase.command import check_command

    check_command(args.command)  # before the house is built: bad text fails at once
    with contextlib.ExitStack() as stack:
        observers = groot2_observers(args, stack)
        return _serve(args, observers)


def _serve(args: argparse.Namespace, observers: tuple) -> int:
    from btcbr.core.errors import CommandError
    from btcbr.dialogue import Channel
    from btcbr.trace import Trace, line

    if args.trace_frames and args.trace is None:
        raise CommandError("--trace-frames keeps the frames beside the trace",
                           "give --trace FILE too")
    manager = open_session(args)
    trace = Trace(args.trace)
    if args.trace_frames:
        from btcbr.sim.frames import FrameRecorder, frames_folder

        robot = manager.robot
        robot.frame_listeners.append(FrameRecorder(frames_folder(args.trace), lambda: robot.time))
    counter = iter(range(1, 10_000))

    def show(record: Record) -> None:
        print(line(next(counter), record), flush=True)

    if not args.quiet:
        trace.listeners.append(show)
    dialogue = Channel(args.answer, responder=_ask_on_terminal if args.interactive else None)
    try:
        current = manager.start(args.command, user=args.user, dialogue=dialogue, trace=trace)
        more = True
        while more:  # Manager.run's loop, with the observers after each tick
            more = current.step()
            for observe in observers:
                observe(current)
        outcome = current.outcome
    finally:
        trace.close()
        manager.robot.close()
        manager.casebase.close()
    if outcome.status == "SUCCESS" and outcome.case_id is None:
        print(f"btcbr: done — nothing to do: {outcome.reason}")
        return 0
    if outcome.status == "SUCCESS":
        print(f"btcbr: done — {args.command!r} succeeded with case {outcome.case_id}")
        return 0
    print(f"btcbr: failed — {outcome.reason}", file=sys.stderr)
    return 1
