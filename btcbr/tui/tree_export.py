"""Export the tree on screen — as it is now, substitutions included — through the compiler's
Graphviz exporter (`btcbr.compile.dot`): the .dot file always, the .svg when `dot` is
installed (otherwise the compiler's one-line error says so and the .dot is still written)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from btcbr.core.errors import BtcbrError


def export_tree(task: Any, directory: Path, stem: str) -> list[Path]:
    from btcbr.compile import dot

    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise BtcbrError(f"cannot create the export folder: {error.strerror}",
                         "give --export-dir a writable folder", path=str(directory)) from None
    return dot.write(task.tree.root, directory / f"{stem}.svg")
