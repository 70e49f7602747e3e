"""Command to plan: btcbr against Fast Downward and pyperplan on the same fetch task.

btcbr ("Bring me a coke", the shipped cases, the PyBullet house): parse -> retrieve -> adapt
(the experta engine built once, reset per plan) -> compile -> first tick, each stage's median;
reported two ways:
- first_tick: the command to the tree's first tick (the robot is acting);
- plan_complete: that plus the path plans the plan needs (every InvokePathPlanner sub-task's
  path plan, leg after leg from the robot's start: what the tree computes while it runs), i.e.
  a plan as complete as a classical planner's.
Every timed plan starts afresh, nothing of it memoised for the command: it is parsed, retrieved,
adapted, compiled and path-planned anew, the engine's Rete networks start with empty memories
(`CognitiveEngine.forget`; their matchers keep nothing per fact value), and the tree is set up
in a run namespace of its own, as the manager does. What stays across plans depends on the house and
the case base only: the engine's Rete networks (built once), the parsed cases and retrieval
index, the planner's footprints of what never moves (walls, furniture, zones, rooms: read when
the house loads; its grids are kept by the `Layout` of the bounds, rooms and walls, so a grid
asked for hashes only what is placed), the occupancy grid and its roadmap (built at house
load, below); once loaded, they are frozen out of the cycle collector's reach (`gc.freeze`,
as `btcbr run` does). Each timed plan follows the house load directly (as when a command
reaches a robot that has loaded its house); the cold plans and the baseline path planner run
after the timed ones, so their memory churn is not in their samples. A step's default-recovery
handlers are built on its first failure; none fails while planning.
Path plans query the roadmap of the house's occupancy grid (`btcbr.sim.grid.Roadmap`: the
visibility graph of the grid's convex obstacle corners with all-pairs shortest ways; a query's
search and line checks in C, `btcbr/sim/_sight.c`), which `PyBulletRobot` builds when the
house is loaded: `house_load_ms` times that build (grid +
roadmap) on its own, outside plan_complete; `plan_complete_cold_ms` is the complete plan with no
grid or roadmap kept, so its first path plan (in the first tick) builds them. A path plan keeps
nothing for the next: the footprints of what moves (doors, people, floor objects) are asked
for anew, and its goal region and every line of sight it needs (from the start to the nodes,
from the nodes to the goal cells) are computed anew. Between two legs the robot is put at the
last leg's end (the drive there, not timed).
Baselines, on the same task in PDDL at the granularity of the case's atomic actions
(`bench/fetch_pddl.py`), over the real house and the house grown 2x and 4x (more rooms,
furniture, objects and people; both sides get the same world knowledge):
- Fast Downward (the `up-fast-downward` wheel's translator and search binary), lama-first and an
  optimal configuration (A* with LM-cut); translate and search reported apart: `fd_search_ms`
  is FD's own "Search time" (the search alone), `fd_end_to_end_ms` the wall time of its
  translator and its search process together (process start, parsing, grounding included);
- pyperplan (greedy best-first and A*, both with hFF; the faster counts), one child process per
  PYTHONHASHSEED (its search order depends on it), several seeds, each with a time limit.
Clocks: FD's "Search time" is CPU time (its timer reads CLOCK_PROCESS_CPUTIME_ID), so btcbr's
stages, `first_tick_ms`, `plan_complete_ms` and `house_load_ms` are CPU time of this process as
well (`time.process_time`, the same clock): on a shared, loaded machine wall time mostly
measures the wait for a core. btcbr's wall times are beside (`first_tick_wall_ms`,
`plan_complete_wall_ms`); `fd_end_to_end_ms` is wall time (it includes process starts).
At each house size btcbr and Fast Downward are measured in turn, `ROUNDS` times, and each
figure is the median of the samples pooled over the rounds (FD's lama-first search run as
many times as btcbr plans, on one translation a round; its translator a few times): a machine
whose speed drifts during the run (other tenants, frequency) slows both sides alike, so their
ratio holds.
At 2x and 4x btcbr adapts over the grown world knowledge and plans the same legs over the real
house's footprints copied side by side (`tiled_grid`: the copies' hallways joined, as in the
PDDL); the first tick still runs in the real PyBullet house.

    python bench/plan.py [--quick] [--seeds 0 1 2 3 4] [--limit 60]

Last line, one JSON object; the keys the team and CI read (the real house; `_x2`, `_x4`: the
grown houses): `fd_search_ms` (lama-first), `fd_end_to_end_ms` (lama-first), `plan_complete_ms`,
`first_tick_ms`; plus their wall times (`*_wall_ms`), `plan_complete_cold_ms`, `house_load_ms`,
`roadmap_nodes`, `fd_opt_*`, `pyperplan_ms_by_seed*`, btcbr's stages (`stages`), the path
plans alone (`path_plans_ms`) and by the planner before the roadmap (`path_plans_astar_ms`: A*
over the grid's cells, then smoothing, on the same legs and grid), `complete_vs_fd_search` (FD
search ÷ btcbr complete, both CPU time: > 1 means btcbr's complete plan is faster than FD's
search alone) and the 1-minute load average at the start and end (`load_average`,
`load_average_end`).
"""

