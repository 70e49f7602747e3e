"""Per-tick cost of a compiled tree against a hand-built py_trees tree of the same shape.

Both trees have the same leaves (one trivial class: RUNNING for `--leaf-ticks` ticks, then
SUCCESS) in the same arrangement — a memory Sequence per sub-task under a memory Sequence, a
`Retry` over each retry span — so the difference is what the compiler adds: done-guarded
sub-tasks, the progress-driven root, recovery bookkeeping and `TaskTree.tick()`'s change queue,
less what it saves: the compiled nodes are `btcbr.nodes.light`'s, which tick and stop as
py_trees' own without formatting py_trees' debug lines (the hand-built tree's nodes format them
on every tick and stop), so a ratio below 1 is largely that saving.
Runs alternate between the two trees in one process; the figure is the median over runs of the
mean time per tick. Last line: one JSON object with `tick_overhead_ratio` (goal ≤ 1.2).

    python bench/tick.py [--case bring-glass-of-coke] [--runs 300] [--leaf-ticks 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import py_trees
from py_trees import composites, decorators
from py_trees.common import Status

from btcbr.compile import compile_case
from btcbr.paths import CASES_DIR
from btcbr.rtdl import load
from btcbr.rtdl.model import AtomicAction, Case, Recovery, SubTask


class Leaf(py_trees.behaviour.Behaviour):
    """The trivial leaf both trees use: RUNNING `ticks - 1` times, then SUCCESS."""

    def __init__(self, name: str, ticks: int) -> None:
        super().__init__(name=name)
        self.ticks = ticks
        self.left = 0

    def initialise(self) -> None:
        self.left = self.ticks

    def update(self) -> Status:
        self.left -= 1
        return Status.RUNNING if self.left > 0 else Status.SUCCESS


class BenchRegistry:
    def __init__(self, ticks: int) -> None:
        self.ticks = ticks

    def create(self, step: AtomicAction, subtask: SubTask) -> Leaf:
        return Leaf(f"{step.id} {step.name}", self.ticks)

    def names(self) -> list[str]:
        from btcbr import taxonomy

        return list(taxonomy.actions())


def _spans(ids: list[str], edges: tuple[Recovery, ...]) -> list[tuple[int, int, Recovery]]:
    found = [(ids.index(r.retry_from), ids.index(r.step), r) for r in edges if r.retry_from]
    return sorted(found, key=lambda s: s[1] - s[0])


def _wrap(nodes: list, ids: list[str], edges: tuple[Recovery, ...], ticks: int) -> list:
    nodes = list(nodes)
    for r in edges:
        if r.alternative is not None:
            i = ids.index(r.step)
            nodes[i] = composites.Selector(f"Fallback {r.step}", memory=True, children=[
                nodes[i], _subtask(r.alternative, ticks)])
    entries = [(i, i, n) for i, n in enumerate(nodes)]
    for lo, hi, r in _spans(ids, edges):
        first = next(i for i, e in enumerate(entries) if e[0] == lo)
        last = next(i for i, e in enumerate(entries) if e[1] == hi)
        inner = [e[2] for e in entries[first:last + 1]]
        child = inner[0] if len(inner) == 1 else composites.Sequence(
            f"{ids[lo]}..{ids[hi]}", memory=True, children=inner)
        entries[first:last + 1] = [(lo, hi, decorators.Retry(
            f"Retry {r.retry_from}..{r.step}", child, r.max_attempts + 1))]
    return [e[2] for e in entries]


def _subtask(st: SubTask, ticks: int) -> composites.Sequence:
    leaves = [Leaf(f"{a.id} {a.name}", ticks) for a in st.actions]
    return composites.Sequence(f"{st.id} {st.name}", memory=True, children=_wrap(
        leaves, [a.id for a in st.actions], st.recoveries, ticks))


def hand_built(case: Case, ticks: int) -> py_trees.trees.BehaviourTree:
    """The same shape from plain py_trees parts: memory Sequences, Retry, memory Selector."""
    subtasks = [_subtask(st, ticks) for st in case.subtasks]
    root = composites.Sequence(case.id, memory=True, children=_wrap(
        subtasks, [st.id for st in case.subtasks], case.recoveries, ticks))
    return py_trees.trees.BehaviourTree(root)


def per_tick(tick, status) -> tuple[float, int]:
    """Mean seconds per tick of one run to SUCCESS, and the number of ticks."""
    n = 0
    start = time.perf_counter()
    while True:
        tick()
        n += 1
        if status() is not Status.RUNNING:
            break
    elapsed = time.perf_counter() - start
    assert status() is Status.SUCCESS
    return elapsed / n, n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="bring-glass-of-coke")
    parser.add_argument("--runs", type=int, default=300)
    parser.add_argument("--leaf-ticks", type=int, default=3)
    args = parser.parse_args()
    library = {c.id: c for c in (load(p) for p in sorted(CASES_DIR.glob("*.xml")))}
    case = library[args.case]
    registry = BenchRegistry(args.leaf_ticks)
    compiled_times, plain_times = [], []
    ticks = (0, 0)
    for i in range(args.runs + 5):  # the first 5 pairs warm up
        task = compile_case(case, registry, resolve=library.__getitem__)
        plain = hand_built(task.case, args.leaf_ticks)
        task.setup()
        plain.setup()
        order = [("compiled", task.tick, lambda t=task: t.status),
                 ("plain", plain.tick, lambda p=plain: p.root.status)]
        if i % 2:
            order.reverse()
        for name, tick, status in order:
            seconds, n = per_tick(tick, status)
            if i >= 5:
                (compiled_times if name == "compiled" else plain_times).append(seconds)
            ticks = (n, ticks[1]) if name == "compiled" else (ticks[0], n)
    assert ticks[0] == ticks[1], f"the trees differ in ticks per run: {ticks}"
    assert len(list(task.tree.root.iterate())) == len(list(plain.root.iterate())), "shapes differ"
    compiled_us = statistics.median(compiled_times) * 1e6
    plain_us = statistics.median(plain_times) * 1e6
    ratio = compiled_us / plain_us
    print(f"case {case.id}: {sum(len(st.actions) for st in task.case.subtasks)} leaves, "
          f"{ticks[0]} ticks per run, {args.runs} runs each")
    print(f"compiled TaskTree.tick(): {compiled_us:8.1f} µs per tick (median)")
    print(f"hand-built py_trees tree: {plain_us:8.1f} µs per tick (median)")
    print(f"overhead ratio {ratio:.3f} (goal ≤ 1.2)")
    print(json.dumps({"bench": "tick", "case": case.id, "runs": args.runs,
                      "ticks_per_run": ticks[0], "compiled_us_per_tick": round(compiled_us, 2),
                      "plain_us_per_tick": round(plain_us, 2),
                      "tick_overhead_ratio": round(ratio, 3), "goal": 1.2}))


if __name__ == "__main__":
    main()
