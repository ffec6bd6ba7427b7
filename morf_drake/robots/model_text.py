"""Robot model files added to a plant from their text.

``Parser.AddModels(file)`` and ``Parser.AddModelsFromString(text, "sdf")`` give
the same model instance (bodies, joints, geometries and their order), but on
Drake 1.51 the file route costs about ten times as much: about 35 ms against
4 ms for MORF's 24 kB SDF (``benchmarks/model_parse.py`` prints both). A
scenario build parses its robot once, a test suite or a sweep hundreds of
times, so the shipped models are read once per process and parsed from their
text. Relative URIs would then have no base folder: the shipped models use
none (only primitive shapes), and :func:`add_model_file` refuses a file that
has one rather than resolving it differently.
"""

from __future__ import annotations

import functools
import re
from pathlib import Path

#: File suffixes Drake's parser reads, by the type name AddModelsFromString takes.
MODEL_TYPES = {".sdf": "sdf", ".urdf": "urdf", ".xml": "xml"}

_RELATIVE_URI = re.compile(r"<uri>\s*(?![a-z]+://)", re.IGNORECASE)


@functools.lru_cache(maxsize=32)
def _model_text(path: str, mtime_ns: int) -> str:
    """The text of ``path`` (cached per file version: ``mtime_ns`` is part of the key)."""
    del mtime_ns  # only the cache key
    return Path(path).read_text(encoding="utf-8")


def model_text(path: str | Path) -> str:
    """The text of the model file ``path``, read once per version of the file."""
    path = Path(path).resolve()
    return _model_text(str(path), path.stat().st_mtime_ns)


def add_model_file(parser, path: str | Path) -> list:
    """``parser.AddModels(path)``, parsed from the file's text; returns the model instances.

    Raises ValueError for a suffix Drake does not parse, or a file with a
    relative ``<uri>`` (it would resolve against no folder).
    """
    path = Path(path)
    kind = MODEL_TYPES.get(path.suffix.lower())
    if kind is None:
        raise ValueError(f"model file {path.name!r}: suffix must be one of {sorted(MODEL_TYPES)}")
    text = model_text(path)
    if _RELATIVE_URI.search(text):
        raise ValueError(
            f"model file {path.name!r} has a relative <uri>; give package:// or file:// URIs"
        )
    return parser.AddModelsFromString(text, kind)


__all__ = ["MODEL_TYPES", "add_model_file", "model_text"]
