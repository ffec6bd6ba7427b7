"""Policy files by name: a path, a bundled policy's name or ``reference:REL``.

The bundled policies are the JSON files of ``morf_drake/learning/policies``
(:func:`morf_drake.paths.policies_dir`); ``base_walking_s1`` names
``base_walking_s1.json`` there. ``reference:REL`` names a file inside the
reference material folder (:func:`morf_drake.paths.reference_file`). Any
other text is a file path, relative ones taken from ``base_dir``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from morf_drake.paths import policies_dir, reference_file
from morf_drake.policy.files import read_policy, read_reference_job


def bundled_policies() -> list[str]:
    """The names of the bundled policies (sorted)."""
    return sorted(p.stem for p in policies_dir().glob("*.json"))


def resolve_policy_name(text: str, base_dir: str = "") -> Path:
    """A policy file from a path, a bundled policy's name or ``reference:REL``."""
    if text.startswith("reference:"):
        return reference_file(text[len("reference:") :])
    if "/" not in text and not text.endswith(".json"):
        bundled = policies_dir() / f"{text}.json"
        if bundled.is_file():
            return bundled
    p = Path(text).expanduser()
    if not p.is_absolute() and base_dir:
        p = Path(base_dir) / p
    return p


def canonical_policy_name(text: str, base_dir: str = "") -> str:
    """``text`` as a dumped task keeps it: ``reference:REL``, bundled names; files absolute."""
    path = resolve_policy_name(text, base_dir)
    if text.startswith("reference:") or path.parent == policies_dir():
        return text
    return str(path.resolve())


def read_base_weights(path: Path, num_kernels: int) -> tuple[np.ndarray, str]:
    """(base weights, motor encoding) of a project policy or a reference job file."""
    try:
        pol = read_policy(path)
        return np.asarray(pol.base_weights, dtype=float), pol.encoding
    except (ValueError, KeyError):
        job = read_reference_job(path, num_kernels=num_kernels)
        return np.asarray(job.base_weights, dtype=float), job.encoding


__all__ = [
    "bundled_policies",
    "canonical_policy_name",
    "read_base_weights",
    "resolve_policy_name",
]
