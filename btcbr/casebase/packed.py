"""Every case's retrieval features, column-wise: what a case base opens with, in one read.

Opening a case base must not parse a million XML documents, nor make a Python object per case
beyond its id. A store keeps `Features` packed in one blob beside the cases (with the revision it
was taken at); `unpack` lays numpy arrays over the blob's bytes (no copy) and the index loads
them, then applies the rows changed since (`Store.changes`). The full document is read only
when a case is retrieved.

Blob layout (version 2): a JSON header (revision, count, each string feature's words and the
bytes per code: 1, 2 or 4, as its number of words needs), then the arrays, each 8-byte aligned:
per string feature its codes, the minutes, the sub-task counts, the usage; then the ids, one a
line. A blob of another version unpacks as None: the store rebuilds it from the rows.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from itertools import compress, islice
from typing import TYPE_CHECKING

from btcbr.casebase.features import minutes

if TYPE_CHECKING:  # numpy loads with the first packing: `btcbr cases list` reads rows alone
    import numpy as np

STRINGS = ("category", "object", "object_state", "container", "location", "user")
FEATURE_COLUMNS = (*STRINGS, "time", "num_subtasks")
_MAGIC = b"btcbrF2\n"
_CHUNK = 65536  # rows taken at a time by `build`


@dataclass
class Features:
    """The feature rows of `ids`: `codes[f][c]` indexes `terms[f]` (feature f of `STRINGS`,
    word 0 is "", no value; the narrowest unsigned type its words fit); `minutes` is the time
    of day (-1: none). Unpacked arrays are read-only views of the blob."""

    revision: int
    ids: list[str]
    terms: list[list[str]]
    codes: list[np.ndarray]  # one per string feature
    minutes: np.ndarray  # int16
    num_subtasks: np.ndarray  # int32
    usage: np.ndarray  # int64

    def __len__(self) -> int:
        return len(self.ids)


def code_type(words: int) -> type:
    """The narrowest unsigned type that indexes `words` words."""
    import numpy as np

    return np.uint8 if words <= 1 << 8 else np.uint16 if words <= 1 << 16 else np.uint32


def build(revision: int, rows: Iterable[Sequence]) -> Features:
    """Features from rows of (id, *FEATURE_COLUMNS, usage), as a store's columns give them
    (taken a chunk at a time, column by column: a few list operations per value)."""
    packer = Packer()
    packer.add(rows)
    return packer.features(revision)


def updated(features: Features, revision: int, removed: Iterable[str],
            rows: Sequence[Sequence]) -> Features:
    """`features` at `revision`: without the `removed` ids, with `rows` (as `build` takes
    them: every row written since, new or rewritten) in place of their ids' old ones. Only
    the changes are read: after an import of a thousand cases into a million, re-packing
    costs a pass over the arrays, not a read of every row."""
    import numpy as np

    gone = set(removed).union(r[0] for r in rows)
    if not gone.isdisjoint(features.ids):  # (an import's new ids: all kept, found in C)
        keep = np.fromiter((i not in gone for i in features.ids), dtype=bool,
                           count=len(features.ids))
        features = Features(features.revision, list(compress(features.ids, keep.tolist())),
                            features.terms, [c[keep] for c in features.codes],
                            features.minutes[keep], features.num_subtasks[keep],
                            features.usage[keep])
    return joined(features, build(revision, rows), revision)


def joined(old: Features, new: Features, revision: int) -> Features:
    """The rows of `old`, then those of `new` (no id in both), at `revision`. Each string
    feature's words are `old`'s, then those only `new` has, in its order: what packing `new`'s
    rows after `old`'s would give. (Words no row uses any more stay in `terms` until a full
    `build`; no code points at them.)"""
    import numpy as np

    terms, codes = [], []
    for words, added, old_codes, new_codes in zip(old.terms, new.terms, old.codes, new.codes,
                                                  strict=True):
        lookup = {w: c for c, w in enumerate(words)}
        words = list(words)
        for w in added:
            if lookup.setdefault(w, len(words)) == len(words):
                words.append(w)
        dtype = code_type(len(words))
        renumber: np.ndarray = np.array([lookup[w] for w in added], dtype=dtype)
        terms.append(words)
        codes.append(np.concatenate((np.asarray(old_codes, dtype=dtype),
                                     renumber[np.asarray(new_codes, dtype=np.intp)])))
    return Features(revision, old.ids + new.ids, terms, codes,
                    *(np.concatenate((a, b)) for a, b in (
                        (old.minutes, new.minutes), (old.num_subtasks, new.num_subtasks),
                        (old.usage, new.usage))))


class Packer:
    """Rows taken into lists column by column as they come (an import packs its rows as it
    stages them), each string feature's words numbered from "" (word 0) on."""

    def __init__(self) -> None:
        self.ids: list[str] = []
        self.lookup: list[dict[str, int]] = [{"": 0} for _ in STRINGS]
        self.codes: list[list[int]] = [[] for _ in STRINGS]
        self.mins: list[int] = []
        self.counts: list[int] = []
        self.usage: list[int] = []
        self.times: dict[str, int] = {}

    def add(self, rows: Iterable[Sequence]) -> None:
        rows = iter(rows)
        while chunk := list(islice(rows, _CHUNK)):
            columns = list(zip(*chunk, strict=True))
            self.ids += columns[0]
            for f, words in enumerate(self.lookup):
                self.codes[f] += [words.setdefault(w or "", len(words)) for w in columns[1 + f]]
            for text in set(columns[7]) - self.times.keys():
                m = minutes(text) if text else None
                self.times[text] = -1 if m is None else m
            self.mins += map(self.times.__getitem__, columns[7])
            self.counts += columns[8]
            self.usage += columns[9]

    def __len__(self) -> int:
        return len(self.ids)

    def features(self, revision: int) -> Features:
        import numpy as np

        return Features(revision, self.ids, [list(words) for words in self.lookup],
                        [np.array(c, dtype=code_type(len(words)))
                         for c, words in zip(self.codes, self.lookup, strict=True)],
                        np.array(self.mins, dtype=np.int16),
                        np.array(self.counts, dtype=np.int32),
                        np.array(self.usage, dtype=np.int64))


