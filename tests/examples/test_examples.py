"""Every script in examples/ runs with MORF_DRAKE_QUICK=1 from a fresh folder, writing its outputs.

Each example runs from a new temporary folder (not the checkout), as a user
who copied the script would run it. One (:data:`IN_A_PROCESS`) runs as a real
``python script.py`` process; the others run in the test's own process
(``runpy.run_path`` as ``__main__``), which saves each a Python start and the
pydrake and project imports (about a second of CPU) and checks the same files.
Example 3 (the hand-wired MORF + SO(2) + DIL Diagram) is also held to its
promise: no scenario file, under 80 lines, and the quickstart's φ
trajectory with the same settings within 1 %.
"""

import os
import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SCRIPTS = sorted(EXAMPLES.glob("[0-9][0-9]_*.py"))

#: Files each example must write into results/examples/<its name>/.
EXPECTED = {
    "01_so2_frequency": ["so2_frequency.png", "frequency.csv"],
    "02_dl_vs_dil": ["dl_vs_dil.png"],
    "03_hand_wired_morf": ["hand_wired_morf.png", "phi.csv"],
    "04_custom_module": ["custom_module.png"],
    "05_frequency_sweep": ["frequency_sweep.png", "results.csv"],
    "06_learn_base_gait": ["learn_base_gait.png", "base_gait_policy.json", "distance.txt"],
    "07_meshcat_replay": ["replay.html"],
}


#: The example run as a real process (the cheapest one).
IN_A_PROCESS = "01_so2_frequency"


def _run(script: Path, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "MORF_DRAKE_QUICK": "1", "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, str(script)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_the_examples_are_there():
    names = [s.stem for s in SCRIPTS]
    assert set(EXPECTED) <= set(names), sorted(set(EXPECTED) - set(names))
    for script in SCRIPTS:
        assert "# %%" in script.read_text(), f"{script.name}: no notebook cells"


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_example_runs_quickly_and_writes_its_outputs(script, tmp_path, monkeypatch):
    if script.stem == IN_A_PROCESS:
        proc = _run(script, tmp_path)
        assert proc.returncode == 0, proc.stderr[-3000:]
    else:
        _run_here(script, tmp_path, monkeypatch)
    out = tmp_path / "results" / "examples" / script.stem
    written = sorted(p.name for p in out.iterdir()) if out.is_dir() else []
    for name in EXPECTED.get(script.stem, []):
        assert name in written, f"{script.name} did not write {name} (wrote {written})"
    figures = [out / n for n in written if n.endswith((".png", ".html"))]
    assert figures, f"{script.name} wrote no figure or replay"
    for f in figures:
        head = f.read_bytes()[:8]
        if f.suffix == ".png":
            assert head == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 10_000, f
        else:
            assert "meshcat" in f.read_text(encoding="utf-8")[:200_000].lower(), f
    if script.stem == "03_hand_wired_morf":
        _check_hand_wired_matches_quickstart(script, out / "phi.csv")
    if script.stem == "06_learn_base_gait":
        _check_learned_policy(out)


def _run_here(script: Path, cwd: Path, monkeypatch) -> None:
    """Run ``script`` as ``__main__`` in this process, from ``cwd``, as :func:`_run` would."""
    import matplotlib
    import matplotlib.pyplot as plt

    monkeypatch.setenv("MORF_DRAKE_QUICK", "1")
    monkeypatch.chdir(cwd)
    monkeypatch.setattr("sys.argv", [str(script)])
    backend = matplotlib.get_backend()
    matplotlib.use("Agg")
    try:
        runpy.run_path(str(script), run_name="__main__")
    finally:
        plt.close("all")
        matplotlib.use(backend)


def _check_learned_policy(out: Path) -> None:
    """The quick run's table, the saved best policy and the reloaded run agree."""
    from morf_drake.learning import read_learning_csv, read_policy

    columns = read_learning_csv(out / "run" / "learning.csv")
    # QUICK: 2 iterations (σ = 0 baseline, then exploring) × 4 roll-outs.
    assert list(columns["iteration"]) == [0, 0, 0, 0, 1, 1, 1, 1]
    assert np.all(columns["sigma"][:4] == 0) and np.all(columns["sigma"][4:] > 0)
    policy = read_policy(out / "base_gait_policy.json")
    best = read_policy(out / "run" / "policy.json")
    np.testing.assert_array_equal(policy.base_weights, best.base_weights)
    assert policy.metadata["reward_value"] == np.max(columns["reward"])
    distance = float((out / "distance.txt").read_text())
    assert np.isfinite(distance) and abs(distance) < 1.0


def _check_hand_wired_matches_quickstart(script: Path, phi_csv: Path) -> None:
    from morf_drake.build import build_scenario
    from morf_drake.scenario import load_scenario
    from morf_drake.simulation import simulate

    text = script.read_text()
    assert len(text.splitlines()) < 80
    assert "load_scenario" not in text and ".yaml" not in text and "build_scenario" not in text
    mine = np.loadtxt(phi_csv, delimiter=",", skiprows=1)
    duration = float(mine[-1, 0])
    assert duration >= 11.0, "the quick run must reach into the supply drop (10 s)"
    reference = simulate(build_scenario(load_scenario("quickstart", duration=duration)))
    np.testing.assert_allclose(mine[:, 0], reference["time"])
    deviation = np.max(np.abs(mine[:, 1] - reference["phi"]) / reference["phi"])
    assert deviation <= 0.01, f"phi differs from the quickstart's by {deviation:.2%}"
    # The adapter acted: φ left φ0 after the start delay.
    assert abs(reference["phi"][-1] - reference["phi"][0]) > 0.05
