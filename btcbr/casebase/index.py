"""The in-memory retrieval index: every case's features as numpy arrays, k-NN without a case loop.

Layout (one row per array, one column per case, so each row is one contiguous scan):
- `packed` (intp, so numpy gathers with it without converting): the case's words for the
  string features, several features per row. Feature i's word is an index ("code") into
  `terms[i]` (index 0 is "", no value) and takes `bits[i]` bits of its row; a row holds at most
  `GROUP_BITS` bits, so the six string features fit in two rows.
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
  by feature in one fixed order. It orders the cases; equal keys are ties (more used first,
  then the smaller id).
- scan (more than `DIRECT` cases): a row's table is the outer sum of its features' `w · d²`
  (a few thousand entries, in L1 cache), so one gather serves three features. Blocks of cases
  are summed heaviest row first; a partial sum is a lower bound, so rows above the k-th best
  so far (plus `MARGIN`) are dropped early and the rest of their features never read. Only the
  few candidates left get the key, so fusing the sums can never reorder or lose a case.
- explanation: the k best, in float64, one (features × k) array of terms; they sum to the
  distance.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from rapidfuzz import fuzz, process

from btcbr.casebase.features import Feature, Schema, minutes
from btcbr.casebase.vocabulary import Vocabulary

Probe = Mapping[str, "str | int | None"]  # feature name -> stated value, None = not stated
Index = slice | np.ndarray  # positions: a slice when consecutive (numpy views, no copies)

GROUP_BITS = 12  # one packed row: at most 4096 code combinations, a 16 KiB table (L1 cache)
BLOCK = 262_144  # cases per scan step: its float32 buffers (1 MiB each) stay in L2 cache
FIRST = 16_384  # the first scan block (read in full): its k-th best is the first bound
DIRECT = 4096  # up to this many cases: key every case directly (no scan tables to build)
MARGIN = 1e-5  # float32 scan slack on Σ w d² (its rounding error is below 1e-6)
TINY = 1e-9  # a feature term below this is float32 noise: reported as 0
TABLE_TERMS = 1023  # up to this many terms (1024 slots with "") a feature keeps a 4 MiB table


class Scored(NamedTuple):
    """One ranked row: where it is, its distance and each feature's share of it (immutable;
    a tuple because a query makes k of them and a frozen dataclass costs 3x to build)."""

    row: int
    distance: float
    contributions: dict[str, float]


@dataclass(frozen=True)
class _Stated:
    """What follows from which features a query states (a few per schema, so kept per index)."""

    strings: tuple[int, ...]  # the stated string features
    stringsel: Index  # the same, as an index
    unpack: tuple[np.ndarray, ...]  # theirs, as column vectors: packed row, shift, mask, offset
    cols: tuple[int, ...]  # the stated numeric columns
    colsel: Index  # the same, as an index
    fixed: dict[str, float]  # unstated features with a fixed `if_missing`: their w·d²
    const: float  # Σ of the fixed terms (strings first, then numerics)
    wsum: float  # the formula's Σ w_i (schema order, as the explanation sums it)
    scan_wsum: float  # the same Σ, strings first (the float32 ranking key's order)
    names: tuple[str, ...]  # the explanation's terms, schema order
    at_strings: Index  # where the stated string features' terms go among them
    at_numbers: Index  # where the stated numeric features' terms go
    starts: np.ndarray  # each stated numeric feature's first column in `cols`
    at_fixed: Index  # where the fixed terms go
    fixed_terms: np.ndarray  # their values (float64 column vector)


@dataclass
class _Plan:
    """One query compiled once: everything its scan and its explanations need but the cases.

    String-feature arrays are indexed by `offset[i] + code` (each feature's terms padded to
    2**bits[i]; unstated features and padding are 0)."""

    stated: _Stated
    key32: np.ndarray  # float32 w·d² per slot: the ranking key's string terms
    terms64: np.ndarray  # float64 w·d² per slot (of the float32 d): the explanation's terms
    q64: np.ndarray  # the stated query columns (scaled, float64 column vector), explanation
    q32: np.ndarray  # the same in float32, for the key
    tables: tuple[np.ndarray, ...] = ()  # float32 per packed row (built for a blocked scan)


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
        self.bits = [1] * len(self.strings)
        self._layout(self.bits)
        # per string feature: term-to-term distances (None: more than TABLE_TERMS terms)
        self._dist: list[np.ndarray | None] = [self._table(i) for i in range(len(self.strings))]
        self.packed = np.zeros((len(self.layout), 0), dtype=np.intp)
        self.numbers = np.zeros((len(self._cols), 0), dtype=np.float32)
        self.usage = np.zeros(0, dtype=np.int64)
        self._rank: np.ndarray | None = None  # id order, for deterministic ties
        self._slots: np.ndarray | None = None  # every case's slot per string feature (small n)
        self._scratch = (np.zeros(0, np.float32),) * 3  # the scan's buffers, reused per query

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
        codes = [self._code(i, str(values.get(f.name, "") or ""))
                 for i, f in enumerate(self.strings)]
        self.packed[:, n] = self._pack(np.asarray(codes, dtype=np.intp)[:, None])[:, 0]
        self.numbers[:, n] = self._numeric_row(values)
        self.usage[n] = usage
        self.ids.append(case_id)
        self._row_of[case_id] = n
        self._rank = self._slots = None

    def remove(self, case_id: str) -> None:
        """Drop one case (the last row moves into its place)."""
        row = self._row_of.pop(case_id)
        last = len(self.ids) - 1
        if row != last:
            moved = self.ids[last]
            self.packed[:, row] = self.packed[:, last]
            self.numbers[:, row] = self.numbers[:, last]
            self.usage[row] = self.usage[last]
            self.ids[row] = moved
            self._row_of[moved] = row
        self.ids.pop()
        self._rank = self._slots = None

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
        self.ids = list(ids)
        self._row_of = {cid: i for i, cid in enumerate(self.ids)}
        self._layout([_bits_for(len(t)) for t in self.terms])
        self._dist = [self._table(i) for i in range(len(self.strings))]
        self.packed = self._pack(np.asarray(codes, dtype=np.intp))
        self.numbers = np.ascontiguousarray(numbers, dtype=np.float32)
        self.usage = np.asarray(usage, dtype=np.int64).copy()
        self._cap = len(self.ids)
        self._rank = self._slots = None

    def _grow(self, cap: int) -> None:
        n = len(self.ids)
        packed = np.zeros((len(self.layout), cap), dtype=np.intp)
        numbers = np.zeros((len(self._cols), cap), dtype=np.float32)
        usage = np.zeros(cap, dtype=np.int64)
        packed[:, :n], numbers[:, :n], usage[:n] = (self.packed[:, :n], self.numbers[:, :n],
                                                    self.usage[:n])
        self.packed, self.numbers, self.usage, self._cap = packed, numbers, usage, cap

    def _code(self, i: int, word: str) -> int:
        ix = self._term_ix[i]
        if word not in ix:
            ix[word] = len(self.terms[i])
            self.terms[i].append(word)
            if len(self.terms[i]) > 1 << self.bits[i]:  # the code no longer fits: repack
                codes = self.codes()
                self._layout([*self.bits[:i], self.bits[i] + 1, *self.bits[i + 1:]])
                self.packed = self._pack(codes, self._cap)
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

    # ---------------------------------------------------------------- packing
    def _layout(self, bits: Sequence[int]) -> None:
        """Group the string features into as few packed rows of ≤ GROUP_BITS bits as we can.

        Widest feature first into the emptiest row that fits, trying 1, 2, ... rows (a feature
        wider than GROUP_BITS gets a row of its own). Fewer rows: fewer gathers per case. The
        row of the most weight comes first: the scan's lower bound after it prunes the most.
        `layout[g]` lists row g's features from the highest bits down, narrowest first: the
        widest is the last axis of the per-query outer sum, which numpy adds fastest.
        """
        self.bits = list(bits)
        order = sorted(range(len(bits)), key=lambda i: (-bits[i], i))
        rows: list[list[int]] = []
        for count in range(1, len(bits) + 1):
            rows, used = [[] for _ in range(count)], [0] * count
            for i in order:
                g = min(range(count), key=lambda g: used[g])
                if used[g] and used[g] + bits[i] > GROUP_BITS:
                    break
                rows[g].append(i)
                used[g] += bits[i]
            else:
                break
        weight = [f.weight for f in self.strings]
        rows.sort(key=lambda r: -sum(weight[i] for i in r))  # heaviest first: prunes most
        self.layout = [tuple(sorted(r, key=lambda i: (bits[i], i))) for r in rows if r]
        self._shift = [0] * len(bits)
        self._row = [0] * len(bits)
        for g, row in enumerate(self.layout):
            shift = 0
            for i in reversed(row):
                self._shift[i], self._row[i] = shift, g
                shift += bits[i]
        self._offset = [sum(1 << b for b in bits[:i]) for i in range(len(bits) + 1)]
        self._stated: dict[frozenset[str], _Stated] = {}  # by the stated features' names
        self._weights64 = np.zeros(self._offset[-1])  # each slot's feature weight
        for i, f in enumerate(self.strings):
            self._weights64[self._offset[i]: self._offset[i + 1]] = f.weight
        self._weights32 = self._weights64.astype(np.float32)
        # per string feature, as column vectors: its packed row, shift, mask, slot offset
        self._unpack = (np.asarray(self._row, np.intp),
                        np.asarray(self._shift, np.intp)[:, None],
                        np.asarray([(1 << b) - 1 for b in bits], np.intp)[:, None],
                        np.asarray(self._offset[:-1], np.intp)[:, None])

    def _pack(self, codes: np.ndarray, cap: int | None = None) -> np.ndarray:
        """Per-feature codes (features × cases) → packed rows (rows × cap)."""
        n = codes.shape[1]
        packed = np.zeros((len(self.layout), max(n, cap or 0)), dtype=np.intp)
        for i in range(len(self.strings)):
            packed[self._row[i], :n] |= codes[i] << self._shift[i]
        return packed

    def code_of(self, i: int) -> np.ndarray:
        """String feature i's codes of every case (unpacked)."""
        n = len(self.ids)
        return (self.packed[self._row[i], :n] >> self._shift[i]) & ((1 << self.bits[i]) - 1)

    def codes(self) -> np.ndarray:
        """Every string feature's codes (features × cases), unpacked."""
        return np.stack([self.code_of(i) for i in range(len(self.strings))]) if self.strings \
            else np.zeros((0, len(self.ids)), dtype=np.intp)

    def view(self) -> tuple[np.ndarray, np.ndarray]:
        """The arrays a query scans, without spare capacity: (packed codes, numbers)."""
        n = len(self.ids)
        return self.packed[:, :n], self.numbers[:, :n]

    # ---------------------------------------------------------------- query side
    def _numeric_row(self, values: Mapping[str, object]) -> np.ndarray:
        """Scaled numeric columns of one case (or query); unstated columns are 0."""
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

    def string_distances(self, i: int, word: str) -> np.ndarray:
        """Distance of `word` to every term of string feature i (features.toml [similarity]):
        its table row when it is a term, else scored now (for baselines and tools)."""
        d = np.zeros(self._offset[-1], np.float32)
        self._fill(d, i, word)
        return d[self._offset[i]: self._offset[i] + len(self.terms[i])]

    def fuzzy_distances(self, i: int, word: str) -> np.ndarray:
        """The same computed afresh, never from the table (what the table must equal)."""
        terms = self.terms[i]
        d = np.ones(len(terms), np.float32)
        if len(terms) > 1:
            d[1:] = self._fuzzy([word], terms[1:])[0]
        if j := self._term_ix[i].get(word):
            d[j] = 0.0
        return d

    def _fill(self, d: np.ndarray, i: int, word: str) -> None:
        """Write `word`'s distances to string feature i's terms into its slots of `d`."""
        j, table, start = self._term_ix[i].get(word), self._dist[i], self._offset[i]
        if j is not None and table is not None:  # a vocabulary term: its precomputed row
            d[start: self._offset[i + 1]] = table[j]
        else:  # a word no case uses (or a feature too wide for a table): score it now
            d[start: start + len(self.terms[i])] = self.fuzzy_distances(i, word)

    def _plan(self, probe: Probe) -> _Plan:
        """Compile a query: its term distances and w·d² per slot, its numeric columns."""
        names = frozenset(f.name for f in self.schema.features
                          if probe.get(f.name) not in (None, ""))
        stated = self._stated.get(names) or self._state(names)
        d = np.zeros(self._offset[-1], np.float32)
        for i in stated.strings:
            self._fill(d, i, str(probe[self.strings[i].name]))
        q64 = self._numeric_row(probe)[stated.colsel][:, None]
        d64 = d.astype(np.float64)
        return _Plan(stated, self._weights32 * d ** 2,  # w·d² as the key sums it
                     self._weights64 * d64 * d64, q64, q64.astype(np.float32))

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
        steps = [f for f in self.schema.features if f.name in names or f.name in fixed]
        at = {kind: [j for j, f in enumerate(steps) if f.name in names and f.kind in kinds]
              for kind, kinds in (("s", ("string",)), ("n", ("time", "number")))}
        starts, start = [], 0
        for f in self.numerics:
            if f.name in names:
                starts.append(start)
                start += len(self._col_of[f.name])
        stated = _Stated(
            strings, _select(strings), tuple(a[list(strings)] for a in self._unpack), cols,
            _select(cols), fixed, const, wsum, scan_wsum, tuple(f.name for f in steps),
            _select(at["s"]), _select(at["n"]), np.asarray(starts, np.intp),
            _select([j for j, f in enumerate(steps) if f.name in fixed]),
            np.asarray([fixed[f.name] for f in steps if f.name in fixed], np.float64)[:, None])
        self._stated[names] = stated
        return stated

    def _tables(self, plan: _Plan) -> tuple[np.ndarray, ...]:
        """Per packed row, the outer sum of its features' w·d² (float32; the scan's tables)."""
        if not plan.tables:
            off, tables = self._offset, []
            for row in self.layout:
                table = plan.key32[off[row[0]]: off[row[0] + 1]]
                for i in row[1:]:
                    table = (table[:, None] + plan.key32[off[i]: off[i + 1]]).ravel()
                tables.append(table if len(row) > 1 else table.copy())
            plan.tables = tuple(tables)
        return plan.tables

    # ---------------------------------------------------------------- querying
    def _scan(self, plan: _Plan, k: int | None, bound: float = math.inf) -> np.ndarray:
        """Rows whose float32 Σ w d² is within MARGIN of the k-th smallest (k None: of `bound`).

        One pass over the packed rows, block by block, heaviest row first. Every term is ≥ 0,
        so a partial sum is a lower bound: once a bound is known (the k-th best of a small
        first block, then of the candidates so far) the rows above it are dropped (a gather
        from the first table's "under the bound" bits: no sums for them), and the later rows
        and the numeric columns are read only for the few left (unless too many are: then for
        the whole block).
        """
        packed, numbers = self.view()
        tables, cols, q32 = self._tables(plan), list(plan.stated.cols), plan.q32
        n = packed.shape[1]
        size = min(n, BLOCK)
        if self._scratch[0].shape[0] != size:  # reused buffers: no page faults per query
            self._scratch = (np.empty(size, np.float32), np.empty(size, np.float32),
                             np.empty(size, np.bool_))
        out_, buf_, under_ = self._scratch
        ok_ = np.empty(max(t.size for t in tables), np.bool_)  # per table entry: under the bound
        limit = np.float32(bound - plan.stated.const + MARGIN)
        found, vals = [], []
        start, step = 0, min(size, FIRST)
        while start < n:  # blocks grow 4x up to BLOCK: the bound tightens on the small ones
            stop = min(n, start + step)
            step = min(size, 4 * step)
            out, buf, under = out_[: stop - start], buf_[: stop - start], under_[: stop - start]
            hit = None
            if math.isfinite(limit):  # which rows' first partial sum is under the bound
                np.less_equal(tables[0], limit, out=ok_[: tables[0].size])
                ok_[: tables[0].size].take(packed[0, start:stop], out=under, mode="wrap")
                hit = np.flatnonzero(under)
            if hit is None or hit.size > out.size // 8:  # every row of the block
                tables[0].take(packed[0, start:stop], out=out, mode="wrap")
                for g in range(1, len(tables)):
                    tables[g].take(packed[g, start:stop], out=buf, mode="wrap")
                    np.add(out, buf, out=out)
                for j, c in enumerate(cols):
                    np.subtract(numbers[c, start:stop], q32[j, 0], out=buf)
                    np.multiply(buf, buf, out=buf)
                    np.add(out, buf, out=out)
                if not math.isfinite(limit) and k is not None and out.size > k:
                    limit = np.float32(np.partition(out, k - 1)[k - 1] + MARGIN)
                hit = np.flatnonzero(np.less_equal(out, limit, out=under))
                rows, part = hit + start, out[hit]
            else:  # only the rows still under the bound, dropping more after each row
                rows = hit + start
                part = tables[0].take(packed[0].take(rows))
                for g in range(1, len(tables)):
                    part += tables[g].take(packed[g].take(rows))
                    keep = part <= limit
                    rows, part = rows[keep], part[keep]
                if cols and rows.size:
                    diff = numbers.take(rows, axis=1)[cols] - q32
                    part += (diff * diff).sum(axis=0)
                    keep = part <= limit
                    rows, part = rows[keep], part[keep]
            if rows.size:
                found.append(rows)
                vals.append(part)
                if k is not None and sum(v.size for v in vals) >= k:  # tighten the bound
                    v, r = np.concatenate(vals), np.concatenate(found)
                    limit = np.float32(np.partition(v, k - 1)[k - 1] + MARGIN)
                    keep = v <= limit
                    found, vals = [r[keep]], [v[keep]]
            start = stop
        return np.concatenate(found) if found else np.zeros(0, dtype=np.intp)

    def _key(self, plan: _Plan, rows: np.ndarray | None = None) -> np.ndarray:
        """The float32 ranking key of `rows` (None: all): Σ w d², feature by feature.

        Summed in one fixed order (strings, then numeric columns, then the constant; a sum
        along axis 0 adds row after row), so equal keys mean a tie (broken by usage, then id)
        whatever the scan's fusion did.
        """
        stated, n = plan.stated, len(self.ids)
        parts = []
        if stated.strings and rows is None:  # every case: their slots, unpacked once
            if self._slots is None:
                row, shift, mask, offset = self._unpack
                self._slots = ((self.packed[:, :n][row] >> shift) & mask) + offset
            parts.append(plan.key32.take(self._slots[stated.stringsel]))
        elif stated.strings:
            row, shift, mask, offset = stated.unpack
            parts.append(plan.key32.take(((self.packed[:, rows][row] >> shift) & mask) + offset))
        if stated.cols:
            numbers = (self.numbers[stated.colsel, :n] if rows is None
                       else self.numbers[:, rows][stated.colsel])
            diff = numbers - plan.q32
            diff *= diff
            parts.append(diff)
        key = (np.concatenate(parts).sum(axis=0) if parts
               else np.zeros(n if rows is None else len(rows), np.float32))
        if stated.const:
            key += np.float32(stated.const)
        return key

    def _explain(self, plan: _Plan, rows: Sequence[int] | np.ndarray) -> list[Scored]:
        """Distances and per-feature shares of a few rows, in float64; the shares sum to it.

        One array of terms (features × rows) built feature kind by kind, the same arithmetic
        as the formula in features.toml: w·d² per string, Σ of squared scaled differences per
        numeric feature, the fixed terms; then the distance and the shares, column by column.
        """
        stated = plan.stated
        if stated.wsum <= 0:  # nothing stated and nothing fixed: nothing to be near
            return [Scored(int(r), 1.0, {}) for r in rows]
        rows = np.asarray(rows, dtype=np.intp)
        terms = np.empty((len(stated.names), rows.size))
        if stated.strings:
            if self._slots is not None:  # unpacked already (small case bases)
                slots = self._slots.take(rows, axis=1)[stated.stringsel]
            else:
                row, shift, mask, offset = stated.unpack
                slots = ((self.packed.take(rows, axis=1)[row] >> shift) & mask) + offset
            terms[stated.at_strings] = plan.terms64.take(slots)
        if stated.cols:
            diff = self.numbers.take(rows, axis=1)[stated.colsel] - plan.q64
            diff *= diff
            terms[stated.at_numbers] = np.add.reduceat(diff, stated.starts, axis=0)
        if stated.fixed:
            terms[stated.at_fixed] = stated.fixed_terms
        terms[terms <= TINY] = 0.0  # float32 noise
        distance = np.sqrt(terms.sum(axis=0) / stated.wsum)  # every term is ≥ 0
        terms /= stated.wsum
        terms /= np.maximum(distance, 1e-300)  # distance 0: every term is 0, and stays 0
        names = stated.names
        return [Scored(r, dist, dict(zip(names, share, strict=True)))
                for r, dist, share in zip(rows.tolist(), distance.tolist(), terms.T.tolist(),
                                          strict=True)]

    def rank(self, probe: Probe, k: int) -> list[Scored]:
        """The k nearest cases, best first; ties by higher usage, then smaller id."""
        n = len(self.ids)
        if not n or k <= 0:
            return []
        plan = self._plan(probe)
        if n <= DIRECT or not self.layout:  # small: key every case, no scan tables to build
            key = self._key(plan)
            rows = np.arange(n)
            if k < n:
                rows = np.flatnonzero(key <= np.partition(key, k - 1)[k - 1])
                key = key[rows]
        else:
            rows = self._scan(plan, k)
            key = self._key(plan, rows)
        return self._explain(plan, rows[self._order(key, rows)][:k])

    def within(self, probe: Probe, distance: float) -> list[Scored]:
        """Every case at most `distance` away, nearest first (retain's novelty check)."""
        if not self.ids:
            return []
        plan = self._plan(probe)
        if plan.stated.scan_wsum <= 0:
            return []
        limit = np.float32(distance * distance * plan.stated.scan_wsum * (1 + 1e-5) + 1e-7)
        if len(self.ids) <= DIRECT or not self.layout:
            key = self._key(plan)
            rows = np.flatnonzero(key <= limit)
            key = key[rows]
        else:
            rows = self._scan(plan, None, float(limit))
            key = self._key(plan, rows)
            rows, key = rows[key <= limit], key[key <= limit]
        return self._explain(plan, rows[self._order(key, rows)])

    def _order(self, key: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Positions of `rows` by key, then higher usage, then smaller id."""
        if self._rank is None or len(self._rank) != len(self.ids):
            order = np.argsort(np.asarray(self.ids, dtype=object), kind="stable")
            self._rank = np.empty(len(self.ids), dtype=np.int64)
            self._rank[order] = np.arange(len(self.ids))
        usage = self.usage[: len(self.ids)]
        return np.lexsort((self._rank[rows], -usage[rows], key))

    def explain(self, probe: Probe, row: int) -> Scored:
        """One case's distance and per-feature terms, in float64; the terms sum to the distance."""
        return self._explain(self._plan(probe), [row])[0]


def _select(positions: Sequence[int]) -> Index:
    """`positions` as an index: a slice when they are consecutive, else an array."""
    if positions and list(positions) == list(range(positions[0], positions[0] + len(positions))):
        return slice(positions[0], positions[0] + len(positions))
    return np.asarray(positions, dtype=np.intp)


def _bits_for(terms: int) -> int:
    """Bits a code of a vocabulary of `terms` words needs (at least 1)."""
    return max(1, (terms - 1).bit_length())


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
