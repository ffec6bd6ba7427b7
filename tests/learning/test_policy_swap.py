"""perturbations.policy_swaps: CPG-RBF weights swapped online, between simulation segments.

A MORF run that starts with policy A and swaps to B at t = 1 s must give,
after the swap, exactly the joint targets (the motor layer's output) of a
run with B from the start: the CPG runs open loop (no adaptation), so its
state is the same in both runs, and only the weights differ. Before the swap
the targets are A's.
"""

import numpy as np
import pytest

from morf_drake.build import build_scenario
from morf_drake.layout import MORF_START_POSTURE
from morf_drake.learning import Policy, read_policy, write_policy
from morf_drake.policy.designed_gait import designed_base_weights
from morf_drake.robots import registry
from morf_drake.runner import Runner
from morf_drake.scenario import ScenarioError, dump_scenario, load_scenario, scenario_from_yaml
from morf_drake.simulation import simulate

SWAP = 1.0  # s, a controller tick (60 Hz)


@pytest.fixture(scope="module")
def policies(tmp_path_factory):
    folder = tmp_path_factory.mktemp("policies")
    a = designed_base_weights(
        20,
        0.04,
        bc_amplitude=registry.MORF_BC_AMPLITUDE,
        cf_offset=MORF_START_POSTURE[1],
        cf_lift=registry.MORF_CF_LIFT,
        ft_offset=registry.MORF_FT_OFFSET,
    )
    rng = np.random.default_rng(3)
    b = a + rng.normal(0.0, 0.05, a.shape)
    pa = write_policy(folder / "a.json", Policy(base_weights=a))
    pb = write_policy(folder / "b.json", Policy(base_weights=b))
    return pa, pb


def _scenario(policy, swaps=(), duration=2.0, extra=()):
    sets = [f"controller.policy.file={policy}", "controller.warmup_steps=60"]
    if swaps:
        items = ", ".join(f"{{time: {t}, file: '{f}'}}" for t, f in swaps)
        sets.append(f"perturbations.policy_swaps=[{items}]")
    return load_scenario("morf_reference_policy", sets + list(extra), duration=duration)


def _targets(table):
    cols = sorted(k for k in table if k.startswith("target_"))
    assert len(cols) == 18, cols
    return np.column_stack([table[c] for c in cols])


@pytest.fixture(scope="module")
def runs(policies):
    pa, pb = policies
    only_a = simulate(build_scenario(_scenario(pa)))
    only_b = simulate(build_scenario(_scenario(pb)))
    swapped = simulate(build_scenario(_scenario(pa, [(SWAP, pb)])))
    return only_a, only_b, swapped


def test_after_the_swap_the_motor_output_is_the_other_policys_exactly(runs):
    only_a, only_b, swapped = runs
    t = swapped["time"]
    np.testing.assert_array_equal(t, only_b["time"])
    after, before = t > SWAP + 1e-9, t < SWAP - 1e-9
    assert after.sum() > 50 and before.sum() > 50
    # The policies differ, so the check could fail.
    assert np.max(np.abs(_targets(only_a)[after] - _targets(only_b)[after])) > 0.01
    np.testing.assert_array_equal(_targets(swapped)[after], _targets(only_b)[after])
    np.testing.assert_array_equal(_targets(swapped)[before], _targets(only_a)[before])
    # Same CPG state in every run (open loop).
    np.testing.assert_array_equal(swapped["cpg_o0"], only_b["cpg_o0"])


def test_a_swap_between_the_1_s_chunks_takes_effect_at_its_own_time(policies, runs):
    """A swap at 1.25 s (the run advances in 1 s chunks): B's targets from 1.25 s on, not 2 s."""
    pa, pb = policies
    only_a, only_b, _ = runs
    late = 1.25  # a controller tick (75 steps), between the chunk ends (1 s, 1.5 s)
    swapped = simulate(build_scenario(_scenario(pa, [(late, pb)], duration=1.5)))
    t = swapped["time"]
    n = len(t)
    np.testing.assert_array_equal(t, only_b["time"][:n])
    before, after = t < late - 1e-9, t > late + 1e-9
    a, b = _targets(only_a)[:n], _targets(only_b)[:n]
    np.testing.assert_array_equal(_targets(swapped)[before], a[before])
    np.testing.assert_array_equal(_targets(swapped)[after], b[after])
    # After 1.25 s the two policies' targets differ: the check can fail.
    assert np.abs(a[after] - b[after]).max() > 1e-3


def test_a_reused_runner_starts_again_from_the_first_policy(policies, runs):
    pa, pb = policies
    only_a, _, swapped = runs
    runner = Runner(build_scenario(_scenario(pa, [(SWAP, pb)])))
    first, second = runner.run(), runner.run()
    np.testing.assert_array_equal(_targets(first), _targets(swapped))
    np.testing.assert_array_equal(_targets(second), _targets(swapped))
    motor = runner.built.motor
    weights = motor.get_base_weights(runner.context_of(motor))
    np.testing.assert_array_equal(weights, read_policy(pa).base_weights)


def test_relative_swap_files_survive_a_dump(policies):
    pa, pb = policies
    text = (
        "controller:\n  pattern: cpg_rbf\n  adaptation: !NoAdaptation {}\n"
        f"  policy: {{file: {pa.name}}}\n"
        f"perturbations:\n  policy_swaps: [{{time: 0.5, file: {pb.name}}}]\n"
    )
    sc = scenario_from_yaml(text, base_dir=str(pa.parent))
    again = scenario_from_yaml(dump_scenario(sc))
    assert again.perturbations.policy_swaps[0].file == str(pb)


def test_bad_swaps_name_the_field(policies, tmp_path):
    pa, pb = policies
    with pytest.raises(ScenarioError, match=r"perturbations\.policy_swaps\[0\]\.file"):
        build_scenario(_scenario(pa, [(0.5, tmp_path / "missing.json")]))
    semi = write_policy(
        tmp_path / "semi.json",
        Policy(base_weights=np.zeros((3, 3, 20)), encoding="semi_indirect"),
    )
    with pytest.raises(ScenarioError, match=r"policy_swaps\[0\]\.file.*semi_indirect"):
        build_scenario(_scenario(pa, [(0.5, semi)]))
    with pytest.raises(ScenarioError, match=r"policy_swaps\[1\]\.time"):
        _scenario(pa, [(0.8, pb), (0.5, pb)])
    with pytest.raises(ScenarioError, match=r"perturbations\.policy_swaps.*cpg_rbf"):
        _scenario(pa, [(0.5, pb)], extra=["controller.pattern=cpg"])
