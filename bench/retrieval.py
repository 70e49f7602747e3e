"""Retrieval benchmark: btcbr's `FeatureIndex.rank` against a tuned numpy brute force, with cbrkit
as context and a floor from this machine's measured main-memory bandwidth.

Case bases of 1k, 10k, 30k, 100k, 300k and 1M cases (either side of the index's scan/runs
crossover, `SMALL`) with the real feature schema (`cases/features.toml`),
in two kinds:
- uniform: every feature drawn at random from `cases/synonyms.toml`'s word lists;
- clustered: each case is one of the shipped cases (the prototypes) with each string feature kept
  with probability 0.85 (else a random word), its time jittered, its sub-task count ±1, and a
  usage count (geometric): how a case base grows from retained variants. Many exact ties.
Two query mixes:
- full: every feature stated (random words, time, sub-task count);
- parse: what real commands parse to: the shipped cases' DESCRIPTION phrasings and the README's
  commands, through the real parser (`parse` + `query_values`, synonyms folded as
  `CaseBase.retrieve` does), e.g. "Bring me a coke" -> {category, object}.
Methods, in the same run, top-5 each:
- ours: `FeatureIndex.rank` (its distance rows, the ranking, the distances; each case's
  per-feature explanation is worked out when it is read: `explained` times rank + reading the
  5 explanations, as `btcbr run` does);
- tuned: numpy brute force, block by block (32k cases: temporaries in L2), compact codes (uint8,
  uint16 above 256 terms, one array per feature), float32 `w·d²` tables (each feature's
  term-by-term table precomputed: a query's row is a view, as ours caches its rows), float32
  numeric columns, only the stated features summed (in place, reused buffers, `take` without
  bounds checks), the first block's k-th key as a bound for the others, `np.partition` for the
  k-th key, ties by a precomputed rank.
  Its top-5 must be IDENTICAL to ours (ids; distances to 1e-5): asserted for every query;
- cbrkit 0.14 (`cbrkit.retrieval`, `sim.attribute_value`, weighted Euclidean): uniform/full at
  1k and 10k only (pure Python, seconds beyond), checked to agree on the top-5 distances.
Warm: the median of repeated queries. Cold: the same queries, each after writing a buffer of 4x
the last-level cache (the arrays come from DRAM). The floor: the bytes a full scan reads (every
string code and numeric column) over this machine's main-memory bandwidth, measured as a
STREAM-like copy (numpy `copyto`, 256 MiB buffers, read + write bytes, best of 5).
`CaseBase.retrieve` (parse excluded; fetching the case documents included) is timed end to end on
the shipped case base, beside the index alone. Peak RSS: a child process builds the 1M index
(`bulk`) and queries it; (peak RSS - RSS before the data) / cases. Upkeep, at the largest size
(clustered): the first query's build of the runs, then 300 changes after it (adds of prototype
variants, usage counts up, removes), each timed with the query after it; then every query of
both mixes must give the tuned brute force's top-5 (asserted), as a fresh build would.

Last line, one JSON object; the keys the team and CI read:
- tuned_numpy_ratio_min: tuned time / ours, the worst over sizes, data kinds and query mixes
  (> 1: ours is faster everywhere), warm;
- tuned_numpy_ratio_1m_clustered_parse: the same at 1M, clustered, parse mix;
- dram_floor_ratio_1m: ours at 1M (cold, the worst data kind and mix) / the DRAM floor;
- peak_rss_bytes_per_case_1m: as above;
- upkeep: {n, build_ms (the first query, which builds the runs), add_us, set_usage_us,
  remove_us (medians), query_after_change_ms (median, the parse mix), rebuilds (how many of
  the changes' next queries rebuilt)};
plus `rows` (every size × kind × mix: ours/tuned warm and cold, ratios, `explained_warm_ms`),
`dram_gbps`, `casebase_retrieve_ms`, `index_rank_ms` (shipped base), `cbrkit` rows. `--quick`:
up to 100k, no child process. The machine is shared: run it several times and quote ranges.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from btcbr.casebase import CaseBase
from btcbr.casebase.command import parse
from btcbr.casebase.features import case_values, load_schema, query_values
from btcbr.casebase.index import FeatureIndex, scale_numbers
from btcbr.casebase.vocabulary import canonical_value, load_vocabulary
from btcbr.paths import CASES_DIR
from btcbr.rtdl.validate import validate_paths

SEED = 20261213
K = 5
QUERIES = 24
BLOCK = 1 << 15  # tuned brute force: cases per block (its float32 temporaries: 128 KiB)
KEEP = 0.85  # clustered: chance a string feature keeps its prototype's word
README = Path(__file__).resolve().parent.parent / "README.md"


def word_lists(vocab) -> dict[str, list[str]]:
    s = vocab.slots
    return {"category": list(s["categories"]), "object": list(s["objects"]),
            "object_state": list(s["states"]), "container": list(s["containers"]),
            "location": list(s["rooms"] + s["furniture"]), "user": list(s["people"])}


def prototypes() -> list[dict]:
    return [case_values(c) for c in validate_paths([CASES_DIR])]


def synthetic(n: int, kind: str, index: FeatureIndex, words: dict[str, list[str]],
              rng: np.random.Generator) -> dict:
    """n cases straight into the index's arrays (`bulk`); the raw columns kept for baselines."""
    terms = [[""] + words[f.name] for f in index.strings]
    for t, f in zip(terms, index.strings, strict=True):  # the prototypes' words are terms too
        t += sorted({str(p[f.name]) for p in prototypes()} - set(t) - {""})
    if kind == "uniform":
        codes = np.stack([rng.integers(1 if f.name == "category" else 0, len(t), n)
                          for f, t in zip(index.strings, terms, strict=True)])
        minutes = rng.integers(0, 1440, n)
        minutes[rng.random(n) < 0.1] = -1
        subtasks = rng.integers(1, 13, n)
        usage = np.zeros(n, np.int64)
    else:
        protos = prototypes()
        which = rng.integers(0, len(protos), n)
        codes = np.empty((len(index.strings), n), np.int64)
        for i, (f, t) in enumerate(zip(index.strings, terms, strict=True)):
            own = np.asarray([t.index(str(p[f.name])) for p in protos])[which]
            other = rng.integers(1 if f.name == "category" else 0, len(t), n)
            codes[i] = np.where(rng.random(n) < KEEP, own, other)
        base = np.asarray([_minutes(p["time"]) for p in protos])[which]
        minutes = np.where(base >= 0, (base + rng.normal(0, 45, n).astype(int)) % 1440, -1)
        subtasks = np.asarray([p["num_subtasks"] for p in protos])[which] + \
            rng.integers(-1, 2, n)
        usage = rng.geometric(0.5, n) - 1
    numbers = scale_numbers(index, {"time": minutes, "num_subtasks": subtasks})
    ids = [f"case-{i:07d}" for i in rng.permutation(n)]  # id order is not row order
    index.bulk(ids, terms, codes, numbers, usage)
    return {"terms": terms, "codes": codes, "minutes": minutes, "subtasks": subtasks, "ids": ids}


