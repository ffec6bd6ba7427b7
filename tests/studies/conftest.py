"""Shared by the study tests: the command line of a study's short variant."""

from pathlib import Path

import pytest

STUDIES = Path(__file__).resolve().parents[2] / "studies"


def short_variant_argv(study: str, out: Path, sets: list[str]) -> list[str]:
    """``morf-drake study studies/STUDY --out OUT``, serial and quiet, ``--set`` each of SETS."""
    argv = ["study", str(STUDIES / study), "--out", str(out), "--workers", "1", "--no-progress"]
    for item in sets:
        argv += ["--set", item]
    return argv


@pytest.fixture
def study_argv():
    return short_variant_argv
