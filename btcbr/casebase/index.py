"""The in-memory retrieval index: every case's features as numpy arrays, k-NN without a case loop.

Layout (one row per array, one column per case, so each row is one contiguous scan):
- `string_codes` (uint8, uint16 once a feature has more than 256 slots): string feature i's
  word as an index ("code") into `terms[i]` (index 0 is "", no value).
- `numbers` (float32): numeric features pre-scaled so that a squared difference is already
  `w · d²`: time of day as (cos, sin) · √w / 2 (chord / 2 = sin(Δangle / 2)), counts as
  clip((v - min) / (max - min)) · √w.
- `_dist[i]` (float32, 2**bits[i] square): string feature i's term-to-term distances, the
  similarity table of a known vocabulary (features.toml [similarity]: WRatio, related groups).
  Computed when a term enters the vocabulary (its row and its column: 2·terms WRatio pairs),
  so a query pays no fuzzy matching for a word that is a term, which `parse` makes the usual
  case. A word no case uses is scored against the feature's terms by that query (rapidfuzz),
  as is every word of a feature with more than `TABLE_TERMS` terms (no table: its square).

A query selects its words' rows (or scores the unknown ones), giving `w · d²` per term. Then:
- key: `Σ_f (w d²)[code_f] + Σ_c (numbers[c] - q_c)² + fixed terms` in float32, summed feature
  by feature in schema order, the same on every path. It orders the cases; equal keys are ties
  (more used first, then the smaller id).
- a base so small that numpy's cost per call would be most of the scan (`PLAIN`: cases ×
  the key's passes): the same key in plain Python lists, each float32 operation rounded to
  float32 as numpy rounds it, so keys, order and distances are the scan's.
- up to `SMALL` cases (measured crossover): a scan, the key of every case block by block, a
  limit from the first cases' k-th key, over an intp copy of the codes (numpy's take converts
  narrower indices on every call). From `PRUNE` cases the scan keys the grouping features
  first (one lookup of their pair code) and adds the other terms only to the cases that
  partial key (a lower bound) keeps within the limit. The scan is also the fallback when the
  runs below would key more than `SCAN_SHARE` of the cases' worth (a query that states no
  grouping feature, on cases that are all different).
- larger: the cases sorted by their string codes, then tie order. A run is the cases of one
  distinct code tuple (a cluster of copies of one prototype: how case bases grow by retain);
  a group is the runs of one (category, object) pair, the two heaviest features, what every
  command states. A group's key over those two features is a lower bound of its cases' keys
  (every other term is >= 0 and float32 rounding is monotone); groups are read best bound
  first and the k-th key of the first ones bounds which others can hold a top-k case. A query
  that states only strings keys a group's runs, not its cases (its cases share their run's
  key), and takes from the runs tied at the k-th key the first cases in tie order; one that
  states a number keys the cases of the runs whose string key is within the bound.
- changes after the runs are built (retain, remove, usage) keep them, not rebuild them: a
  changed or removed case leaves its run, new and changed cases form a tail that every query
  keys apart and merges; the runs are rebuilt once the tail and freed slots pass a share.
- distance: √(key / Σ w). Explanation: for the k returned only, in float64, worked out when
  first read (`Scored.contributions`); the shares sum to the distance.
"""

from __future__ import annotations

import bisect
import math
from array import array
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
from rapidfuzz import fuzz, process

from btcbr.casebase.features import Feature, Schema, minutes
from btcbr.casebase.vocabulary import Vocabulary

Probe = Mapping[str, "str | int | None"]  # feature name -> stated value, None = not stated
Index = slice | np.ndarray  # positions: a slice when consecutive (numpy views, no copies)

PLAIN = 90  # a query keys the cases in plain Python while cases × passes over them is at most
# this (a pass per stated string feature and for the constant, six per numeric column): numpy's
# cost per call, not the cases, is most of such a scan (callgrind, the shipped 15 cases and
# "bring a coke": 107k instructions a query against the scan's 151k; 48 cases: 218k against 162k)
SMALL = 32768  # up to this many cases a scan is cheaper than the runs (bench/retrieval.py)
SCAN_SHARE = 0.25  # runs (or cases) to key past this share of the cases: scan them all
BLOCK = 1 << 15  # a scan's cases per block: its float32 temporaries stay in the L2 cache
PRUNE = 16384  # from this many cases a scan prunes by the grouping features' partial key
PAIR_BITS = 12  # the grouping features' pair table: at most this many bits (16 KiB)
SAMPLE = 16  # a scan's limit: the k-th key of the first 1/SAMPLE of its cases
TINY = 1e-9  # a feature term below this is float32 noise: reported as 0
TABLE_TERMS = 1023  # up to this many terms (1024 slots with "") a feature keeps a 4 MiB table
GROUPED = 2  # the first this many string features (schema order) group the cases
TAIL = 64  # the runs are rebuilt once their tail and freed slots pass this many cases
TAIL_SHARE = 16  # ... or this share of the cases, whichever is more
_STRING, _NUMBER, _FIXED = range(3)  # the kinds of an explanation's terms
_NONE = np.zeros(0)


class Scored:
    """One ranked row: where it is and its distance, √(key / Σ w) from the float32 key that
    ranked it. Each feature's float64 term and share are worked out when first read, for all
    the rows of one answer at once (`_Why`): ranking needs none of them."""

    __slots__ = ("row", "distance", "_why", "_at")

    def __init__(self, row: int, distance: float, why: _Why | None = None, at: int = 0) -> None:
        self.row, self.distance, self._why, self._at = row, distance, why, at

    def __repr__(self) -> str:
        return f"Scored(row={self.row}, distance={self.distance})"

    @property
    def terms(self) -> tuple[float, ...]:
        """Each explained feature's w·d², float64, schema order (Σ = Σ w · distance²)."""
        return self._why.terms()[self._at] if self._why else ()

    @property
    def contributions(self) -> dict[str, float]:
        """Each feature's share of the distance (term / Σ terms · distance): they sum to it."""
        if self._why is None:
            return {}
        terms = self.terms
        total = sum(terms)
        scale = total / self.distance if self.distance and total else 1.0
        return {name: t / scale for name, t in zip(self._why.names, terms, strict=True)}


