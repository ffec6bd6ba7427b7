"""Runner: one Simulator, the Context reset between runs, parameters kept."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from morf_drake.build import build_scenario
from morf_drake.measures import measure_frequency
from morf_drake.runner import Runner, RunnerCache
from morf_drake.scenario import load_scenario
from morf_drake.simulation import simulate
from morf_drake.systems import SO2Oscillator
from morf_drake.timing import phi_to_hz

SETTINGS = ["duration=2", "controller.adaptation.start_delay_steps=0", "perturbations.supply=[]"]


def test_context_parameter_change_matches_a_rebuilt_scenario():
    runner = Runner(build_scenario(load_scenario("quickstart", SETTINGS)))
    first = runner.run()
    again = runner.run()
    for key in ("phi", "position_BC0", "body_x"):
        np.testing.assert_array_equal(first[key], again[key])
    adapter = runner.built.adapter
    adapter.set_bias(runner.context_of(adapter), 0.08)
    changed = runner.run()
    rebuilt = simulate(
        build_scenario(load_scenario("quickstart", [*SETTINGS, "controller.adaptation.bias=0.08"]))
    )
    assert not np.array_equal(changed["phi"], first["phi"])
    for key in ("phi", "position_BC0", "tracking_error_filtered"):
        np.testing.assert_array_equal(changed[key], rebuilt[key])
    assert runner.simulator is runner.simulator and runner.runs == 3
    # A shorter run from the same Runner starts at t = 0 again.
    short = runner.run(duration=1.0)
    assert short["time"][0] == 0.0 and short["time"][-1] == pytest.approx(1.0)
    np.testing.assert_array_equal(short["phi"], rebuilt["phi"][: len(short["phi"])])


def test_hand_built_diagram_keeps_parameters_and_resets_state():
    builder = DiagramBuilder()
    cpg = builder.AddSystem(SO2Oscillator(phi=0.1))
    log = LogVectorOutput(cpg.GetOutputPort("cpg"), builder, 1 / 60)
    starts = []
    runner = Runner(
        builder.Build(), logs={"cpg": log}, initialize=lambda c: starts.append(c.get_time())
    )
    a = runner.run(10.0)
    cpg.set_phi(runner.context_of(cpg), 0.3)
    b = runner.run(10.0)
    assert starts == [0.0, 0.0]
    assert a["cpg"].shape == b["cpg"].shape == (2, 601)
    np.testing.assert_array_equal(a["cpg"][:, 0], b["cpg"][:, 0])  # state reset
    for table, phi in ((a, 0.1), (b, 0.3)):
        f = measure_frequency(table["t"], table["cpg"][0], 0.0)
        assert f == pytest.approx(phi_to_hz(phi), rel=0.02)
    runner.reset_parameters()
    assert cpg.get_phi(runner.context_of(cpg)) == pytest.approx(0.1)
    with pytest.raises(ValueError, match="duration"):
        runner.run()
    with pytest.raises(TypeError, match="Diagram or a BuiltScenario"):
        Runner(log)


def test_restore_gives_the_pristine_context_and_the_cache_keeps_the_newest_runners():
    cache = RunnerCache(1)
    scenario = load_scenario("quickstart", [*SETTINGS[1:], "duration=1"])
    runner, reused = cache.get("a", lambda: build_scenario(scenario))
    assert not reused and cache.get("a", lambda: None) == (runner, True)
    first = runner.simulate()
    adapter = runner.built.adapter
    default = adapter.get_bias(runner.context_of(adapter))
    adapter.set_bias(runner.context_of(adapter), 0.08)
    context = runner.restore()
    assert context is runner.context and adapter.get_bias(runner.context_of(adapter)) == default
    again = runner.simulate()
    for key in first:
        np.testing.assert_array_equal(first[key], again[key], err_msg=key)
    other, reused = cache.get("b", lambda: Runner(runner.diagram))
    assert not reused and other is not runner and other.built is None
    assert "a" not in cache and "b" in cache and len(cache) == 1
    assert cache.stats == {"builds": 2, "reuses": 1}
    with pytest.raises(TypeError, match="run\\(duration\\)"):
        other.simulate()
