"""A speed-limited joint and a frequency-adaptation loop around it.

A stand-in for a servo that cannot follow a fast command: useful to test and
study the frequency adapters (mechanisms §2.4) without a MultibodyPlant. The loop is
the Paper V arrangement (mechanisms §2.2–2.4)::

    SO(2) CPG ─► gain ─► command ─► RateLimitedJoint ─► position ─┐
        ▲                   └──► ForwardModel (G = 1, d) ─► expected
        │                                                          │
        └─ phi ◄─ FrequencyAdapter ◄─ error ◄─ TrackingError ◄─────┘
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.systems.framework import BasicVector, Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, MatrixGain, VectorLogSink

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.systems.forward_model import ForwardModel
from morf_drake.systems.frequency_adapter import FrequencyAdapter
from morf_drake.systems.learners import LearnerParameters
from morf_drake.systems.signal import ERROR_FILTER_COEFFICIENT, TrackingError
from morf_drake.systems.so2 import SO2Oscillator
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_array, check_int, check_positive, check_range


@no_witness_lookup
class RateLimitedJoint(LeafSystem):
    """A position-controlled joint whose speed is limited to v (toy servo).

    Per controller step: ``p(n+1) = p(n) + clip(k · (c(n − d_t) − p(n)), −v·dt, v·dt)``
    where c is the command, d_t a transport delay in steps and k ∈ (0, 1] a
    first-order lag (k = 1: the joint reaches any command within v·dt in one
    step).

    .. code-block:: text

                   ┌──────────────────┐
        command ──►│ RateLimitedJoint ├──► position
                   └──────────────────┘

    Ports:
        command (input, ``size``): target angle (rad).
        position (output, ``size``): joint angle (rad), read from state; it
            reflects the command ``sensor_delay_steps = 1 + d_t`` steps later
            (use that as the forward model's delay).

    State (discrete, every ``period`` s, default 1/60 s):
        position (``size``); the transport delay line (d_t × ``size``).

    Parameters (Context):
        max_speed v > 0 (rad/s), ``set_max_speed``; lag k in (0, 1], ``set_lag``.
    """

    def __init__(
        self,
        max_speed: float = 3.0,
        *,
        lag: float = 1.0,
        transport_delay_steps: int = 0,
        size: int = 1,
        initial_position=0.0,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__()
        size = check_int("size", size, low=1)
        self.size = size
        self.period = check_positive("period", period)
        self.transport_delay_steps = check_int("transport_delay_steps", transport_delay_steps, 0)
        self.sensor_delay_steps = 1 + self.transport_delay_steps
        p0 = check_array("initial_position", np.broadcast_to(initial_position, (size,)), (size,))
        self._speed_param = self.DeclareNumericParameter(
            BasicVector([check_positive("max_speed", max_speed)])
        )
        self._lag_param = self.DeclareNumericParameter(
            BasicVector([check_range("lag", lag, 0.0, 1.0, low_open=True)])
        )
        self._position = self.DeclareDiscreteState(BasicVector(p0))
        self._buffer = (
            self.DeclareDiscreteState(self.transport_delay_steps * size)
            if self.transport_delay_steps
            else None
        )
        self.command_input_port = self.DeclareVectorInputPort("command", size)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self.Update)
        self.position_output_port = self.DeclareStateOutputPort("position", self._position)

    def get_max_speed(self, context) -> float:
        return float(context.get_numeric_parameter(self._speed_param).GetAtIndex(0))

    def set_max_speed(self, context, max_speed: float) -> None:
        context.get_mutable_numeric_parameter(self._speed_param).SetAtIndex(
            0, check_positive("max_speed", max_speed)
        )

    def set_lag(self, context, lag: float) -> None:
        context.get_mutable_numeric_parameter(self._lag_param).SetAtIndex(
            0, check_range("lag", lag, 0.0, 1.0, low_open=True)
        )

    def Update(self, context, discrete_state):
        c = self.command_input_port.Eval(context)
        if self._buffer is not None:
            buf = context.get_discrete_state(self._buffer).get_value()
            target = buf[: self.size]
            discrete_state.get_mutable_vector(self._buffer).SetFromVector(
                np.concatenate([buf[self.size :], c])
            )
        else:
            target = c
        p = context.get_discrete_state(self._position).get_value()
        k = context.get_numeric_parameter(self._lag_param).GetAtIndex(0)
        dmax = self.get_max_speed(context) * self.period
        discrete_state.get_mutable_vector(self._position).SetFromVector(
            p + np.clip(k * (target - p), -dmax, dmax)
        )


@dataclasses.dataclass
class RateLimitedLoop:
    """Handles into :func:`build_rate_limited_loop`'s Diagram."""

    diagram: Diagram
    cpg: SO2Oscillator
    plant: RateLimitedJoint
    forward_model: ForwardModel
    tracking_error: TrackingError
    adapter: FrequencyAdapter
    phi_log: VectorLogSink | None
    error_log: VectorLogSink | None


def build_rate_limited_loop(
    *,
    max_speed: float = 3.0,
    kind: str = "dil",
    parameters: str | LearnerParameters = "paper5",
    phi0: float = 0.2,
    amplitude_gain: float = 1.5,
    error_filter: float = ERROR_FILTER_COEFFICIENT,
    lag: float = 1.0,
    transport_delay_steps: int = 0,
    forward_model_delay_steps: int | None = None,
    log_period: float | None = CONTROL_PERIOD,
    **adapter_kwargs,
) -> RateLimitedLoop:
    """CPG → speed-limited joint → forward model → tracking error → adapter → CPG.

    The CPG's o0 times ``amplitude_gain`` (default 1.5: 0.3 rad for the
    limit-cycle amplitude ≈ 0.2) is the joint command; the forward model has
    G = 1 and the joint's sensor delay (``forward_model_delay_steps`` = None),
    or the delay given (to study a mis-identified delay). ``log_period`` (None: no logging)
    adds VectorLogSinks on φ and on the filtered tracking error ε. Extra
    keyword arguments go to :class:`FrequencyAdapter`.
    """
    builder = DiagramBuilder()
    cpg = builder.AddNamedSystem("cpg", SO2Oscillator(phi=phi0, phi_input=True))
    gain = builder.AddNamedSystem("command_gain", MatrixGain(np.array([[amplitude_gain, 0.0]])))
    plant = builder.AddNamedSystem(
        "joint",
        RateLimitedJoint(max_speed, lag=lag, transport_delay_steps=transport_delay_steps),
    )
    d = (
        plant.sensor_delay_steps
        if forward_model_delay_steps is None
        else forward_model_delay_steps
    )
    fm = builder.AddNamedSystem("forward_model", ForwardModel(1.0, d))
    err = builder.AddNamedSystem("tracking_error", TrackingError(1, error_filter))
    adapter = builder.AddNamedSystem(
        "adapter", FrequencyAdapter(parameters, kind=kind, phi0=phi0, **adapter_kwargs)
    )
    builder.Connect(cpg.cpg_output_port, gain.get_input_port())
    builder.Connect(gain.get_output_port(), plant.command_input_port)
    builder.Connect(gain.get_output_port(), fm.command_input_port)
    builder.Connect(fm.expected_output_port, err.expected_input_port)
    builder.Connect(plant.position_output_port, err.actual_input_port)
    builder.Connect(err.error_output_port, adapter.tracking_error_input_port)
    builder.Connect(adapter.phi_output_port, cpg.phi_input_port)
    phi_log = error_log = None
    if log_period is not None:
        phi_log = LogVectorOutput(adapter.phi_output_port, builder, log_period)
        error_log = LogVectorOutput(err.error_output_port, builder, log_period)
    diagram = builder.Build()
    return RateLimitedLoop(diagram, cpg, plant, fm, err, adapter, phi_log, error_log)


def commanded_speed_limit_phi(max_speed: float, amplitude: float = 0.3) -> float:
    """φ above which a sinusoid of ``amplitude`` (rad) outruns ``max_speed`` (rad/s).

    Peak speed of ``A sin(ω t)`` is A·ω with ω = φ / dt, so φ = v·dt / A.
    """
    return (
        check_positive("max_speed", max_speed)
        * CONTROL_PERIOD
        / check_positive("amplitude", amplitude)
    )


__all__ = [
    "RateLimitedJoint",
    "RateLimitedLoop",
    "build_rate_limited_loop",
    "commanded_speed_limit_phi",
]