from __future__ import annotations

import argparse
import gc
import importlib.util
import itertools
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from functools import partial
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fetch_pddl import DOMAIN, grow, problem  # noqa: E402

from btcbr.casebase import CaseBase, parse  # noqa: E402
from btcbr.cognition import CognitiveEngine, Facts, load_profiles  # noqa: E402
from btcbr.compile import compile_case  # noqa: E402
from btcbr.dialogue import Channel  # noqa: E402
from btcbr.nodes.blackboard import Scope  # noqa: E402
from btcbr.sim import PyBulletRobot  # noqa: E402
from btcbr.sim.components.planner import INFLATION  # noqa: E402
from btcbr.sim.grid import Grid, Layout, forget_grids  # noqa: E402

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


def tiled_grid(robot: PyBulletRobot, copies: int) -> Grid:
    """The occupancy grid of the real house's footprints (walls, doors, furniture, people,
    floor objects as they are now) copied `copies` times side by side along x, each copy's
    hallway opening into the next one's (its end walls cut there), as `fetch_pddl.grow` chains
    the copies' hallways: the house `copies` times the size, for the path plans. What moves is
    asked for anew, once per copy (`Planner.placed`: the queries a house that size makes);
    the rooms and walls, fixed, are laid out once (`tiled_layout`: a `Layout`, as the
    planner's of the real house)."""
    layout, width = tiled_layout(robot.world, copies)
    rects = []
    for k in range(copies):
        dx = k * width
        rects += [(r[0] + dx, r[1], r[2] + dx, r[3]) for r in robot.planner.placed()]
    return Grid.of(layout, rects, INFLATION)


_LAYOUTS: dict[tuple[int, int], tuple[Layout, float]] = {}


def tiled_layout(world, copies: int) -> tuple[Layout, float]:
    """`tiled_grid`'s fixed part: the `Layout` of its bounds, the rooms' rects and the walls'
    (cut where the hallways join), and one copy's width, made once per world and size (as a
    house that size would make its planner's when it loads)."""
    key = (id(world), copies)
    if key not in _LAYOUTS:
        x0, y0, x1, y1 = world.bounds
        width = x1 - x0
        hall = max(world.rooms, key=lambda r: r.rect[2] - r.rect[0])  # spanning the house
        joints = [x0 + k * width for k in range(1, copies)]
        rects, areas = [], []
        for k in range(copies):
            dx = k * width
            areas += [(r.rect[0] + dx, r.rect[1], r.rect[2] + dx, r.rect[3]) for r in world.rooms]
            for w in world.walls:
                r = (w.rect[0] + dx, w.rect[1], w.rect[2] + dx, w.rect[3])
                if any(r[0] <= j <= r[2] for j in joints):  # keep what is beside the hallway
                    rects += [(r[0], r[1], r[2], min(r[3], hall.rect[1]))] \
                        if r[1] < hall.rect[1] else []
                    rects += [(r[0], max(r[1], hall.rect[3]), r[2], r[3])] \
                        if r[3] > hall.rect[3] else []
                else:
                    rects.append(r)
        _LAYOUTS[key] = (Layout((x0, y0, x0 + copies * width, y1), tuple(areas),
                                tuple(rects)), width)
    return _LAYOUTS[key]