@dataclass(frozen=True)
class _Stated:
    """What follows from which features a query states (a few per schema, so kept per index)."""

    strings: tuple[int, ...]  # the stated string features (schema order: the key's order)
    string_names: tuple[tuple[int, str], ...]  # the same with their names
    grouped: tuple[int, ...]  # those among the grouping features: the group bound's terms
    cols: tuple[int, ...]  # the stated numeric columns
    fixed: dict[str, float]  # unstated features with a fixed `if_missing`: their w·d²
    const: float  # Σ of the fixed terms (strings first, then numerics)
    wsum: float  # the formula's Σ w_i (schema order, as the explanation sums it)
    scan_wsum: float  # the same Σ, strings first (the float32 ranking key's order)
    names: tuple[str, ...]  # the explanation's terms, schema order
    steps: tuple[tuple[int, Any], ...]  # per term: how `_Why` computes it


@dataclass
class _Plan:
    """One query compiled once: everything its key and its explanations need but the cases."""

    stated: _Stated
    terms: dict[int, list[float]]  # stated string feature -> w·d² by code, float64
    key: dict[int, np.ndarray]  # the same -> float32 w·d² by code: the key's string terms
    key_list: dict[int, list[float]]  # the same float32 values as a list (the plain key)
    q: list[float]  # the stated query columns (scaled), for the explanation
    q32: np.ndarray  # the same in float32, for the key


@dataclass(frozen=True)
class _Lists:
    """The index as Python lists, for `PLAIN` cases or fewer (made by the first query after
    a change): each string feature's codes, each numeric column's float32 values, each
    case's place in tie order (used more first, then the smaller id) and its usage."""

    codes: list[list[int]]
    numbers: list[list[float]]
    tie: list[int]
    usage: list[int]


@dataclass(frozen=True)
class _Runs:
    """The cases sorted by their string codes (schema order), then tie order: a run is the
    cases of one distinct code tuple, a group the runs of one (category, object) pair.

    Kept up to date in place, not rebuilt, as cases change (`_retire`): a case that goes or
    changes leaves its run (the run's later cases move up one place, the slot freed at the
    run's end belongs to no run; `count` and `group_cases` count the cases left); new and
    changed cases are the tail (`FeatureIndex._tail`), keyed apart and merged per query."""

    order: np.ndarray  # rows in run order
    start: np.ndarray  # each run's first position in `order`
    count: np.ndarray  # its number of cases
    codes: np.ndarray  # its string codes (features × runs)
    group_first: np.ndarray  # each group's first run
    group_runs: np.ndarray  # its number of runs
    group_cases: np.ndarray  # its number of cases
    group_codes: np.ndarray  # its grouping features' codes (GROUPED × groups)
    tie: np.ndarray  # each position's place in tie order
    numbers: np.ndarray  # the numeric columns in run order


