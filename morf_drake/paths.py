"""Where bundled resources and the optional reference material live."""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path


def models_dir() -> Path:
    """Folder of the installed robot descriptions (the repository's ``urdf/``)."""
    return Path(str(resources.files("morf_drake.models")))


def scenarios_dir() -> Path:
    """Folder of the bundled scenario files (the repository's ``diagrams/``)."""
    return Path(str(resources.files("morf_drake.scenarios")))


def studies_dir() -> Path:
    """Folder of the bundled study files (the repository's ``studies/``)."""
    return Path(str(resources.files("morf_drake.studies")))


def policies_dir() -> Path:
    """Folder of the bundled policy files (``morf_drake/learning/policies``).

    Found from the package root, so that looking up a bundled policy does not
    import ``morf_drake.learning``.
    """
    return Path(str(resources.files("morf_drake").joinpath("learning", "policies")))


def tasks_dir() -> Path:
    """Folder of the bundled learning task files (``morf_drake/learning/tasks``)."""
    return Path(str(resources.files("morf_drake").joinpath("learning", "tasks")))


def reference_dir() -> Path | None:
    """The reference material folder (``shared/reference`` beside the checkout).

    ``MORF_DRAKE_REFERENCE`` overrides the location. Returns ``None`` when the
    folder is absent; callers (tests, cross-checks) must then skip.
    """
    env = os.environ.get("MORF_DRAKE_REFERENCE")
    candidates = [Path(env)] if env else []
    repo_root = Path(__file__).resolve().parent.parent
    candidates.append(repo_root.parent / "shared" / "reference")
    candidates.append(Path.cwd().parent / "shared" / "reference")
    for c in candidates:
        if c.is_dir():
            return c
    return None


def reference_file(rel: str) -> Path:
    """The file ``rel`` inside the reference material folder (``reference:REL`` names).

    When the folder is absent the path lies under ``<reference folder absent>``
    (so that "file not found" messages say why).
    """
    ref = reference_dir()
    return (ref / rel) if ref is not None else Path("<reference folder absent>") / rel


def bundled_yaml(name, folder: Path) -> Path | None:
    """The bundled file ``folder/NAME.yaml`` for a bare name (``.yaml`` optional), or None.

    A name with a ``/`` is a path, never a bundled file; scenarios, studies
    and learning tasks are all looked up this way.
    """
    text = str(name)
    if "/" in text:
        return None
    bundled = Path(folder) / (text if text.endswith(".yaml") else f"{text}.yaml")
    return bundled if bundled.is_file() else None


def bundled_folders() -> dict[str, Path]:
    """The bundled resource folders by kind: scenario, study, task, policy."""
    return {
        "scenario": scenarios_dir(),
        "study": studies_dir(),
        "task": tasks_dir(),
        "policy": policies_dir(),
    }


#: What :func:`display_name` appends to a bundled file's name.
BUNDLED_SUFFIX = " (bundled)"


def display_name(path) -> str:
    """How messages name a file: ``quickstart (bundled)`` for a bundled one, else the path.

    A bundled scenario, study, task or policy lives inside the installed
    package (site-packages), a place a user does not edit and need not see.
    """
    p = Path(path)
    try:
        resolved = p.resolve()
    except OSError:
        return str(p)
    for folder in bundled_folders().values():
        try:
            if resolved.parent == folder.resolve():
                return f"{p.stem}{BUNDLED_SUFFIX}"
        except OSError:
            continue
    return str(p)


def bundled_names(folder: Path, suffix: str = ".yaml") -> list[str]:
    """The names (file stems) of the bundled files in ``folder``, sorted."""
    return sorted(p.stem for p in Path(folder).glob(f"*{suffix}") if not p.stem.startswith("_"))
