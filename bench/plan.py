"""How long from command text to the first tick, against a classical planner on the same task.

Ours: parse → retrieve → adapt (the experta engine built once, reset per plan) → compile →
first tick, each stage's median shown, with the shipped cases and with 10k extra synthetic
cases. Baseline: pyperplan on the fetch task written in PDDL at the granularity of the
case's atomic actions (`bench/fetch_pddl.py`; the faster of A* and greedy best-first search
with hFF), over the real house and the house grown 2× and 4×
(more rooms, furniture, objects and people). Both sides get the same world knowledge.

    python bench/plan.py [--quick]

Last line: one JSON object (planner_speedup = planner time ÷ ours, at the real house).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fetch_pddl import DOMAIN, grow, problem  # noqa: E402
from pyperplan.heuristics.relaxation import hFFHeuristic  # noqa: E402
from pyperplan.planner import _ground, _parse  # noqa: E402
from pyperplan.search import astar_search, greedy_best_first_search  # noqa: E402

from btcbr.casebase import CaseBase, parse  # noqa: E402
from btcbr.cognition import CognitiveEngine, Facts, load_profiles  # noqa: E402
from btcbr.compile import compile_case  # noqa: E402
from btcbr.dialogue import Channel  # noqa: E402
from btcbr.paths import CASES_DIR  # noqa: E402
from btcbr.rtdl import dump, load  # noqa: E402
from btcbr.rtdl.model import Context  # noqa: E402
from btcbr.sim import PyBulletRobot  # noqa: E402

COMMAND = "Bring me a coke"


def synthetic_cases(folder: Path, n: int) -> None:
    """n variants of the shipped cases (other users, times, locations): realistic rows."""
    base = [load(p) for p in sorted(CASES_DIR.glob("*.xml"))]
    base = [c for c in base if not any(st.case_ref for st in c.subtasks)]
    users = ["user", "guest", "grandma", "kid", "alex", "sam"]
    rooms = ["kitchen", "living_room", "bedroom", "hallway"]
    for i in range(n):
        case = base[i % len(base)]
        context = Context(location=rooms[(i // 7) % 4], user=users[(i // 3) % len(users)],
                          time=f"{(i * 7) % 24:02d}:{(i * 13) % 60:02d}",
                          constraints=case.context.constraints)
        (folder / f"syn-{i:05d}.xml").write_bytes(
            dump(replace(case, id=f"syn-{i:05d}-{case.id}", context=context)))


def time_ours(casebase: CaseBase, robot: PyBulletRobot, engine: CognitiveEngine,
              profile: dict, knowledge: dict, repeats: int) -> dict[str, float]:
    stages: dict[str, list[float]] = {s: [] for s in
                                      ("parse", "retrieve", "adapt", "compile", "first_tick")}
    totals = []
    for _ in range(repeats):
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
        for stage, dt in zip(stages, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4), strict=True):
            dt_list = stages[stage]
            dt_list.append(dt)
        totals.append(t5 - t0)
    result = {f"{s}_ms": statistics.median(v) * 1e3 for s, v in stages.items()}
    result["total_ms"] = statistics.median(totals) * 1e3
    return result


def time_planner(knowledge: dict, open_doors: set[str], folder: Path, repeats: int
                 ) -> tuple[float, float, int]:
    """pyperplan's whole cost (parse + ground + search) and the search part alone, with the
    faster of its two informed searches (A* and greedy best-first, both with hFF), so the
    baseline gets its best showing; both must find a plan."""
    domain = folder / "domain.pddl"
    domain.write_text(DOMAIN)
    prob = folder / f"problem-{len(knowledge)}.pddl"
    prob.write_text(problem(knowledge, "dock", "coke_can", "user", open_doors))
    totals, searches, length = [], [], 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        task = _ground(_parse(str(domain), str(prob)))
        t1_ground = time.perf_counter()
        best = None
        for search in (greedy_best_first_search, astar_search):
            t1 = time.perf_counter()
            plan = search(task, hFFHeuristic(task))
            t2 = time.perf_counter()
            if plan is None:
                raise SystemExit(f"pyperplan ({search.__name__}) found no plan for {prob}")
            if best is None or t2 - t1 < best[0]:
                best = (t2 - t1, len(plan))
        totals.append(t1_ground - t0 + best[0])
        searches.append(best[0])
        length = best[1]
    return statistics.median(totals), statistics.median(searches), length


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, 1k extra cases")
    args = parser.parse_args()
    repeats = 5 if args.quick else 15
    extra = 1000 if args.quick else 10_000

    robot = PyBulletRobot(seed=1)
    knowledge = {k: dict(v) for k, v in robot.knowledge().items()}
    open_doors = {d.name for d in robot.world.doors if d.open}
    profile = {"id": "young-adult", **load_profiles()["young-adult"]}
    engine = CognitiveEngine()
    figures: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp)
        shipped = CaseBase.open(tmp_path / "shipped.db")
        ours = time_ours(shipped, robot, engine, profile, knowledge, repeats)
        print(f"ours, {len(shipped)} shipped cases: " +
              ", ".join(f"{k[:-3]} {v:.2f} ms" for k, v in ours.items()))
        (tmp_path / "syn").mkdir()
        synthetic_cases(tmp_path / "syn", extra)
        big = CaseBase.open(tmp_path / "big.db")
        big.import_paths([tmp_path / "syn"])
        ours_big = time_ours(big, robot, engine, profile, knowledge, repeats)
        print(f"ours, {len(big)} cases: " +
              ", ".join(f"{k[:-3]} {v:.2f} ms" for k, v in ours_big.items()))
        figures.update({f"ours_{k}": round(v, 3) for k, v in ours.items()})
        figures[f"ours_total_ms_{len(big)}_cases"] = round(ours_big["total_ms"], 3)

        for copies in (1, 2, 4):
            grown = grow(knowledge, copies)
            doors = open_doors | {n for n, i in grown.items() if i.get("open")}
            doors |= {f"{d}_{k}" for d in open_doors for k in range(2, copies + 1)}
            ours_k = time_ours(shipped, robot, engine, profile, grown, repeats)
            planner_s, search_s, length = time_planner(grown, doors, tmp_path,
                                                       max(3, repeats // 3))
            ratio = planner_s * 1e3 / ours_k["total_ms"]
            print(f"house x{copies} ({len(grown)} things): pyperplan {planner_s * 1e3:.1f} ms "
                  f"(search alone {search_s * 1e3:.1f} ms; plan of {length} actions), "
                  f"ours {ours_k['total_ms']:.2f} ms → {ratio:.1f}×")
            figures[f"planner_search_ms_x{copies}"] = round(search_s * 1e3, 3)
            figures[f"planner_ms_x{copies}"] = round(planner_s * 1e3, 3)
            figures[f"ours_ms_x{copies}"] = round(ours_k["total_ms"], 3)
            figures[f"ratio_x{copies}"] = round(ratio, 2)
        shipped.close()
        big.close()
    robot.close()
    figures["planner_speedup"] = figures["ratio_x1"]
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