def _minutes(text: str) -> int:
    m = re.match(r"(\d+):(\d+)", str(text))
    return int(m.group(1)) * 60 + int(m.group(2)) if m else -1


def full_queries(words: dict[str, list[str]], rng: np.random.Generator) -> list[dict]:
    out = []
    for _ in range(QUERIES):
        q = {name: str(rng.choice(ws)) for name, ws in words.items()}
        q["time"] = f"{int(rng.integers(24)):02d}:{int(rng.integers(60)):02d}"
        q["num_subtasks"] = int(rng.integers(1, 13))
        out.append(q)
    return out


def phrasings() -> list[str]:
    """The shipped phrasings: every case's DESCRIPTION and every `btcbr run "..."` in the README."""
    texts = [c.metadata.description for c in validate_paths([CASES_DIR])]
    texts += re.findall(r'btcbr run "([^"]+)"', README.read_text(encoding="utf-8"))
    return list(dict.fromkeys(texts))


def parse_queries(vocab) -> list[dict]:
    """What the phrasings parse to, folded to canonical words as `CaseBase.retrieve` does."""
    out = []
    for text in phrasings():
        values = query_values(parse(text))
        out.append({k: canonical_value(v, vocab) if isinstance(v, str) else v
                    for k, v in values.items() if v not in (None, "")})
    return out


