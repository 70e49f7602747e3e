"""Fleet benchmark: N robots sharing one case base, and a million cases opened and imported.

Part 1, the fleet (PostgreSQL, then the same run on one shared SQLite file for comparison):
N robot processes (default 4), each in its own PyBullet house (the shipped houses home and
flat, then the same houses with other seeds), run `--sim-runs` commands end to end through the
Robot Task Manager ("vacuum the kitchen" and the like: adapted, run, retained), then serve a
stream of commands against the shared base for `--seconds`: every iteration retrieves a
command (timed: retrieve latency under the others' concurrent writes) and about one in
`--learn-every` teaches a new task, all robots asking for the same id, so allocation must give
each its own. Printed:
- lost writes: cases a robot was told were stored that the base does not hold at the end;
- duplicate ids: ids two stores were given;
- propagation: from a robot's commit to another robot's first retrieve whose index has the
  case (p50/p99 over every case learned in the command stream and every other robot), i.e. how
  fresh a robot's view is. A robot checks the base's revision at every retrieve, so this is one
  retrieve interval plus the catch-up read. (A case retained by a sim run is left out: the
  others may still be simulating, retrieving nothing, and its lag would time their runs);
- retrieve latency p50/p99 while the others write.

Part 2, a million cases (SQLite file and PostgreSQL): a base of `--cases` (default 1M) synthetic
cases (written straight through the store, not timed), then `open_1m_s`: `CaseBase.open` in a
fresh process (wall and CPU seconds; the packed features, no XML), with its peak memory
(tracemalloc: the index's bytes per case, and the peak during the open); and
`import_cases_per_s`: `cases import` of `--import-n` generated RTDL files (every file validated,
one transaction, batched inserts) into a fresh base of each backend; a third of the files carry
a recovery edge. The baselines measured in the same run: for the open, the old way of opening
(every row read and added to the index one by one, on `--baseline-n` cases; its per-case cost
times the size); for the import, the same files into another fresh base with every file taken
through the full path (`load_with_source`, `check_case`: the model built, as before the fast
path of `rtdl.fast`), so `import_speedup` is fast path over full path, wall and per CPU-second.

It starts its own throwaway PostgreSQL server (`btcbr.casebase.pgcluster`, as the tests do), or
uses `--db postgresql://...`. On a shared machine, wall time includes waiting for the CPU: CPU
seconds are printed beside it. Last line: one JSON object: `lost_writes`, `duplicate_ids`
(both backends), `propagation_p99_ms` (PostgreSQL), `open_1m_s` and `import_cases_per_s` (the
slower backend's), `import_speedup` (fast path over full path, wall, the smaller of the two
backends), `import_into_1m_cases_per_s` (a quarter of `--import-n` files imported into the
large base, the slower backend: what a robot's sync into a fleet's base costs), then `fleet`
and `large` (every figure above, per backend; an import's also gives the CPU per file of this
process, `main_us_per_file`: staging, merging, re-packing, and of
its workers, `workers_us_per_file`: reading, parsing, checking; and `close_ms`, the close after
it, not in `cases_per_s`: SQLite's waits for the checkpoint thread copying the import's WAL into
the file, which a robot's import does not wait for but a `btcbr cases import` process does),
`open_1m_s_by_backend` and `load_average`. `--import-only`: the import part alone (both
backends, each with its full-path baseline); its JSON has `import_cases_per_s`,
`import_speedup`, `large` and `load_average`.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HOUSES = ("home", "flat")
COMMANDS = ("bring me a coke", "vacuum the kitchen", "bring me a book", "wait for a command",
            "push the box", "vacuum the living room", "open the bedroom door")
SIM_COMMANDS = {"home": ("vacuum the kitchen", "wait for a command"),
                "flat": ("vacuum the kitchen", "wait for a command")}


# ---------------------------------------------------------------------- one robot (a process)
def robot(args: argparse.Namespace) -> None:
    """One robot: its house, its sim runs, then its command stream; JSON lines on stdout."""
    from dataclasses import replace

    from btcbr.casebase import CaseBase, Stored, parse
    from btcbr.rtdl.model import AtomicAction, SubTask

    rng = random.Random(args.robot)
    out = sys.stdout

    def say(**record) -> None:
        out.write(json.dumps(record) + "\n")
        out.flush()

    cb = CaseBase.open(args.db, outbox=Path(args.work) / f"outbox-{args.robot}.db")
    house = HOUSES[args.robot % len(HOUSES)]
    if args.sim_runs:
        from btcbr.cognition import load_profiles
        from btcbr.dialogue import Channel
        from btcbr.manager import Manager
        from btcbr.sim import PyBulletRobot
        from btcbr.sim.world import WORLDS_DIR

        with PyBulletRobot(WORLDS_DIR / f"{house}.toml", seed=args.robot) as sim:
            manager = Manager(cb, sim, load_profiles())
            for command in SIM_COMMANDS[house][:args.sim_runs]:
                sim.reset(seed=args.robot)
                outcome = manager.run(command, user="young-adult", dialogue=Channel(()))
                say(kind="sim", house=house, command=command, status=outcome.status,
                    retained=outcome.retained)
                if outcome.retained:  # (the others may be simulating: no freshness told)
                    say(kind="stored", id=outcome.retained, t=time.time(), sim=True)
    base = cb.get("wait-for-command")
    Path(f"{args.barrier}.ready{args.robot}").touch()
    while not os.path.exists(args.barrier):
        time.sleep(0.005)
    known = set(cb.ids())
    end, i = time.time() + args.seconds, 0
    while time.time() < end:
        t0 = time.perf_counter()
        cb.retrieve(parse(rng.choice(COMMANDS)), k=5)
        say(kind="retrieve", ms=(time.perf_counter() - t0) * 1e3)
        now = time.time()
        if len(cb) != len(known):
            ids = set(cb.ids())
            for new in ids - known:
                say(kind="seen", id=new, t=now)
            known = ids
        if rng.random() < 1 / args.learn_every:
            i += 1
            wait = SubTask("3", "Wait", actions=(
                AtomicAction("3.1", "Wait", f"{args.robot * 100000 + i}"),))
            case = replace(base, id="patrol-hallway-taught", category="patrol",
                           subtasks=base.subtasks + (wait,))
            result = cb.retain(case)
            if isinstance(result, Stored):
                known.add(result.case_id)
                say(kind="stored", id=result.case_id, t=time.time())
    cb.close()


def fleet(db: str, n: int, args: argparse.Namespace, work: Path) -> dict:
    """Run n robots on `db`; the figures of part 1."""
    from btcbr.casebase import CaseBase

    CaseBase.open(db).close()  # created and seeded once, before the robots race
    barrier = work / f"go-{abs(hash(db))}"
    procs = [subprocess.Popen(
        [sys.executable, __file__, "--robot", str(r), "--db", db, "--work", str(work),
         "--barrier", str(barrier), "--seconds", str(args.seconds),
         "--learn-every", str(args.learn_every), "--sim-runs", str(args.sim_runs)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for r in range(n)]
    while any(p.poll() is None for p in procs) and not all(
            Path(f"{barrier}.ready{r}").exists() for r in range(n)):
        time.sleep(0.1)
    barrier.touch()
    records = []
    for r, p in enumerate(procs):
        out, err = p.communicate(timeout=args.seconds * 20 + 900)
        if p.returncode != 0:
            raise SystemExit(f"robot {r} failed:\n{err[-2000:]}")
        records += [dict(json.loads(line), robot=r) for line in out.splitlines()]
    stored = [x for x in records if x["kind"] == "stored"]
    ids = [x["id"] for x in stored]
    with CaseBase.open(db) as cb:
        present = set(cb.ids())
    committed = {x["id"]: (x["robot"], x["t"]) for x in stored if not x.get("sim")}
    lags = [(x["t"] - committed[x["id"]][1]) * 1e3 for x in records
            if x["kind"] == "seen" and x["id"] in committed and committed[x["id"]][0] != x["robot"]]
    retrieves = [x["ms"] for x in records if x["kind"] == "retrieve"]
    sims = [x for x in records if x["kind"] == "sim"]
    return {"robots": n, "stored": len(ids), "lost_writes": len(set(ids) - present),
            "duplicate_ids": len(ids) - len(set(ids)),
            "propagated": len(lags), "propagation_p50_ms": _pct(lags, 50),
            "propagation_p99_ms": _pct(lags, 99), "retrieves": len(retrieves),
            "retrieve_p50_ms": _pct(retrieves, 50), "retrieve_p99_ms": _pct(retrieves, 99),
            "sim_runs": len(sims), "sim_success": sum(x["status"] == "SUCCESS" for x in sims)}


def _pct(values: list[float], q: int) -> float | None:
    if not values:
        return None
    ordered = sorted(values)
    return round(ordered[min(len(ordered) - 1, int(len(ordered) * q / 100))], 2)


# ---------------------------------------------------------------------- a million cases
CATEGORIES = ("bring", "vacuum", "guide", "open", "close", "push", "pull", "wait", "throw",
              *(f"task{i}" for i in range(40)))
OBJECTS = ("", "coke", "book", "cup", "box", "door", *(f"thing{i}" for i in range(300)))
ROOMS = ("kitchen", "bedroom", "hallway", "living_room", "bathroom", "garden", "office")
USERS = ("user", "elder", "child", "guest", "young-adult")


def document(i: int, rng: random.Random) -> bytes:
    """A valid, novel RTDL case: random features, 1-8 Wait sub-tasks (its own durations), one
    case in three with a retry edge on its last sub-task."""
    steps = rng.randrange(1, 9)
    time_of_day = rng.choice(("", f"{rng.randrange(24):02d}:{rng.randrange(0, 60, 15):02d}"))
    subtasks = "".join(
        f'<SUBTASK ID="{s}" NAME="Wait"><TARGET>dock</TARGET><SHOBJECT></SHOBJECT><NUMAT>1'
        f'</NUMAT><ATOMICACTION ID="{s}.1" NAME="Wait" VALUE="{i % 997 + s}"/>'
        + (f'<RECOVERY STEP="{s}.1" TRIGGER="FAILURE" RETRYFROM="{s}.1" MAXATTEMPTS="2"/>'
           if s == steps and i % 3 == 0 else "") + '</SUBTASK>'
        for s in range(1, steps + 1))
    return (
        f'<?xml version="1.0" encoding="UTF-8"?>\n<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" '
        f'ID="gen-{i:07d}"><CTASKCATEGORY>{rng.choice(CATEGORIES)}</CTASKCATEGORY>'
        f'<CHANDLINGOBJECT>{rng.choice(OBJECTS)}</CHANDLINGOBJECT><OBJECTSTATE></OBJECTSTATE>'
        f'<CONTAINER></CONTAINER><CONTEXTINFORMATION><LOCATION>{rng.choice(ROOMS)}</LOCATION>'
        f'<USER>{rng.choice(USERS)}</USER><TIME>{time_of_day}</TIME></CONTEXTINFORMATION>'
        f'<METADATA SOURCE="adapted" USAGE="0" CREATED="2026-12-17T00:00:00Z"><DESCRIPTION>'
        f'generated {i}</DESCRIPTION></METADATA><NUMST>{steps}</NUMST>{subtasks}</CASE>'
    ).encode()


def records(n: int, seed: int = 1):
    """n synthetic records (documents as above, features and signature read from them)."""
    import re

    from btcbr.casebase.store import Record

    rng = random.Random(seed)
    tag = re.compile(rb"<(CTASKCATEGORY|CHANDLINGOBJECT|LOCATION|USER|TIME|NUMST)>([^<]*)<")
    for i in range(n):
        doc = document(i, rng)
        v = {k.decode(): x.decode() for k, x in tag.findall(doc)}
        steps = int(v["NUMST"])
        values = {"category": v["CTASKCATEGORY"], "object": v["CHANDLINGOBJECT"],
                  "object_state": "", "container": "", "location": v["LOCATION"],
                  "user": v["USER"], "time": v["TIME"], "num_subtasks": steps}
        sig = "\n".join(f"Wait/Wait={i % 997 + s}" for s in range(1, steps + 1))
        yield Record(f"gen-{i:07d}", doc, values, sig, "adapted", 0, "2026-12-17T00:00:00Z")


def build_base(db: str | Path, n: int) -> None:
    """A base of n synthetic cases, written through the store in one transaction."""
    from btcbr.casebase.store import open_store

    store = open_store(db, None)
    batch = []
    with store.write() as tx:
        for r in records(n):
            batch.append(r)
            if len(batch) == 20_000:
                tx.insert_many(batch)
                batch = []
        tx.insert_many(batch)
    store.snapshot()
    store.close()


_OPEN = """
import json, os, resource, sys, time, tracemalloc
from btcbr.casebase import CaseBase, parse
import btcbr.casebase.casebase, btcbr.casebase.pgstore, btcbr.rtdl.io  # modules, not the open
def rss():  # resident set size now, bytes
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
before = rss()
tracemalloc.start() if sys.argv[2] == "mem" else None
wall, cpu = time.perf_counter(), time.process_time()
cb = CaseBase.open(sys.argv[1], seed_dir=None)
n = len(cb)  # the index is read on first use: the open a robot waits for before a command
wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
current, peak = tracemalloc.get_traced_memory() if sys.argv[2] == "mem" else (0, 0)
peak_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
t = time.perf_counter()
best = cb.retrieve(parse("bring me a book in the kitchen"), k=5)
first = time.perf_counter() - t
t = time.perf_counter()
cb.retrieve(parse("vacuum the bedroom"), k=5)
print(json.dumps({"cases": len(cb), "wall_s": wall, "cpu_s": cpu, "index_b": current / len(cb),
                  "peak_b": peak / len(cb), "rss_before_mb": before / 2**20,
                  "peak_rss_mb": peak_rss / 2**20, "rss_after_mb": rss() / 2**20,
                  "first_retrieve_ms": first * 1e3,
                  "retrieve_ms": (time.perf_counter() - t) * 1e3, "best": best[0].case.id}))