def plan_paths(robot: PyBulletRobot, legs: list, copies: int = 1, astar: bool = False
               ) -> tuple[float, float]:
    """The path plans, leg after leg from the robot's pose (each starts where the last ended):
    the robot's own (`robot.plan`) in the real house, the same legs over `tiled_grid` (the
    same goal windows and `Grid.route`, as `Planner.plan` calls them) in the grown ones.
    `astar`: the planner btcbr had before the roadmap instead (A* over the grid's cells, then
    smoothing), as the baseline. Returns the CPU and wall seconds of the plans alone: putting
    the robot at a leg's end before the next plan (the drive there) is not timed."""
    cpu = wall = 0.0
    start = (robot.pose[0], robot.pose[1])
    for kind, name, xy in legs:
        cpu_at, wall_at = time.process_time(), time.perf_counter()
        if copies == 1 and not astar:
            path, _ = robot.plan(kind, name, xy)
        else:
            g = robot.planner.grid() if copies == 1 else tiled_grid(robot, copies)
            if astar:
                goals, aim, slack = robot.planner.goal_region(g, kind, name, xy)
                raw = g.astar(start, goals, aim, slack)
                path = None if raw is None else g.smooth(raw)
            else:
                (at, goals), aim, slack = robot.planner.goal_window(g, kind, name, xy)
                path = g.route(start, goals, aim, slack, at)
        cpu += time.process_time() - cpu_at
        wall += time.perf_counter() - wall_at
        if path is None:
            raise SystemExit(f"btcbr found no path to {name}")
        start = path[-1]
        robot.set_base(start[0], start[1], robot.pose[2])
    return cpu, wall


def house_load(robot: PyBulletRobot, copies: int = 1) -> tuple[float, int]:
    """What loading a house builds for its path plans (`PyBulletRobot` does it on load and
    reset), built anew: the occupancy grid and its roadmap. (CPU ms, roadmap nodes)"""
    forget_grids()
    t = time.process_time()
    roadmap = (robot.planner.grid() if copies == 1 else tiled_grid(robot, copies)).roadmap()
    return (time.process_time() - t) * 1e3, len(roadmap.nodes)


STAGES = ("parse", "retrieve", "adapt", "compile", "first_tick", "path_plans")
ROUNDS = 3  # btcbr and Fast Downward measured in turn, this many times per house size
RUNS = itertools.count(1)  # each plan's blackboard namespace


def plan_once(casebase: CaseBase, robot: PyBulletRobot, engine: CognitiveEngine,
              profile: dict, knowledge: dict, copies: int
              ) -> tuple[list[float], float, float, list]:
    """From the command to the complete plan: CPU seconds of each stage in STAGES, the wall
    seconds to the first tick and to the complete plan, and the legs planned. Afresh: the
    engine forgets what earlier plans left in its matchers, and the tree is set up in a run
    namespace of its own (as the manager does)."""
    engine.forget()
    board = Scope(f"/run/bench{next(RUNS)}")
    cpu, wall = [time.process_time()], [time.perf_counter()]

    def mark() -> None:
        cpu.append(time.process_time())
        wall.append(time.perf_counter())

    query = parse(COMMAND)
    mark()
    match = casebase.retrieve(query, k=5)[0]
    mark()
    facts = Facts(profile=profile, capabilities=robot.capabilities(), knowledge=knowledge,
                  query=query)
    adapted, _ = engine.plan(match.case, query, facts)
    mark()
    task = compile_case(adapted, resolve=casebase.get)
    mark()
    task.setup(robot=robot, dialogue=Channel(["yes"]), emit=lambda result: None,
               namespace=board.namespace)
    task.tick()
    mark()
    task.tree.interrupt()  # planning moved nothing: the path plans start where it started
    board.clear()
    legs = path_plan_legs(robot, adapted)
    cpu_paths, wall_paths = plan_paths(robot, legs, copies)
    cpu.append(cpu[-1] + cpu_paths)
    wall.append(wall[-1] + wall_paths)
    return [b - a for a, b in zip(cpu, cpu[1:], strict=False)], wall[5] - wall[0], \
        wall[6] - wall[0], legs


