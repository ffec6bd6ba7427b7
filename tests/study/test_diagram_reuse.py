"""A worker reuses a Diagram across points by setting the Context: same result as a rebuild."""

import numpy as np
import pytest

from morf_drake.context_values import structure_key
from morf_drake.study import worker
from morf_drake.study.spec import resolve_scenario_file


def _scenario(name, overrides):
    return worker.load_point_scenario(resolve_scenario_file(name), overrides)


def _same(a, b):
    return [k for k in b if not np.array_equal(a[k], b[k])]


@pytest.mark.parametrize(
    "name, first, second",
    [
        (
            "sled_light_none",
            ["controller.phi0=0.3"],
            ["controller.phi0=0.2", "controller.alpha=1.02"],
        ),
        (
            "sled_light_dil",
            ["controller.phi0=0.3", "controller.adaptation.bias=0.02"],
            [
                "controller.phi0=0.2",
                "controller.adaptation.bias=0.1",
                "controller.adaptation.start_delay_steps=5",
                "controller.adaptation.phi_min=0.1",
                "controller.adaptation.phi_max=0.5",
            ],
        ),
        (
            "sled_light_afdc",
            ["controller.phi0=0.3"],
            ["controller.phi0=0.2", "controller.adaptation.phase_shift=0.5"],
        ),
        (
            "sled_light_dil",
            ["perturbations.sensor_noise_variance=0.05", "seed=3"],
            ["perturbations.sensor_noise_variance=0.01", "seed=5"],
        ),
        (
            "morf_supply_drop_dil",
            ["controller.phi0=0.2", "controller.warmup_steps=30"],
            ["controller.phi0=0.25", "controller.warmup_steps=30"],
        ),
    ],
)
def test_reused_diagram_gives_the_rebuilt_result_bit_for_bit(name, first, second):
    common = ["duration=0.6", "perturbations.current=[]"]
    worker.runners.clear()
    a = _scenario(name, common + first)
    b = _scenario(name, common + second)
    worker.simulate_point(a)
    before = dict(worker.stats)
    reused, _ = worker.simulate_point(b)
    assert worker.stats["reuses"] == before["reuses"] + 1
    assert worker.stats["builds"] == before["builds"]
    rebuilt, _ = worker.simulate_point(b, reuse=False)
    assert _same(reused, rebuilt) == []
    # ... and the second point is not the first one's result.
    first_again, _ = worker.simulate_point(a, reuse=False)
    assert _same(reused, first_again) != []


def test_structure_changes_rebuild():
    worker.runners.clear()
    common = ["duration=0.2"]
    keys = {
        structure_key(_scenario("sled_light_dil", common + ov))
        for ov in (["controller.phi0=0.2"], ["controller.phi0=0.3"], ["seed=9"])
    }
    assert len(keys) == 1
    for ov in (
        ["perturbations.supply=[{time: 0.1, voltage: 12.0}]"],
        ["controller.adaptation.parameter_set=paper2_morf"],
        ["perturbations.sensor_noise_variance=0.05"],
        ["robot.name=sled_heavy"],
    ):
        assert structure_key(_scenario("sled_light_dil", common + ov)) not in keys, ov
