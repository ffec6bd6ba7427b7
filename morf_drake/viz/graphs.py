"""Drawings of Diagrams' system graphs."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

from morf_drake.validation import check_int


def write_diagram_svg(diagram, filename: Path, max_depth: int = 1) -> Path:
    """Render ``diagram.GetGraphvizString(max_depth)`` to an SVG file with Graphviz.

    Also writes the Graphviz source beside it (``.dot``). Needs the ``dot``
    program (Debian/Ubuntu: ``apt-get install graphviz``); without it a
    ``FileNotFoundError`` says so. ``max_depth`` must be ≥ 0 (a ``ValueError``
    names it otherwise; Drake itself would only assert).
    """
    max_depth = check_int("max_depth", max_depth, 0)
    filename = Path(filename)
    filename.parent.mkdir(parents=True, exist_ok=True)
    dot_source = diagram.GetGraphvizString(max_depth=max_depth)
    filename.with_suffix(".dot").write_text(dot_source)
    dot = shutil.which("dot")
    if dot is None:
        raise FileNotFoundError(
            "the Graphviz program 'dot' is needed to draw SVG (apt-get install graphviz); "
            f"the graph source was written to {filename.with_suffix('.dot')}"
        )
    svg = subprocess.run(
        [dot, "-Tsvg"], input=dot_source.encode(), capture_output=True, check=True
    ).stdout
    filename.write_bytes(svg)
    return filename
