"""Command lines of the thesis studies' short variants (as CI runs them)."""

from pathlib import Path

STUDIES = Path(__file__).resolve().parents[2] / "studies"


def study_argv(name: str, out: Path, sets: list[str], workers: int = 1) -> list[str]:
    """``morf-drake study studies/NAME --out OUT --workers N --no-progress --set ...``.

    One worker runs the points in the test's process (pytest-xdist already
    spreads the tests over the cores).
    """
    argv = ["study", str(STUDIES / name), "--out", str(out), "--workers", str(workers)]
    argv.append("--no-progress")
    for item in sets:
        argv += ["--set", item]
    return argv
