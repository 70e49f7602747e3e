"""The retrieval feature schema (`btcbr/cases/features.toml`): features, weights, thresholds.

A case and a query are both reduced to the same named feature values here, so retrieval (query
vs cases) and retain (case vs cases) compare like with like. The file's comments document every
weight and rule; this module only reads and checks it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from btcbr.casebase.query import Query
from btcbr.core.errors import CaseBaseError
from btcbr.core.tomlfile import read_toml
from btcbr.paths import CASES_DIR
from btcbr.rtdl.model import Case

FEATURES_FILE = CASES_DIR / "features.toml"
KINDS = ("string", "time", "number")
_TIME = re.compile(r"^([01]?\d|2[0-3]):([0-5]\d)$")


@dataclass(frozen=True)
class Feature:
    name: str
    kind: str
    weight: float
    if_missing: float | None  # None: "spread" (weight spread over the stated features)
    low: float = 0.0  # number range
    high: float = 1.0


@dataclass(frozen=True)
class Schema:
    features: tuple[Feature, ...]
    related: float  # string distance of two related words
    fuzzy: float  # string distance = 1 - fuzzy * WRatio / 100
    max_distance: float
    novelty: float
    sequence_novelty: float
    min_length: int  # parsing: shorter words are never read as typos
    long_word: int  # from this length a typo may hold two edits (else one)
    category_distance: float  # a case of the category the command names: reused up to this

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.features)

    def of_kind(self, kind: str) -> tuple[Feature, ...]:
        return tuple(f for f in self.features if f.kind == kind)


def minutes(text: str) -> int | None:
    """'18:30' → 1110; '' or anything else → None (no time)."""
    m = _TIME.match(text.strip())
    return int(m.group(1)) * 60 + int(m.group(2)) if m else None


def case_values(case: Case) -> dict[str, str | int]:
    """A case's feature values by feature name (strings canonical, time 'HH:MM', counts int)."""
    return {"category": case.category, "object": case.object, "object_state": case.object_state,
            "container": case.container, "location": case.context.location,
            "user": case.context.user, "time": case.context.time,
            "num_subtasks": case.num_subtasks}


def query_values(query: Query) -> dict[str, str | int | None]:
    """A query's stated values; None for what the command did not say."""
    return {"category": query.category or None, "object": query.object or None,
            "object_state": query.object_state or None, "container": query.container or None,
            "location": query.location or None, "user": query.user or None,
            "time": query.time or None, "num_subtasks": None}


@cache
def load_schema(path: Path = FEATURES_FILE) -> Schema:
    where = str(path)
    raw, _ = read_toml(path, CaseBaseError, "features file", "restore btcbr/cases/features.toml")
    try:
        features = []
        for name, spec in raw["features"].items():
            kind = spec["kind"]
            if kind not in KINDS:
                raise CaseBaseError(f"feature {name}: kind '{kind}' is not one of "
                                    f"{', '.join(KINDS)}", "fix the file", path=where)
            missing = spec.get("if_missing", "spread")
            if missing != "spread" and not (isinstance(missing, int | float) and
                                            0 <= missing <= 1):
                raise CaseBaseError(f"feature {name}: if_missing must be \"spread\" or a "
                                    "distance in [0, 1]", "fix the file", path=where)
            weight = float(spec["weight"])
            if weight < 0:
                raise CaseBaseError(f"feature {name}: negative weight", "fix the file",
                                    path=where)
            features.append(Feature(name, kind, weight,
                                    None if missing == "spread" else float(missing),
                                    float(spec.get("min", 0)), float(spec.get("max", 1))))
        known = {"category", "object", "object_state", "container", "location", "user", "time",
                 "num_subtasks"}
        unknown = [f.name for f in features if f.name not in known]
        if unknown:
            raise CaseBaseError(f"unknown feature {unknown[0]}",
                                f"use one of {', '.join(sorted(known))}", path=where)
        total = sum(f.weight for f in features)
        if abs(total - 1.0) > 1e-6:
            raise CaseBaseError(f"weights add up to {total:g}, not 1", "fix the file",
                                path=where)
        sim, thr, prs = raw["similarity"], raw["thresholds"], raw["parse"]
        return Schema(tuple(features), float(sim["related"]), float(sim["fuzzy"]),
                      float(thr["max_distance"]), float(thr["novelty"]),
                      float(thr.get("sequence_novelty", 0.0)), int(prs["min_length"]),
                      int(prs["long_word"]), float(thr["category_distance"]))
    except KeyError as missing:
        raise CaseBaseError(f"missing key {missing}", "compare with the shipped file",
                            path=where) from None
    except (AttributeError, TypeError, ValueError) as error:  # a table, a number, as text …
        raise CaseBaseError(f"a value has the wrong type ({error})",
                            "compare with the shipped file", path=where) from None
