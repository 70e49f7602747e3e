"""Retrieval benchmark: btcbr's vectorised k-NN against a memory floor, plain numpy, a Python loop
and cbrkit.

Synthetic case bases of 1k, 10k, 100k and 1M cases with the real feature schema
(`cases/features.toml`: six string features drawn from `cases/synonyms.toml`'s word lists, time of
day, number of sub-tasks). For each size it prints the median single-query top-5 latency of
`FeatureIndex.rank`: all a query costs (its words' distance rows, the ranking, the explanation of
the 5); the queries' words are vocabulary terms, as `parse` gives them, so they select rows of the
term-to-term tables the index built with its vocabulary. That index-time work is reported apart:
`build_us_per_case` (`bulk`: packing plus the tables) and `add_us_per_case` (`add`, case by case as
the case base loads, the tables growing term by term). `typo_ms`: the median of the same queries
with the object misspelt (a word no case uses: scored by rapidfuzz in the query). Measured in the
same run:
- floor: one numpy pass (`.max()`, the fastest reduction) over every array the index scans: the
  packed string codes (intp) and the float32 numeric columns, i.e. the bytes a query reads when
  it cannot prune. The scan prunes by a lower bound, so most queries read the packed codes and
  only a few numeric values: `codes_floor` is the pass over the packed codes alone (a stricter
  reference, also printed);
- numpy: the plain vectorised formula (one gather per feature from its own code array, numeric
  columns, `np.argpartition`), all sizes;
- loop: a plain per-case Python loop computing the same formula (up to 100k cases);
- cbrkit 0.14: `cbrkit.retrieval` with `sim.attribute_value` over the same attributes and a
  weighted Euclidean aggregator, the same per-attribute distances (while a query is predicted
  to take under 10 s from the size before: 100k cases take 1-4 s, so 1M runs only on a quiet
  machine, and then for a single query).
Timings count only when the top-5 agree (same distances; ids equal except among exact ties).
Last line: one JSON object with every figure. `--quick`: sizes up to 100k only.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import statistics
import sys
import time

import numpy as np

from btcbr.casebase.features import load_schema
from btcbr.casebase.index import FeatureIndex, scale_numbers
from btcbr.casebase.vocabulary import load_vocabulary

SEED = 20261213
QUERIES = 15
BASELINE_QUERIES = 3
LOOP_MAX = 100_000
CBRKIT_BUDGET_S = 10.0  # cbrkit runs at the next size only if its predicted query time is below


def word_lists(vocab) -> dict[str, list[str]]:
    s = vocab.slots
    return {"category": list(s["categories"]), "object": list(s["objects"]),
            "object_state": list(s["states"]), "container": list(s["containers"]),
            "location": list(s["rooms"] + s["furniture"]), "user": list(s["people"])}


def synthetic(n: int, index: FeatureIndex, words: dict[str, list[str]],
              rng: np.random.Generator) -> dict:
    """n random cases straight into the index's arrays; raw values kept for the baselines.
    `build_s`: the time of `bulk` (packing the codes, the term-to-term tables)."""
    terms = [[""] + words[f.name] for f in index.strings]
    codes = np.stack([rng.integers(0 if f.name != "category" else 1, len(t), n, dtype=np.intp)
                      for f, t in zip(index.strings, terms, strict=True)])
    minutes = rng.integers(0, 1440, n)
    minutes[rng.random(n) < 0.1] = -1  # some cases have no time
    subtasks = rng.integers(1, 13, n)
    numbers = scale_numbers(index, {"time": minutes, "num_subtasks": subtasks})
    ids = [f"case-{i:07d}" for i in range(n)]
    t = time.perf_counter()
    index.bulk(ids, terms, codes, numbers, np.zeros(n, dtype=np.int64))
    build = time.perf_counter() - t
    return {"terms": terms, "codes": codes, "minutes": minutes, "subtasks": subtasks, "ids": ids,
            "build_s": build}


def add_time(index: FeatureIndex, data: dict, count: int) -> float:
    """Seconds per case to `add` the first `count` cases to an empty index, one by one (what
    loading a case base does: each new term extends its feature's table)."""
    fresh = FeatureIndex(index.schema, index.vocabulary)
    rows = []
    for j in range(count):
        values = {f.name: data["terms"][i][data["codes"][i][j]]
                  for i, f in enumerate(index.strings)}
        m = int(data["minutes"][j])
        values["time"] = f"{m // 60:02d}:{m % 60:02d}" if m >= 0 else ""
        values["num_subtasks"] = int(data["subtasks"][j])
        rows.append((data["ids"][j], values))
    t = time.perf_counter()
    for cid, values in rows:
        fresh.add(cid, values)
    return (time.perf_counter() - t) / count


def misspelt(query: dict, index: FeatureIndex, rng: np.random.Generator) -> dict:
    """The query with its object misspelt (one letter dropped or doubled): not a term."""
    word = query["object"]
    at = int(rng.integers(len(word)))
    typo = word[:at] + word[at + 1:] if len(word) > 4 else word[:at] + word[at] + word[at:]
    terms = set(index.terms[index.strings.index(next(f for f in index.strings
                                                     if f.name == "object"))])
    while typo in terms:
        typo += "x"
    return {**query, "object": typo}


def random_query(words: dict[str, list[str]], rng: np.random.Generator) -> dict:
    q = {name: str(rng.choice(ws)) for name, ws in words.items()}
    q["time"] = f"{int(rng.integers(24)):02d}:{int(rng.integers(60)):02d}"
    q["num_subtasks"] = int(rng.integers(1, 13))
    return q


# ---------------------------------------------------------------------- ours and the floor
def ours(index: FeatureIndex, query: dict) -> tuple[float, list[tuple[str, float]]]:
    t = time.perf_counter()
    ranked = index.rank(query, 5)
    elapsed = time.perf_counter() - t
    return elapsed, [(index.ids[s.row], s.distance) for s in ranked]


def floor(arrays: list[np.ndarray], repeats: int = 7) -> float:
    """Best time of one `.max()` pass over each array: every byte read once, nothing else."""
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        for a in arrays:
            a.max()
        best = min(best, time.perf_counter() - t)
    return best


# ---------------------------------------------------------------------- baselines
def distance_tables(index: FeatureIndex, query: dict) -> list[list[float]]:
    """Per string feature: the query word's distance to every term (shared by all methods)."""
    return [index.string_distances(i, query[f.name]).astype(float).tolist()
            for i, f in enumerate(index.strings)]


def plain_numpy(index: FeatureIndex, data: dict, query: dict) -> tuple[float, list]:
    """The formula vectorised the plain way: float64, one gather per feature, argpartition."""
    t = time.perf_counter()
    tables = distance_tables(index, query)
    total = np.zeros(len(data["ids"]))
    for (i, f), codes in zip(enumerate(index.strings), data["codes"], strict=True):
        total += f.weight * np.asarray(tables[i])[codes] ** 2
    numbers = index.view()[1]
    qrow = index._numeric_row(query)
    for c in range(numbers.shape[0]):
        total += (numbers[c].astype(np.float64) - qrow[c]) ** 2
    top = np.argpartition(total, 5)[:5]
    top = top[np.lexsort((top, total[top]))]
    elapsed = time.perf_counter() - t
    return elapsed, [(data["ids"][j], math.sqrt(total[j])) for j in top]


def python_loop(index: FeatureIndex, data: dict, query: dict) -> tuple[float, list]:
    """The formula case by case in plain Python (lists, math), same per-term distances."""
    schema = index.schema
    w = {f.name: f.weight for f in schema.features}
    nf = next(f for f in schema.features if f.name == "num_subtasks")
    t = time.perf_counter()
    tables = distance_tables(index, query)
    weights = [w[f.name] for f in index.strings]
    qh, qm = (int(x) for x in query["time"].split(":"))
    qmin = qh * 60 + qm
    qn = (query["num_subtasks"] - nf.low) / (nf.high - nf.low)
    columns = data["lists"]
    best: list[tuple[float, str]] = []
    for j, cid in enumerate(data["ids"]):
        total = 0.0
        for i in range(len(tables)):
            d = tables[i][columns[i][j]]
            total += weights[i] * d * d
        cm = data["minutes_list"][j]
        d = 0.5 if cm < 0 else abs(math.sin(math.pi * (qmin - cm) / 1440))
        total += w["time"] * d * d
        d = qn - (min(max(data["subtasks_list"][j], nf.low), nf.high) - nf.low) / (
            nf.high - nf.low)
        total += w["num_subtasks"] * d * d
        best.append((total, cid))
    best.sort()
    elapsed = time.perf_counter() - t
    return elapsed, [(cid, math.sqrt(total)) for total, cid in best[:5]]


def cbrkit_retriever(index: FeatureIndex, query: dict):
    """cbrkit attribute_value retrieval with the same local distances, weighted Euclidean."""
    import cbrkit

    schema = index.schema
    w = {f.name: f.weight for f in schema.features}
    total_w = sum(w.values())
    nf = next(f for f in schema.features if f.name == "num_subtasks")
    tables = {f.name: dict(zip(index.terms[i], index.string_distances(i, query[f.name])
                               .astype(float).tolist(), strict=True))
              for i, f in enumerate(index.strings)}

    def string_sim(name):
        table = tables[name]
        return lambda x, y: 1.0 - table[x] ** 2  # local similarity 1 - d²

    def time_sim(x, y):
        if x < 0:
            return 0.75
        d = math.sin(math.pi * (y - x) / 1440)
        return 1.0 - d * d

    def count_sim(x, y):
        span = nf.high - nf.low
        d = (min(max(x, nf.low), nf.high) - min(max(y, nf.low), nf.high)) / span
        return 1.0 - d * d

    attributes = {f.name: string_sim(f.name) for f in index.strings}
    attributes["time"] = time_sim
    attributes["num_subtasks"] = count_sim

    def euclidean(sims):  # weighted Euclidean pooling: 1 - sqrt(Σ w (1 - s) / Σ w)
        return 1.0 - math.sqrt(max(0.0, sum(w[k] * (1.0 - s) for k, s in sims.items())
                                   / total_w))

    return cbrkit.retrieval.build(cbrkit.sim.attribute_value(attributes=attributes,
                                                             aggregator=euclidean), limit=5)


def run_cbrkit(index: FeatureIndex, data: dict, query: dict) -> tuple[float, list]:
    import cbrkit

    q = {f.name: query[f.name] for f in index.strings}
    qh, qm = (int(x) for x in query["time"].split(":"))
    q["time"], q["num_subtasks"] = qh * 60 + qm, query["num_subtasks"]
    casebase = data["cbrkit"]
    t = time.perf_counter()
    retriever = cbrkit_retriever(index, query)
    result = cbrkit.retrieval.apply(casebase, q, retriever)
    elapsed = time.perf_counter() - t
    ranking = [(cid, 1.0 - cbrkit.helpers.unpack_sim(result.similarities[cid]))
               for cid in result.ranking[:5]]
    return elapsed, ranking


def agree(a: list[tuple[str, float]], b: list[tuple[str, float]], tol: float = 1e-4) -> bool:
    """Same top-5: equal distances rank by rank; ids equal except within exact-tie groups."""
    if len(a) != len(b):
        return False
    if any(abs(x[1] - y[1]) > tol for x, y in zip(a, b, strict=True)):
        return False
    last = a[-1][1]
    strict_a = {cid for cid, d in a if d < last - tol}
    strict_b = {cid for cid, d in b if d < last - tol}
    return strict_a == strict_b


# ---------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="sizes up to 100k only")
    args = parser.parse_args(argv)
    sizes = [1_000, 10_000, 100_000] + ([] if args.quick else [1_000_000])
    schema, vocab = load_schema(), load_vocabulary()
    words = word_lists(vocab)
    figures: dict[str, object] = {"sizes": sizes, "queries": QUERIES}
    rows = []
    cbrkit_ok = True
    speedups = []
    for n in sizes:
        rng = np.random.default_rng(SEED + n)
        index = FeatureIndex(schema, vocab)
        data = synthetic(n, index, words, rng)
        queries = [random_query(words, rng) for _ in range(QUERIES)]
        ours(index, queries[0])  # warm-up
        latencies, results = [], []
        for q in queries:
            elapsed, top = ours(index, q)
            latencies.append(elapsed)
            results.append(top)
        median = statistics.median(latencies)
        typos = [misspelt(q, index, rng) for q in queries]
        typo_latencies, typo_results = [], []
        for q in typos:
            elapsed, top = ours(index, q)
            typo_latencies.append(elapsed)
            typo_results.append(top)
        packed, numbers = index.view()
        fl, codes_fl = floor([packed, numbers]), floor([packed])
        row = {"n": n, "ours_ms": median * 1e3, "floor_ms": fl * 1e3, "floor_ratio": median / fl,
               "codes_floor_ms": codes_fl * 1e3, "codes_floor_ratio": median / codes_fl,
               "typo_ms": statistics.median(typo_latencies) * 1e3,
               "build_us_per_case": data["build_s"] / n * 1e6}
        if n == sizes[0]:
            figures["add_us_per_case"] = round(add_time(index, data, n) * 1e6, 2)
        times = []
        for q, top in zip(queries[:BASELINE_QUERIES], results, strict=False):
            elapsed, theirs = plain_numpy(index, data, q)
            if not agree(top, theirs):
                raise SystemExit(f"plain numpy disagrees at n={n}: {top} vs {theirs}")
            times.append(elapsed)
        for q, top in zip(typos[:BASELINE_QUERIES], typo_results, strict=False):
            _, theirs = plain_numpy(index, data, q)
            if not agree(top, theirs):
                raise SystemExit(f"plain numpy disagrees (typo) at n={n}: {top} vs {theirs}")
        row["numpy_ms"] = statistics.median(times) * 1e3
        row["numpy_speedup"] = row["numpy_ms"] / row["ours_ms"]
        if n <= LOOP_MAX:
            data["lists"] = [c.tolist() for c in data["codes"]]
            data["minutes_list"], data["subtasks_list"] = (data["minutes"].tolist(),
                                                           data["subtasks"].tolist())
            times = []
            for q, top in zip(queries[:BASELINE_QUERIES], results, strict=False):
                elapsed, theirs = python_loop(index, data, q)
                if not agree(top, theirs):
                    raise SystemExit(f"loop disagrees at n={n}: {top} vs {theirs}")
                times.append(elapsed)
            row["loop_ms"] = statistics.median(times) * 1e3
            row["loop_speedup"] = row["loop_ms"] / row["ours_ms"]
            del data["lists"], data["minutes_list"], data["subtasks_list"]
        if cbrkit_ok:
            gc.collect()
            data["cbrkit"] = {cid: {**{f.name: data["terms"][i][data["codes"][i][j]]
                                       for i, f in enumerate(index.strings)},
                                    "time": int(data["minutes"][j]),
                                    "num_subtasks": int(data["subtasks"][j])}
                              for j, cid in enumerate(data["ids"])}
            times = []
            for q, top in zip(queries[:BASELINE_QUERIES], results, strict=False):
                elapsed, theirs = run_cbrkit(index, data, q)
                if not agree(top, theirs):
                    raise SystemExit(f"cbrkit disagrees at n={n}: {top} vs {theirs}")
                times.append(elapsed)
                if elapsed > CBRKIT_BUDGET_S:
                    break
            row["cbrkit_ms"] = statistics.median(times) * 1e3
            row["cbrkit_speedup"] = row["cbrkit_ms"] / row["ours_ms"]
            speedups.append(row["cbrkit_speedup"])
            cbrkit_ok = statistics.median(times) * 10 < CBRKIT_BUDGET_S
            del data["cbrkit"]
        rows.append(row)
        line = (f"n={n:>9,}  ours {row['ours_ms']:8.3f} ms  floor {row['floor_ms']:7.3f} ms "
                f"(x{row['floor_ratio']:.2f}; codes {row['codes_floor_ms']:.3f} ms, "
                f"x{row['codes_floor_ratio']:.2f})  numpy {row['numpy_ms']:8.2f} ms "
                f"(x{row['numpy_speedup']:.1f})  typo {row['typo_ms']:.3f} ms  "
                f"build {row['build_us_per_case']:.3f} us/case")
        if "loop_ms" in row:
            line += f"  loop {row['loop_ms']:10.1f} ms (ours {row['loop_speedup']:.0f}x faster)"
        if "cbrkit_ms" in row:
            line += (f"  cbrkit {row['cbrkit_ms']:10.1f} ms "
                     f"(ours {row['cbrkit_speedup']:.0f}x faster)")
        print(line, flush=True)
        del index, data
        gc.collect()
    figures["rows"] = [{k: (round(v, 4) if isinstance(v, float) else v) for k, v in r.items()}
                       for r in rows]
    big = next((r for r in rows if r["n"] == 1_000_000), None)
    figures["floor_ratio_1m"] = round(big["floor_ratio"], 3) if big else None
    figures["codes_floor_ratio_1m"] = round(big["codes_floor_ratio"], 3) if big else None
    figures["cbrkit_speedup_min"] = round(min(speedups), 1) if speedups else None
    figures["cbrkit_max_n"] = max((r["n"] for r in rows if "cbrkit_ms" in r), default=None)
    figures["agreement"] = ("top-5 equal (distances and ids up to exact ties) for every baseline;"
                            " typo queries checked against plain numpy")
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