# ---------------------------------------------------------------------- the tuned brute force
class Tuned:
    """Plain numpy over compact arrays: what a careful engineer writes without an index."""

    def __init__(self, index: FeatureIndex) -> None:
        codes, numbers = index.view()
        self.index, self.n = index, len(index)
        self.codes = [np.ascontiguousarray(c, dtype=np.uint8 if len(t) <= 256 else np.uint16)
                      for c, t in zip(codes, index.terms, strict=True)]
        self.numbers = [np.ascontiguousarray(c) for c in numbers]
        rank = np.empty(self.n, np.intp)
        rank[np.argsort(np.asarray(index.ids, dtype=object), kind="stable")] = np.arange(self.n)
        self.tie = np.empty(self.n, np.intp)
        self.tie[np.lexsort((rank, -index.usage[: self.n]))] = np.arange(self.n)
        self.key, self.buf = np.empty(BLOCK, np.float32), np.empty(BLOCK, np.float32)
        self.cols = {f.name: c for f in index.numerics
                     for c in [[j for j, (g, _) in enumerate(index._cols) if g is f]]}
        self.wd2 = []  # per feature, w·d² of every term (row) to every term (column)
        for i, f in enumerate(index.strings):
            d = np.stack([index.string_distances(i, w) for w in index.terms[i]])
            self.wd2.append(np.float32(f.weight) * (d * d))

    def rank(self, query: dict, k: int) -> list[tuple[str, float]]:
        index = self.index
        stated = {name for name, v in query.items() if v not in (None, "")}
        tables = []  # (codes, w·d² table) per stated string feature, schema order
        for i, f in enumerate(index.strings):
            if f.name in stated:
                word = str(query[f.name])
                j = index._term_ix[i].get(word)
                if j is None:  # a word no case uses: scored now
                    d = index.string_distances(i, word)
                    tables.append((self.codes[i], np.float32(f.weight) * (d * d)))  # as ours
                else:
                    tables.append((self.codes[i], self.wd2[i][j]))
        qrow = np.asarray(index._numeric_row(query), np.float32)
        columns = [(self.numbers[c], qrow[c]) for f in index.numerics if f.name in stated
                   for c in self.cols[f.name]]
        const = wsum = 0.0
        for f in (*index.strings, *index.numerics):
            if f.name in stated:
                wsum += f.weight
            elif f.if_missing is not None:
                const, wsum = const + f.weight * f.if_missing ** 2, wsum + f.weight
        limit, found = np.float32(np.inf), []
        for start in range(0, self.n, BLOCK):  # block by block: the temporaries stay in L2
            stop = min(self.n, start + BLOCK)
            key, buf = self.key[: stop - start], self.buf[: stop - start]
            if not tables:
                key[:] = 0
            for j, (codes, table) in enumerate(tables):
                table.take(codes[start:stop], out=buf if j else key, mode="clip")
                if j:
                    key += buf
            for column, q in columns:
                np.subtract(column[start:stop], q, out=buf)
                buf *= buf
                key += buf
            if const:
                key += np.float32(const)
            if not found and key.size > k:  # the first block's k-th key: the first bound
                limit = np.partition(key, k - 1)[k - 1]
            hit = np.flatnonzero(key <= limit)
            found.append((hit + start, key[hit]))
        rows = np.concatenate([r for r, _ in found])
        keys = np.concatenate([v for _, v in found])
        kth = np.partition(keys, k - 1)[k - 1] if keys.size > k else np.inf
        keep = keys <= kth
        rows, keys = rows[keep], keys[keep]
        below, equal = keys < kth, keys == kth
        if equal.sum() > k - below.sum():  # ties at the k-th key: the first in tie order
            need = k - int(below.sum())
            tied = np.flatnonzero(equal)
            tied = tied[np.argpartition(self.tie[rows[tied]], need - 1)[:need]]
            pick = np.concatenate((np.flatnonzero(below), tied))
            rows, keys = rows[pick], keys[pick]
        top = np.lexsort((self.tie[rows], keys))[:k]
        return [(index.ids[j], math.sqrt(float(v) / wsum)) for j, v in zip(rows[top], keys[top],
                                                                         strict=True)]


