"""The two pattern generators of a scenario agree: CPG gait and designed CPG-RBF weights."""

import numpy as np
import pytest

from morf_drake.build import build_scenario
from morf_drake.scenario import scenario_from_yaml
from morf_drake.simulation import simulate

YAML = """
duration: 4.0
robot: {name: morf}
controller:
  pattern: %s
  phi0: 0.2
  adaptation: !NoAdaptation {}
"""


@pytest.fixture(scope="module")
def runs():
    return {p: simulate(build_scenario(scenario_from_yaml(YAML % p))) for p in ("cpg", "cpg_rbf")}


def test_designed_rbf_weights_reproduce_the_cpg_gait(runs):
    a, b = runs["cpg"], runs["cpg_rbf"]
    late = a["time"] > 1.0
    for joint in ("BC0", "CF0", "FT0", "BC3", "CF1"):
        col = f"target_{joint}"
        span = np.ptp(a[col][late]) or 1.0
        # The RBF fit at the reference centre phi stays within 5 % of the
        # pattern's span at phi = 0.2 (the RBF pattern scales with phi).
        assert np.max(np.abs(a[col][late] - b[col][late])) < 0.05 * max(span, 0.1), joint


def test_both_patterns_walk_forward(runs):
    for pattern, table in runs.items():
        dx = table["body_x"][-1] - table["body_x"][0]
        assert dx > 0.4, (pattern, dx)  # ≈ 0.2 m/s at phi = 0.2


def test_warmup_runs_the_cpg_ahead():
    from morf_drake.systems.so2 import SO2_REFERENCE_INITIAL_STATE, so2_step

    text = YAML % "cpg" + "  warmup_steps: 37\n"
    text = text.replace("duration: 4.0", "duration: 0.1")
    table = simulate(build_scenario(scenario_from_yaml(text)))
    o = np.array(SO2_REFERENCE_INITIAL_STATE)
    for _ in range(37):
        o = so2_step(o, 0.2, 1.01)
    assert table["cpg_o0"][0] == pytest.approx(o[0]) and table["cpg_o1"][0] == pytest.approx(o[1])


def test_warmup_needs_the_so2_cpg():
    from morf_drake.scenario import ScenarioError

    text = (YAML % "cpg").replace("!NoAdaptation {}", "!Afdc {}") + "  warmup_steps: 5\n"
    with pytest.raises(ScenarioError, match="warmup_steps"):
        build_scenario(scenario_from_yaml(text))


def _enable_at(built, module, times):
    motor = built.motor
    context = built.diagram.CreateDefaultContext()
    out = []
    for t in times:
        context.SetTime(t)
        port = motor.GetInputPort(f"enable_{module}")
        out.append(float(port.Eval(motor.GetMyContextFromRoot(context))[0]))
    return out


def test_module_windows_switch_modules_online():
    text = (YAML % "cpg_rbf") + (
        "perturbations:\n  modules:\n"
        "    - {module: obstacle, start: 1.0, end: 2.0, enabled: false}\n"
        "    - {module: tilt, start: 1.0, end: 2.0, enabled: true}\n"
    )
    built = build_scenario(scenario_from_yaml(text))
    assert _enable_at(built, "obstacle", [0.5, 1.5, 2.5]) == [1.0, 0.0, 1.0]
    assert _enable_at(built, "tilt", [0.5, 1.5, 2.5]) == [0.0, 1.0, 0.0]


def test_module_windows_need_the_rbf_pattern():
    from morf_drake.scenario import ScenarioError

    text = (YAML % "cpg") + "perturbations:\n  modules: [{module: obstacle, start: 1, end: 2}]\n"
    with pytest.raises(ScenarioError, match="cpg_rbf"):
        scenario_from_yaml(text)
