"""Every name the docs, the README and the examples import from the package imports from there.

The guide's snippets that run are checked by ``test_docs_build``; this reads
every ``from morf_drake… import …`` line of the Markdown pages (code blocks and
inline code alike) and of the examples, and every ``::: morf_drake.…`` API
reference, and imports each, so that a module moved inside the package cannot
leave a page pointing at where it used to be.
"""

import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = sorted((ROOT / "docs").rglob("*.md")) + [ROOT / "README.md"]
PAGES += sorted((ROOT / "examples").glob("*.py")) + sorted((ROOT / "studies").glob("*.md"))
FROM_IMPORT = re.compile(r"from (morf_drake(?:\.\w+)*) import (?:\(([^)]*)\)|([\w, ]+))")
API_REF = re.compile(r"^::: (morf_drake(?:\.\w+)*)\s*$", re.M)


def documented_imports(text: str) -> list[tuple[str, str]]:
    """(module, name) pairs of the ``from morf_drake… import a, b`` statements in ``text``."""
    out = []
    for m in FROM_IMPORT.finditer(text):
        listed = (m.group(2) if m.group(2) is not None else m.group(3)).replace("\n", " ")
        names = [n.strip().split(" as ")[0].strip() for n in listed.split(",")]
        out += [(m.group(1), n) for n in names if n]
    return out


def test_the_reader_finds_imports_and_ignores_prose():
    text = "x `from morf_drake.run import simulate` and\nfrom morf_drake import (a,\n b)\n"
    assert documented_imports(text) == [
        ("morf_drake.run", "simulate"),
        ("morf_drake", "a"),
        ("morf_drake", "b"),
    ]


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_documented_import_resolves(page):
    text = page.read_text(encoding="utf-8")
    missing = []
    for module, name in documented_imports(text):
        try:
            mod = importlib.import_module(module)
        except ImportError as e:
            missing.append(f"{module}: {e}")
            continue
        if not hasattr(mod, name):
            try:
                importlib.import_module(f"{module}.{name}")
            except ImportError:
                missing.append(f"{module}.{name}")
    for module in API_REF.findall(text):
        try:
            importlib.import_module(module)
        except ImportError:
            head, _, attr = module.rpartition(".")
            if not hasattr(importlib.import_module(head), attr):
                missing.append(module)
    assert missing == []
