"""The in-memory retrieval index: every case's features as numpy arrays, k-NN without a case loop.

Layout (one row per feature, one column per case, so each feature is one contiguous array):
- `codes[f]` (intp, so numpy gathers with it without converting): the case's word for string
  feature f, as an index into `terms[f]` (index 0 is "", no value). Per query, the distance
  from the query's word to every *term* is computed once (a few dozen rapidfuzz calls), then
  gathered by code: `dvec[codes[f]]`.
- `numbers` (float32): numeric features pre-scaled so that a squared difference is already
  `w · d²`: time of day as (cos, sin) · √w / 2 (chord / 2 = sin(Δangle / 2)), counts as
  clip((v - min) / (max - min)) · √w.
Per query the squared distance of every case is `Σ_f table_f[codes[f]] + Σ_c (numbers[c] - q_c)²`
plus the constant part of features the query does not state (features.toml `if_missing`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from rapidfuzz import fuzz, process

from btcbr.casebase.features import Feature, Schema, minutes
from btcbr.casebase.vocabulary import Vocabulary

Probe = Mapping[str, "str | int | None"]  # feature name -> stated value, None = not stated


@dataclass(frozen=True)
class Scored:
    """One ranked row: where it is, its distance and each feature's share of it."""

    row: int
    distance: float
    contributions: dict[str, float]