class FeatureIndex:
    """The case base's features as arrays. Append/remove keep it in step with the store."""

    def __init__(self, schema: Schema, vocabulary: Vocabulary) -> None:
        self.schema, self.vocabulary = schema, vocabulary
        self.strings = schema.of_kind("string")
        self._string_pos = {f.name: i for i, f in enumerate(self.strings)}
        self.numerics = tuple(f for f in schema.features if f.kind in ("time", "number"))
        self.terms: list[list[str]] = [[""] for _ in self.strings]
        self._term_ix: list[dict[str, int]] = [{"": 0} for _ in self.strings]
        self._bits_of: dict[str, int] = {}  # word -> its related-group bits
        for g, group in enumerate(vocabulary.related):
            for word in group:
                self._bits_of[word] = self._bits_of.get(word, 0) | 1 << g
        self._wide = len(vocabulary.related) > 62  # group bits beyond int64: Python ints
        self._cols = [(f, c) for f in self.numerics for c in range(2 if f.kind == "time" else 1)]
        self._col_of: dict[str, tuple[int, ...]] = {}
        for c, (f, _) in enumerate(self._cols):
            self._col_of[f.name] = (*self._col_of.get(f.name, ()), c)
        self.ids: list[str] = []
        self._row_of: dict[str, int] = {}
        self._cap = 0
        self._layout([1] * len(self.strings))
        # per string feature: term-to-term distances (None: more than TABLE_TERMS terms)
        self._dist: list[np.ndarray | None] = [self._table(i) for i in range(len(self.strings))]
        self.string_codes = np.zeros((len(self.strings), 0), dtype=np.uint8)
        self.numbers = np.zeros((len(self._cols), 0), dtype=np.float32)
        self.usage = np.zeros(0, dtype=np.int64)
        self._built: _Runs | None = None  # the runs (built by the first query)
        self._where = np.zeros(0, np.intp)  # each row's position in the runs, -1: in the tail
        self._tail: list[int] = []  # the rows added or changed since, in tie order
        self._tail_array: np.ndarray | None = None  # the same as an array (`_tail_rows`)
        self._tail_rank = np.zeros(0, np.intp)  # each tail row's place in the tail
        self._freed = 0  # slots freed in the runs since they were built
        self._pairs: np.ndarray | None = None  # the grouping features' codes as one (`_pair`)
        self._scan_array: np.ndarray | None = None  # `_scan_codes`
        self._lists: _Lists | None = None  # `_plain`
        self._scratch = np.zeros(0, np.float32)  # a scan's key buffer, reused

    # ---------------------------------------------------------------- building
    def __len__(self) -> int:
        return len(self.ids)

    def __contains__(self, case_id: object) -> bool:
        return case_id in self._row_of

    def add(self, case_id: str, values: Mapping[str, str | int], usage: int = 0) -> None:
        """Append one case (amortised O(1): the arrays grow by doubling)."""
        if case_id in self._row_of:
            raise KeyError(f"{case_id} is already indexed")
        n = len(self.ids)
        if n == self._cap:
            self._grow(max(16, 2 * self._cap))
        codes = [self._code(i, str(values.get(f.name, "") or ""))
                 for i, f in enumerate(self.strings)]
        self.string_codes[:, n] = codes
        self.numbers[:, n] = self._numeric_row(values)
        self.usage[n] = usage
        self.ids.append(case_id)
        self._row_of[case_id] = n
        self._pairs = self._scan_array = self._lists = None
        self._enter(n)

    def remove(self, case_id: str) -> None:
        """Drop one case (the last row moves into its place)."""
        row = self._row_of.pop(case_id)
        self._retire(row)
        last = len(self.ids) - 1
        if row != last:
            moved = self.ids[last]
            self.string_codes[:, row] = self.string_codes[:, last]
            self.numbers[:, row] = self.numbers[:, last]
            self.usage[row] = self.usage[last]
            self.ids[row] = moved
            self._row_of[moved] = row
            if self._built is not None:  # the moved case keeps its place, under its new row
                at = self._where[row] = self._where[last]
                if at >= 0:
                    self._built.order[at] = row
                else:
                    self._tail[self._tail.index(last)] = row
                    self._tail_array = None
        self.ids.pop()
        self._pairs = self._scan_array = self._lists = None

    def usage_of(self, case_id: str) -> int:
        """The case's usage count (from the lists, when `_plain` has made them: an element of
        a list costs less than one of an array)."""
        row, lists = self._row_of[case_id], self._lists
        return lists.usage[row] if lists is not None else int(self.usage[row])

    def set_usage(self, case_id: str, usage: int) -> None:
        row = self._row_of[case_id]
        self._retire(row)  # its place in tie order changes
        self.usage[row] = usage
        self._lists = None
        self._enter(row)

    def bulk(self, ids: Sequence[str], terms: Sequence[Sequence[str]], codes: np.ndarray,
             numbers: np.ndarray, usage: np.ndarray) -> None:
        """Replace the whole index from ready arrays (stored feature columns, benchmarks).

        `terms[i]` is string feature i's vocabulary with "" first; `codes` (features × cases,
        any integer dtype) indexes it; `numbers` is already scaled (see `scale_numbers`);
        `usage` is per case. The arrays are copied; the groups are built by the first query.
        """
        self.terms = [list(t) for t in terms]
        assert all(t[0] == "" for t in self.terms)
        self._term_ix = [{w: j for j, w in enumerate(t)} for t in self.terms]
        self.ids = list(ids)
        self._row_of = {cid: i for i, cid in enumerate(self.ids)}
        self._layout([_bits_for(len(t)) for t in self.terms])
        self._dist = [self._table(i) for i in range(len(self.strings))]
        self.string_codes = np.asarray(codes).astype(_code_dtype(self.bits))
        self.numbers = np.ascontiguousarray(numbers, dtype=np.float32)
        self.usage = np.asarray(usage, dtype=np.int64).copy()
        self._cap = len(self.ids)
        self._built = self._pairs = self._scan_array = self._lists = None

    def _grow(self, cap: int) -> None:
        n = len(self.ids)
        codes = np.zeros((len(self.strings), cap), dtype=self.string_codes.dtype)
        numbers = np.zeros((len(self._cols), cap), dtype=np.float32)
        usage = np.zeros(cap, dtype=np.int64)
        where = np.full(cap, -1, np.intp)
        codes[:, :n], numbers[:, :n], usage[:n] = (self.string_codes[:, :n], self.numbers[:, :n],
                                                   self.usage[:n])
        where[: min(n, self._where.size)] = self._where[:n]
        self.string_codes, self.numbers, self.usage, self._cap = codes, numbers, usage, cap
        self._where = where

    def _code(self, i: int, word: str) -> int:
        ix = self._term_ix[i]
        if word not in ix:
            ix[word] = len(self.terms[i])
            self.terms[i].append(word)
            if len(self.terms[i]) > 1 << self.bits[i]:  # one more bit: twice the table's slots
                self._layout([*self.bits[:i], self.bits[i] + 1, *self.bits[i + 1:]])
                wider = _code_dtype(self.bits)
                if wider != self.string_codes.dtype:
                    self.string_codes = self.string_codes.astype(wider)
            self._add_term(i)
        return ix[word]

    # ---------------------------------------------------------------- term distances
    def _fuzzy(self, words: Sequence[str], terms: Sequence[str]) -> np.ndarray:
        """d of each word (rows) to each term (columns) by features.toml [similarity], float32:
        1 - fuzzy · WRatio / 100 (one rapidfuzz call), at most `related` for related words (one
        synonyms.toml [related] group). The same word (0) and no value (1) are the caller's."""
        score = process.cdist(words, terms, scorer=fuzz.WRatio, dtype=np.float32)
        np.multiply(score, self.schema.fuzzy, out=score)
        np.divide(score, 100.0, out=score)
        np.subtract(1.0, score, out=score)
        mine = [self._bits_of.get(w, 0) for w in words]
        theirs = [self._bits_of.get(t, 0) for t in terms]
        if any(mine) and any(theirs):
            kind = object if self._wide else np.int64
            both = np.asarray(mine, dtype=kind)[:, None] & np.asarray(theirs, dtype=kind)
            np.minimum(score, self.schema.related, out=score, where=both != 0)
        return score

    def _table(self, i: int) -> np.ndarray | None:
        """String feature i's term-to-term distances, padded to its slots (2**bits square).

        Row a is term a as a query word: column 0 (no value) 1, its own column 0, padding 0.
        Computed once per vocabulary, not per query: a query word that is a term (what
        `parse` gives) just selects its row. None above TABLE_TERMS terms (the table would
        grow as their square): then every word of the feature is scored per query."""
        terms = self.terms[i]
        if len(terms) - 1 > TABLE_TERMS:
            return None
        size = 1 << self.bits[i]
        table = np.zeros((size, size), np.float32)
        table[:, 0] = 1.0
        if len(terms) > 1:
            table[1:len(terms), 1:len(terms)] = self._fuzzy(terms[1:], terms[1:])
            diagonal = np.arange(1, len(terms))
            table[diagonal, diagonal] = 0.0
        return table

    def _add_term(self, i: int) -> None:
        """Extend feature i's table by its newest term: its row, and its column in every
        other term's row (WRatio need not be symmetric), 2·terms pairs."""
        self._rows.clear()  # the rows handed to queries change
        table, terms = self._dist[i], self.terms[i]
        j = len(terms) - 1
        if table is None or j > TABLE_TERMS:
            self._dist[i] = None
            return
        size = 1 << self.bits[i]
        if table.shape[0] < size:  # the feature's code widened: twice the slots
            wider = np.zeros((size, size), np.float32)
            wider[:, 0] = 1.0
            wider[:j, :j] = table[:j, :j]
            self._dist[i] = table = wider
        table[j, 1:j + 1] = self._fuzzy(terms[j:], terms[1:])[0]
        table[j, j] = 0.0
        if j > 1:
            table[1:j, j] = self._fuzzy(terms[1:j], terms[j:])[:, 0]

    # ---------------------------------------------------------------- codes
    def _layout(self, bits: Sequence[int]) -> None:
        """Each string feature's code width (its table has 2**bits slots)."""
        self.bits = list(bits)
        self._stated: dict[frozenset[str], _Stated] = {}  # by the stated features' names
        self._rows: dict[tuple[int, str], tuple[list[float], np.ndarray, list[float]]] = {}

    def codes(self) -> np.ndarray:
        """Every string feature's codes (features × cases)."""
        return self.string_codes[:, : len(self.ids)].astype(np.intp)

    def view(self) -> tuple[np.ndarray, np.ndarray]:
        """The arrays a query reads, without spare capacity: (string codes, numbers)."""
        n = len(self.ids)
        return self.string_codes[:, :n], self.numbers[:, :n]

    # ---------------------------------------------------------------- query side
    def _numeric_row(self, values: Mapping[str, object]) -> list[float]:
        """Scaled numeric columns of one case (or query); unstated columns are 0."""
        out: list[float] = []
        for f in self.numerics:
            value = values.get(f.name)
            if f.kind == "time":
                mins = minutes(str(value)) if value not in (None, "") else None
                if mins is None:  # no time: the circle's centre (d = 0.5 to any time)
                    out += (0.0, 0.0)
                else:
                    angle, half = 2 * math.pi * mins / 1440, math.sqrt(f.weight) / 2
                    out += (half * math.cos(angle), half * math.sin(angle))
            else:
                out.append(_unit(float(cast(float, value)), f) * math.sqrt(f.weight)
                           if value not in (None, "") else 0.0)
        return out

    def string_distances(self, i: int, word: str) -> np.ndarray:
        """Distance of `word` to every term of string feature i (features.toml [similarity]):
        its table row when it is a term, else scored now (for baselines and tools)."""
        j, table = self._term_ix[i].get(word), self._dist[i]
        if j is None or table is None:
            return self.fuzzy_distances(i, word)
        return table[j, : len(self.terms[i])].copy()

    def fuzzy_distances(self, i: int, word: str) -> np.ndarray:
        """The same computed afresh, never from the table (what the table must equal)."""
        terms = self.terms[i]
        d = np.ones(len(terms), np.float32)
        if len(terms) > 1:
            d[1:] = self._fuzzy([word], terms[1:])[0]
        if j := self._term_ix[i].get(word):
            d[j] = 0.0
        return d

    def _term_rows(self, i: int, word: str) -> tuple[list[float], np.ndarray, list[float]]:
        """`word`'s w·d² to each of string feature i's terms, in float64 (a list, for the
        explanation) and in float32 (what the key sums; as an array and as a list of the same
        values, for the numpy and the plain key): from a vocabulary term's table row
        (kept until the vocabulary grows), or for a word no case uses (or of a feature too
        wide for a table) scored now."""
        known = self._rows.get((i, word))
        if known is not None:
            return known
        j, table = self._term_ix[i].get(word), self._dist[i]
        d = self.fuzzy_distances(i, word) if j is None or table is None else table[j]
        weight = self.strings[i].weight
        wd2 = np.float32(weight) * (d * d)
        rows = [weight * x * x for x in d.tolist()], wd2, wd2.tolist()
        if j is not None and table is not None:
            self._rows[i, word] = rows
        return rows

    def _plan(self, probe: Probe) -> _Plan:
        """Compile a query: its term distances and w·d² per stated feature, its columns."""
        names = frozenset([name for name, value in probe.items()
                           if value is not None and value != ""])
        stated = self._stated.get(names) or self._state(names)
        terms, key, key_list = {}, {}, {}
        for i, name in stated.string_names:
            terms[i], key[i], key_list[i] = self._term_rows(i, str(probe[name]))
        if not stated.cols:
            return _Plan(stated, terms, key, key_list, [], _NONE)
        row = self._numeric_row(probe)
        q = [row[c] for c in stated.cols]
        return _Plan(stated, terms, key, key_list, q, np.asarray(q, np.float32))

    def _state(self, names: frozenset[str]) -> _Stated:
        """The `_Stated` of a set of stated features (memoised in `_stated`)."""
        strings = tuple(i for i, f in enumerate(self.strings) if f.name in names)
        fixed = {f.name: f.weight * f.if_missing ** 2 for f in self.schema.features
                 if f.name not in names and f.if_missing is not None}
        wsum = 0.0
        for f in self.schema.features:
            if f.name in names or f.name in fixed:
                wsum += f.weight
        const = scan_wsum = 0.0
        for f in (*self.strings, *self.numerics):
            if f.name in names:
                scan_wsum += f.weight
            elif f.name in fixed:
                const, scan_wsum = const + fixed[f.name], scan_wsum + f.weight
        cols = tuple(c for f in self.numerics if f.name in names for c in self._col_of[f.name])
        features = [f for f in self.schema.features if f.name in names or f.name in fixed]
        # per term: (STRING, feature) | (NUMBER, its query columns) | (FIXED, w·d²)
        steps: list[tuple[int, Any]] = []
        for f in features:
            if f.name in fixed:
                steps.append((_FIXED, fixed[f.name]))
            elif f.kind == "string":
                steps.append((_STRING, self._string_pos[f.name]))
            else:
                steps.append((_NUMBER, tuple(cols.index(c) for c in self._col_of[f.name])))
        stated = _Stated(
            strings, tuple((i, self.strings[i].name) for i in strings),
            tuple(i for i in strings if i < GROUPED), cols, fixed, const, wsum, scan_wsum,
            tuple(f.name for f in features), tuple(steps))
        self._stated[names] = stated
        return stated

    # ---------------------------------------------------------------- the key
    def _strings(self, plan: _Plan, codes: np.ndarray, at: Index, m: int,
                 features: Sequence[int], out: np.ndarray | None = None) -> np.ndarray:
        """The float32 sum of `features`' w·d² over m cases (or runs) `codes[:, at]`, feature by
        feature in schema order (0 when there are none)."""
        key = np.empty(m, np.float32) if out is None else out[:m]
        if not features:
            key[:] = 0.0
            return key
        plan.key[features[0]].take(codes[features[0]][at], out=key, mode="clip")
        for i in features[1:]:
            key += plan.key[i].take(codes[i][at], mode="clip")
        return key

    def _finish(self, plan: _Plan, key: np.ndarray, numbers: np.ndarray, at: Index,
                codes: np.ndarray | None = None, strings: Sequence[int] = ()) -> np.ndarray:
        """Add `strings`' terms of `codes[:, at]`, then the numeric terms of `numbers[:, at]` and
        the constant to `key`, in place: in one fixed order, so a row's key never depends on the
        path (float32 addition is not associative)."""
        stated = plan.stated
        for i in strings:
            key += plan.key[i].take(cast(np.ndarray, codes)[i][at], mode="clip")
        for j, c in enumerate(stated.cols):
            diff = numbers[c][at] - plan.q32[j]
            diff *= diff
            key += diff
        if stated.const:
            key += np.float32(stated.const)
        return key

    def _scan(self, plan: _Plan, k: int = 0, limit: float = math.inf
              ) -> tuple[np.ndarray, np.ndarray]:
        """Rows (and keys) of every case whose key is at most `limit`, block by block (the
        temporaries stay in the L2 cache). k > 0: the limit is the k-th key of the first
        block's first sixteenth (any k cases bound the k-th best; a few times k pass it).

        From PRUNE cases on, a block is keyed over the grouping features first (one lookup
        in their pair table): that partial key is a lower bound (the other terms are >= 0),
        so only the cases within the limit (a few percent) get the other terms, the same
        additions in the same order."""
        n, stated = len(self.ids), plan.stated
        big = n >= PRUNE
        head = stated.grouped if big else stated.strings
        rest = stated.strings[len(head):]
        prune = big and bool(head) and bool(rest or stated.cols)
        pair = self._pair(plan) if big and len(head) == 2 else None
        rows: list[np.ndarray] = []
        keys: list[np.ndarray] = []
        if self._scratch.size < min(n, BLOCK):
            self._scratch = np.empty(min(n, BLOCK), np.float32)
        codes, numbers = self._scan_codes(), self.numbers
        limit32 = np.float32(limit)
        for start in range(0, n, BLOCK):
            stop = min(n, start + BLOCK)
            block = slice(start, stop)
            if pair is None:
                key = self._strings(plan, codes, block, stop - start, head, self._scratch)
            else:
                key = pair[0].take(pair[1][block], out=self._scratch[: stop - start], mode="clip")
            if not prune:
                self._finish(plan, key, numbers, block, codes, rest)
            if k and not rows and key.size > k:
                m = max(k, key.size // SAMPLE)
                sample = key[:m] if not prune else self._finish(
                    plan, key[:m].copy(), numbers, slice(start, start + m), codes, rest)
                limit32 = min(limit32, np.partition(sample, k - 1)[k - 1])
            if prune:
                near = np.flatnonzero(key <= limit32)
                at = near + start if start else near
                key = self._finish(plan, key[near], numbers, at, codes, rest)
                hit = np.flatnonzero(key <= limit32)
                rows.append(at[hit])
            else:
                hit = np.flatnonzero(key <= limit32)
                rows.append(hit + start if start else hit)
            keys.append(key[hit])
        if len(rows) == 1:
            return rows[0], keys[0]
        return np.concatenate(rows), np.concatenate(keys)

    def _pair(self, plan: _Plan) -> tuple[np.ndarray, np.ndarray] | None:
        """The two grouping features as one: (w·d² table by pair code, each row's pair code
        c0 · 2**bits[1] + c1), None when their codes are too wide. The table's entries are
        the float32 sums the key would make (t0 + t1), so the key is the same."""
        if self.bits[0] + self.bits[1] > PAIR_BITS:
            return None
        if self._pairs is None:
            n = len(self.ids)
            wide: type = np.intp if n <= SMALL else np.uint16
            self._pairs = np.left_shift(self.string_codes[0, :n].astype(wide), self.bits[1])
            self._pairs |= self.string_codes[1, :n]
        t0, t1 = plan.key[0], plan.key[1]
        table = np.zeros((t0.size, 1 << self.bits[1]), np.float32)
        table[:, : t1.size] = t0[:, None] + t1
        return table.ravel(), self._pairs

    def _scan_codes(self) -> np.ndarray:
        """The codes a scan reads: up to SMALL cases an intp copy (numpy's take converts
        narrower indices on every call, most of its cost; 8 B a code), above the stored ones."""
        n = len(self.ids)
        if n > SMALL:
            return self.string_codes
        if self._scan_array is None:
            self._scan_array = self.string_codes[:, :n].astype(np.intp)
        return self._scan_array

    # ---------------------------------------------------------------- the runs
    def _runs(self) -> _Runs:
        """The runs and groups: built by the first query (one sort), rebuilt once the tail
        and the freed slots pass max(TAIL, cases / TAIL_SHARE)."""
        n = len(self.ids)
        if self._built is None or len(self._tail) + self._freed > max(TAIL, n // TAIL_SHARE):
            ids = np.asarray(self.ids, dtype=str)  # fixed-width: sorted in C, 3x objects
            id_rank = np.empty(n, np.intp)
            id_rank[np.argsort(ids, kind="stable")] = np.arange(n)
            tie = np.empty(n, np.intp)  # each row's place in tie order: used more, smaller id
            tie[np.lexsort((id_rank, -self.usage[:n]))] = np.arange(n)
            codes = self.string_codes[:, :n]
            order = np.lexsort((tie, *codes[::-1]))
            ordered = codes[:, order]
            new = np.ones(n, bool)
            np.any(ordered[:, 1:] != ordered[:, :-1], axis=0, out=new[1:])
            start = np.flatnonzero(new)
            run_codes = np.ascontiguousarray(ordered[:, start])
            width = min(GROUPED, len(self.strings))
            fresh = np.ones(start.size, bool)
            np.any(run_codes[:width, 1:] != run_codes[:width, :-1], axis=0, out=fresh[1:])
            group = np.r_[np.flatnonzero(fresh), start.size]
            start = np.r_[start, n]
            self._built = _Runs(
                order, start[:-1], np.diff(start), run_codes, group[:-1], np.diff(group),
                np.diff(start[group]), np.ascontiguousarray(run_codes[:width, group[:-1]]),
                tie[order], np.ascontiguousarray(self.numbers[:, :n][:, order]))
            if self._where.size < self._cap:  # after `bulk`
                self._where = np.full(self._cap, -1, np.intp)
            self._where[order] = np.arange(n)
            self._tail, self._tail_array, self._freed = [], None, 0
        return self._built

    def _retire(self, row: int) -> None:
        """Take a row that changes or goes out of the runs (or the tail)."""
        runs = self._built
        if runs is None:
            return
        at = int(self._where[row])
        if at < 0:
            self._tail.remove(row)
            self._tail_array = None
            return
        run = int(np.searchsorted(runs.start, at, side="right")) - 1
        end = int(runs.start[run] + runs.count[run])
        runs.order[at:end - 1] = runs.order[at + 1:end]
        runs.tie[at:end - 1] = runs.tie[at + 1:end]
        runs.numbers[:, at:end - 1] = runs.numbers[:, at + 1:end]
        self._where[runs.order[at:end - 1]] = np.arange(at, end - 1)
        runs.count[run] -= 1
        runs.group_cases[int(np.searchsorted(runs.group_first, run, side="right")) - 1] -= 1
        self._where[row] = -1
        self._freed += 1

    def _enter(self, row: int) -> None:
        """Put a new or changed row in the tail, in tie order."""
        if self._built is not None:
            bisect.insort(self._tail, row, key=lambda r: (-int(self.usage[r]), self.ids[r]))
            self._where[row] = -1
            self._tail_array = None

    def _tail_rows(self) -> np.ndarray:
        """The tail's rows in tie order (`_tail_rank[row]`: a tail row's place in it)."""
        if self._tail_array is None:
            self._tail_array = np.asarray(self._tail, dtype=np.intp)
            self._tail_rank = np.empty(len(self.ids), np.intp)
            self._tail_rank[self._tail_array] = np.arange(self._tail_array.size)
        return self._tail_array

    def _tail_part(self, plan: _Plan, k: int | None, limit: float = math.inf
                   ) -> tuple[np.ndarray, np.ndarray]:
        """The tail's k best rows and keys (k None: all within `limit`), best first."""
        rows = self._tail_rows()
        key = self._finish(plan, self._strings(plan, self.string_codes, rows, rows.size,
                                               plan.stated.strings), self.numbers, rows)
        if limit < math.inf:
            hit = key <= np.float32(limit)
            rows, key = rows[hit], key[hit]
        return _ordered(key, rows, self._tail_rank, k)

    def _best(self, runs: _Runs, rows: np.ndarray, key: np.ndarray, k: int | None
              ) -> tuple[np.ndarray, np.ndarray]:
        """The k best (None: all, in order) of scanned rows, the tail's apart and merged."""
        where = self._where[rows]
        if not self._tail:
            pos, key = _ordered(key, where, runs.tie, k)
            return runs.order[pos], key
        main = where >= 0
        pos, near = _ordered(key[main], where[main], runs.tie, k)
        self._tail_rows()
        tail = _ordered(key[~main], rows[~main], self._tail_rank, k)
        return self._merge((runs.order[pos], near), tail, k)

    def _merge(self, a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray],
               k: int | None) -> tuple[np.ndarray, np.ndarray]:
        """Two answers (rows, keys; each in order) as one: by key, then usage, then id."""
        if not b[0].size:
            return a
        rows, keys = np.concatenate((a[0], b[0])), np.concatenate((a[1], b[1]))
        r, v, usage, ids = rows.tolist(), keys.tolist(), self.usage, self.ids
        by = sorted(range(len(r)), key=lambda j: (v[j], -int(usage[r[j]]), ids[r[j]]))[:k]
        return rows[by], keys[by]

    def _bounds(self, plan: _Plan, runs: _Runs) -> np.ndarray:
        """Per group, its cases' key over the grouping features plus the constant: a lower
        bound (every other term is >= 0 and float32 rounding is monotone)."""
        bound = np.zeros(runs.group_runs.size, np.float32)
        for i in plan.stated.grouped:
            bound += plan.key[i].take(runs.group_codes[i])
        if plan.stated.const:
            bound += np.float32(plan.stated.const)
        return bound

    def _items(self, plan: _Plan, runs: _Runs, groups: np.ndarray | None,
               limit: float = math.inf) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """The keys of `groups`' cases (None: every group) as items (key, first position in
        run order, count): a query of strings only keys runs (their cases share the key),
        else each case of the runs whose string key (a lower bound) is at most `limit`."""
        if groups is None:
            at: Index = slice(None)
            m = runs.start.size
        else:
            groups = np.sort(groups)
            at = _expand(runs.group_first[groups], runs.group_runs[groups])
            m = at.size
        key = self._strings(plan, runs.codes, at, m, plan.stated.strings)
        if not plan.stated.cols:
            self._finish(plan, key, runs.numbers, at)  # the constant: the runs' exact keys
            return key, runs.start[at], runs.count[at]
        if limit < math.inf:
            near = np.flatnonzero(key <= np.float32(limit))
            at, key = near if groups is None else cast(np.ndarray, at)[near], key[near]
        count = runs.count[at]
        pos = _expand(runs.start[at], count)
        key = self._finish(plan, np.repeat(key, count), runs.numbers, pos)
        return key, pos, None

    # ---------------------------------------------------------------- querying
    def rank(self, probe: Probe, k: int) -> list[Scored]:
        """The k nearest cases, best first; ties by higher usage, then smaller id."""
        n = len(self.ids)
        if not n or k <= 0:
            return []
        plan = self._plan(probe)
        stated = plan.stated
        if n * (len(stated.strings) + 6 * len(stated.cols) + (stated.const > 0)) <= PLAIN:
            return self._rank_plain(plan, k)
        runs = self._runs()
        found = self._rank_runs(plan, k, runs) if n > SMALL and self.strings else None
        if found is None:
            rows, key = self._scan(plan, k)
            return self._answer(plan, *self._best(runs, rows, key, k))
        if self._tail:
            found = self._merge(found, self._tail_part(plan, k), k)
        return self._answer(plan, *found)

    def _rank_runs(self, plan: _Plan, k: int, runs: _Runs
                   ) -> tuple[np.ndarray, np.ndarray] | None:
        """The rows of the k best by groups and runs; None when they would key more than
        SCAN_SHARE of the cases' worth of runs (or cases), where a scan is cheaper.

        Groups are read best bound first: the k-th best key of the fewest best groups that
        hold k cases bounds which other groups can still hold a top-k case."""
        stated, n = plan.stated, len(self.ids)
        work = runs.group_cases if stated.cols else runs.group_runs
        if not stated.grouped:  # every group's bound is the constant: all are read
            if int(work.sum()) > SCAN_SHARE * n:
                return None
            key, pos, count = self._items(plan, runs, None)
        else:
            bound = self._bounds(plan, runs)
            by = np.argsort(bound, kind="stable")
            first = int(np.searchsorted(np.cumsum(runs.group_cases[by]), k)) + 1
            key, pos, count = self._items(plan, runs, by[:first])
            kth = _kth(key, count, k)
            rest = by[first: int(np.searchsorted(bound[by], kth, side="right"))]
            if int(work[rest].sum()) > SCAN_SHARE * n:
                return None
            if rest.size:
                more = self._items(plan, runs, rest, kth)
                key, pos = np.concatenate((key, more[0])), np.concatenate((pos, more[1]))
                if count is not None:
                    count = np.concatenate((count, cast(np.ndarray, more[2])))
        pos, key = _top(key, pos, count, runs.tie, k)
        return runs.order[pos], key

    def within(self, probe: Probe, distance: float) -> list[Scored]:
        """Every case at most `distance` away, nearest first (retain's novelty check)."""
        n = len(self.ids)
        if not n:
            return []
        plan = self._plan(probe)
        if plan.stated.scan_wsum <= 0:
            return []
        limit = distance * distance * plan.stated.scan_wsum * (1 + 1e-5) + 1e-7
        limit32, runs = np.float32(limit), self._runs()
        if n > SMALL and self.strings:
            near = np.flatnonzero(self._bounds(plan, runs) <= limit32)
            work = runs.group_runs[near] if not plan.stated.cols else runs.group_cases[near]
            if int(work.sum()) <= SCAN_SHARE * n:
                key, pos, count = self._items(plan, runs, near, limit)
                hit = key <= limit32
                if count is not None:
                    pos, key = _expand(pos[hit], count[hit]), np.repeat(key[hit], count[hit])
                else:
                    pos, key = pos[hit], key[hit]
                pos, key = _ordered(key, pos, runs.tie, None)
                found = (runs.order[pos], key)
                if self._tail:
                    found = self._merge(found, self._tail_part(plan, None, limit), None)
                return self._answer(plan, *found)
        rows, key = self._scan(plan, limit=limit)
        return self._answer(plan, *self._best(runs, rows, key, None))

    def _rank_plain(self, plan: _Plan, k: int) -> list[Scored]:
        """`rank` in plain Python: the scan's float32 key, each addition rounded to float32 as
        numpy rounds it (an operation of two float32 values in float64, then rounded to
        float32, is the float32 operation's result: 53 ≥ 2·24 + 2 bits), so the keys, the
        order and the distances are the scan's."""
        lists, stated = self._plain(), plan.stated
        key: list[float] | None = None
        for i in stated.strings:
            wd2, codes = plan.key_list[i], lists.codes[i]
            key = [wd2[c] for c in codes] if key is None else _f32(
                [a + wd2[c] for a, c in zip(key, codes, strict=True)])
        if key is None:
            key = [0.0] * len(self.ids)
        for j, c in enumerate(stated.cols):
            q = float(plan.q32[j])
            diff = _f32([x - q for x in lists.numbers[c]])
            key = _f32([a + d for a, d in zip(key, _f32([d * d for d in diff]), strict=True)])
        if stated.const:
            const = _f32([stated.const])[0]  # (numpy's float32 of it, without a numpy scalar)
            key = _f32([a + const for a in key])
        best = sorted(zip(key, lists.tie, range(len(key)), strict=True))[:k]
        rows = [r for _, _, r in best]
        if stated.wsum <= 0:  # nothing stated and nothing fixed: nothing to be near
            return [Scored(r, 1.0) for r in rows]
        why = _Why(plan, {i: [lists.codes[i][r] for r in rows] for i in stated.strings},
                   {c: [lists.numbers[c][r] for r in rows] for c in stated.cols}, len(rows))
        wsum = stated.scan_wsum
        return [Scored(r, d if (d := math.sqrt(b[0] / wsum)) < 1.0 else 1.0, why, at)
                for at, (r, b) in enumerate(zip(rows, best, strict=True))]  # (min(1.0, d))

    def _plain(self) -> _Lists:
        """The `_Lists` of the index as it is now (made anew after a change)."""
        if self._lists is None:
            n = len(self.ids)
            usage, ids = self.usage[:n].tolist(), self.ids
            tie = [0] * n
            for place, row in enumerate(sorted(range(n), key=lambda r: (-usage[r], ids[r]))):
                tie[row] = place
            self._lists = _Lists(self.string_codes[:, :n].tolist(),
                                 self.numbers[:, :n].tolist(), tie, usage)
        return self._lists

    def _answer(self, plan: _Plan, rows: np.ndarray, keys: np.ndarray) -> list[Scored]:
        """The Scored rows of an answer: distances from their keys, the codes and numbers
        their explanation will read taken now (the index may change before it is read)."""
        stated = plan.stated
        if stated.wsum <= 0:  # nothing stated and nothing fixed: nothing to be near
            return [Scored(r, 1.0) for r in rows.tolist()]
        why = _Why(plan, self.string_codes.take(rows, axis=1),
                   self.numbers.take(rows, axis=1) if stated.cols else _NONE, rows.size)
        wsum = stated.scan_wsum  # at most 1: float32 rounding can take a key past Σ w
        return [Scored(r, d if (d := math.sqrt(key / wsum)) < 1.0 else 1.0, why, at)  # min(1, d)
                for at, (r, key) in enumerate(zip(rows.tolist(), keys.tolist(), strict=True))]

    def explain(self, probe: Probe, row: int) -> Scored:
        """One case's distance and per-feature terms, by the formula in float64 (not the key)."""
        plan = self._plan(probe)
        if plan.stated.wsum <= 0:
            return Scored(row, 1.0)
        why = _Why(plan, self.string_codes[:, [row]], self.numbers[:, [row]], 1)
        return Scored(row, math.sqrt(sum(why.terms()[0]) / plan.stated.wsum), why)


class _Why:
    """The float64 terms of one answer's rows (the formula in features.toml: w·d² per string,
    Σ of squared scaled differences per numeric feature, the fixed terms; float32 noise below
    TINY is 0), worked out on first use in plain Python: k rows, a few features."""

    __slots__ = ("plan", "codes", "numbers", "rows", "names", "_terms")

    def __init__(self, plan: _Plan, codes: np.ndarray | dict[int, list[int]],
                 numbers: np.ndarray | dict[int, list[float]], rows: int) -> None:
        """`codes` and `numbers`: the rows' string codes and numeric columns (features × rows:
        every feature's, or a dict of the stated features' only)."""
        self.plan, self.codes, self.numbers, self.names = plan, codes, numbers, plan.stated.names
        self.rows = rows
        self._terms: list[tuple[float, ...]] | None = None

    def terms(self) -> list[tuple[float, ...]]:
        if self._terms is None:
            plan, stated = self.plan, self.plan.stated
            codes, numbers, rows = self.codes, self.numbers, self.rows
            if isinstance(codes, np.ndarray):
                codes, numbers = codes.tolist(), cast(np.ndarray, numbers).tolist()
            columns = []  # per term, its value for each row
            for kind, what in stated.steps:
                if kind == _STRING:
                    wd2 = plan.terms[what]
                    columns.append([wd2[c] for c in codes[what]])
                elif kind == _NUMBER:
                    term = [0.0] * rows
                    for j in what:
                        q = plan.q[j]
                        term = [t + (x - q) * (x - q)
                                for t, x in zip(term, numbers[stated.cols[j]], strict=True)]
                    columns.append([t if t > TINY else 0.0 for t in term])  # float32 noise
                else:
                    columns.append([what] * rows)
            self._terms = list(zip(*columns, strict=True))
        return self._terms


def _f32(values: list[float]) -> list[float]:
    """Each value rounded to the nearest float32 (as numpy's float32 arithmetic rounds)."""
    return array("f", values).tolist()


def _expand(first: np.ndarray, count: np.ndarray) -> np.ndarray:
    """The positions first[j] .. first[j] + count[j] - 1 of every j, in that order."""
    ends = np.cumsum(count)
    if not ends.size:
        return ends
    return np.repeat(first - (ends - count), count) + np.arange(ends[-1])


def _kth(key: np.ndarray, count: np.ndarray | None, k: int) -> float:
    """The k-th smallest key of items of `count` cases each (None: one each); inf if fewer."""
    if count is None:
        return float(np.partition(key, k - 1)[k - 1]) if key.size >= k else math.inf
    best = np.argpartition(key, k - 1)[:k] if key.size > k else np.arange(key.size)
    best = best[np.argsort(key[best], kind="stable")]
    at = int(np.searchsorted(np.cumsum(count[best]), k))
    return float(key[best[at]]) if at < best.size else math.inf


def _top(key: np.ndarray, first: np.ndarray, count: np.ndarray | None, tie: np.ndarray,
         k: int) -> tuple[np.ndarray, np.ndarray]:
    """The positions (and keys) of the k best cases, best first, ties in tie order
    (`tie[position]`).

    Items are runs of positions first[j] .. first[j] + count[j] - 1 (count None: one) that
    share key[j], in tie order. O(items) however many tie: of the items at the k-th key
    only the `need` with the best first tie ranks can hold the `need` cases still wanted."""
    if count is None and key.size <= 64 * k:  # a few candidates: just sort them
        by = np.lexsort((tie[first], key))[:k]
        return first[by], key[by]
    kth = np.float32(_kth(key, count, k))
    picked = np.flatnonzero(key <= kth)
    tied = key[picked] == kth
    below, equal = picked[~tied], picked[tied]
    need = k - (below.size if count is None else int(count[below].sum()))
    if count is not None:  # runs whose cases have all left hold none
        equal = equal[count[equal] > 0]
    if equal.size > need:
        equal = equal[np.argpartition(tie[first[equal]], need - 1)[:need]]
    if count is None:
        chosen = np.concatenate((below, equal))
        pos, keys = first[chosen], key[chosen]
    else:
        take = np.concatenate((count[below], np.minimum(count[equal], need)))
        chosen = np.concatenate((below, equal))
        pos, keys = _expand(first[chosen], take), np.repeat(key[chosen], take)
    by = np.lexsort((tie[pos], keys))[:k]
    return pos[by], keys[by]


def _ordered(key: np.ndarray, first: np.ndarray, tie: np.ndarray, k: int | None
             ) -> tuple[np.ndarray, np.ndarray]:
    """The k best (None: all) of single cases at positions `first`, best first, with keys."""
    if k is not None:
        return _top(key, first, None, tie, k)
    by = np.lexsort((tie[first], key))
    return first[by], key[by]


def _bits_for(terms: int) -> int:
    """Bits a code of a vocabulary of `terms` words needs (at least 1)."""
    return max(1, (terms - 1).bit_length())


def _code_dtype(bits: Sequence[int]) -> type:
    """The narrowest unsigned type every feature's codes fit."""
    widest = max(bits, default=1)
    return np.uint8 if widest <= 8 else np.uint16 if widest <= 16 else np.uint32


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
