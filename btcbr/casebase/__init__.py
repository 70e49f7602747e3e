"""The Robot Task Case Database (paper Sec. IV.B): storage, command parsing, k-NN retrieval.

    cb = CaseBase.open(path)              # a file or postgresql:// URL; None: $BTCBR_DB
    matches = cb.retrieve(parse("Bring me a coke"), k=5)
    cb.similar_enough(matches[0])         # else ask for a demonstration: cb.teach(text, steps)
    cb.retain(executed_case)              # Stored(case_id) or Duplicate(nearest_id, distance)
                                          # (a fleet's server away: Queued(case_id), sent later)
"""

from typing import TYPE_CHECKING

from btcbr.casebase.command import parse
from btcbr.casebase.query import Query
from btcbr.core import lazy
from btcbr.core.errors import CaseBaseError

if TYPE_CHECKING:
    from btcbr.casebase.casebase import (
        CaseBase,
        CaseInfo,
        Duplicate,
        ImportReport,
        Match,
        Queued,
        Stored,
        default_path,
    )

# The case base itself (numpy, the RTDL schema) loads on first use: `btcbr --help` needs none.
__getattr__, __dir__ = lazy.exports(__name__, {
    "casebase": ("CaseBase", "CaseInfo", "Duplicate", "ImportReport", "Match", "Queued",
                 "Stored", "default_path"),
})

__all__ = ["CaseBase", "CaseBaseError", "CaseInfo", "Duplicate", "ImportReport", "Match", "Query",
           "Queued", "Stored", "default_path", "parse"]