def ours(index: FeatureIndex, query: dict, k: int = K) -> list[tuple[str, float]]:
    return [(index.ids[s.row], s.distance) for s in index.rank(query, k)]


def explained(index: FeatureIndex):
    """rank, then every returned case's per-feature shares read (what `btcbr run` records)."""
    return lambda query, k: [s.contributions for s in index.rank(query, k)]


def identical(a: list, b: list, tol: float = 1e-5) -> bool:
    return [x[0] for x in a] == [y[0] for y in b] and all(
        abs(x[1] - y[1]) <= tol for x, y in zip(a, b, strict=True))


def upkeep(index: FeatureIndex, mixes: dict[str, list[dict]], rng: np.random.Generator) -> dict:
    """300 changes after the runs are built (adds, usage counts up, removes), each timed with
    the query after it; then every query's top-5 must be the tuned brute force's over the
    changed cases (a fresh build, in effect)."""
    protos, probes = prototypes(), mixes["parse"]
    times: dict[str, list[float]] = {"add": [], "set_usage": [], "remove": []}
    after, rebuilds = [], 0
    for i in range(300):
        op = ("add", "set_usage", "remove")[i % 3]
        t = time.perf_counter()
        if op == "add":
            index.add(f"retained-{i:04d}", protos[int(rng.integers(len(protos)))])
        elif op == "set_usage":
            case_id = index.ids[int(rng.integers(len(index)))]
            index.set_usage(case_id, index.usage_of(case_id) + 1)
        else:
            index.remove(index.ids[int(rng.integers(len(index)))])
        times[op].append(time.perf_counter() - t)
        built = index._built
        t = time.perf_counter()
        index.rank(probes[i % len(probes)], K)
        after.append(time.perf_counter() - t)
        rebuilds += index._built is not built
    tuned = Tuned(index)
    for mix, queries in mixes.items():
        for q in queries:
            if not identical(ours(index, q), tuned.rank(q, K)):
                raise SystemExit(f"top-{K} differ after the changes ({mix}) {q}")
    return {"n": len(index), **{f"{op}_us": round(statistics.median(t) * 1e6, 1)
                                for op, t in times.items()},
            "query_after_change_ms": round(statistics.median(after) * 1e3, 4),
            "rebuilds": rebuilds}


# ---------------------------------------------------------------------- timing
def l3_bytes() -> int:
    try:
        text = Path("/sys/devices/system/cpu/cpu0/cache/index3/size").read_text().strip()
        return int(text[:-1]) * 1024 if text.endswith("K") else int(text)
    except (OSError, ValueError):
        return 32 << 20


