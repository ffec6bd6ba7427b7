"""The modules, robot models and scenarios ship inside the package (non-editable installs)."""

import importlib.metadata
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from morf_drake.paths import models_dir, scenarios_dir

ROOT = Path(__file__).resolve().parent.parent


def test_bundled_resources_resolve_to_the_repository_folders():
    assert (models_dir() / "package.xml").is_file()
    assert (models_dir() / "morf" / "morf.sdf").is_file()
    assert (scenarios_dir() / "quickstart.yaml").is_file()


def _has_build_backend() -> bool:
    """setuptools >= 77 and wheel installed here (pyproject.toml's [build-system] needs)."""
    try:
        major = int(importlib.metadata.version("setuptools").split(".")[0])
        importlib.metadata.version("wheel")
    except importlib.metadata.PackageNotFoundError:
        return False
    return major >= 77


def test_wheel_contains_every_module_model_and_scenario(tmp_path):
    # Built from a clean copy of the sources: setuptools reuses a checkout's build/
    # folder, where files of an earlier build would hide a package left out now.
    src = tmp_path / "src"
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info")
    for name in ("morf_drake", "urdf", "diagrams", "studies"):
        shutil.copytree(ROOT / name, src / name, ignore=ignore)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    # The dev extra installs the build backend; with it here no isolated build
    # environment is made (and filled from the package index) for the test.
    isolation = ["--no-build-isolation"] if _has_build_backend() else []
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "-q",
            *isolation,
            "-w",
            str(tmp_path),
            str(src),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    if proc.returncode != 0 and "No matching distribution" in proc.stderr:
        pytest.skip("the build backend (setuptools) could not be fetched from the package index")
    assert proc.returncode == 0, proc.stderr
    (wheel,) = tmp_path.glob("morf_drake-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    expected = [
        f"morf_drake/models/{p.relative_to(ROOT / 'urdf').as_posix()}"
        for p in (ROOT / "urdf").rglob("*")
        if p.suffix in {".sdf", ".urdf", ".xml"}
    ]
    expected += [f"morf_drake/scenarios/{p.name}" for p in (ROOT / "diagrams").glob("*.yaml")]
    # Every module of the package (pyproject.toml lists its subpackages one by one).
    expected += [
        p.relative_to(ROOT).as_posix()
        for p in (ROOT / "morf_drake").rglob("*.py")
        if "__pycache__" not in p.parts
    ]
    assert len(expected) >= 120
    missing = [e for e in expected if e not in names]
    assert not missing, f"not in the wheel: {missing}"
