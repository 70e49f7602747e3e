"""Bench: the same episode headless (`Manager.run`, what `btcbr run` does) and in the dashboard
(headless Textual `run_test`, pace "max", the real wall clock), same seed, same answer.

Prints each side's median wall time over a few repeats, checks that both produced the same trace
(the same run), and ends with one JSON line: {"tui_over_headless": …, …}. Goal: ≤ 1.5×.

    python bench/tui.py [--repeats 3] [--command "Bring me a coke"] [--answer "..."]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import py_trees

from btcbr.casebase import CaseBase
from btcbr.cognition import load_profiles
from btcbr.dialogue import Channel
from btcbr.manager import Manager
from btcbr.sim import PyBulletRobot
from btcbr.trace import Trace
from btcbr.tui.app import DashboardApp


def fresh_manager(robot: PyBulletRobot, seed: int, db: Path) -> Manager:
    """Same start every time: the robot reset to the seed, a new case base, a clean board."""
    robot.reset(seed)
    py_trees.blackboard.Blackboard.clear()
    if db.exists():
        db.unlink()
    return Manager(CaseBase.open(db), robot, load_profiles(None))


def headless(manager: Manager, command: str, answer: str) -> tuple[float, list[dict]]:
    trace = Trace()
    start = time.perf_counter()
    outcome = manager.run(command, user="young-adult", dialogue=Channel([answer]), trace=trace)
    elapsed = time.perf_counter() - start
    assert outcome.status == "SUCCESS", outcome.reason
    return elapsed, trace.records


async def _in_tui(manager: Manager, command: str, answer: str) -> tuple[float, list[dict]]:
    app = DashboardApp(manager, "young-adult", answers=(answer,))
    app.pace.set_max()
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        start = time.perf_counter()
        app.submit(command)
        while app.session.active:
            await asyncio.sleep(0.001)
        elapsed = time.perf_counter() - start
        await pilot.pause()
        run = app.session.run
    assert run.outcome.status == "SUCCESS", run.outcome.reason
    return elapsed, run.trace.records


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--command", default="Bring me a coke")
    parser.add_argument("--answer", default="A can of coke is also OK")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    robot = PyBulletRobot(seed=args.seed)
    heads, tuis, same = [], [], True
    with tempfile.TemporaryDirectory() as tmp:
        db = Path(tmp) / "cases.db"
        for _ in range(args.repeats):
            manager = fresh_manager(robot, args.seed, db)
            h_time, h_records = headless(manager, args.command, args.answer)
            manager.casebase.close()
            manager = fresh_manager(robot, args.seed, db)
            t_time, t_records = asyncio.run(_in_tui(manager, args.command, args.answer))
            manager.casebase.close()
            heads.append(h_time)
            tuis.append(t_time)
            same = same and h_records == t_records
    actions = sum(1 for r in h_records if r["kind"] == "action")
    robot.close()
    head, tui = statistics.median(heads), statistics.median(tuis)
    sim = h_records[-1]["t"]
    print(f"episode: {args.command!r}, answer {args.answer!r}, seed {args.seed}: "
          f"{sim:.1f} s simulated, {actions} actions, {h_records[-1]['ticks']} ticks")
    print(f"headless (Manager.run):          median {head * 1000:8.1f} ms over {args.repeats}")
    print(f"dashboard (run_test, pace max):  median {tui * 1000:8.1f} ms over {args.repeats}")
    print(f"same trace in both: {same}")
    ratio = tui / head
    print(f"tui / headless = {ratio:.2f}x (goal <= 1.5x)")
    print(json.dumps({"tui_over_headless": round(ratio, 3), "headless_ms": round(head * 1000, 1),
                      "tui_ms": round(tui * 1000, 1), "same_trace": same,
                      "sim_seconds": sim, "repeats": args.repeats}))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
