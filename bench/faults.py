"""How often a task still reaches its goal when every fault can fire: a seeded fault campaign.

Five task kinds (bring a coke, bring a cup, guide the guest, throw the can away, fetch the
book), each over seeds 0..N-1, with *every* fault name of `btcbr.sim.faults` at one rate; rates
0, 0.1, 0.2, 0.3 and 0.5. Every episode runs the full pipeline (retrieve, adapt, compile, tick
in the PyBullet house) from a fresh case base holding the shipped cases (a copy of one seeded
at the start). An episode succeeds
only when the task's goal holds in the world afterwards (who holds what, where the guest is,
whether the can lies in the wastebasket: checked here, from the world) and btcbr's own goal check
(`btcbr.goals`, its `verify` record) agrees, whatever the tree reported.

The baseline, measured in the same run: the same episodes at 0.2 and 0.5 with the case's own
recovery edges only (no default recovery), which is what btcbr did before the repertoire.

    python bench/faults.py [--quick] [--seeds N] [--rates 0.2,0.5] [--no-baseline]

Prints, per rate: success rate, recoveries per episode (case edges and default), mean extra
simulated time over the fault-free run of the same task and seed, crashes (an exception) and
hangs (the run hit the manager's tick limit); `--rates` always includes rate 0, that reference.
Last line: one JSON object with success_at_0_2,
success_at_0_5, crashes, hangs and the baseline's figures.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import shutil
import statistics
import tempfile
import time
import traceback
from collections.abc import Callable
from pathlib import Path

from btcbr.casebase import CaseBase
from btcbr.cognition import load_profiles
from btcbr.dialogue import Channel
from btcbr.manager import Manager
from btcbr.recovery import NONE
from btcbr.sim import PyBulletRobot
from btcbr.sim.faults import FAULTS
from btcbr.trace import Trace

RATES = (0.0, 0.1, 0.2, 0.3, 0.5)
BASELINE_RATES = (0.2, 0.5)


def _given(obj: str, person: str = "user") -> Callable[[PyBulletRobot], bool]:
    return lambda robot: robot.given.get(obj) == person


def _in_room(person: str, room: str) -> Callable[[PyBulletRobot], bool]:
    return lambda robot: robot.world.room_at(*robot.people_at[person]) == room


def _in_container(obj: str, container: str) -> Callable[[PyBulletRobot], bool]:
    def holds(robot: PyBulletRobot) -> bool:
        (x, y, z), _ = robot.body_pose(robot.scene.objects[obj])
        f = robot.furniture(container)
        x0, y0, x1, y1 = f.rect
        return robot.held != obj and x0 < x < x1 and y0 < y < y1 and z < f.top
    return holds


#: (name, command, scripted answers, the goal in the world)
TASKS = (
    ("bring coke", "Bring me a coke", ("A can of coke is also OK",), _given("coke_can")),
    ("bring cup", "bring me a cup", (), _given("cup")),
    ("guide guest", "take the guest to the kitchen", (), _in_room("guest", "kitchen")),
    ("throw can", "throw the can away", (), _in_container("empty_can", "wastebasket")),
    ("fetch book", "fetch me my book", (), _given("book")),
)


def episode(robot: PyBulletRobot, profiles, folder: Path, task, seed: int, rate: float,
            recovery=None) -> dict:
    name, command, answers, goal = task
    spec = ",".join(f"{fault}={rate:g}" for fault in FAULTS) if rate else ""
    robot.reset(seed=seed, faults=spec)
    db = folder / "episode.db"
    shutil.copyfile(folder / "shipped.db", db)  # a fresh case base: the shipped cases only
    trace = Trace()
    crashed = ""
    with CaseBase.open(db) as casebase:
        manager = Manager(casebase, robot, profiles, recovery=recovery)
        try:
            outcome = manager.run(command, user="young-adult", dialogue=Channel(answers),
                                  trace=trace)
            reason = outcome.reason
        except Exception:  # noqa: BLE001 - a crash is what this counts
            crashed = traceback.format_exc(limit=3)
            reason = "crash"
    db.unlink(missing_ok=True)
    recovers = trace.of_kind("recover")
    verified = all(r.get("holds") for r in trace.of_kind("verify"))  # btcbr's own goal check
    return {"task": name, "seed": seed, "rate": rate,
            "ok": not crashed and verified and goal(robot),
            "crash": crashed, "hang": reason.startswith("not done after"), "reason": reason,
            "fired": dict(robot.faults.fired),
            "time": robot.time, "edges": sum(1 for r in recovers if "policy" not in r
                                             and "why" not in r),
            "defaults": sum(1 for r in recovers if "policy" in r)}


def campaign(seeds: int, rates: tuple[float, ...], recovery=None, label: str = "") -> list[dict]:
    profiles = load_profiles()
    out = []
    with tempfile.TemporaryDirectory() as tmp, PyBulletRobot(seed=0) as robot:
        CaseBase.open(Path(tmp) / "shipped.db").close()  # seeded once, copied per episode
        for rate in rates:
            t0 = time.perf_counter()
            for task in TASKS:
                for seed in range(seeds):
                    out.append(episode(robot, profiles, Path(tmp), task, seed, rate, recovery))
            done = [e for e in out if e["rate"] == rate]
            print(f"  {label}rate {rate:<4g} {len(done)} episodes in "
                  f"{time.perf_counter() - t0:5.1f} s wall", flush=True)
    return out


def summary(episodes: list[dict], base: dict[tuple[str, int], float]) -> dict:
    n = len(episodes)
    ok = [e for e in episodes if e["ok"]]
    extra = [e["time"] - base[(e["task"], e["seed"])] for e in ok
             if (e["task"], e["seed"]) in base]
    return {"episodes": n, "success": len(ok) / n if n else math.nan,
            "edges": sum(e["edges"] for e in episodes) / n,
            "defaults": sum(e["defaults"] for e in episodes) / n,
            "extra_s": statistics.fmean(extra) if extra else 0.0,
            "crashes": sum(1 for e in episodes if e["crash"]),
            "hangs": sum(1 for e in episodes if e["hang"])}


_STEP = re.compile(r"^(\S+) (\w+) failed: (\w+)")


def failure_kind(e: dict) -> str:
    """'throw can: FindLocationFromVision not_visible, defaults gave up (relook x2, ...)': a
    failed episode's task, the action and reason of the step that failed, and how recovery ended
    (the case's edge, the default policies tried, or none)."""
    if e["crash"]:
        return f"{e['task']}: crash {e['crash'].strip().splitlines()[-1][:60]}"
    m = _STEP.match(e["reason"])
    if not m:
        return f"{e['task']}: {e['reason'][:70]}"
    step = f"{m[2]} {m[3]}"
    _, gave_up, tail = e["reason"].partition("; default recovery ")
    ended = f"defaults {tail[:60]}" if gave_up else "no default policy fired"
    return f"{e['task']}: {step}, {ended}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="8 seeds a task instead of 40")
    parser.add_argument("--seeds", type=int, default=None, help="seeds per task and rate")
    parser.add_argument("--rates", default="", help="comma-separated rates (default: all)")
    parser.add_argument("--no-baseline", action="store_true", help="skip the edges-only runs")
    args = parser.parse_args()
    rates = tuple(float(r) for r in args.rates.split(",")) if args.rates else RATES
    if 0.0 not in rates:  # the fault-free runs are the reference of the extra time
        rates = (0.0, *rates)
    seeds = args.seeds or (8 if args.quick else 40)
    print(f"fault campaign: {len(TASKS)} tasks x {seeds} seeds = {len(TASKS) * seeds} episodes "
          f"a rate, every fault ({', '.join(FAULTS)}) at the rate")
    t0 = time.perf_counter()
    ours = campaign(seeds, rates)
    baseline = [] if args.no_baseline else campaign(
        seeds, tuple(r for r in BASELINE_RATES if r in rates), recovery=NONE, label="baseline ")
    base = {(e["task"], e["seed"]): e["time"] for e in ours if e["rate"] == 0.0 and e["ok"]}
    print()
    print("rate   success  recoveries/episode (edges + default)  extra sim s  crashes  hangs"
          "   baseline (edges only)")
    result: dict = {}
    for rate in rates:
        s = summary([e for e in ours if e["rate"] == rate], base)
        b = summary([e for e in baseline if e["rate"] == rate], base) if baseline and \
            rate in BASELINE_RATES else None
        print(f"{rate:<5g}  {s['success']:6.1%}   {s['edges'] + s['defaults']:5.2f} "
              f"({s['edges']:.2f} + {s['defaults']:.2f}){'':19}{s['extra_s']:8.1f}   "
              f"{s['crashes']:5d}  {s['hangs']:5d}"
              + (f"   {b['success']:6.1%}" if b else ""))
        key = f"{rate:g}".replace(".", "_")
        result[f"success_at_{key}"] = round(s["success"], 4)
        result[f"recoveries_at_{key}"] = round(s["edges"] + s["defaults"], 3)
        result[f"extra_seconds_at_{key}"] = round(s["extra_s"], 2)
        if b:
            result[f"baseline_success_at_{key}"] = round(b["success"], 4)
    print()
    for task in TASKS:
        rows = [[e for e in ours if e["task"] == task[0] and e["rate"] == r] for r in rates]
        row = [f"{summary(r, base)['success']:5.0%}" for r in rows]
        print(f"  {task[0]:<12} " + "  ".join(row))
    for rate in (r for r in rates if r in (0.2, 0.5)):
        failures: dict[str, int] = {}
        for e in ours:
            if not e["ok"] and e["rate"] == rate:
                key = failure_kind(e)
                failures[key] = failures.get(key, 0) + 1
        if failures:
            print(f"\nfailures at {rate:g} by task, step and how recovery ended:")
            for key, count in sorted(failures.items(), key=lambda kv: (-kv[1], kv[0]))[:12]:
                print(f"  {count:4d}  {key}")
    crashes = sum(1 for e in ours + baseline if e["crash"])
    hangs = sum(1 for e in ours + baseline if e["hang"])
    result.update(crashes=crashes, hangs=hangs, episodes=len(ours) + len(baseline),
                  seeds=seeds, wall_seconds=round(time.perf_counter() - t0, 1))
    print(json.dumps(result))


if __name__ == "__main__":
    main()