EVICT = np.ones(4 * l3_bytes() // 4, np.float32)


def evict() -> None:
    """Write a buffer of 4x the last-level cache: the next query's arrays come from DRAM."""
    EVICT.__iadd__(1.0)


def timed(fns: list, queries: list, cold: bool, repeats: int = 1, *args) -> list[float]:
    """Median seconds of each fn(query, *args) over the queries (cold: each call after
    `evict`); the functions alternate query by query, so load on the shared machine hits all."""
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(repeats):
        for q in queries:
            for fn, out in zip(fns, times, strict=True):
                if cold:
                    evict()
                t = time.perf_counter()
                fn(q, *args)
                out.append(time.perf_counter() - t)
    return [statistics.median(t) for t in times]


def dram_bandwidth() -> float:
    """Bytes per second of a STREAM-like copy (read + write) over 256 MiB buffers, best of 5."""
    src = np.ones(64 << 20, np.float32)
    dst = np.empty_like(src)
    best = math.inf
    for _ in range(5):
        t = time.perf_counter()
        np.copyto(dst, src)
        best = min(best, time.perf_counter() - t)
    return 2 * src.nbytes / best


def rss_now() -> int:
    return int(Path("/proc/self/statm").read_text().split()[1]) * resource.getpagesize()


def rss_peak() -> int:
    """This process's peak RSS (VmHWM: the peak of its own memory since exec; getrusage's
    ru_maxrss would start from the parent's RSS at fork, the whole benchmark's)."""
    line = next(x for x in Path("/proc/self/status").read_text().splitlines()
                if x.startswith("VmHWM:"))
    return int(line.split()[1]) * 1024


def rss_child(n: int) -> dict:
    """Build an n-case clustered index and query it; peak RSS over RSS before the data."""
    schema, vocab = load_schema(), load_vocabulary()
    words, rng = word_lists(vocab), np.random.default_rng(SEED)
    queries = parse_queries(vocab) + full_queries(words, rng)
    gc.collect()
    before = rss_now()
    index = FeatureIndex(schema, vocab)
    synthetic(n, "clustered", index, words, rng)
    gc.collect()
    for q in queries:
        index.rank(q, K)
    peak = rss_peak()
    arrays = index.string_codes.nbytes + index.numbers.nbytes + index.usage.nbytes
    return {"peak_rss_bytes_per_case": (peak - before) / n, "array_bytes_per_case": arrays / n}


# ---------------------------------------------------------------------- context
def cbrkit_retriever(index: FeatureIndex, query: dict):
    """cbrkit attribute_value retrieval with the same local distances, weighted Euclidean."""
    import cbrkit

    w = {f.name: f.weight for f in index.schema.features}
    nf = next(f for f in index.numerics if f.name == "num_subtasks")
    tables = {f.name: dict(zip(index.terms[i], index.string_distances(i, query[f.name])
                               .astype(float).tolist(), strict=True))
              for i, f in enumerate(index.strings)}

    def string_sim(table):
        return lambda x, y: 1.0 - table[x] ** 2  # local similarity 1 - d²

    def time_sim(x, y):
        return 0.75 if x < 0 else 1.0 - math.sin(math.pi * (y - x) / 1440) ** 2

    def count_sim(x, y):
        span = nf.high - nf.low
        d = (min(max(x, nf.low), nf.high) - min(max(y, nf.low), nf.high)) / span
        return 1.0 - d * d

    def euclidean(sims):  # weighted Euclidean pooling: 1 - sqrt(Σ w (1 - s))
        return 1.0 - math.sqrt(max(0.0, sum(w[k] * (1.0 - s) for k, s in sims.items())))

    attributes = {f.name: string_sim(tables[f.name]) for f in index.strings}
    attributes |= {"time": time_sim, "num_subtasks": count_sim}
    return cbrkit.retrieval.build(cbrkit.sim.attribute_value(attributes=attributes,
                                                             aggregator=euclidean), limit=K)


def cbrkit_ms(index: FeatureIndex, data: dict, queries: list[dict]) -> float:
    """Median cbrkit query time (3 full queries), its top-5 distances checked against ours."""
    import cbrkit

    casebase = {cid: {**{f.name: data["terms"][i][data["codes"][i][j]]
                         for i, f in enumerate(index.strings)},
                      "time": int(data["minutes"][j]), "num_subtasks": int(data["subtasks"][j])}
                for j, cid in enumerate(data["ids"])}
    times = []
    for query in queries[:3]:
        q = {f.name: query[f.name] for f in index.strings}
        q |= {"time": _minutes(query["time"]), "num_subtasks": query["num_subtasks"]}
        t = time.perf_counter()
        result = cbrkit.retrieval.apply(casebase, q, cbrkit_retriever(index, query))
        times.append(time.perf_counter() - t)
        got = [1.0 - cbrkit.helpers.unpack_sim(result.similarities[c])
               for c in result.ranking[:K]]
        want = [d for _, d in ours(index, query)]
        if any(abs(a - b) > 1e-4 for a, b in zip(got, want, strict=True)):
            raise SystemExit(f"cbrkit disagrees: {got} vs {want}")
    return statistics.median(times) * 1e3


def casebase_figures(vocab) -> dict:
    """`CaseBase.retrieve` end to end on the shipped case base, and the index alone."""
    texts = phrasings()
    with tempfile.TemporaryDirectory() as tmp, CaseBase.open(Path(tmp) / "cases.db") as cb:
        queries = [parse(t) for t in texts]
        probes = parse_queries(vocab)
        for q in queries:
            cb.retrieve(q, K)
        (retrieve,) = timed([cb.retrieve], queries, False, 20, K)
        index = cb._index
        (rank,) = timed([index.rank], probes, False, 20, K)
        (parsing,) = timed([parse], texts, False, 5)
        return {"cases": len(cb), "casebase_retrieve_ms": retrieve * 1e3,
                "index_rank_ms": rank * 1e3, "parse_ms": parsing * 1e3}


# ---------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="sizes up to 100k only")
    parser.add_argument("--sizes", type=int, nargs="+", help="these sizes instead")
    parser.add_argument("--rss-child", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.rss_child:
        print(json.dumps(rss_child(args.rss_child)))
        return 0
    sizes = args.sizes or [1_000, 10_000, 30_000, 100_000] + \
        ([] if args.quick else [300_000, 1_000_000])
    schema, vocab = load_schema(), load_vocabulary()
    words = word_lists(vocab)
    bandwidth = dram_bandwidth()
    figures: dict[str, object] = {"sizes": sizes, "k": K, "dram_gbps": round(bandwidth / 1e9, 2)}
    print(f"DRAM copy bandwidth {bandwidth / 1e9:.1f} GB/s; LLC {l3_bytes() >> 20} MiB", flush=True)
    mixes = {"parse": parse_queries(vocab)}
    rows, context = [], []
    for n in sizes:
        for kind in ("uniform", "clustered"):
            rng = np.random.default_rng(SEED + n)
            index = FeatureIndex(schema, vocab)
            data = synthetic(n, kind, index, words, rng)
            mixes["full"] = full_queries(words, rng)
            tuned = Tuned(index)
            if kind == "clustered" and n == max(sizes):  # the first query builds the runs
                t = time.perf_counter()
                index.rank(mixes["parse"][0], K)
                build_ms = (time.perf_counter() - t) * 1e3
            codes, numbers = index.view()
            floor = (codes.nbytes + numbers.nbytes) / bandwidth
            for mix, queries in mixes.items():
                for q in queries:  # warm-up, and the agreement every timing depends on
                    mine, theirs = ours(index, q), tuned.rank(q, K)
                    if not identical(mine, theirs):
                        raise SystemExit(f"top-{K} differ at n={n} {kind}/{mix} {q}: "
                                         f"{mine} vs {theirs}")
                row = {"n": n, "data": kind, "mix": mix}
                for temp in ("warm", "cold"):
                    cold = temp == "cold"
                    repeats = 1 if cold or n >= 1_000_000 else 3
                    fns = [index.rank, tuned.rank] + ([] if cold else [explained(index)])
                    mine, theirs, *why = timed(fns, queries, cold, repeats, K)
                    row[f"ours_{temp}_ms"], row[f"tuned_{temp}_ms"] = mine * 1e3, theirs * 1e3
                    row[f"ratio_{temp}"] = row[f"tuned_{temp}_ms"] / row[f"ours_{temp}_ms"]
                    if why:
                        row["explained_warm_ms"] = why[0] * 1e3
                row["dram_floor_ms"] = floor * 1e3
                row["dram_floor_ratio_cold"] = row["ours_cold_ms"] / row["dram_floor_ms"]
                rows.append(row)
                print(f"n={n:>9,} {kind:9} {mix:5}  ours {row['ours_warm_ms']:7.3f} ms "
                      f"(cold {row['ours_cold_ms']:7.3f})  tuned numpy {row['tuned_warm_ms']:7.3f}"
                      f" ms (cold {row['tuned_cold_ms']:7.3f})  x{row['ratio_warm']:.2f} warm, "
                      f"x{row['ratio_cold']:.2f} cold  DRAM floor {row['dram_floor_ms']:.3f} ms",
                      flush=True)
            if kind == "uniform" and n <= 10_000 and not args.quick:
                ms = cbrkit_ms(index, data, mixes["full"])
                mine = next(r for r in rows if r["n"] == n and r["data"] == kind
                            and r["mix"] == "full")["ours_warm_ms"]
                context.append({"n": n, "cbrkit_ms": ms, "cbrkit_ratio": ms / mine})
                print(f"n={n:>9,} cbrkit {ms:9.1f} ms (x{ms / mine:.0f} ours)", flush=True)
            if kind == "clustered" and n == max(sizes):
                figures["upkeep"] = {**upkeep(index, mixes, rng), "build_ms": round(build_ms, 1)}
                print(f"upkeep at n={n:,}: {figures['upkeep']}", flush=True)
            del index, data, tuned
            gc.collect()
    cb = casebase_figures(vocab)
    print(f"shipped case base ({cb['cases']} cases): CaseBase.retrieve "
          f"{cb['casebase_retrieve_ms']:.3f} ms, index.rank {cb['index_rank_ms']:.3f} ms, "
          f"parse {cb['parse_ms']:.3f} ms", flush=True)
    figures |= cb
    figures["tuned_numpy_ratio_min"] = round(min(r["ratio_warm"] for r in rows), 3)
    big = [r for r in rows if r["n"] == 1_000_000]
    figures["tuned_numpy_ratio_1m_clustered_parse"] = next(
        (round(r["ratio_warm"], 3) for r in big if r["data"] == "clustered"
         and r["mix"] == "parse"), None)
    figures["dram_floor_ratio_1m"] = (round(max(r["dram_floor_ratio_cold"] for r in big), 3)
                                      if big else None)
    figures["peak_rss_bytes_per_case_1m"] = None
    if 1_000_000 in sizes:
        out = subprocess.run([sys.executable, __file__, "--rss-child", "1000000"], check=True,
                             capture_output=True, text=True).stdout
        child = json.loads(out.strip().splitlines()[-1])
        figures["peak_rss_bytes_per_case_1m"] = round(child["peak_rss_bytes_per_case"], 1)
        figures["array_bytes_per_case_1m"] = round(child["array_bytes_per_case"], 1)
        print(f"1M clustered: peak RSS {child['peak_rss_bytes_per_case']:.0f} B/case "
              f"(index arrays {child['array_bytes_per_case']:.0f} B/case)", flush=True)
    figures["rows"] = [{k: (round(v, 4) if isinstance(v, float) else v) for k, v in r.items()}
                       for r in rows]
    figures["cbrkit"] = [{k: round(v, 2) for k, v in r.items()} for r in context]
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
