"""Start-up time of the light commands against a bare interpreter (`python -c pass`).

`btcbr --help`, `btcbr actions` and `btcbr cases list` should import only what they use (no
PyBullet, no xmlschema, no py_trees for the first two), so their wall time stays close to the
interpreter's own. Each command runs `--runs` times, alternating with the baseline, in fresh
processes; the figure is the median. `cases list` uses a throw-away case base (seeded on the
first, unmeasured, run). Last line: one JSON object (goal: `actions_s` <= 0.3).

    python bench/startup.py [--runs 7]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

COMMANDS = {"help": ["--help"], "actions": ["actions"], "cases_list": ["cases", "list"]}


def wall(argv: list[str], env: dict[str, str]) -> float:
    start = time.perf_counter()
    subprocess.run(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   check=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "BTCBR_DB": str(Path(tmp) / "cases.db")}
        btcbr = [sys.executable, "-m", "btcbr.cli"]
        wall(btcbr + COMMANDS["cases_list"], env)  # seed the case base once
        times: dict[str, list[float]] = {name: [] for name in ("python", *COMMANDS)}
        for _ in range(args.runs):
            times["python"].append(wall([sys.executable, "-c", "pass"], env))
            for name, argv in COMMANDS.items():
                times[name].append(wall(btcbr + argv, env))
    median = {name: statistics.median(ts) for name, ts in times.items()}
    base = median["python"]
    print(f"python -c pass       {base:6.3f} s")
    for name in COMMANDS:
        print(f"btcbr {' '.join(COMMANDS[name]):<14} {median[name]:6.3f} s  "
              f"({median[name] / base:4.1f}x the interpreter)")
    print(json.dumps({"python_s": round(base, 4),
                      **{f"{name}_s": round(median[name], 4) for name in COMMANDS},
                      "actions_ratio": round(median["actions"] / base, 2), "goal_actions_s": 0.3,
                      "runs": args.runs}))


if __name__ == "__main__":
    main()
