"""Command to plan: btcbr against Fast Downward and pyperplan on the same fetch task.

btcbr ("Bring me a coke", the shipped cases, the PyBullet house): parse -> retrieve -> adapt
(the experta engine built once, reset per plan) -> compile -> first tick, each stage's median;
reported two ways:
- first_tick: the command to the tree's first tick (the robot is acting);
- plan_complete: that plus the path plans the plan needs (every InvokePathPlanner sub-task's
  A* over the occupancy grid, leg after leg from the robot's start: what the tree computes
  while it runs), i.e. a plan as complete as a classical planner's.
Baselines, on the same task in PDDL at the granularity of the case's atomic actions
(`bench/fetch_pddl.py`), over the real house and the house grown 2x and 4x (more rooms,
furniture, objects and people; both sides get the same world knowledge):
- Fast Downward (the `up-fast-downward` wheel's translator and search binary), lama-first and an
  optimal configuration (A* with LM-cut); translate and search reported apart: `fd_search_ms`
  is FD's own "Search time" (the search alone), `fd_end_to_end_ms` the wall time of its
  translator and its search process together (process start, parsing, grounding included);
- pyperplan (greedy best-first and A*, both with hFF; the faster counts), one child process per
  PYTHONHASHSEED (its search order depends on it), several seeds, each with a time limit.
At 2x and 4x btcbr adapts over the grown world knowledge, but its path plans run in the real
PyBullet house (the simulated house is not grown): its legs are the real house's.

    python bench/plan.py [--quick] [--seeds 0 1 2 3 4] [--limit 60]

Last line, one JSON object; the keys the team and CI read (the real house; `_x2`, `_x4`: the
grown houses): `fd_search_ms` (lama-first), `fd_end_to_end_ms` (lama-first), `plan_complete_ms`,
`first_tick_ms`; plus `fd_opt_*`, `pyperplan_ms_by_seed*`, btcbr's stages (`stages`), the path
plans alone (`path_plans_ms`), and `complete_vs_fd_search` (FD search ÷ btcbr complete: > 1
means btcbr's complete plan is faster than FD's search alone).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fetch_pddl import DOMAIN, grow, problem  # noqa: E402

from btcbr.casebase import CaseBase, parse  # noqa: E402
from btcbr.cognition import CognitiveEngine, Facts, load_profiles  # noqa: E402
from btcbr.compile import compile_case  # noqa: E402
from btcbr.dialogue import Channel  # noqa: E402
from btcbr.sim import PyBulletRobot  # noqa: E402

COMMAND = "Bring me a coke"
PYPERPLAN_LIMIT_S = 60.0
FD_CONFIGS = {
    "lama-first": ["--search",
                   "let(hlm, eval_modify_costs(landmark_sum(lm_factory=lm_reasonable_orders_hps("
                   "lm_rhw()),pref=false),cost_type=one),let(hff, eval_modify_costs(ff(),"
                   "cost_type=one),lazy_greedy([hff,hlm],preferred=[hff,hlm],cost_type=one,"
                   "reopen_closed=false)))"],
    "opt-lmcut": ["--search", "astar(lmcut())"],
}


def fd_paths() -> tuple[Path, Path]:
    """Where Fast Downward's translator package lives and its search binary (the wheel's)."""
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise SystemExit("Fast Downward is not installed: pip install -e '.[bench]'")
    bin_dir = Path(spec.submodule_search_locations[0]) / "downward" / "builds" / "release" / "bin"
    return bin_dir, bin_dir / "downward"


# ---------------------------------------------------------------------- btcbr
def path_plan_legs(robot: PyBulletRobot, case) -> list[tuple[str, str, tuple[float, float]]]:
    """(kind, name, where) of every InvokePathPlanner sub-task's target, in plan order."""
    legs = []
    for st in case.subtasks:
        if any(a.name == "InvokePathPlanner" for a in st.actions):
            kind, name = robot.resolve(st.target)
            xy = robot.true_xyz(name)[:2] if kind == "object" else robot.believed_xy(kind, name)
            legs.append((kind, name, xy))
    return legs


def plan_paths(robot: PyBulletRobot, legs: list) -> int:
    """The path plans, leg after leg from the robot's pose (each starts where the last ended)."""
    cells = 0
    for kind, name, xy in legs:
        path, _ = robot.plan(kind, name, xy)
        if path is None:
            raise SystemExit(f"btcbr found no path to {name}")
        robot.set_base(path[-1][0], path[-1][1], robot.pose[2])
        cells += len(path)
    return cells


