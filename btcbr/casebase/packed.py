"""Every case's retrieval features, column-wise: what a case base opens with, in one read.

Opening a case base must not parse a million XML documents. A store keeps `Features` packed in
one blob beside the cases (with the revision it was taken at); the index loads it with a few
numpy reads and applies the rows changed since (`Store.changes`). The full document is read only
when a case is retrieved.

Blob layout: a JSON header (revision, counts, each string feature's words), then the arrays
(codes, minutes, sub-task counts, usage) and the ids, one per line.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from btcbr.casebase.features import minutes

if TYPE_CHECKING:  # numpy loads with the first packing: `btcbr cases list` reads rows alone
    import numpy as np

STRINGS = ("category", "object", "object_state", "container", "location", "user")
FEATURE_COLUMNS = (*STRINGS, "time", "num_subtasks")
_MAGIC = b"btcbrF1\n"


@dataclass
class Features:
    """The feature rows of `ids`: `codes[f, c]` indexes `terms[f]` (feature f of `STRINGS`,
    word 0 is "", no value); `minutes` is the time of day (-1: none)."""

    revision: int
    ids: list[str]
    terms: list[list[str]]
    codes: np.ndarray  # uint32, len(STRINGS) × cases
    minutes: np.ndarray  # int16
    num_subtasks: np.ndarray  # int32
    usage: np.ndarray  # int64

    def __len__(self) -> int:
        return len(self.ids)


def build(revision: int, rows: Iterable[Sequence]) -> Features:
    """Features from rows of (id, *FEATURE_COLUMNS, usage), as a store's columns give them."""
    import numpy as np

    ids: list[str] = []
    lookup: list[dict[str, int]] = [{"": 0} for _ in STRINGS]
    codes: list[list[int]] = [[] for _ in STRINGS]
    mins: list[int] = []
    counts: list[int] = []
    usage: list[int] = []
    for row in rows:
        ids.append(row[0])
        for f, words in enumerate(lookup):
            word = row[1 + f] or ""
            code = words.get(word)
            if code is None:
                code = words[word] = len(words)
            codes[f].append(code)
        m = minutes(row[7]) if row[7] else None
        mins.append(-1 if m is None else m)
        counts.append(row[8])
        usage.append(row[9])
    n = len(ids)
    return Features(revision, ids, [list(words) for words in lookup],
                    np.array(codes, dtype=np.uint32).reshape(len(STRINGS), n),
                    np.array(mins, dtype=np.int16), np.array(counts, dtype=np.int32),
                    np.array(usage, dtype=np.int64))


def pack(features: Features) -> bytes:
    import numpy as np

    header = json.dumps({"revision": features.revision, "n": len(features.ids),
                         "terms": features.terms}).encode()
    parts = [np.ascontiguousarray(a).tobytes() for a in
             (features.codes.astype(np.uint32), features.minutes.astype(np.int16),
              features.num_subtasks.astype(np.int32), features.usage.astype(np.int64))]
    return b"".join([_MAGIC, struct.pack("<Q", len(header)), header, *parts,
                     "\n".join(features.ids).encode()])


def unpack(blob: bytes) -> Features | None:
    """The features packed in `blob`, or None when it is not one (written by another btcbr)."""
    import numpy as np

    view = memoryview(blob)
    if bytes(view[:len(_MAGIC)]) != _MAGIC:
        return None
    at = len(_MAGIC) + 8
    (size,) = struct.unpack("<Q", view[len(_MAGIC):at])
    header = json.loads(bytes(view[at:at + size]))
    at += size
    n = header["n"]
    arrays = []
    for dtype, count in ((np.uint32, len(STRINGS) * n), (np.int16, n), (np.int32, n),
                         (np.int64, n)):
        arrays.append(np.frombuffer(view, dtype=dtype, count=count, offset=at).copy())
        at += arrays[-1].nbytes
    ids = bytes(view[at:]).decode().split("\n") if n else []
    return Features(header["revision"], ids, header["terms"],
                    arrays[0].reshape(len(STRINGS), n), *arrays[1:])
