"""AFDC/Hopf fed from any MORF joint: the builder passes the joint's command phase and φ range."""

import math

import numpy as np
import pytest

from morf_drake.build import build_scenario
from morf_drake.scenario import scenario_from_yaml
from morf_drake.simulation import simulate

STAND = """
duration: {duration}
robot: {{name: morf, on_stand: true}}
controller:
  pattern: {pattern}
  phi0: 0.3
  tracking_error: {{joints: [{joint}]}}
  adaptation: !{mechanism} {{phi_min: 0.05, phi_max: 0.5}}
"""


@pytest.mark.parametrize("mechanism", ["Afdc", "HopfAfo"])
@pytest.mark.parametrize(
    ("joint", "psi"),
    [("BC0", 0.0), ("BC1", math.pi), ("BC3", 0.0), ("BC4", math.pi), ("CF0", None)],
)
def test_builder_gives_the_fed_back_joints_command_phase_and_phi_range(mechanism, joint, psi):
    sc = scenario_from_yaml(
        STAND.format(duration=1.0, pattern="cpg", mechanism=mechanism, joint=joint)
    )
    built = build_scenario(sc)
    cpg = built.cpg
    ctx = cpg.CreateDefaultContext()
    if psi is None:  # a CF joint is driven by o1 alone: a quarter period from o0
        assert abs(cpg.get_parameter(ctx, "input_phase")) == pytest.approx(math.pi / 2)
    else:
        assert cpg.get_parameter(ctx, "input_phase") == pytest.approx(psi)
    assert cpg.get_parameter(ctx, "phi_min") == 0.05
    assert cpg.get_parameter(ctx, "phi_max") == 0.5


def test_rbf_pattern_delayed_tripod_legs_get_half_a_period():
    for joint, psi in (("BC0", 0.0), ("BC1", math.pi), ("FT5", math.pi), ("CF4", 0.0)):
        sc = scenario_from_yaml(
            STAND.format(duration=1.0, pattern="cpg_rbf", mechanism="Afdc", joint=joint)
        )
        cpg = build_scenario(sc).cpg
        assert cpg.get_parameter(cpg.CreateDefaultContext(), "input_phase") == pytest.approx(psi)


def test_afdc_fed_by_middle_leg_follows_bc0_on_the_stand():
    """BC1 (delayed tripod) no longer drives φ away: it tracks the BC0-fed run."""
    phis = {}
    for joint in ("BC0", "BC1"):
        sc = scenario_from_yaml(
            STAND.format(duration=8.0, pattern="cpg", mechanism="Afdc", joint=joint)
        )
        phis[joint] = simulate(build_scenario(sc))["phi"]
    assert 0.05 <= phis["BC1"].min() and phis["BC1"].max() <= 0.5
    assert np.abs(phis["BC1"] - phis["BC0"]).max() < 0.02