def time_ours(casebase: CaseBase, robot: PyBulletRobot, engine: CognitiveEngine,
              profile: dict, knowledge: dict, repeats: int) -> dict[str, float]:
    stages: dict[str, list[float]] = {s: [] for s in ("parse", "retrieve", "adapt", "compile",
                                                      "first_tick", "path_plans")}
    first, complete = [], []
    for _ in range(repeats):
        robot.reset()
        t0 = time.perf_counter()
        query = parse(COMMAND)
        t1 = time.perf_counter()
        match = casebase.retrieve(query, k=5)[0]
        t2 = time.perf_counter()
        facts = Facts(profile=profile, capabilities=robot.capabilities(), knowledge=knowledge,
                      query=query)
        adapted, _ = engine.plan(match.case, query, facts)
        t3 = time.perf_counter()
        task = compile_case(adapted, resolve=casebase.get)
        t4 = time.perf_counter()
        task.setup(robot=robot, dialogue=Channel(["yes"]), emit=lambda result: None)
        task.tick()
        t5 = time.perf_counter()
        task.tree.interrupt()
        robot.reset()
        legs = path_plan_legs(robot, adapted)
        t6 = time.perf_counter()
        plan_paths(robot, legs)
        t7 = time.perf_counter()
        for stage, dt in zip(stages, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t7 - t6),
                             strict=True):
            stages[stage].append(dt)
        first.append(t5 - t0)
        complete.append(t5 - t0 + t7 - t6)
    result = {f"{s}_ms": statistics.median(v) * 1e3 for s, v in stages.items()}
    result["first_tick_total_ms"] = statistics.median(first) * 1e3
    result["plan_complete_ms"] = statistics.median(complete) * 1e3
    return result


# ---------------------------------------------------------------------- Fast Downward
def time_fd(domain: Path, prob: Path, config: str, repeats: int) -> dict[str, float]:
    translator, search = fd_paths()
    env = {**os.environ, "PYTHONPATH": str(translator)}
    sas = prob.with_suffix(f".{config}.sas")
    translate_s, search_s, fd_search_s, length = [], [], [], 0
    for _ in range(repeats):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "fast_downward.translate", str(domain), str(prob),
                        "--sas-file", str(sas)], check=True, capture_output=True, env=env,
                       cwd=prob.parent)
        translate_s.append(time.perf_counter() - t)
        t = time.perf_counter()
        with sas.open("rb") as stdin:
            run = subprocess.run([str(search), *FD_CONFIGS[config]], stdin=stdin,
                                 capture_output=True, text=True, cwd=prob.parent)
        search_s.append(time.perf_counter() - t)
        found = re.search(r"Search time: ([0-9.]+)s", run.stdout)
        steps = re.search(r"Plan length: (\d+)", run.stdout)
        if run.returncode != 0 or not found or not steps:
            raise SystemExit(f"Fast Downward ({config}) found no plan for {prob}:\n{run.stdout}")
        fd_search_s.append(float(found.group(1)))
        length = int(steps.group(1))
    ms = {k: statistics.median(v) * 1e3 for k, v in (("translate_ms", translate_s),
                                                      ("search_process_ms", search_s),
                                                      ("search_ms", fd_search_s))}
    ms["end_to_end_ms"] = ms["translate_ms"] + ms["search_process_ms"]
    ms["length"] = length
    return ms


# ---------------------------------------------------------------------- pyperplan
def pyperplan_child(domain: str, prob: str) -> None:
    """In a child process (its own PYTHONHASHSEED): ground, then both searches; prints JSON."""
    from pyperplan.heuristics.relaxation import hFFHeuristic
    from pyperplan.planner import _ground, _parse
    from pyperplan.search import astar_search, greedy_best_first_search

    t = time.perf_counter()
    task = _ground(_parse(domain, prob))
    out = {"ground_ms": (time.perf_counter() - t) * 1e3}
    for search in (greedy_best_first_search, astar_search):
        t = time.perf_counter()
        plan = search(task, hFFHeuristic(task))
        out[f"{search.__name__}_ms"] = (time.perf_counter() - t) * 1e3
        out[f"{search.__name__}_length"] = None if plan is None else len(plan)
    print(json.dumps(out))


def time_pyperplan(domain: Path, prob: Path, seed: int, limit: float) -> dict | None:
    """pyperplan with PYTHONHASHSEED=seed: ground + the faster search; None past the limit."""
    env = {**os.environ, "PYTHONHASHSEED": str(seed)}
    try:
        run = subprocess.run([sys.executable, __file__, "--pyperplan-child", str(domain),
                              str(prob)], env=env, capture_output=True, text=True, check=True,
                             timeout=limit)
    except subprocess.TimeoutExpired:
        return None
    out = json.loads(run.stdout.strip().splitlines()[-1])
    search = min(out["greedy_best_first_search_ms"], out["astar_search_ms"])
    return {"search_ms": search, "total_ms": out["ground_ms"] + search}


