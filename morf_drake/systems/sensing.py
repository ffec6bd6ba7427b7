"""Sensor pre-processing for the sub-behaviour modules (mechanisms §2.8; thesis Paper IV).

Each system turns one raw sensor (or an operator's activation signal) into the
per-leg vector S_k that a :class:`~morf_drake.systems.motor.MotorLayer`
module input expects. All are discrete at the controller rate (60 Hz) and use
single-pole low-pass filters ``y(n) = a·y(n−1) + (1−a)·x(n)``; the output
reads the state updated at the latest tick, so it includes that tick's input.

Leg order (as in the MotorLayer): legs 0..L/2−1 left front to back,
L/2..L−1 right front to back; the front legs are 0 and L/2.

===============  ==========================  ==========================================
module           system                      per-leg output S_k
===============  ==========================  ==========================================
obstacle reflex  :class:`ObstacleSensing`    front legs: binary detection through three
                                             LPFs in series (a = 0.5, 0.5, 0.95)
body posture     :class:`BodyPostureSensing` y = LPF(5·roll, a = 0.96); left legs
                                             max(y, 0), right legs max(−y, 0)
directional      :class:`DirectionalSensing` e = clip(LPF(1.2·(yaw − bearing)), ±0.5);
                                             left legs +e, right legs −e
advanced         :class:`ActivationSensing`  all legs: binary activation (0 or 1)
===============  ==========================  ==========================================
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.systems.motor import check_num_legs
from morf_drake.systems.signal import check_filter_coefficient, lpf_step
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_choice, check_positive, check_range

#: Cut-off of the reference optic distance sensor on MORF's head (mechanisms §2.8), m.
OBSTACLE_CUTOFF_DISTANCE: float = 0.115


def wrap_angle(angle: float) -> float:
    """Angle wrapped to (−π, π]."""
    w = math.remainder(float(angle), 2.0 * math.pi)
    return math.pi if w == -math.pi else w


def bearing_to_target(position_xy, target_xy) -> float:
    """Bearing (rad, world frame, from +x towards +y) from a position to a target."""
    p = np.asarray(position_xy, dtype=float)
    t = np.asarray(target_xy, dtype=float)
    return math.atan2(t[1] - p[1], t[0] - p[0])


@no_witness_lookup
class _PerLegSensing(LeafSystem):
    """Common part: filter state, periodic update, per-leg output from state."""

    def __init__(self, num_legs: int, num_states: int, period: float):
        super().__init__()
        self.num_legs = check_num_legs(num_legs)
        self.period = check_positive("period", period)
        m = self.num_legs // 2
        self._left = np.zeros(self.num_legs)
        self._left[:m] = 1.0
        self._right = 1.0 - self._left
        self._front = np.zeros(self.num_legs)
        self._front[[0, m]] = 1.0
        self._state = self.DeclareDiscreteState(num_states)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self.Update)
        self.sensor_output_port = self.DeclareVectorOutputPort(
            "sensor",
            self.num_legs,
            self.CalcSensor,
            prerequisites_of_calc={self.xd_ticket(), self.all_parameters_ticket()},
        )

    def _x(self, context) -> np.ndarray:
        return np.asarray(context.get_discrete_state(self._state).get_value())

    def set_filter_state(self, context, values) -> None:
        """Set the filter state (e.g. to resume from a stored run)."""
        v = np.asarray(values, dtype=float).ravel()
        size = context.get_discrete_state(self._state).size()
        if v.shape != (size,):
            raise ValueError(f"filter state must have shape ({size},), got shape {v.shape}")
        context.get_mutable_discrete_state(self._state).SetFromVector(v)


class ObstacleSensing(_PerLegSensing):
    """Obstacle reflex input: binary distance detection → 3 LPFs in series → front legs.

    .. code-block:: text

                           ┌─────────────────┐
        detection|distance►│ ObstacleSensing ├────► sensor (L)
                           └─────────────────┘

    Ports:
        detection (input, 1): binary obstacle detection (≥ 0.5 means detected);
            present when ``distance_input=False`` (default).
        distance (input, 1, m): raw distance reading; present when
            ``distance_input=True``; detection is ``0 ≤ d < cutoff``.
        sensor (output, L): the third filter's output on the two front legs
            (0 and L/2), 0 on the others.

    State: discrete (3): the three filter outputs, updated every 1/60 s:
        y1 ← a1·y1 + (1−a1)·x, y2 ← a2·y2 + (1−a2)·y1, y3 ← a3·y3 + (1−a3)·y2
        (each filter takes the new output of the previous one).

    Parameters: ``coefficients`` (a1, a2, a3) = (0.5, 0.5, 0.95), each in [0, 1);
    ``cutoff`` = 0.115 m (constructor). mechanisms §2.8.
    """

    def __init__(
        self,
        *,
        coefficients: Sequence[float] = (0.5, 0.5, 0.95),
        distance_input: bool = False,
        cutoff: float = OBSTACLE_CUTOFF_DISTANCE,
        num_legs: int = 6,
        period: float = CONTROL_PERIOD,
    ):
        coeffs = tuple(coefficients)
        if len(coeffs) < 1:
            raise ValueError("coefficients must hold at least one filter coefficient")
        self.coefficients = tuple(
            check_filter_coefficient(f"coefficients[{i}]", a) for i, a in enumerate(coeffs)
        )
        self.cutoff = check_positive("cutoff", cutoff)
        self.distance_input = bool(distance_input)
        super().__init__(num_legs, len(self.coefficients), period)
        name = "distance" if self.distance_input else "detection"
        self.input_port = self.DeclareVectorInputPort(name, 1)

    def detection(self, context) -> float:
        v = float(self.input_port.Eval(context)[0])
        if self.distance_input:
            return 1.0 if 0.0 <= v < self.cutoff else 0.0
        return 1.0 if v >= 0.5 else 0.0

    def Update(self, context, discrete_state):
        y = self._x(context).copy()
        x = self.detection(context)
        for i, a in enumerate(self.coefficients):
            y[i] = lpf_step(y[i], x, a)
            x = y[i]
        discrete_state.get_mutable_vector(self._state).SetFromVector(y)

    def CalcSensor(self, context, output):
        output.SetFromVector(self._front * self._x(context)[-1])


class BodyPostureSensing(_PerLegSensing):
    """Body posture input: roll → ×5 → LPF a = 0.96 → positive part left, negative right.

    .. code-block:: text

                   ┌────────────────────┐
        roll ─────►│ BodyPostureSensing ├────► sensor (L)
                   └────────────────────┘

    Ports:
        roll (input, 1, rad): body tilt about the walking (forward x) axis,
            right-hand rule (positive = left side up in the x-forward, y-left,
            z-up body frame).
        sensor (output, L): y = filtered ``gain·roll_sign·roll``; left legs get
            max(y, 0), right legs max(−y, 0) ("a positive tilt is projected to
            the legs on the left side and a negative to the right side", thesis
            Paper IV). ``roll_sign = −1`` adapts to an IMU with the opposite
            convention.

    State: discrete (1): y, updated every 1/60 s.
    Parameters (Context): gain (5.0) and coefficient a (0.96, in [0, 1)). mechanisms §2.8.
    """

    def __init__(
        self,
        *,
        gain: float = 5.0,
        coefficient: float = 0.96,
        roll_sign: float = 1.0,
        num_legs: int = 6,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__(num_legs, 1, period)
        if roll_sign not in (1, -1, 1.0, -1.0):
            raise ValueError(f"roll_sign must be one of [-1, 1], got {roll_sign!r}")
        self.roll_sign = float(roll_sign)
        self._gain = self.DeclareNumericParameter(BasicVector([check_range("gain", gain)]))
        self._a = self.DeclareNumericParameter(
            BasicVector([check_filter_coefficient("coefficient", coefficient)])
        )
        self.roll_input_port = self.DeclareVectorInputPort("roll", 1)

    def set_gain(self, context, gain: float) -> None:
        context.get_mutable_numeric_parameter(self._gain).SetAtIndex(0, check_range("gain", gain))

    def set_coefficient(self, context, a: float) -> None:
        context.get_mutable_numeric_parameter(self._a).SetAtIndex(
            0, check_filter_coefficient("coefficient", a)
        )

    def Update(self, context, discrete_state):
        gain = context.get_numeric_parameter(self._gain).GetAtIndex(0)
        a = context.get_numeric_parameter(self._a).GetAtIndex(0)
        x = gain * self.roll_sign * float(self.roll_input_port.Eval(context)[0])
        y = lpf_step(self._x(context)[0], x, a)
        discrete_state.get_mutable_vector(self._state).SetAtIndex(0, y)

    def CalcSensor(self, context, output):
        y = self._x(context)[0]
        output.SetFromVector(self._left * max(y, 0.0) + self._right * max(-y, 0.0))


class DirectionalSensing(_PerLegSensing):
    """Directional input: heading error → ×1.2 → LPF a = 0.375 → clip ±0.5, signed per side.

    .. code-block:: text

                      ┌────────────────────┐
        yaw ─────────►│ DirectionalSensing ├────► sensor (L)
        bearing ─────►│                    │
                      └────────────────────┘

    Ports:
        yaw (input, 1, rad): body heading about +z.
        bearing (input, 1, rad): direction to the target (waypoint or joystick),
            e.g. from :func:`bearing_to_target`.
        sensor (output, L): e = clip(y, ±limit); left legs +e, right legs −e.

    State: discrete (1): y = LPF(gain · wrap(yaw − bearing)), unclipped (the
        clip acts on the output only), updated every 1/60 s.
    Parameters (Context): gain 1.2, coefficient a 0.375, limit 0.5. mechanisms §2.8.
    """

    def __init__(
        self,
        *,
        gain: float = 1.2,
        coefficient: float = 0.375,
        limit: float = 0.5,
        num_legs: int = 6,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__(num_legs, 1, period)
        self._gain = self.DeclareNumericParameter(BasicVector([check_range("gain", gain)]))
        self._a = self.DeclareNumericParameter(
            BasicVector([check_filter_coefficient("coefficient", coefficient)])
        )
        self._limit = self.DeclareNumericParameter(BasicVector([check_positive("limit", limit)]))
        self.yaw_input_port = self.DeclareVectorInputPort("yaw", 1)
        self.bearing_input_port = self.DeclareVectorInputPort("bearing", 1)

    def heading_error(self, context) -> float:
        """wrap(yaw − bearing) in (−π, π]."""
        yaw = float(self.yaw_input_port.Eval(context)[0])
        bearing = float(self.bearing_input_port.Eval(context)[0])
        return wrap_angle(yaw - bearing)

    def Update(self, context, discrete_state):
        gain = context.get_numeric_parameter(self._gain).GetAtIndex(0)
        a = context.get_numeric_parameter(self._a).GetAtIndex(0)
        y = lpf_step(self._x(context)[0], gain * self.heading_error(context), a)
        discrete_state.get_mutable_vector(self._state).SetAtIndex(0, y)

    def CalcSensor(self, context, output):
        limit = context.get_numeric_parameter(self._limit).GetAtIndex(0)
        e = float(np.clip(self._x(context)[0], -limit, limit))
        output.SetFromVector(e * (self._left - self._right))


class ActivationSensing(_PerLegSensing):
    """Advanced-module input (high, low, narrow, pipe, wall): binary activation to all legs.

    .. code-block:: text

                         ┌───────────────────┐
        activation ─────►│ ActivationSensing ├────► sensor (L)
                         └───────────────────┘

    Ports:
        activation (input, 1): ≥ 0.5 activates the module; unconnected means
            inactive.
        sensor (output, L): 1 on the selected legs (all by default) while
            active, else 0.

    State: discrete (1): the sampled activation (0 or 1), updated every 1/60 s.
    mechanisms §2.8.
    """

    def __init__(
        self,
        *,
        legs: str = "all",
        num_legs: int = 6,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__(num_legs, 1, period)
        check_choice("legs", legs, ("all", "left", "right", "front"))
        self._mask = {
            "all": np.ones(self.num_legs),
            "left": self._left,
            "right": self._right,
            "front": self._front,
        }[legs]
        self.activation_input_port = self.DeclareVectorInputPort("activation", 1)

    def Update(self, context, discrete_state):
        port = self.activation_input_port
        active = port.HasValue(context) and float(port.Eval(context)[0]) >= 0.5
        discrete_state.get_mutable_vector(self._state).SetAtIndex(0, 1.0 if active else 0.0)

    def CalcSensor(self, context, output):
        output.SetFromVector(self._mask * self._x(context)[0])
