"""Bench: the same episode headless (`Manager.run`, what `btcbr run` does) and in the dashboard
(headless Textual `run_test`, pace "max", the real wall clock), same seed, same answer.

Prints each side's median wall time over a few repeats (the order alternates, so neither side
always runs on a warm cache), checks that both produced the same trace (the same run), and ends
with one JSON line: {"tui_over_headless": …, …}. Goal: ≤ 1.5×.

At pace "max" the dashboard redraws once per `max_budget` wall seconds of ticking (0.25 s: four
frames a second); the same episode is also timed at 20 frames a second (0.05 s) to show what
the redraws themselves cost.

    python bench/tui.py [--repeats 5] [--command "Bring me a coke"] [--answer "..."]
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

DEFAULT_BUDGET = DashboardApp.__init__.__kwdefaults__["max_budget"]
FAST_FRAMES = 0.05


def fresh_manager(robot: PyBulletRobot, seed: int, db: Path) -> Manager:
    """Same start every time: the robot reset to the seed, a new case base, a clean board."""
    robot.reset(seed)
    py_trees.blackboard.Blackboard.clear()
    if db.exists():
        db.unlink()
    return Manager(CaseBase.open(db), robot, load_profiles(None))


def headless(manager: Manager, command: str, answer: str) -> tuple[float, float, list[dict]]:
    trace = Trace()
    start, cpu = time.perf_counter(), time.process_time()
    outcome = manager.run(command, user="young-adult", dialogue=Channel([answer]), trace=trace)
    elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu
    assert outcome.status == "SUCCESS", outcome.reason
    return elapsed, cpu, trace.records


async def _in_tui(manager: Manager, command: str, answer: str,
                  max_budget: float) -> tuple[float, float, list[dict]]:
    app = DashboardApp(manager, "young-adult", answers=(answer,), max_budget=max_budget)
    app.pace.set_max()
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        start, cpu = time.perf_counter(), time.process_time()
        app.submit(command)
        while app.session.active:
            await asyncio.sleep(0.001)
        elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu
        await pilot.pause()
        run = app.session.run
    assert run.outcome.status == "SUCCESS", run.outcome.reason
    return elapsed, cpu, run.trace.records


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--command", default="Bring me a coke")
    parser.add_argument("--answer", default="A can of coke is also OK")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    robot = PyBulletRobot(seed=args.seed)
    budgets = (DEFAULT_BUDGET, FAST_FRAMES)
    times: dict[str, list[float]] = {"headless": [], **{str(b): [] for b in budgets}}
    cpus: dict[str, list[float]] = {side: [] for side in times}
    same = True
    with tempfile.TemporaryDirectory() as tmp:
        db = Path(tmp) / "cases.db"

        def measure(side: str) -> list[dict]:
            manager = fresh_manager(robot, args.seed, db)
            try:
                if side == "headless":
                    elapsed, cpu, records = headless(manager, args.command, args.answer)
                else:
                    elapsed, cpu, records = asyncio.run(
                        _in_tui(manager, args.command, args.answer, float(side)))
            finally:
                manager.casebase.close()
            times[side].append(elapsed)
            cpus[side].append(cpu)
            return records

        for n in range(args.repeats):
            sides = list(times) if n % 2 == 0 else list(reversed(times))
            traces = {side: measure(side) for side in sides}
            reference = traces["headless"]
            same = same and all(records == reference for records in traces.values())
    robot.close()
    actions = sum(1 for r in reference if r["kind"] == "action")
    head = statistics.median(times["headless"])
    tui = statistics.median(times[str(DEFAULT_BUDGET)])
    fast = statistics.median(times[str(FAST_FRAMES)])
    print(f"episode: {args.command!r}, answer {args.answer!r}, seed {args.seed}: "
          f"{reference[-1]['t']:.1f} s simulated, {actions} actions, "
          f"{reference[-1]['ticks']} ticks")
    print(f"headless (Manager.run):                   median {head * 1000:8.1f} ms")
    print(f"dashboard, pace max, 4 frames/s (default): median {tui * 1000:8.1f} ms")
    print(f"dashboard, pace max, 20 frames/s:          median {fast * 1000:8.1f} ms")
    print(f"({args.repeats} repeats each; same trace on every run: {same})")
    ratio = tui / head
    cpu_ratio = (statistics.median(cpus[str(DEFAULT_BUDGET)])
                 / statistics.median(cpus["headless"]))
    print(f"CPU time of this process, dashboard / headless: {cpu_ratio:.2f}x "
          "(less sensitive to other load on the machine)")
    print(f"tui / headless = {ratio:.2f}x (goal <= 1.5x); at 20 frames/s {fast / head:.2f}x")
    print(json.dumps({"tui_over_headless": round(ratio, 3),
                      "tui_over_headless_cpu": round(cpu_ratio, 3),
                      "tui_over_headless_20fps": round(fast / head, 3),
                      "headless_ms": round(head * 1000, 1), "tui_ms": round(tui * 1000, 1),
                      "tui_20fps_ms": round(fast * 1000, 1), "same_trace": same,
                      "sim_seconds": reference[-1]["t"], "repeats": args.repeats}))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
