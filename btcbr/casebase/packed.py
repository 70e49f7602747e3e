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
from itertools import islice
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
    import numpy as np

    ids: list[str] = []
    lookup: list[dict[str, int]] = [{"": 0} for _ in STRINGS]
    codes: list[list[int]] = [[] for _ in STRINGS]
    mins: list[int] = []
    counts: list[int] = []
    usage: list[int] = []
    times: dict[str, int] = {}
    rows = iter(rows)
    while chunk := list(islice(rows, _CHUNK)):
        columns = list(zip(*chunk, strict=True))
        ids += columns[0]
        for f, words in enumerate(lookup):
            codes[f] += [words.setdefault(w or "", len(words)) for w in columns[1 + f]]
        for text in set(columns[7]) - times.keys():
            m = minutes(text) if text else None
            times[text] = -1 if m is None else m
        mins += map(times.__getitem__, columns[7])
        counts += columns[8]
        usage += columns[9]
    return Features(revision, ids, [list(words) for words in lookup],
                    [np.array(c, dtype=code_type(len(words))) for c, words in zip(codes, lookup,
                                                                                 strict=True)],
                    np.array(mins, dtype=np.int16), np.array(counts, dtype=np.int32),
                    np.array(usage, dtype=np.int64))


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