# ---------------------------------------------------------------------- main
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and seeds")
    parser.add_argument("--seeds", type=int, nargs="+", help="PYTHONHASHSEEDs for pyperplan")
    parser.add_argument("--limit", type=float, default=PYPERPLAN_LIMIT_S,
                        help="seconds a pyperplan run may take (then: timeout)")
    parser.add_argument("--pyperplan-child", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.pyperplan_child:
        pyperplan_child(*args.pyperplan_child)
        return
    repeats = 5 if args.quick else 15
    seeds = args.seeds or ([0, 3] if args.quick else [0, 1, 2, 3, 4, 5, 6, 7])

    robot = PyBulletRobot(seed=1)
    knowledge = {k: dict(v) for k, v in robot.knowledge().items()}
    open_doors = {d.name for d in robot.world.doors if d.open}
    profile = {"id": "young-adult", **load_profiles()["young-adult"]}
    engine = CognitiveEngine()
    figures: dict[str, object] = {"command": COMMAND, "seeds": seeds,
                                  "pyperplan_limit_s": args.limit}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        domain = folder / "domain.pddl"
        domain.write_text(DOMAIN)
        shipped = CaseBase.open(folder / "shipped.db")
        for copies in (1, 2, 4):
            tag = "" if copies == 1 else f"_x{copies}"
            grown = grow(knowledge, copies)
            doors = open_doors | {n for n, i in grown.items() if i.get("open")}
            doors |= {f"{d}_{k}" for d in open_doors for k in range(2, copies + 1)}
            prob = folder / f"problem{tag or '_x1'}.pddl"
            prob.write_text(problem(grown, "dock", "coke_can", "user", doors))
            ours = time_ours(shipped, robot, engine, profile, grown, repeats)
            fd = {c: time_fd(domain, prob, c, max(3, repeats // 3)) for c in FD_CONFIGS}
            pyper = {s: time_pyperplan(domain, prob, s, args.limit) for s in seeds}
            lama, opt = fd["lama-first"], fd["opt-lmcut"]
            seeds_text = ", ".join(f"{s}: " + ("timeout" if r is None else f"{r['total_ms']:.0f}")
                                   for s, r in pyper.items())
            print(f"house x{copies} ({len(grown)} things):\n"
                  f"  btcbr: first tick {ours['first_tick_total_ms']:.2f} ms ("
                  + ", ".join(f"{s} {ours[f'{s}_ms']:.2f}" for s in
                              ("parse", "retrieve", "adapt", "compile", "first_tick")) +
                  f"), complete plan {ours['plan_complete_ms']:.2f} ms (path plans "
                  f"{ours['path_plans_ms']:.2f})\n"
                  f"  Fast Downward lama-first: search {lama['search_ms']:.2f} ms, translate "
                  f"{lama['translate_ms']:.1f} ms, search process {lama['search_process_ms']:.1f}"
                  f" ms, end to end {lama['end_to_end_ms']:.1f} ms ({lama['length']} steps)\n"
                  f"  Fast Downward A*/LM-cut: search {opt['search_ms']:.2f} ms, end to end "
                  f"{opt['end_to_end_ms']:.1f} ms ({opt['length']} steps)\n"
                  f"  pyperplan ms by PYTHONHASHSEED (limit {args.limit:.0f} s): "
                  f"{seeds_text}\n  FD search / btcbr complete plan: "
                  f"x{lama['search_ms'] / ours['plan_complete_ms']:.2f}", flush=True)
            figures[f"fd_search_ms{tag}"] = round(lama["search_ms"], 3)
            figures[f"fd_end_to_end_ms{tag}"] = round(lama["end_to_end_ms"], 2)
            figures[f"fd_translate_ms{tag}"] = round(lama["translate_ms"], 2)
            figures[f"fd_opt_search_ms{tag}"] = round(opt["search_ms"], 3)
            figures[f"fd_opt_end_to_end_ms{tag}"] = round(opt["end_to_end_ms"], 2)
            figures[f"plan_complete_ms{tag}"] = round(ours["plan_complete_ms"], 3)
            figures[f"first_tick_ms{tag}"] = round(ours["first_tick_total_ms"], 3)
            figures[f"path_plans_ms{tag}"] = round(ours["path_plans_ms"], 3)
            figures[f"complete_vs_fd_search{tag}"] = round(
                lama["search_ms"] / ours["plan_complete_ms"], 3)
            figures[f"pyperplan_ms_by_seed{tag}"] = {
                str(s): None if r is None else round(r["total_ms"], 1) for s, r in pyper.items()}
            figures[f"stages{tag}"] = {k: round(v, 3) for k, v in ours.items()}
        shipped.close()
    robot.close()
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
