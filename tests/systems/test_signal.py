"""Signal blocks: low-pass, amplitude extraction, tracking errors (SPEC 2.3)."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, Sine
from system_helpers import drive

from morf_drake.simulation import run_and_collect
from morf_drake.systems.signal import (
    AmplitudeExtractor,
    AmplitudeTrackingError,
    LowPassFilter,
    TrackingError,
    lpf_step,
)
from morf_drake.timing import CONTROL_PERIOD


# -- LowPassFilter -----------------------------------------------------------
def test_low_pass_step_response_follows_single_pole():
    a = 0.9
    lpf = LowPassFilter(a, size=2)
    x = np.tile([1.0, -2.0], (50, 1))
    y, _ = drive(lpf, {lpf.x_input_port: x}, lpf.y_output_port)
    n = np.arange(50)[:, None]
    np.testing.assert_allclose(y, (1.0 - a ** (n + 1)) * x, rtol=1e-12)


def test_low_pass_coefficient_in_context_changes_time_constant():
    lpf = LowPassFilter(0.9)
    ctx = lpf.CreateDefaultContext()
    lpf.set_a(ctx, 0.5)
    y, _ = drive(lpf, {lpf.x_input_port: np.ones((5, 1))}, lpf.y_output_port, ctx)
    np.testing.assert_allclose(y[:, 0], 1.0 - 0.5 ** np.arange(1, 6))
    lpf.set_a(ctx, 0.0)  # a = 0 passes the signal through
    lpf.x_input_port.FixValue(ctx, [3.0])
    assert lpf.y_output_port.Eval(ctx)[0] == 3.0


@pytest.mark.parametrize("bad", [-0.1, 1.0, 1.5, float("nan")])
def test_low_pass_rejects_coefficient_outside_unit_interval(bad):
    with pytest.raises(ValueError, match=r"a must be in \[0, 1\)"):
        LowPassFilter(bad)
    lpf = LowPassFilter()
    with pytest.raises(ValueError, match=r"a must be in \[0, 1\)"):
        lpf.set_a(lpf.CreateDefaultContext(), bad)


# -- AmplitudeExtractor --------------------------------------------------------
def _sine(amplitude, freq_hz, n, offset=0.0, phase=0.3):
    t = np.arange(n) * CONTROL_PERIOD
    return offset + amplitude * np.sin(2 * np.pi * freq_hz * t + phase)


def test_amplitude_extractor_recovers_amplitude_independent_of_offset():
    n = 600
    x = np.column_stack([_sine(0.3, 1.0, n), _sine(0.1, 2.5, n, offset=0.7)])
    ext = AmplitudeExtractor(size=2, a=0.9)
    amp, _ = drive(ext, {ext.signal_input_port: x}, ext.amplitude_output_port)
    np.testing.assert_allclose(amp[-1], [0.3, 0.1], rtol=0.01)
    assert np.all(amp[:10] == 0.0)  # no estimate before a maximum and a minimum


def test_amplitude_extractor_tracks_an_amplitude_drop_within_two_cycles():
    n = 900
    x = np.where(np.arange(n) < 450, _sine(0.3, 1.0, n), _sine(0.1, 1.0, n))
    ext = AmplitudeExtractor(a=0.9)
    amp, _ = drive(ext, {ext.signal_input_port: x[:, None]}, ext.amplitude_output_port)
    assert amp[449, 0] == pytest.approx(0.3, rel=0.01)
    # One cycle = 60 steps; after two cycles the estimate is the new amplitude.
    assert amp[450 + 120, 0] == pytest.approx(0.1, rel=0.02)


def _amplitude_spread(peak: str, freq_hz: float, amplitude: float = 0.3):
    """Last 10 s of the raw amplitude of a sine sampled at 60 Hz: (min, max)."""
    n = 1800
    ext = AmplitudeExtractor(a=0.0, peak=peak)
    x = _sine(amplitude, freq_hz, n, phase=0.1)
    raw, _ = drive(
        ext, {ext.signal_input_port: x[:, None]}, ext.raw_amplitude_output_port, record="after"
    )
    tail = raw[-600:, 0]
    return tail.min(), tail.max()


@pytest.mark.parametrize("freq_hz", [2.79, 1.37, 4.1])
def test_parabolic_peaks_measure_a_sampled_sine_without_the_sampling_ripple(freq_hz):
    # 21.5, 43.8 and 14.6 samples per period: the sampled extremum falls up to
    # half a sample from the true one, so the plain sample is low by up to
    # A (1 - cos(pi / N)) and by a different amount each cycle (a ripple).
    lo, hi = _amplitude_spread("sample", freq_hz)
    n_per = 60.0 / freq_hz
    assert lo < 0.3 * (1 - 0.5 * (1 - np.cos(np.pi / n_per)))  # a real sampling error
    assert hi <= 0.3 + 1e-12
    plo, phi_ = _amplitude_spread("parabolic", freq_hz)
    # The parabola through three samples: error of 4th order in the step.
    assert abs(plo - 0.3) < 0.3 * 0.4 * (np.pi / n_per) ** 4  # worst case 0.37 (pi/N)^4
    assert abs(phi_ - 0.3) < 0.3 * 0.4 * (np.pi / n_per) ** 4
    assert (phi_ - plo) < 0.05 * (hi - lo)


def test_peak_method_is_a_context_parameter_and_sample_reproduces_the_reference_unit():
    n = 600
    x = _sine(0.3, 2.79, n)[:, None]
    ext = AmplitudeExtractor(a=0.0)
    ctx = ext.CreateDefaultContext()
    assert ext.get_peak(ctx) == "parabolic"
    ext.set_peak(ctx, "sample")
    port = ext.raw_amplitude_output_port
    raw, _ = drive(ext, {ext.signal_input_port: x}, port, ctx, record="after")
    ref = AmplitudeExtractor(a=0.0, peak="sample")
    raw_ref, _ = drive(
        ref, {ref.signal_input_port: x}, ref.raw_amplitude_output_port, record="after"
    )
    np.testing.assert_array_equal(raw, raw_ref)
    # The reference unit: half the distance of the latest extremal samples.
    i = n - 1
    while raw[i, 0] == raw[i - 1, 0]:
        i -= 1
    seg = x[i - 22 : i, 0]  # one period (21.5 samples) up to the extremum at i - 1
    assert raw[i, 0] == pytest.approx(0.5 * (seg.max() - seg.min()), abs=1e-12)
    with pytest.raises(ValueError, match=r"peak must be one of \['parabolic', 'sample'\]"):
        AmplitudeExtractor(peak="cubic")


def test_parabolic_peak_handles_a_plateau_and_collinear_samples():
    from morf_drake.systems.signal import parabolic_peak

    # Two equal top samples: the vertex is midway, above them.
    assert parabolic_peak(1.0, 1.0, 0.0) == pytest.approx(1.125)
    assert parabolic_peak(0.5, 0.5, 0.5) == 0.5  # no curvature: the sample
    assert parabolic_peak(np.cos(-0.2), 1.0, np.cos(0.2)) == pytest.approx(1.0, abs=1e-4)


def test_amplitude_tracking_error_is_difference_of_amplitudes():
    n = 600
    expected = np.column_stack([_sine(0.3, 1.0, n), _sine(0.3, 1.0, n)])
    actual = np.column_stack([_sine(0.2, 1.0, n, phase=-0.5), _sine(0.3, 1.0, n)])
    ate = AmplitudeTrackingError(size=2, channels=[0])
    inputs = {ate.expected_input_port: expected, ate.actual_input_port: actual}
    eps, _ = drive(ate, inputs, ate.error_output_port, record="after")
    assert eps[-1, 0] == pytest.approx(0.1, abs=0.003)
    both = AmplitudeTrackingError(size=2)
    assert both.channels.tolist() == [0, 1]


# -- TrackingError ---------------------------------------------------------------
def test_tracking_error_is_filtered_mean_absolute_error_over_channels():
    te = TrackingError(size=3, a=0.99, channels=[0, 2])
    n = 300
    expected = np.tile([0.1, 5.0, -0.2], (n, 1))
    actual = np.tile([0.0, 0.0, 0.1], (n, 1))  # |d| = 0.1, (5 ignored), 0.3
    eps, _ = drive(
        te, {te.expected_input_port: expected, te.actual_input_port: actual}, te.error_output_port
    )
    np.testing.assert_allclose(eps[:, 0], 0.2 * (1.0 - 0.99 ** np.arange(1, n + 1)), rtol=1e-12)


def test_tracking_error_default_filter_is_reference_value():
    te = TrackingError()
    assert te.get_a(te.CreateDefaultContext()) == 0.996


def test_tracking_error_of_phase_shifted_sines_in_a_simulated_diagram():
    # |A sin(wt) − A sin(wt − δ)| averages to (4/π) A sin(δ/2) over a cycle.
    amp, delta = 0.3, 0.5
    builder = DiagramBuilder()
    f = builder.AddSystem(Sine(amp, 2 * np.pi, 0.0, 1))
    s = builder.AddSystem(Sine(amp, 2 * np.pi, -delta, 1))
    te = builder.AddSystem(TrackingError())  # a = 0.996, τ ≈ 4.2 s
    builder.Connect(f.get_output_port(0), te.expected_input_port)
    builder.Connect(s.get_output_port(0), te.actual_input_port)
    log = LogVectorOutput(te.error_output_port, builder, CONTROL_PERIOD)
    eps = run_and_collect(builder.Build(), {"error": log}, 25.0)["error"][0]
    assert eps[-1] == pytest.approx(4 / np.pi * amp * np.sin(delta / 2), rel=0.02)
    assert eps[60] < 0.3 * eps[-1]  # after 1 s the slow filter is at 1 − 0.996^60 ≈ 21 %


def test_tracking_error_state_ports_hold_what_the_latest_update_consumed_and_produced():
    te = TrackingError(size=2, a=0.9, channels=[1])
    n = 40
    rng = np.random.default_rng(3)
    expected, actual = rng.normal(size=(n, 2)), rng.normal(size=(n, 2))
    inputs = {te.expected_input_port: expected, te.actual_input_port: actual}
    fed, _ = drive(te, inputs, te.error_output_port, record="before")
    ports = [te.raw_error_output_port, te.latest_error_output_port]
    data, _ = drive(te, inputs, ports, record="after")
    raw, latest = data[:, 0, 0], data[:, 1, 0]
    np.testing.assert_array_equal(raw, np.abs(expected[:, 1] - actual[:, 1]))
    np.testing.assert_array_equal(latest, fed[:, 0])  # the state is what the error port gave
    eps = 0.0
    for k in range(n):
        eps = lpf_step(eps, raw[k], 0.9)
        assert latest[k] == eps


class _Stepper(LeafSystem):
    """A position that an unrestricted update moves at each tick (as a sampled plant)."""

    def __init__(self, period):
        super().__init__()
        self._x = self.DeclareDiscreteState(1)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._step)
        self.DeclareStateOutputPort("position", self._x)

    def _step(self, context, state):
        x = state.get_mutable_discrete_state(self._x)
        x.SetAtIndex(0, x.GetAtIndex(0) + 0.1 * np.sin(3.0 * context.get_time()) + 0.05)


class _Consumer(LeafSystem):
    """Stores the error it reads at each 60 Hz update, as the frequency adapter does."""

    def __init__(self):
        super().__init__()
        self._seen = self.DeclareDiscreteState(1)
        self._u = self.DeclareVectorInputPort("error", 1)
        self.DeclarePeriodicDiscreteUpdateEvent(CONTROL_PERIOD, 0.0, self._update)
        self.DeclareStateOutputPort("seen", self._seen)

    def _update(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._seen).SetFromVector(self._u.Eval(context))


def test_logged_state_ports_equal_what_a_consumer_saw_when_a_plant_updates_first():
    # A plant whose unrestricted update falls on the 60 Hz tick runs first, so
    # a publish (a log) at the tick sees other inputs than the tick's updates.
    builder = DiagramBuilder()
    plant = builder.AddSystem(_Stepper(CONTROL_PERIOD / 2))
    zero = builder.AddSystem(Sine([0.0], [1.0], [0.0]))
    te = builder.AddSystem(TrackingError(a=0.9))
    consumer = builder.AddSystem(_Consumer())
    builder.Connect(zero.get_output_port(0), te.expected_input_port)
    builder.Connect(plant.get_output_port(), te.actual_input_port)
    builder.Connect(te.error_output_port, consumer.get_input_port())
    ports = {
        "seen": consumer.get_output_port(),
        "raw": te.raw_error_output_port,
        "latest": te.latest_error_output_port,
        "published": te.error_output_port,
    }
    logs = {k: LogVectorOutput(p, builder, CONTROL_PERIOD) for k, p in ports.items()}
    r = run_and_collect(builder.Build(), logs, 1.0)
    seen, raw, latest = r["seen"][0], r["raw"][0], r["latest"][0]
    np.testing.assert_array_equal(latest, seen)
    np.testing.assert_allclose(raw[1:], (latest[1:] - 0.9 * latest[:-1]) / 0.1, rtol=0, atol=1e-12)
    # The direct-feedthrough port, logged, is not what the consumer saw.
    assert np.max(np.abs(r["published"][0][:-1] - seen[1:])) > 1e-3


def test_bad_signal_arguments_raise():
    with pytest.raises(ValueError, match=r"a must be in \[0, 1\)"):
        TrackingError(a=1.0)
    with pytest.raises(ValueError, match=r"a must be in \[0, 1\)"):
        AmplitudeExtractor(a=-0.5)
    with pytest.raises(ValueError, match=r"channels\[\] must be an integer in \[0, 1\]"):
        TrackingError(size=2, channels=[2])
    with pytest.raises(ValueError, match="size must be an integer"):
        LowPassFilter(size=0)