def _arrays(features: Features) -> list[np.ndarray]:
    import numpy as np

    return [*(np.asarray(c, dtype=code_type(len(t))) for c, t in
              zip(features.codes, features.terms, strict=True)),
            np.asarray(features.minutes, np.int16), np.asarray(features.num_subtasks, np.int32),
            np.asarray(features.usage, np.int64)]


def pack(features: Features) -> bytes:
    import numpy as np

    arrays = _arrays(features)
    header = json.dumps({"revision": features.revision, "n": len(features.ids),
                         "terms": features.terms,
                         "widths": [a.itemsize for a in arrays[:len(STRINGS)]]}).encode()
    parts = [_MAGIC, struct.pack("<Q", len(header)), header]
    at = sum(map(len, parts))
    for a in arrays:
        parts += [bytes(-at % 8), np.ascontiguousarray(a).tobytes()]
        at += len(parts[-2]) + len(parts[-1])
    parts.append("\n".join(features.ids).encode())
    return b"".join(parts)


def unpack(blob: bytes | memoryview) -> Features | None:
    """The features packed in `blob` (views of it, no copy), or None when it is not one of
    this version (written by another btcbr) or is damaged."""
    try:
        return _unpack(memoryview(blob))
    except (ValueError, KeyError, TypeError, IndexError, struct.error):  # UnicodeError too
        return None


def _unpack(view: memoryview) -> Features | None:
    import numpy as np

    if bytes(view[:len(_MAGIC)]) != _MAGIC:
        return None
    at = len(_MAGIC) + 8
    (size,) = struct.unpack("<Q", view[len(_MAGIC):at])
    header = json.loads(bytes(view[at:at + size]))
    at += size
    n = header["n"]
    types = [np.dtype(f"u{w}") for w in header["widths"]] + [np.dtype(np.int16),
                                                            np.dtype(np.int32),
                                                            np.dtype(np.int64)]
    arrays = []
    for dtype in types:
        at += -at % 8
        arrays.append(np.frombuffer(view, dtype=dtype, count=n, offset=at))
        at += dtype.itemsize * n
    ids = str(view[at:], "utf-8").split("\n") if n else []
    if len(ids) != n:
        return None
    return Features(header["revision"], ids, header["terms"], arrays[:len(STRINGS)],
                    *arrays[len(STRINGS):])
