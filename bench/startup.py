"""Start-up time of the light commands against a bare interpreter (`python -c pass`).

`btcbr --help`, `btcbr actions` and `btcbr cases list` import only what they use (no PyBullet,
xmlschema, py_trees, numpy or rapidfuzz; `cases list` reads the store's rows without building
the retrieval index), so their wall time stays close to the interpreter's own. Each command
runs `--runs` times, alternating with the baseline, in fresh processes, after one unmeasured
run each (bytecode cached, as after `pip install`); the figure is the median wall time, and the
median CPU time (user + system: what the command costs, whatever else the machine is doing).
`cases list` uses a throw-away case base (seeded on that first run). Last line: one JSON
object (goal: `actions_s` <= 0.3).

    python bench/startup.py [--runs 7]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

COMMANDS = {"help": ["--help"], "actions": ["actions"], "cases_list": ["cases", "list"]}


def wall(argv: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(wall seconds, CPU seconds) of one run of `argv` in a fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   check=True)
    took = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return took, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        # As installed: bytecode cached (a shell with PYTHONDONTWRITEBYTECODE would measure the
        # compiler instead), the case base seeded, every command run once unmeasured.
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        env["BTCBR_DB"] = str(Path(tmp) / "cases.db")
        btcbr = [sys.executable, "-m", "btcbr.cli"]
        for argv in COMMANDS.values():
            wall(btcbr + argv, env)
        times: dict[str, list[tuple[float, float]]] = {n: [] for n in ("python", *COMMANDS)}
        for _ in range(args.runs):
            times["python"].append(wall([sys.executable, "-c", "pass"], env))
            for name, argv in COMMANDS.items():
                times[name].append(wall(btcbr + argv, env))
    median = {name: statistics.median(w for w, _ in ts) for name, ts in times.items()}
    cpu = {name: statistics.median(c for _, c in ts) for name, ts in times.items()}
    base = median["python"]
    print(f"python -c pass       {base:6.3f} s  (cpu {cpu['python']:5.3f} s)")
    for name in COMMANDS:
        print(f"btcbr {' '.join(COMMANDS[name]):<14} {median[name]:6.3f} s  (cpu "
              f"{cpu[name]:5.3f} s)  {median[name] / base:4.1f}x the interpreter")
    print(json.dumps({"python_s": round(base, 4),
                      **{f"{name}_s": round(median[name], 4) for name in COMMANDS},
                      **{f"{name}_ratio": round(median[name] / base, 2) for name in COMMANDS},
                      "python_cpu_s": round(cpu["python"], 4),
                      **{f"{name}_cpu_s": round(cpu[name], 4) for name in COMMANDS},
                      "goal_actions_s": 0.3, "runs": args.runs,
                      "load_average": round(os.getloadavg()[0], 2)}))


if __name__ == "__main__":
    main()