class FeatureIndex:
    """The case base's features as arrays. Append/remove keep it in step with the store."""

    def __init__(self, schema: Schema, vocabulary: Vocabulary) -> None:
        self.schema, self.vocabulary = schema, vocabulary
        self.strings = schema.of_kind("string")
        self._string_pos = {f.name: i for i, f in enumerate(self.strings)}
        self.numerics = tuple(f for f in schema.features if f.kind in ("time", "number"))
        self.terms: list[list[str]] = [[""] for _ in self.strings]
        self._term_ix: list[dict[str, int]] = [{"": 0} for _ in self.strings]
        self._dvec_cache: list[dict[str, np.ndarray]] = [{} for _ in self.strings]
        self._groups: list[list[int]] = [[0] for _ in self.strings]  # per term: related-group bits
        self._cols = [(f, c) for f in self.numerics for c in range(2 if f.kind == "time" else 1)]
        self.ids: list[str] = []
        self._row_of: dict[str, int] = {}
        self._cap = 0
        self.codes = np.zeros((len(self.strings), 0), dtype=np.intp)
        self.numbers = np.zeros((len(self._cols), 0), dtype=np.float32)
        self.usage = np.zeros(0, dtype=np.int64)
        self._rank: np.ndarray | None = None  # id order, for deterministic ties
        self._scratch = (np.zeros(0, np.float32), np.zeros(0, np.float32))  # reused per query

    # ---------------------------------------------------------------- building
    def __len__(self) -> int:
        return len(self.ids)

    def __contains__(self, case_id: str) -> bool:
        return case_id in self._row_of

    def add(self, case_id: str, values: Mapping[str, str | int], usage: int = 0) -> None:
        """Append one case (amortised O(1): the arrays grow by doubling)."""
        if case_id in self._row_of:
            raise KeyError(f"{case_id} is already indexed")
        n = len(self.ids)
        if n == self._cap:
            self._grow(max(16, 2 * self._cap))
        for i, f in enumerate(self.strings):
            self.codes[i, n] = self._code(i, str(values.get(f.name, "") or ""))
        self.numbers[:, n] = self._numeric_row(values, case=True)
        self.usage[n] = usage
        self.ids.append(case_id)
        self._row_of[case_id] = n
        self._rank = None

    def remove(self, case_id: str) -> None:
        """Drop one case (the last row moves into its place)."""
        row = self._row_of.pop(case_id)
        last = len(self.ids) - 1
        if row != last:
            moved = self.ids[last]
            self.codes[:, row] = self.codes[:, last]
            self.numbers[:, row] = self.numbers[:, last]
            self.usage[row] = self.usage[last]
            self.ids[row] = moved
            self._row_of[moved] = row
        self.ids.pop()
        self._rank = None

    def set_usage(self, case_id: str, usage: int) -> None:
        self.usage[self._row_of[case_id]] = usage

    def bulk(self, ids: Sequence[str], terms: Sequence[Sequence[str]], codes: np.ndarray,
             numbers: np.ndarray, usage: np.ndarray) -> None:
        """Replace the whole index from ready arrays (benchmarks, fast loads).

        `terms[i]` is string feature i's vocabulary with "" first; `codes` (features × cases)
        indexes it; `numbers` is already scaled (see `scale_numbers`).
        """
        self.terms = [list(t) for t in terms]
        assert all(t[0] == "" for t in self.terms)
        self._term_ix = [{w: j for j, w in enumerate(t)} for t in self.terms]
        self._groups = [[self._group_bits(w) for w in t] for t in self.terms]
        self._dvec_cache = [{} for _ in self.strings]
        self.ids = list(ids)
        self._row_of = {cid: i for i, cid in enumerate(self.ids)}
        self.codes = np.ascontiguousarray(codes, dtype=np.intp)
        self.numbers = np.ascontiguousarray(numbers, dtype=np.float32)
        self.usage = np.asarray(usage, dtype=np.int64).copy()
        self._cap = len(self.ids)
        self._rank = None

    def _grow(self, cap: int) -> None:
        n = len(self.ids)
        codes = np.zeros((len(self.strings), cap), dtype=np.intp)
        numbers = np.zeros((len(self._cols), cap), dtype=np.float32)
        usage = np.zeros(cap, dtype=np.int64)
        codes[:, :n], numbers[:, :n], usage[:n] = (self.codes[:, :n], self.numbers[:, :n],
                                                   self.usage[:n])
        self.codes, self.numbers, self.usage, self._cap = codes, numbers, usage, cap

    def _code(self, i: int, word: str) -> int:
        ix = self._term_ix[i]
        if word not in ix:
            ix[word] = len(self.terms[i])
            self.terms[i].append(word)
            self._groups[i].append(self._group_bits(word))
            self._dvec_cache[i].clear()  # cached distance vectors are one term short now
        return ix[word]

    def _numeric_row(self, values: Mapping[str, object], *, case: bool) -> np.ndarray:
        """Scaled numeric columns of one case (or query); a query's unstated columns are 0."""
        out = np.zeros(len(self._cols), dtype=np.float64)
        col = 0
        for f in self.numerics:
            value = values.get(f.name)
            if f.kind == "time":
                mins = minutes(str(value)) if value not in (None, "") else None
                if mins is not None:  # no time: the circle's centre (d = 0.5 to any time)
                    angle = 2 * math.pi * mins / 1440
                    half = math.sqrt(f.weight) / 2
                    out[col], out[col + 1] = half * math.cos(angle), half * math.sin(angle)
                col += 2
            else:
                if value not in (None, ""):
                    out[col] = _unit(float(value), f) * math.sqrt(f.weight)
                col += 1
        return out

    # ---------------------------------------------------------------- querying
    def view(self) -> tuple[np.ndarray, np.ndarray]:
        """The live (codes, numbers) arrays, without spare capacity."""
        n = len(self.ids)
        return self.codes[:, :n], self.numbers[:, :n]

    def _group_bits(self, word: str) -> int:
        """Bit g set when synonyms.toml [related] group g holds `word`."""
        return sum(1 << g for g, group in enumerate(self.vocabulary.related) if word in group)

    def string_distances(self, i: int, word: str) -> np.ndarray:
        """Distance of `word` to every term of string feature i (features.toml [similarity])."""
        cache = self._dvec_cache[i]
        if word in cache:
            return cache[word]
        terms = self.terms[i]
        score = process.cdist([word], terms, scorer=fuzz.WRatio, dtype=np.float32)[0]
        d = 1.0 - self.schema.fuzzy * score / 100.0
        bits = self._group_bits(word)
        if bits:
            wide = len(self.vocabulary.related) > 62  # beyond int64 bits: Python ints
            related = (np.asarray(self._groups[i], dtype=object if wide else np.int64)
                       & bits) != 0
            d = np.where(related, np.minimum(d, self.schema.related), d)
        same = self._term_ix[i].get(word)
        if same is not None:
            d[same] = 0.0
        d[0] = 1.0 if word else 0.0  # a case without a value is far from any stated value
        d = d.astype(np.float32)
        cache[word] = d
        return d

    def squared(self, probe: Probe) -> tuple[np.ndarray, float]:
        """(Σ w_i d_i² over stated features for every case, Σ w_i of the formula's denominator).

        Unstated features with a fixed `if_missing` distance add their constant `w · d²` here.
        The array is a reused buffer: valid until the next call.
        """
        codes, numbers = self.view()
        n = codes.shape[1]
        if self._scratch[0].shape[0] != n:  # reused buffers: no page faults per query
            self._scratch = (np.empty(n, np.float32), np.empty(n, np.float32))
        total, buf = self._scratch
        total.fill(0.0)
        const, wsum = 0.0, 0.0
        for i, f in enumerate(self.strings):
            word = probe.get(f.name)
            if word in (None, ""):
                if f.if_missing is not None:
                    const += f.weight * f.if_missing ** 2
                    wsum += f.weight
                continue
            table = (f.weight * self.string_distances(i, str(word)) ** 2).astype(np.float32)
            table.take(codes[i], out=buf, mode="wrap")  # codes are always in range
            np.add(total, buf, out=total)
            wsum += f.weight
        qrow = self._numeric_row(probe, case=False)
        col = 0
        for f in self.numerics:
            width = 2 if f.kind == "time" else 1
            if probe.get(f.name) in (None, ""):
                if f.if_missing is not None:
                    const += f.weight * f.if_missing ** 2
                    wsum += f.weight
            else:
                for c in range(col, col + width):
                    np.subtract(numbers[c], np.float32(qrow[c]), out=buf)
                    np.multiply(buf, buf, out=buf)
                    np.add(total, buf, out=total)
                wsum += f.weight
            col += width
        if const:
            total += np.float32(const)
        return total, wsum

    def rank(self, probe: Probe, k: int) -> list[Scored]:
        """The k nearest cases, best first; ties by higher usage, then smaller id."""
        if not self.ids or k <= 0:
            return []
        total, wsum = self.squared(probe)
        rows = self._top(total, k)
        return [self.explain(probe, int(r)) for r in rows]

    def within(self, probe: Probe, distance: float) -> list[Scored]:
        """Every case at most `distance` away, nearest first (retain's novelty check)."""
        if not self.ids:
            return []
        total, wsum = self.squared(probe)
        if wsum <= 0:
            return []
        limit = np.float32(distance * distance * wsum * (1 + 1e-5) + 1e-7)
        rows = np.flatnonzero(total <= limit)
        rows = rows[self._order(total, rows)]
        return [self.explain(probe, int(r)) for r in rows]

    def _top(self, total: np.ndarray, k: int) -> np.ndarray:
        n = total.shape[0]
        if k >= n:
            rows = np.arange(n)
        else:
            kth = np.partition(total, k - 1)[k - 1]
            rows = np.flatnonzero(total <= kth)  # every tie of the k-th, ordered below
        return rows[self._order(total, rows)][:k]

    def _order(self, total: np.ndarray, rows: np.ndarray) -> np.ndarray:
        if self._rank is None or len(self._rank) != len(self.ids):
            order = np.argsort(np.asarray(self.ids, dtype=object), kind="stable")
            self._rank = np.empty(len(self.ids), dtype=np.int64)
            self._rank[order] = np.arange(len(self.ids))
        usage = self.usage[: len(self.ids)]
        return np.lexsort((self._rank[rows], -usage[rows], total[rows]))

    def explain(self, probe: Probe, row: int) -> Scored:
        """One case's distance and per-feature terms, in float64; the terms sum to the distance."""
        codes, numbers = self.view()
        qrow = self._numeric_row(probe, case=False)
        terms: dict[str, float] = {}
        col = 0
        for f in self.schema.features:
            value = probe.get(f.name)
            stated = value not in (None, "")
            if f.kind == "string":
                i = self._string_pos[f.name]
                if stated:
                    d = float(self.string_distances(i, str(value))[codes[i, row]])
                    terms[f.name] = f.weight * d * d
                elif f.if_missing is not None:
                    terms[f.name] = f.weight * f.if_missing ** 2
                continue
            width = 2 if f.kind == "time" else 1
            if stated:
                terms[f.name] = float(sum((float(numbers[c, row]) - qrow[c]) ** 2
                                          for c in range(col, col + width)))
            elif f.if_missing is not None:
                terms[f.name] = f.weight * f.if_missing ** 2
            col += width
        wsum = sum(f.weight for f in self.schema.features
                   if probe.get(f.name) not in (None, "") or f.if_missing is not None)
        if wsum <= 0:  # nothing stated and nothing fixed: nothing to be near
            return Scored(row, 1.0, {})
        terms = {name: (t if t > 1e-9 else 0.0) for name, t in terms.items()}  # float32 noise
        squared = sum(terms.values()) / wsum
        distance = math.sqrt(max(squared, 0.0))
        shares = {name: (t / wsum / distance if distance > 0 else 0.0)
                  for name, t in terms.items()}
        return Scored(row, distance, shares)


def _unit(value: float, f: Feature) -> float:
    span = f.high - f.low
    return min(max((value - f.low) / span, 0.0), 1.0) if span > 0 else 0.0


def scale_numbers(index: FeatureIndex, columns: Mapping[str, np.ndarray]) -> np.ndarray:
    """Scaled numeric matrix for `bulk` from raw columns: time in minutes (-1 = none), counts."""
    n = len(next(iter(columns.values())))
    out = np.zeros((len(index._cols), n), dtype=np.float32)
    col = 0
    for f in index.numerics:
        raw = np.asarray(columns[f.name], dtype=np.float64)
        if f.kind == "time":
            has = raw >= 0
            angle = 2 * np.pi * raw / 1440
            half = math.sqrt(f.weight) / 2
            out[col] = np.where(has, half * np.cos(angle), 0.0)
            out[col + 1] = np.where(has, half * np.sin(angle), 0.0)
            col += 2
        else:
            span = f.high - f.low
            out[col] = np.clip((raw - f.low) / span, 0, 1) * math.sqrt(f.weight)
            col += 1
    return out