def time_ours(casebase: CaseBase, robot: PyBulletRobot, engine: CognitiveEngine,
              profile: dict, knowledge: dict, copies: int, repeats: int
              ) -> dict[str, list[float]]:
    """Samples (CPU seconds unless `_wall`): each stage, to the first tick, to the complete plan
    with the house's roadmap built at load (`plan_complete`) and with none kept
    (`plan_complete_cold`: the first path plan builds it), and the house load itself."""
    stages: dict[str, list[float]] = {s: [] for s in STAGES}
    runs: dict[str, list[float]] = {k: [] for k in (
        "first_tick_total", "plan_complete", "plan_complete_cold", "house_load",
        "first_tick_wall", "plan_complete_wall", "path_plans_astar")}
    for _ in range(repeats):  # each timed plan right after the house is loaded (as it is
        # when a command reaches a robot that has loaded its house), none after a baseline
        # or a cold plan: their memory churn would land in the samples
        robot.reset()
        runs["house_load"].append(house_load(robot, copies)[0] / 1e3)
        times, first_wall, complete_wall, legs = plan_once(casebase, robot, engine, profile,
                                                           knowledge, copies)
        for stage, dt in zip(stages, times, strict=True):
            stages[stage].append(dt)
        runs["first_tick_total"].append(sum(times[:5]))
        runs["plan_complete"].append(sum(times))
        runs["first_tick_wall"].append(first_wall)
        runs["plan_complete_wall"].append(complete_wall)
    for _ in range(repeats):  # then the cold plans and the baseline path planner, apart
        robot.reset()
        forget_grids()
        runs["plan_complete_cold"].append(sum(plan_once(casebase, robot, engine, profile,
                                                        knowledge, copies)[0]))
        robot.reset()
        runs["path_plans_astar"].append(plan_paths(robot, legs, copies, astar=True)[0])
    return {f"{k}_ms": v for k, v in (*stages.items(), *runs.items())}


# ---------------------------------------------------------------------- Fast Downward
def time_fd(domain: Path, prob: Path, config: str, repeats: int, searches: int
            ) -> dict[str, list]:
    """Samples (seconds) of FD's translator (`repeats` runs) and of its search process and its
    own search time (`searches` runs on the last translation: the search alone is the headline
    figure, and a process-based figure needs many samples for a steady median)."""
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
    for _ in range(searches):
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
    return {"translate_ms": translate_s, "search_process_ms": search_s,
            "search_ms": fd_search_s, "length": [length]}


def medians(samples: dict[str, list[float]]) -> dict[str, float]:
    """Each key's median, seconds as ms (`length`: as it is)."""
    return {k: v[-1] if k == "length" else statistics.median(v) * 1e3
            for k, v in samples.items()}