"""


def open_figures(db: str | Path) -> dict:
    """Open in fresh processes: timed without tracemalloc, then once more measuring memory."""
    def run(mode: str) -> dict:
        done = subprocess.run([sys.executable, "-c", _OPEN, str(db), mode], capture_output=True,
                              text=True, timeout=1800)
        if done.returncode:
            raise SystemExit(f"open failed:\n{done.stderr[-2000:]}")
        return json.loads(done.stdout.splitlines()[-1])

    timed, memory = run("time"), run("mem")
    n = timed["cases"]
    return {"cases": n, "open_s": round(timed["wall_s"], 3),
            "open_cpu_s": round(timed["cpu_s"], 3),
            "index_bytes_per_case": round(memory["index_b"]),
            "peak_bytes_per_case": round(memory["peak_b"]),
            # the whole process (no tracemalloc): before the open (Python, numpy, lxml …
            # loaded), its peak, and per case what the open added to the peak
            "rss_before_mb": round(timed["rss_before_mb"]),
            "peak_rss_mb": round(timed["peak_rss_mb"]),
            "peak_rss_bytes_per_case": round((timed["peak_rss_mb"] - timed["rss_before_mb"])
                                             * 2**20 / n),
            "retrieve_ms": round(timed["retrieve_ms"], 2)}


def import_figures(db: str | Path, n: int, work: Path, full_path: bool = False,
                   first: int = 0) -> dict:
    """`cases import` of n generated files into `db` (a fresh base, or one of `first` cases:
    the files' ids follow its); `full_path`: every file through the full path, as before the
    fast path (the baseline)."""
    folder = work / f"import-{first}-{n}"
    if not folder.exists():
        folder.mkdir()
        rng = random.Random(7)
        for i in range(first, first + n):
            (folder / f"gen-{i:07d}.xml").write_bytes(document(i, rng))
    from btcbr.casebase import CaseBase, importing

    def cpu() -> tuple[float, float]:  # this process, its (finished) workers
        return tuple(sum(resource.getrusage(who)[:2])
                     for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))

    fast = importing.fast_rows
    if full_path:  # the workers are forks: they see it too
        importing.fast_rows = lambda documents: [None] * len(documents)
    try:
        with CaseBase.open(db, seed_dir=None) as cb:
            wall, (main, workers) = time.perf_counter(), cpu()
            report = cb.import_paths([folder])
            wall = time.perf_counter() - wall
            main, workers = cpu()[0] - main, cpu()[1] - workers
            closing = time.perf_counter()
        closing = time.perf_counter() - closing
    finally:
        importing.fast_rows = fast
    assert report.imported == n, report
    return {"imported": n, "cases_per_s": round(n / wall),
            "close_ms": round(closing * 1000),
            "cases_per_cpu_s": round(n / (main + workers)),
            "main_us_per_file": round(main / n * 1e6, 1),
            "workers_us_per_file": round(workers / n * 1e6, 1),
            "load_average": round(os.getloadavg()[0], 2)}


def repack_every_row_s(db: str | Path) -> float:
    """Seconds to pack the features from every row (read and packed, not written), as every
    re-pack did before one started from the kept pack: the baseline of an import into a large
    base."""
    from btcbr.casebase.packed import build
    from btcbr.casebase.store import _ENTRY, open_store

    store = open_store(db, None)
    try:
        with store._reading(), store._consistent():
            t = time.perf_counter()
            build(0, store._stream(f"SELECT {_ENTRY} FROM cases"))
            return round(time.perf_counter() - t, 2)
    finally:
        store.close()


def baseline_open(n: int, work: Path) -> float:
    """Seconds per case of the old open, measured on n cases: every row read (`records()`)
    and added to the index one by one (`FeatureIndex.add`), as before the packed features."""
    from btcbr.casebase import CaseBase
    from btcbr.casebase.index import FeatureIndex

    db = work / "baseline.db"
    if not db.exists():
        build_base(db, n)
    with CaseBase.open(db, seed_dir=None) as cb:
        t = time.perf_counter()
        index = FeatureIndex(cb.schema, cb.vocabulary)
        for r in cb.store.records():
            index.add(r.id, r.values, r.usage)
        return (time.perf_counter() - t) / n


# ---------------------------------------------------------------------- main
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--robots", type=int, default=4)
    parser.add_argument("--seconds", type=float, default=20.0, help="command stream per robot")
    parser.add_argument("--learn-every", type=int, default=5, help="1 in N commands teaches")
    parser.add_argument("--sim-runs", type=int, default=2, help="PyBullet runs per robot")
    parser.add_argument("--cases", type=int, default=1_000_000, help="the large base's size")
    parser.add_argument("--import-n", type=int, default=20_000, help="files imported (timed)")
    parser.add_argument("--baseline-n", type=int, default=20_000, help="cases the old open "
                        "is timed on (its per-case cost times --cases is the baseline)")
    parser.add_argument("--quick", action="store_true",
                        help="a short fleet run (the million-case part runs in full)")
    parser.add_argument("--import-only", action="store_true",
                        help="only the import part (both backends, with its baseline)")
    parser.add_argument("--db", help="a postgresql:// URL to use instead of a throwaway server")
    for hidden in ("--robot", "--work", "--barrier"):
        parser.add_argument(hidden, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.robot is not None:
        args.robot = int(args.robot)
        return robot(args)
    if args.quick:
        args.seconds, args.sim_runs, args.import_n = 6.0, 1, 10_000

    from btcbr.casebase.pgcluster import Cluster

    work = Path(tempfile.mkdtemp(prefix="btcbr-fleet-"))
    cluster = None
    if args.db is None:
        cluster = Cluster()
        cluster.start()
    url = (lambda name: cluster.create(name)) if cluster else (lambda name: args.db)
    try:
        results: dict = {}
        large: dict = {"sqlite": {}, "postgresql": {}}
        for backend, db in () if args.import_only else (("postgresql", url("fleet")),
                                                         ("sqlite", str(work / "fleet.db"))):
            f = fleet(db, args.robots, args, work)
            results[backend] = f
            print(f"{backend:10s} {f['robots']} robots: {f['stored']} cases learned, lost "
                  f"{f['lost_writes']}, duplicate ids {f['duplicate_ids']}; propagation p50 "
                  f"{f['propagation_p50_ms']} ms p99 {f['propagation_p99_ms']} ms "
                  f"({f['propagated']} sightings); retrieve p50 {f['retrieve_p50_ms']} ms p99 "
                  f"{f['retrieve_p99_ms']} ms ({f['retrieves']}); sim runs "
                  f"{f['sim_success']}/{f['sim_runs']} succeeded", flush=True)
        for backend, db in () if args.import_only else (("sqlite", str(work / "large.db")),
                                                         ("postgresql", url("large"))):
            t = time.perf_counter()
            build_base(db, args.cases)
            built = time.perf_counter() - t
            o = open_figures(db)
            per_case = baseline_open(args.baseline_n, work)
            o["baseline_open_s"] = round(per_case * args.cases, 1)
            o["speedup"] = round(o["baseline_open_s"] / o["open_s"], 1)
            large[backend].update(o)
            print(f"{backend:10s} open {o['cases']} cases: {o['open_s']} s wall, "
                  f"{o['open_cpu_s']} s CPU (row by row as before: ~{o['baseline_open_s']} s, "
                  f"x{o['speedup']}); index {o['index_bytes_per_case']} B/case, peak "
                  f"{o['peak_bytes_per_case']} B/case; retrieve {o['retrieve_ms']} ms "
                  f"(built in {built:.0f} s, not timed)", flush=True)
            i = import_figures(db, args.import_n // 4, work, first=args.cases)
            i["repack_every_row_s"] = repack_every_row_s(db)
            large[backend]["import_into_large"] = i
            print(f"{backend:10s} import {i['imported']} files into the {args.cases} cases: "
                  f"{i['cases_per_s']} cases/s wall, its re-pack reading only the new rows; "
                  f"a re-pack reading every row, as before, takes {i['repack_every_row_s']} s "
                  "alone", flush=True)
        for backend, db, full in (("sqlite", str(work / "import.db"), False),
                                  ("sqlite", str(work / "import-full.db"), True),
                                  ("postgresql", url("imp"), False),
                                  ("postgresql", url("impfull"), True)):
            i = import_figures(db, args.import_n, work, full)
            if full:
                fast = large[backend]["import"]
                fast["full_path"] = i
                fast["speedup"] = round(fast["cases_per_s"] / i["cases_per_s"], 2)
                fast["speedup_cpu"] = round(fast["cases_per_cpu_s"] / i["cases_per_cpu_s"], 2)
            else:
                large[backend]["import"] = i
            print(f"{backend:10s} import {i['imported']} files"
                  f"{' (full path, as before)' if full else ''}: {i['cases_per_s']} cases/s "
                  f"wall, {i['cases_per_cpu_s']} cases/CPU-s (CPU per file: this process "
                  f"{i['main_us_per_file']} µs, workers {i['workers_us_per_file']} µs; then the "
                  f"close {i['close_ms']} ms; load {i['load_average']})", flush=True)
    finally:
        if cluster:
            cluster.close()
        import shutil

        shutil.rmtree(work, ignore_errors=True)
    imports = {
        "import_cases_per_s": min(large[b]["import"]["cases_per_s"] for b in large),
        "import_speedup": min(large[b]["import"]["speedup"] for b in large)}
    if args.import_only:
        print(json.dumps({**imports, "large": large, "load_average": os.getloadavg()[0]}))
        return
    pg = results["postgresql"]
    print(json.dumps({
        "lost_writes": pg["lost_writes"] + results["sqlite"]["lost_writes"],
        "duplicate_ids": pg["duplicate_ids"] + results["sqlite"]["duplicate_ids"],
        "propagation_p99_ms": pg["propagation_p99_ms"],
        "open_1m_s": max(large[b]["open_s"] for b in large), **imports,
        "import_into_1m_cases_per_s": min(large[b]["import_into_large"]["cases_per_s"]
                                          for b in large),
        "fleet": results, "large": large,
        "open_1m_s_by_backend": {b: large[b]["open_s"] for b in large},
        "load_average": os.getloadavg()[0]}))


if __name__ == "__main__":
    main()
