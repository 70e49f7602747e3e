"""RTDL, the Robot Task Description Language: the model, hardened load/dump, semantic checks."""

from btcbr.rtdl.io import dump, load, load_with_source, schema
from btcbr.rtdl.model import (
    RTDL_NAMESPACE,
    RTDL_VERSION,
    AtomicAction,
    Case,
    Context,
    Metadata,
    Recovery,
    Source,
    SubTask,
)
from btcbr.rtdl.multierror import RtdlErrors

__all__ = [
    "RTDL_NAMESPACE", "RTDL_VERSION", "AtomicAction", "Case", "Context", "Metadata", "Recovery",
    "RtdlErrors", "Source", "SubTask", "dump", "load", "load_with_source", "schema",
]
