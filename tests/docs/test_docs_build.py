"""The documentation site builds with no warning, and its Python snippets run."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_mkdocs_builds_strictly_offline(tmp_path):
    pytest.importorskip("mkdocstrings", reason='the docs tools: pip install -e ".[docs]"')
    site = tmp_path / "site"
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", "mkdocs.yml", "-d", site],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert "WARNING" not in proc.stderr, proc.stderr[-4000:]
    api = (site / "api" / "systems.html").read_text(encoding="utf-8")
    assert "SO2Oscillator" in api and "DualIntegralLearner" in api
    assert "cpg_gait" in (site / "api" / "composing.html").read_text(encoding="utf-8")
    reference = (site / "scenario_reference.html").read_text(encoding="utf-8")
    assert "controller.tracking_error.forward_model_delay" in reference
    assert (site / "images" / "quickstart_overview.png").is_file()
    for page in site.rglob("*.html"):  # the site works offline: nothing from a CDN
        assert "cdnjs" not in page.read_text(encoding="utf-8"), page
    # The API reference: a page per layer a user calls, docstring roles as links.
    for name in ("systems", "robots", "scenarios", "studies", "learning", "viz", "monitor"):
        html = (site / "api" / f"{name}.html").read_text(encoding="utf-8")
        assert not re.search(r":(func|class|meth|attr|data|mod):<code>", html), name
        assert "autorefs-internal" in html or "autorefs-external" in html, name
    monitor = (site / "api" / "monitor.html").read_text(encoding="utf-8")
    assert 'href="#morf_drake.monitor.RunMonitor"' in monitor
    assert "Dual Integral Learner" in (site / "mechanisms.html").read_text(encoding="utf-8")


@pytest.mark.parametrize("page", ["getting_started.md", "concepts.md"])
def test_python_snippets_in_the_guide_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # as a user would, outside the checkout
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "docs" / page).read_text(), re.S)
    assert blocks
    for code in blocks:
        scope: dict = {}
        exec(compile(code, f"docs/{page}", "exec"), scope)  # noqa: S102
    if page == "concepts.md":  # a faster CPG walks farther in the same 5 s
        assert scope["x_faster"][-1] > scope["x"][-1] > 0.3


def test_readme_python_examples_run_outside_the_checkout(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert len(blocks) >= 2
    scopes = []
    for code in blocks:
        scopes.append({})
        exec(compile(code, "README.md", "exec"), scopes[-1])  # noqa: S102
    runs = scopes[1]
    assert runs["runner"].runs == 2
    assert runs["table"]["phi"][-1] != runs["table_2"]["phi"][-1]  # the new bias acted
