"""RTDL, the Robot Task Description Language: the model, hardened load/dump, semantic checks."""

from typing import TYPE_CHECKING

from btcbr.core import lazy
from btcbr.rtdl.expand import expand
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
from btcbr.rtdl.source import SourceMap

if TYPE_CHECKING:
    from btcbr.rtdl.checks import check_case, check_references
    from btcbr.rtdl.io import dump, load, load_with_source, schema
    from btcbr.rtdl.validate import load_library, validate_paths

# Reading and checking files (lxml, xmlschema) loads on first use; the model is plain dataclasses.
__getattr__, __dir__ = lazy.exports(__name__, {
    "checks": ("check_case", "check_references"),
    "io": ("dump", "load", "load_with_source", "schema"),
    "validate": ("load_library", "validate_paths"),
})

__all__ = [
    "RTDL_NAMESPACE", "RTDL_VERSION", "AtomicAction", "Case", "Context", "Metadata", "Recovery",
    "RtdlErrors", "Source", "SourceMap", "SubTask", "check_case", "check_references", "dump",
    "expand", "load", "load_library", "load_with_source", "schema", "validate_paths",
]
