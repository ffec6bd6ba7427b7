"""AFDC's learning rate is a scenario field (Paper II ran AFDC with 8)."""

import pytest

from morf_drake.build import build_scenario
from morf_drake.scenario import ScenarioError, load_scenario, validate_scenario
from morf_drake.systems.afdc import AFDC_FORMS, AfdcOscillator


def test_the_learning_rate_reaches_the_oscillator_and_is_range_checked():
    sc = load_scenario("sled_light_afdc", ["controller.adaptation.learning_rate=8"])
    built = build_scenario(sc)
    cpg = next(s for s in built.diagram.GetSystems() if isinstance(s, AfdcOscillator))
    ctx = cpg.CreateDefaultContext()
    assert cpg.get_parameter(ctx, "learning_rate") == 8.0
    # Unset, the model's form keeps its own rate.
    assert load_scenario("sled_light_afdc").controller.adaptation.learning_rate == (
        AFDC_FORMS["homeostatic"].learning_rate
    )
    sc.controller.adaptation.learning_rate = -1.0
    with pytest.raises(ScenarioError, match=r"controller\.adaptation\.learning_rate"):
        validate_scenario(sc, warn=False)
