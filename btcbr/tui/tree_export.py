"""Export the tree on screen (as it is now, substitutions included) through the compiler's
exporters: dot always, SVG when Graphviz's `dot` is installed."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def export_tree(task: Any, directory: Path, stem: str) -> list[Path]:
    from btcbr.compile import export  # the compiler's exporters

    directory.mkdir(parents=True, exist_ok=True)
    dot_path = directory / f"{stem}.dot"
    svg_path = directory / f"{stem}.svg"
    export.write_dot(task, dot_path)
    written = [dot_path]
    export.write_svg(task, svg_path)
    written.append(svg_path)
    return written
