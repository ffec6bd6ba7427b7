"""Signal blocks: low-pass filter, amplitude extraction, tracking errors (mechanisms §2.3).

* :class:`LowPassFilter` — the digital single-pole IIR filter of the papers,
  ``y(n) = a · y(n−1) + (1 − a) · x(n)``.
* :class:`AmplitudeExtractor` — the Papers I/II post-processing unit (PP):
  half the peak-to-peak over the last cycle, from successive extrema, then
  low-passed.
* :class:`TrackingError` — the Paper V error
  ``ε(n) = LPF(mean_j |f_j(n) − s_j(n)|)`` (and the mean before the LPF).
* :class:`AmplitudeTrackingError` — the Papers I/II error
  ``ε(n) = A_expected(n) − A_actual(n)``, amplitudes read from extrema.
* :class:`WindowAmplitudeTrackingError` — the same error with the amplitudes
  read from the waveform over the last CPG period (:func:`window_amplitude`:
  half the range, or √2 · RMS), which noise cannot fool with spurious extrema.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.symbolic import Variable
from pydrake.systems.framework import (
    BasicVector,
    Diagram,
    DiagramBuilder,
    LeafSystem,
)
from pydrake.systems.primitives import MatrixGain, Multiplexer

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.systems.symbolic import (
    DiscreteLaw,
    parameter_source,
    read_parameters,
    select,
    variables,
    write_parameters,
)
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_array, check_int, check_positive, check_range

#: Reference-code coefficients (mechanisms §2.3): on the signals and on the error.
SIGNAL_FILTER_COEFFICIENT = 0.90
ERROR_FILTER_COEFFICIENT = 0.996


def lpf_step(y, x, a: float):
    """One step of the single-pole low-pass filter, ``a · y + (1 − a) · x``.

    ``y`` is the previous output y(n−1), ``x`` the input x(n); scalars or
    numpy arrays (elementwise). Every filter of the package computes with this.
    """
    return a * y + (1.0 - a) * x


def mean_abs_difference(f, s, channels):
    """``mean_{j∈channels} |f_j − s_j|`` as a symbolic expression, summed in channel order."""
    terms = [abs(f[j] - s[j]) for j in channels]
    total = terms[0]
    for t in terms[1:]:
        total = total + t
    return total / float(len(terms))


def check_filter_coefficient(name: str, a: float) -> float:
    """A single-pole coefficient ``a`` in [0, 1) (a = 0 passes the signal through)."""
    return check_range(name, a, 0.0, 1.0, high_open=True)


def check_channels(channels: Sequence[int] | None, size: int) -> np.ndarray:
    if channels is None:
        return np.arange(size)
    idx = [check_int("channels[]", c, low=0, high=size - 1) for c in channels]
    if not idx:
        raise ValueError("channels must name at least one channel")
    if len(set(idx)) != len(idx):
        raise ValueError(f"channels must not repeat, got {list(channels)}")
    return np.array(idx, dtype=int)


@no_witness_lookup
class LowPassFilter(LeafSystem):
    """Vector single-pole IIR low-pass, ``y(n) = a · y(n−1) + (1 − a) · x(n)``.

    .. code-block:: text

                ┌───────────────┐
        x ─────►│ LowPassFilter ├────► y
                └───────────────┘

    Ports:
        x (input, ``size``): signal, any unit.
        y (output, ``size``): y(n), same unit. Direct feedthrough: at step n it
            is ``a · y(n−1) + (1 − a) · x(n)`` with the current input, so that a
            chain of blocks computes within one controller step as in the
            reference code.

    State:
        discrete (``size``): y(n−1), updated every ``period`` seconds (default
        1/60 s) by a periodic event at offset 0; ``initial`` initially (0).

    Parameters (Context):
        a in [0, 1) (dimensionless; time constant ≈ period / (1 − a)).
    """

    def __init__(
        self,
        a: float = SIGNAL_FILTER_COEFFICIENT,
        size: int = 1,
        *,
        initial=0.0,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__()
        a = check_filter_coefficient("a", a)
        size = check_int("size", size, low=1)
        period = check_positive("period", period)
        y0 = check_array("initial", np.broadcast_to(initial, (size,)), (size,))
        self.size = size
        self.period = period
        self._a_param = self.DeclareNumericParameter(BasicVector([a]))
        self._state = self.DeclareDiscreteState(BasicVector(y0))
        self.x_input_port = self.DeclareVectorInputPort("x", size)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self.Update)
        self.y_output_port = self.DeclareVectorOutputPort(
            "y",
            size,
            self.CalcY,
            prerequisites_of_calc={
                self.xd_ticket(),
                self.all_parameters_ticket(),
                self.x_input_port.ticket(),
            },
        )

    def get_a(self, context) -> float:
        return float(context.get_numeric_parameter(self._a_param).GetAtIndex(0))

    def set_a(self, context, a: float) -> None:
        context.get_mutable_numeric_parameter(self._a_param).SetAtIndex(
            0, check_filter_coefficient("a", a)
        )

    def set_state(self, context, y) -> None:
        """Set y(n−1) in the Context (scalars are broadcast)."""
        context.get_mutable_discrete_state(self._state).SetFromVector(
            check_array("y", np.broadcast_to(y, (self.size,)), (self.size,))
        )

    def _filtered(self, context) -> np.ndarray:
        a = self.get_a(context)
        y_prev = context.get_discrete_state(self._state).get_value()
        return lpf_step(y_prev, self.x_input_port.Eval(context), a)

    def CalcY(self, context, output):
        output.SetFromVector(self._filtered(context))

    def Update(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._state).SetFromVector(self._filtered(context))


# Per-channel rows of the AmplitudeExtractor's detector state.
_PREV, _SLOPE, _MAX, _MIN, _HAVE, _RAW, _PREV2 = range(7)
_ROWS = 7

#: How the AmplitudeExtractor takes each extremum's value from the samples.
PEAK_METHODS = ("parabolic", "sample")


def parabolic_peak(before, at, after):
    """Value at the vertex of the parabola through three equally spaced samples.

    ``at`` is a sampled extremum (not below/above both neighbours); the
    vertex lies within half a sample of it, so the refinement is bounded by
    ``|before − after| / 8``. Where the three samples are collinear (no
    curvature) the sample itself is returned. Elementwise on arrays.
    """
    before, at, after = (np.asarray(v, dtype=float) for v in (before, at, after))
    curvature = before - 2.0 * at + after
    safe = np.where(np.abs(curvature) > 1e-15, curvature, 1.0)
    return np.where(np.abs(curvature) > 1e-15, at - (before - after) ** 2 / (8.0 * safe), at)


@no_witness_lookup
class AmplitudeExtractor(LeafSystem):
    """Post-processing unit of Papers I/II: oscillation amplitude of each channel.

    Local extrema are found from sign changes of the sample-to-sample slope (a
    flat step keeps the previous slope). On each new extremum, the raw
    amplitude becomes half the distance between the latest maximum and the
    latest minimum, i.e. half the peak-to-peak over the last cycle; it is
    zero until both have been seen. The raw amplitude is smoothed by the
    single-pole low-pass ``A(n) = a · A(n−1) + (1 − a) · raw(n)``.

    **Extremum value** (``peak``). The signal is a continuous joint motion (or
    the CPG's smooth output) sampled every ``period``; its true extremum
    generally falls between two samples, so the largest sample
    underestimates it by up to ``A (1 − cos(π / N))`` for a sine of amplitude
    A with N samples per period (1.1 % at N = 21, MORF stepping at 2.8 Hz),
    and by an amount that changes from cycle to cycle with the phase of the
    sampling: a ripple at the beat between the signal and the sampling
    frequency. ``"parabolic"`` (default) takes the vertex of the parabola
    through the extremal sample and its two neighbours (:func:`parabolic_peak`),
    which brings that error to fourth order in the sampling step (at most
    0.37 (π / N)⁴ A: 1.7e−4 A at N = 21, against 1.1e−2 A) at no added
    delay: the value is known when the extremum is detected, one sample
    after it, as before. ``"sample"`` is the reference
    code's plain extremal sample (the papers' PP unit as written).

    Meant for the CPG's smooth waveform: put a :class:`LowPassFilter` before it
    for noisy signals, or the noise creates spurious extrema.

    .. code-block:: text

                     ┌────────────────────┐
        signal ─────►│ AmplitudeExtractor ├────► amplitude
                     └────────────────────┘

    Ports:
        signal (input, ``size``): any unit.
        amplitude (output, ``size``): A(n), same unit, read from state (the
            value after the update of step n includes sample n).
        raw_amplitude (output, ``size``): raw(n), the half peak-to-peak that
            the amplitude low-pass consumes, same unit, read from state.

    State (discrete, updated every ``period`` seconds, default 1/60 s):
        detector (7 × ``size``): previous sample, slope sign, latest maximum,
        latest minimum, which extrema were seen, raw amplitude, the sample
        before the previous one;
        amplitude (``size``): the filtered amplitude A.

    Parameters (Context):
        a in [0, 1): coefficient of the amplitude low-pass (default 0.9).
        peak: 1 for ``"parabolic"``, 0 for ``"sample"`` (``set_peak``).
    """

    def __init__(
        self,
        size: int = 1,
        a: float = SIGNAL_FILTER_COEFFICIENT,
        *,
        period: float = CONTROL_PERIOD,
        peak: str = "parabolic",
    ):
        super().__init__()
        size = check_int("size", size, low=1)
        a = check_filter_coefficient("a", a)
        period = check_positive("period", period)
        self.size = size
        self.period = period
        self._a_param = self.DeclareNumericParameter(BasicVector([a]))
        self._peak_param = self.DeclareNumericParameter(BasicVector([self._peak_flag(peak)]))
        self._state = self.DeclareDiscreteState(_ROWS * size)
        self._amp = self.DeclareDiscreteState(size)
        self.signal_input_port = self.DeclareVectorInputPort("signal", size)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self.Update)
        self.amplitude_output_port = self.DeclareStateOutputPort("amplitude", self._amp)
        self.raw_amplitude_output_port = self.DeclareVectorOutputPort(
            "raw_amplitude",
            size,
            self.CalcRawAmplitude,
            prerequisites_of_calc={self.discrete_state_ticket(self._state)},
        )

    @staticmethod
    def _peak_flag(peak: str) -> float:
        if peak not in PEAK_METHODS:
            raise ValueError(f"peak must be one of {list(PEAK_METHODS)}, got {peak!r}")
        return 1.0 if peak == "parabolic" else 0.0

    def get_a(self, context) -> float:
        return float(context.get_numeric_parameter(self._a_param).GetAtIndex(0))

    def set_a(self, context, a: float) -> None:
        context.get_mutable_numeric_parameter(self._a_param).SetAtIndex(
            0, check_filter_coefficient("a", a)
        )

    def get_peak(self, context) -> str:
        """``"parabolic"`` or ``"sample"``: how extrema are valued in this Context."""
        flag = context.get_numeric_parameter(self._peak_param).GetAtIndex(0)
        return "parabolic" if flag else "sample"

    def set_peak(self, context, peak: str) -> None:
        context.get_mutable_numeric_parameter(self._peak_param).SetAtIndex(
            0, self._peak_flag(peak)
        )

    def CalcRawAmplitude(self, context, output):
        s = context.get_discrete_state(self._state).get_value().reshape(_ROWS, self.size)
        output.SetFromVector(s[_RAW])

    def Update(self, context, discrete_state):
        x = self.signal_input_port.Eval(context)
        s = context.get_discrete_state(self._state).get_value().reshape(_ROWS, self.size).copy()
        a = self.get_a(context)
        have = s[_HAVE].astype(int)  # bit 1: a maximum seen, bit 2: a minimum seen
        started = (have & 4) != 0  # bit 4: a previous sample exists
        two = (have & 8) != 0  # bit 8: the sample before the previous one exists
        d = np.where(started, x - s[_PREV], 0.0)
        slope = np.where(d > 0.0, 1.0, np.where(d < 0.0, -1.0, s[_SLOPE]))
        is_max = started & (s[_SLOPE] > 0.0) & (slope < 0.0)
        is_min = started & (s[_SLOPE] < 0.0) & (slope > 0.0)
        value = s[_PREV]
        if is_max.any() or is_min.any():
            if context.get_numeric_parameter(self._peak_param).GetAtIndex(0):
                value = np.where(two, parabolic_peak(s[_PREV2], s[_PREV], x), s[_PREV])
        s[_MAX] = np.where(is_max, value, s[_MAX])
        s[_MIN] = np.where(is_min, value, s[_MIN])
        have = have | np.where(is_max, 1, 0) | np.where(is_min, 2, 0) | np.where(started, 12, 4)
        both = (have & 3) == 3
        new = (is_max | is_min) & both
        s[_RAW] = np.where(new, 0.5 * (s[_MAX] - s[_MIN]), s[_RAW])
        s[_PREV2] = s[_PREV]
        s[_PREV] = x
        s[_SLOPE] = slope
        s[_HAVE] = have
        amp = context.get_discrete_state(self._amp).get_value()
        discrete_state.get_mutable_vector(self._state).SetFromVector(s.ravel())
        discrete_state.get_mutable_vector(self._amp).SetFromVector(lpf_step(amp, s[_RAW], a))


class TrackingError(Diagram):
    """Paper V tracking error ``ε(n) = LPF( mean_{j∈J} |f_j(n) − s_j(n)| )`` (mechanisms §2.3).

    .. code-block:: text

                      ┌───────────────┐
        expected ────►│               ├────► error
                      │ TrackingError ├────► raw_error
        actual ──────►│               ├────► latest_error
                      └───────────────┘

    Ports:
        expected (input, ``size``): f(n), the forward model's output (rad).
        actual (input, ``size``): s(n), the measured joint angles (rad).
        error (output, 1): ε(n) ≥ 0 (rad). Direct feedthrough,
            ``a · ε(n−1) + (1 − a) · mean_j |f_j(n) − s_j(n)|``; put it in a
            loop behind a state-output block (the frequency adapter is one).
        raw_error (output, 1): ``mean_j |f_j − s_j|`` (rad) that the low-pass
            consumed at the latest update, read from state.
        latest_error (output, 1): ε after the latest update (rad), read from
            state: the value the ``error`` port gave every block that read it
            during that update (the frequency adapter among them).

    The two state outputs hold what the update consumed and produced. A
    MultibodyPlant whose step falls on the same instant applies its
    (unrestricted) update first, so the inputs at the update can differ from
    those a publish event saw just before; log these ports, not ``error``.
    With them, ``latest_error(n) = a · latest_error(n−1) + (1 − a) · raw_error(n)``.

    Built of Drake's C++ systems, nothing in Python while it runs: a
    :class:`~morf_drake.systems.symbolic.DiscreteLaw` (``tracking_error``)
    and ``MatrixGain`` selections for the three ports.

    State (of the ``tracking_error`` register):
        discrete (2): ε(n−1) and the raw mean consumed at that update, updated
        every ``period`` seconds (default 1/60 s); both zero initially.

    Parameters (Context):
        a in [0, 1) (default 0.996, the reference code's error filter).

    ``channels`` selects the indices J averaged (default: all). The reference
    code additionally low-passed the signals with a = 0.9; compose
    :class:`LowPassFilter` blocks in front for that.
    """

    def __init__(
        self,
        size: int = 1,
        a: float = ERROR_FILTER_COEFFICIENT,
        *,
        channels: Sequence[int] | None = None,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__()
        size = check_int("size", size, low=1)
        a = check_filter_coefficient("a", a)
        period = check_positive("period", period)
        self.size = size
        self.period = period
        self.channels = check_channels(channels, size)
        f, sv = variables("f", size), variables("s", size)
        eps, raw_state, a_var = Variable("eps"), Variable("raw"), Variable("a")
        raw = mean_abs_difference(f, sv, self.channels)
        filtered = lpf_step(eps, raw, a_var)
        builder = DiagramBuilder()
        self._params = parameter_source(builder, [a], "parameters")
        law = DiscreteLaw(
            builder,
            "tracking_error",
            [eps, raw_state],
            [0.0, 0.0],
            [f, sv, [a_var]],
            [filtered, raw],
            period,
        )
        builder.Connect(self._params.get_output_port(), law.input_port(2))
        state = law.register.get_output_port()
        builder.ExportInput(law.input_port(0), "expected")
        builder.ExportInput(law.input_port(1), "actual")
        # ``error`` is the law's ε(n) with the current inputs (direct feedthrough).
        builder.ExportOutput(select(builder, law.law.get_output_port(), [0], "error"), "error")
        builder.ExportOutput(select(builder, state, [1], "raw_error"), "raw_error")
        builder.ExportOutput(select(builder, state, [0], "latest_error"), "latest_error")
        builder.BuildInto(self)
        self._law = law
        self.expected_input_port = self.GetInputPort("expected")
        self.actual_input_port = self.GetInputPort("actual")
        self.error_output_port = self.GetOutputPort("error")
        self.raw_error_output_port = self.GetOutputPort("raw_error")
        self.latest_error_output_port = self.GetOutputPort("latest_error")

    def get_a(self, context) -> float:
        return float(read_parameters(self, self._params, context)[0])

    def set_a(self, context, a: float) -> None:
        write_parameters(self, self._params, context, [check_filter_coefficient("a", a)])


class AmplitudeTrackingError(Diagram):
    """Papers I/II error ``ε(n) = A_expected(n) − A_actual(n)`` (mechanisms §2.3).

    Two :class:`AmplitudeExtractor` units and the mean over the selected
    channels of the amplitude difference (a ``MatrixGain``).

    .. code-block:: text

        expected ──► AmplitudeExtractor ─┐
                                          ├─► Mux ─► mean(A_e − A_a) ──► error
        actual ────► AmplitudeExtractor ─┘   (raw amplitudes: ──────────► raw_error)

    Ports:
        expected (input, ``size``), actual (input, ``size``): signals (rad).
        error (output, 1): ε(n) (rad), from the extractors' state; positive
            when the joints move less than commanded.
        raw_error (output, 1): the mean difference of the extractors' raw
            (not yet low-passed) amplitudes (rad), from state: with both
            extractors at the same ``a``, ``ε(n) = a · ε(n−1) + (1 − a) · raw_error(n)``.

    Attributes:
        expected_amplitude, actual_amplitude: the two extractors (their ``a``
            is a Context parameter).
        latest_error_output_port: the ``error`` port (already the latest
            update's value), named as on :class:`TrackingError`.
    """

    def __init__(
        self,
        size: int = 1,
        a: float = SIGNAL_FILTER_COEFFICIENT,
        *,
        channels: Sequence[int] | None = None,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__()
        size = check_int("size", size, low=1)
        idx = check_channels(channels, size)
        builder = DiagramBuilder()
        self.expected_amplitude = builder.AddNamedSystem(
            "expected_amplitude", AmplitudeExtractor(size, a, period=period)
        )
        self.actual_amplitude = builder.AddNamedSystem(
            "actual_amplitude", AmplitudeExtractor(size, a, period=period)
        )
        mux = builder.AddNamedSystem("mux", Multiplexer([size, size]))
        row = np.zeros((1, 2 * size))
        row[0, idx] = 1.0 / idx.size
        row[0, size + idx] = -1.0 / idx.size
        mean = builder.AddNamedSystem("mean_difference", MatrixGain(row))
        raw_mux = builder.AddNamedSystem("raw_mux", Multiplexer([size, size]))
        raw_mean = builder.AddNamedSystem("mean_raw_difference", MatrixGain(row))
        builder.Connect(self.expected_amplitude.amplitude_output_port, mux.get_input_port(0))
        builder.Connect(self.actual_amplitude.amplitude_output_port, mux.get_input_port(1))
        builder.Connect(mux.get_output_port(), mean.get_input_port())
        builder.Connect(
            self.expected_amplitude.raw_amplitude_output_port, raw_mux.get_input_port(0)
        )
        builder.Connect(self.actual_amplitude.raw_amplitude_output_port, raw_mux.get_input_port(1))
        builder.Connect(raw_mux.get_output_port(), raw_mean.get_input_port())
        builder.ExportInput(self.expected_amplitude.signal_input_port, "expected")
        builder.ExportInput(self.actual_amplitude.signal_input_port, "actual")
        builder.ExportOutput(mean.get_output_port(), "error")
        builder.ExportOutput(raw_mean.get_output_port(), "raw_error")
        builder.BuildInto(self)
        self.size = size
        self.channels = idx
        self.expected_input_port = self.GetInputPort("expected")
        self.actual_input_port = self.GetInputPort("actual")
        self.error_output_port = self.GetOutputPort("error")
        self.raw_error_output_port = self.GetOutputPort("raw_error")
        #: ``error`` is read from state already: it is the latest update's value.
        self.latest_error_output_port = self.error_output_port


#: How an amplitude-form error reads each amplitude (``tracking_error.amplitude_reading``).
AMPLITUDE_READINGS = ("extremum", "range", "rms")


def window_amplitude(samples, reading: str):
    """Amplitude of the waveform ``samples`` (one period along axis 0) read as ``reading``.

    ``"range"``: half the range, ``(max − min) / 2``; ``"rms"``: √2 times the
    RMS about the window's mean (the standard deviation), which is the
    amplitude of a sine over whole periods. Both use every sample of the
    window, so an independent noise of SD σ biases them smoothly (the range
    by about the window's extreme noise values, the RMS reading to
    ``√(A² + 2σ²)``) instead of creating extrema.
    """
    x = np.asarray(samples, dtype=float)
    if reading == "range":
        return 0.5 * (np.max(x, axis=0) - np.min(x, axis=0))
    if reading == "rms":
        return np.sqrt(2.0) * np.std(x, axis=0)
    raise ValueError(f"reading must be one of {list(AMPLITUDE_READINGS[1:])}, got {reading!r}")


# Scalar rows at the end of the WindowAmplitudeTrackingError state.
_W_COUNT, _W_PREV, _W_SLOPE, _W_LAST_MAX, _W_PERIOD, _W_RAW, _W_ERR = range(7)
_W_SCALARS = 7

#: Longest CPG period the window reading holds (samples): 2π/φ at φ = 0.025 rad/step.
WINDOW_MAX_SAMPLES = 252


@no_witness_lookup
class WindowAmplitudeTrackingError(LeafSystem):
    """Papers I/II error ``ε(n) = A_expected(n) − A_actual(n)``, amplitudes over one CPG period.

    Every ``period`` the system keeps the latest samples of both signals. The
    CPG period is measured on the expected signal (the command, noise-free):
    the number of samples between its two latest maxima (of the first selected
    channel; every joint of a gait follows one CPG). Each step, both
    amplitudes are read over the last period's samples with
    :func:`window_amplitude` (``reading``: ``"range"`` or ``"rms"``) and
    ``raw(n) = mean_{j∈J} (A_expected,j − A_actual,j)``; the error is its
    single-pole low-pass ``ε(n) = a · ε(n−1) + (1 − a) · raw(n)`` (the same
    filter as the extremum units of :class:`AmplitudeTrackingError`, so the two
    readings differ only in how an amplitude is read). ``raw`` is zero until
    two maxima have been seen; a period longer than ``max_window`` samples is
    read over the ``max_window`` latest.

    .. code-block:: text

                     ┌──────────────────────────────┐
        expected ───►│                              ├────► error
        actual ─────►│ WindowAmplitudeTrackingError ├────► raw_error
                     └──────────────────────────────┘

    Ports:
        expected (input, ``size``), actual (input, ``size``): signals (rad).
        error (output, 1): ε(n) (rad), from state; positive when the joints
            move less than commanded.
        raw_error (output, 1): raw(n) (rad), from state.

    State (discrete, updated every ``period`` s, default 1/60 s): the two
    sample buffers (``max_window`` × ``size`` each) and seven scalars (samples
    seen, previous expected sample and slope sign, index of the latest
    maximum, the measured period, raw(n), ε(n)).

    Parameters (Context): a in [0, 1) (default 0.9).

    Attributes:
        latest_error_output_port: the ``error`` port (already the latest
            update's value), named as on :class:`TrackingError`.
    """

    def __init__(
        self,
        size: int = 1,
        a: float = SIGNAL_FILTER_COEFFICIENT,
        *,
        reading: str = "range",
        channels: Sequence[int] | None = None,
        period: float = CONTROL_PERIOD,
        max_window: int = WINDOW_MAX_SAMPLES,
    ):
        super().__init__()
        size = check_int("size", size, low=1)
        a = check_filter_coefficient("a", a)
        period = check_positive("period", period)
        if reading not in AMPLITUDE_READINGS[1:]:
            raise ValueError(
                f"reading must be one of {list(AMPLITUDE_READINGS[1:])}, got {reading!r}"
            )
        self.size = size
        self.period = period
        self.reading = reading
        self.channels = check_channels(channels, size)
        self.max_window = check_int("max_window", max_window, low=3)
        self._a_param = self.DeclareNumericParameter(BasicVector([a]))
        n_buf = 2 * self.max_window * size
        self._n_buf = n_buf
        self._state = self.DeclareDiscreteState(n_buf + _W_SCALARS)
        self.expected_input_port = self.DeclareVectorInputPort("expected", size)
        self.actual_input_port = self.DeclareVectorInputPort("actual", size)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self.Update)
        ticket = {self.discrete_state_ticket(self._state)}
        self.error_output_port = self.DeclareVectorOutputPort(
            "error", 1, self._calc(_W_ERR), prerequisites_of_calc=ticket
        )
        self.raw_error_output_port = self.DeclareVectorOutputPort(
            "raw_error", 1, self._calc(_W_RAW), prerequisites_of_calc=ticket
        )
        self.latest_error_output_port = self.error_output_port

    def _calc(self, row: int):
        def calc(context, output):
            value = context.get_discrete_state(self._state).GetAtIndex(self._n_buf + row)
            output.SetAtIndex(0, value)

        return calc

    def get_a(self, context) -> float:
        return float(context.get_numeric_parameter(self._a_param).GetAtIndex(0))

    def set_a(self, context, a: float) -> None:
        context.get_mutable_numeric_parameter(self._a_param).SetAtIndex(
            0, check_filter_coefficient("a", a)
        )

    def Update(self, context, discrete_state):
        w, k = self.max_window, self.size
        x = context.get_discrete_state(self._state).get_value().copy()
        buf = x[: self._n_buf].reshape(2, w, k)
        sc = x[self._n_buf :]
        e = self.expected_input_port.Eval(context)
        s = self.actual_input_port.Eval(context)
        n = int(sc[_W_COUNT])
        slot = n % w
        buf[0, slot], buf[1, slot] = e, s
        probe = float(e[self.channels[0]])
        if n > 0:
            d = probe - sc[_W_PREV]
            slope = 1.0 if d > 0.0 else (-1.0 if d < 0.0 else sc[_W_SLOPE])
            if sc[_W_SLOPE] > 0.0 and slope < 0.0:  # the previous sample was a maximum
                if sc[_W_LAST_MAX] >= 0.0:
                    sc[_W_PERIOD] = (n - 1) - sc[_W_LAST_MAX]
                sc[_W_LAST_MAX] = n - 1
            sc[_W_SLOPE] = slope
        else:
            sc[_W_LAST_MAX] = -1.0
        sc[_W_PREV] = probe
        n += 1
        sc[_W_COUNT] = n
        p = int(sc[_W_PERIOD])
        if p >= 3:
            p = min(p, w, n)
            rows = (np.arange(n - p, n)) % w
            ch = self.channels
            a_e = window_amplitude(buf[0][rows][:, ch], self.reading)
            a_s = window_amplitude(buf[1][rows][:, ch], self.reading)
            sc[_W_RAW] = float(np.mean(a_e - a_s))
        sc[_W_ERR] = lpf_step(sc[_W_ERR], sc[_W_RAW], self.get_a(context))
        discrete_state.get_mutable_vector(self._state).SetFromVector(x)