def interleaved(rounds: int, measures: dict) -> dict[str, dict[str, list]]:
    """Each measure (a name: a function giving samples) run in turn, `rounds` times, their
    samples pooled: a machine whose speed drifts during a run slows each side alike, so the
    ratio between them holds."""
    pooled: dict[str, dict[str, list]] = {name: {} for name in measures}
    for _ in range(rounds):
        for name, measure in measures.items():
            for key, values in measure().items():
                pooled[name].setdefault(key, []).extend(values)
    return pooled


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
                                  "pyperplan_limit_s": args.limit,
                                  "load_average": os.getloadavg()[0]}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        domain = folder / "domain.pddl"
        domain.write_text(DOMAIN)
        shipped = CaseBase.open(folder / "shipped.db")
        gc.collect()  # what was loaded lives as long as the process: frozen, as `btcbr run` does
        gc.freeze()
        for copies in (1, 2, 4):
            tag = "" if copies == 1 else f"_x{copies}"
            grown = grow(knowledge, copies)
            doors = open_doors | {n for n, i in grown.items() if i.get("open")}
            doors |= {f"{d}_{k}" for d in open_doors for k in range(2, copies + 1)}
            prob = folder / f"problem{tag or '_x1'}.pddl"
            prob.write_text(problem(grown, "dock", "coke_can", "user", doors))
            per_round = -(-repeats // ROUNDS)  # as many of FD's searches as btcbr's plans
            translations = -(-max(3, repeats // 3) // ROUNDS)
            pooled = interleaved(ROUNDS, {
                "btcbr": partial(time_ours, shipped, robot, engine, profile, grown, copies,
                                 per_round),
                **{c: partial(time_fd, domain, prob, c, translations,
                              per_round if c == "lama-first" else translations)
                   for c in FD_CONFIGS}})
            ours = medians(pooled.pop("btcbr"))
            fd = {c: medians(v) for c, v in pooled.items()}
            for f in fd.values():
                f["end_to_end_ms"] = f["translate_ms"] + f["search_process_ms"]
            nodes = house_load(robot, copies)[1]
            pyper = {s: time_pyperplan(domain, prob, s, args.limit) for s in seeds}
            lama, opt = fd["lama-first"], fd["opt-lmcut"]
            seeds_text = ", ".join(f"{s}: " + ("timeout" if r is None else f"{r['total_ms']:.0f}")
                                   for s, r in pyper.items())
            print(f"house x{copies} ({len(grown)} things):\n"
                  f"  btcbr (CPU): first tick {ours['first_tick_total_ms']:.2f} ms ("
                  + ", ".join(f"{s} {ours[f'{s}_ms']:.2f}" for s in
                              ("parse", "retrieve", "adapt", "compile", "first_tick")) +
                  f"), complete plan {ours['plan_complete_ms']:.2f} ms (path plans "
                  f"{ours['path_plans_ms']:.2f}; with no roadmap kept "
                  f"{ours['plan_complete_cold_ms']:.2f}); wall time: first tick "
                  f"{ours['first_tick_wall_ms']:.2f} ms, complete "
                  f"{ours['plan_complete_wall_ms']:.2f} ms\n"
                  f"  btcbr house load (grid + roadmap of {nodes} nodes, built once): "
                  f"{ours['house_load_ms']:.2f} ms; the same path plans by A* over the grid "
                  f"(the planner before the roadmap): {ours['path_plans_astar_ms']:.2f} ms "
                  f"(x{ours['path_plans_astar_ms'] / ours['path_plans_ms']:.1f})\n"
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
            figures[f"plan_complete_wall_ms{tag}"] = round(ours["plan_complete_wall_ms"], 3)
            figures[f"first_tick_wall_ms{tag}"] = round(ours["first_tick_wall_ms"], 3)
            figures[f"path_plans_ms{tag}"] = round(ours["path_plans_ms"], 3)
            figures[f"plan_complete_cold_ms{tag}"] = round(ours["plan_complete_cold_ms"], 3)
            figures[f"house_load_ms{tag}"] = round(ours["house_load_ms"], 3)
            figures[f"roadmap_nodes{tag}"] = nodes
            figures[f"path_plans_astar_ms{tag}"] = round(ours["path_plans_astar_ms"], 3)
            figures[f"complete_vs_fd_search{tag}"] = round(
                lama["search_ms"] / ours["plan_complete_ms"], 3)
            figures[f"pyperplan_ms_by_seed{tag}"] = {
                str(s): None if r is None else round(r["total_ms"], 1) for s, r in pyper.items()}
            figures[f"stages{tag}"] = {k: round(v, 3) for k, v in ours.items()}
        shipped.close()
    robot.close()
    figures["load_average_end"] = os.getloadavg()[0]
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
