"""A plant with ``use_sampled_output_ports: false``: the log sinks, the monitor and rewards work.

Sampling decides what the plant's output ports report (the values of the
last step, or values computed from the current state when read); it does not
change the discrete update. So an open-loop run moves the same either way,
and everything that reads a plant output (the shared log sink, the run
monitor, the contact flags the module rewards read) must still run and give
the same numbers, up to the contact flags at a contact's first or last
sample (the last step's contacts, or the current state's).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from morf_drake.build import build_scenario
from morf_drake.build_modules import ModuleSensing, module_scenario
from morf_drake.learning.module_rewards import module_reward
from morf_drake.learning.rewards import RewardSettings, base_walking_reward
from morf_drake.monitor import RunStatus
from morf_drake.policy.designed_gait import designed_base_weights
from morf_drake.scenario import apply_overrides, scenario_from_yaml
from morf_drake.simulation import simulate

WALK = (
    "duration: 1.6\nrobot: {name: morf, time_step: 0.008}\n"
    "controller: {pattern: cpg, phi0: 0.25, hold_time: 0.3}\n"
)
#: Columns computed from the logged state and targets (the motion itself).
MOTION = ["body_x", "body_y", "body_z", "body_roll", "position_BC0", "position_FT5", "foot3_z"]


def _sampled(sc, sampled: bool):
    return apply_overrides(sc, [f"robot.plant.use_sampled_output_ports={str(sampled).lower()}"])


def _walk(sampled: bool):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        built = build_scenario(_sampled(scenario_from_yaml(WALK), sampled))
    assert built.robot.plant.has_sampled_output_ports() is sampled
    return built, simulate(built)


@pytest.fixture(scope="module")
def walks():
    return {s: _walk(s) for s in (True, False)}


def test_the_log_sinks_give_every_column_and_the_same_motion(walks):
    (_, on), (_, off) = walks[True], walks[False]
    assert list(off) == list(on)
    for name in off:
        assert np.all(np.isfinite(np.asarray(off[name], float))), name
    for name in MOTION:
        np.testing.assert_allclose(off[name], on[name], atol=1e-9, err_msg=name)


def test_the_monitor_watches_a_run_without_sampled_outputs(walks):
    built, table = walks[False]
    assert built.run_monitor is not None
    assert built.run_monitor.monitor.status is RunStatus.OK
    assert table["time"][-1] == pytest.approx(1.6)


def test_the_walking_reward_is_the_same_without_sampled_outputs(walks):
    settings = RewardSettings(start=0.8)
    on = base_walking_reward(walks[True][1], settings)
    off = base_walking_reward(walks[False][1], settings)
    assert on["distance"] > 0.01  # it walked
    assert off == pytest.approx(on, rel=1e-9, abs=1e-12)


def test_foot_contacts_and_the_module_reward_without_sampled_outputs():
    rng = np.random.default_rng(7)
    weights = {"obstacle": 0.3 * rng.standard_normal((3, 20))}
    tables = {}
    for sampled in (True, False):
        sc = _sampled(module_scenario(1.6, hold_time=0.3, time_step=0.008), sampled)
        built = build_scenario(
            sc,
            scenes="plate",
            sensing=ModuleSensing(roll_sign=-1.0, heading_sign=-1.0),
            modules=("obstacle",),
            base_weights=designed_base_weights(),
            module_weights=weights,
        )
        tables[sampled] = simulate(built)
    on, off = tables[True], tables[False]
    flags = np.array([off[f"foot_in_contact_{k}"] for k in range(6)])
    assert set(np.unique(flags)) <= {0.0, 1.0}
    assert flags.mean() > 0.2  # the feet touch the ground in the flags
    same = flags == np.array([on[f"foot_in_contact_{k}"] for k in range(6)])
    assert same.mean() > 0.95  # they differ only at a contact's first or last sample
    assert module_reward(off, "obstacle") == pytest.approx(module_reward(on, "obstacle"))
