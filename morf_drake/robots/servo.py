"""Dynamixel position servos with a supply-voltage-dependent torque–speed envelope (mechanisms §3).

A DC-motor servo in PWM position mode behaves as (mechanisms §3.1)::

    τ_m   = clamp( K_p(V) · (q_d − q) − K_d(V) · v,  ±τ_max(V, I_lim) )
    τ_net = τ_m − b · v                     (what reaches the joint)

with ``K_p(V) = k_duty · τ_stall(V)`` (the firmware's position gain turns the
position error into a PWM duty cycle, and a full duty gives the stall torque at
that supply), ``τ_max = min(τ_stall(V), k_t · I_lim)``, and the back-EMF
damping ``b = τ_stall / ω_noload`` (independent of V, because both intercepts
of the torque–speed line scale with V). At zero load the joint settles at
``ω = τ_stall(V)/b ≈ ω_noload(V)``; against a stop it pushes ``τ_stall(V)``.

How it maps onto Drake (measured, see ``docs/robots.md``):

* the plant's built-in PD clamps at the actuator's fixed ``effort_limit``,
  which cannot follow a supply-voltage input during a run (and it is not
  faster on MORF, see ``benchmarks/plant_floor.py``), so the
  clamped P(D) law lives in :class:`DynamixelServo`, a feed-through Diagram of
  Drake's C++ systems that writes ``τ_m`` into the plant's actuation input
  every plant step (no Python at the plant rate);
* the back-EMF ``b`` is the joint's viscous damping, and the reflected rotor
  inertia ``I_rotor · N²`` is the joint's armature (rotor inertia and gear
  ratio of the JointActuator); the discrete SAP plant treats both implicitly,
  which keeps the explicit P loop stable up to the controller period
  (ω_n·h ≈ 0.7 at h = 1/60 s for the XM430 on a MORF leg).

Use :func:`configure_servo_joints` before ``plant.Finalize()`` (damping,
armature, effort limit, missing actuators) and :func:`add_servos` after it.

**Electrical power** (what Paper II measured, ``P = V · I`` of the servos).
The servo law above is a DC motor on its datasheet line, driven at the PWM
duty ``d = τ_m / τ_stall(V)``: the motor current is ``I = τ / k_e(V)`` with
the datasheet's stall torque constant ``k_e(V) = τ_stall(V) / I_stall(V)``
(the stall torque and stall current the datasheet gives at each voltage),
the terminal resistance is ``R(V) = V / I_stall(V)`` (at stall the whole
supply drops across it), and the back-EMF constant is ``V / ω_noload(V)``.
The supply then delivers ``d · V · I = R · I² + (V / ω_noload) · ω · I``
(copper loss plus the power the motor converts) per servo, plus the standby
draw ``V · I_standby`` of its electronics. :meth:`ServoSpec.electrical_power`
computes it; :func:`morf_drake.metrics.servo_electrical_power` is the formula.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.tree import JointActuatorIndex
from pydrake.symbolic import Variable, if_then_else
from pydrake.symbolic import max as smax
from pydrake.symbolic import min as smin
from pydrake.systems.framework import Diagram, DiagramBuilder, InputPortIndex, LeafSystem
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    Gain,
    Multiplexer,
    PortSwitch,
    SymbolicVectorSystem,
)

from morf_drake.metrics import servo_electrical_power
from morf_drake.pyleaf import no_witness_lookup
from morf_drake.robots.selectors import add_joint_selectors, select_rows
from morf_drake.validation import check_nonnegative, check_positive

RPM = 2.0 * math.pi / 60.0

# Dynamixel firmware (protocol 2.0, X and MX(2.0) series): the position P gain
# register is KPP = P/128 in PWM units per encoder pulse; 4096 pulses per turn;
# full duty = 885 PWM units.
_PULSES_PER_RAD = 4096.0 / (2.0 * math.pi)
_PWM_FULL = 885.0


def dynamixel_position_gain(p_gain: float) -> float:
    """Duty cycle per rad of position error for a protocol-2.0 P-gain register value.

    ``P = 800`` (X-series default) gives 4.60 /rad, i.e. K_p = 18.9 N·m/rad at
    12 V and 23 N·m/rad at 15.5 V on the XM430-W350 (mechanisms §3.1: ≈ 18.7 and 23).
    """
    return p_gain / 128.0 * _PULSES_PER_RAD / _PWM_FULL


@dataclass(frozen=True)
class ServoSpec:
    """Datasheet model of one servo type.

    Attributes:
        name: model name.
        voltages: supply voltages (V) of the datasheet points, increasing.
        stall_torques: stall torque (N·m) at each voltage.
        no_load_speeds_rpm: no-load speed (rpm) at each voltage.
        gear_ratio: N (motor turns per output turn).
        rotor_inertia: motor-side rotor inertia (kg·m²); the joint sees
            ``rotor_inertia · gear_ratio²``.
        position_gain: firmware position gain as duty cycle per rad (see
            :func:`dynamixel_position_gain`); ``K_p(V) = position_gain · τ_stall(V)``.
        velocity_gain: duty cycle per rad/s (firmware D term; 0 by default).
        torque_constant: output torque per motor current (N·m/A), for the
            current limit.
        current_limit: default current limit (A), the firmware's default.
        nominal_voltage: supply used when the voltage input is unconnected (V).
        voltage_range: recommended operating range (low, high) in V; ``high``
            (or the last datasheet voltage, if larger) sets the actuators'
            effort limit in :func:`configure_servo_joints`.
        mass: servo mass (kg).
        stall_currents: datasheet stall current (A) at each voltage, for the
            electrical power (empty: the model has no electrical data).
        standby_current: the datasheet's standby current (A), drawn by the
            servo's electronics whatever the load.

    Between datasheet points τ_stall and ω_noload are interpolated linearly;
    above the last point they are extrapolated along the last segment, below the
    first point (or with a single point) they scale in proportion to V (the DC
    motor's intercepts ∝ V); both are clipped at 0.
    """

    name: str
    voltages: tuple[float, ...]
    stall_torques: tuple[float, ...]
    no_load_speeds_rpm: tuple[float, ...]
    gear_ratio: float
    rotor_inertia: float
    position_gain: float
    torque_constant: float
    current_limit: float
    nominal_voltage: float
    voltage_range: tuple[float, float]
    mass: float
    velocity_gain: float = 0.0
    stall_currents: tuple[float, ...] = ()
    standby_current: float = 0.0

    def __post_init__(self):
        n = len(self.voltages)
        if n == 0 or len(self.stall_torques) != n or len(self.no_load_speeds_rpm) != n:
            raise ValueError(
                "voltages, stall_torques and no_load_speeds_rpm must be non-empty and of "
                f"equal length, got {n}, {len(self.stall_torques)}, "
                f"{len(self.no_load_speeds_rpm)}"
            )
        if any(b <= a for a, b in zip(self.voltages, self.voltages[1:], strict=False)):
            raise ValueError(f"voltages must be strictly increasing, got {self.voltages}")
        for v, t, w in zip(
            self.voltages, self.stall_torques, self.no_load_speeds_rpm, strict=True
        ):
            check_positive("voltages", v)
            check_positive("stall_torques", t)
            check_positive("no_load_speeds_rpm", w)
        check_positive("gear_ratio", self.gear_ratio)
        check_nonnegative("rotor_inertia", self.rotor_inertia)
        check_positive("position_gain", self.position_gain)
        check_nonnegative("velocity_gain", self.velocity_gain)
        check_positive("torque_constant", self.torque_constant)
        check_positive("current_limit", self.current_limit)
        check_positive("nominal_voltage", self.nominal_voltage)
        if len(self.voltage_range) != 2:
            raise ValueError(f"voltage_range must be (low, high), got {self.voltage_range!r}")
        low = check_positive("voltage_range", self.voltage_range[0])
        if check_positive("voltage_range", self.voltage_range[1]) <= low:
            raise ValueError(f"voltage_range must be increasing, got {self.voltage_range!r}")
        check_positive("mass", self.mass)
        if self.stall_currents:
            if len(self.stall_currents) != n:
                raise ValueError(
                    f"stall_currents must have one value per voltage ({n}), "
                    f"got {len(self.stall_currents)}"
                )
            for i in self.stall_currents:
                check_positive("stall_currents", i)
        check_nonnegative("standby_current", self.standby_current)

    # -- datasheet curves ---------------------------------------------------
    def _interp(self, values: Sequence[float], voltage: float) -> float:
        v = float(voltage)
        xs, ys = self.voltages, values
        if len(xs) == 1 or v <= xs[0]:
            return max(0.0, ys[0] * v / xs[0])
        if v >= xs[-1]:
            i = len(xs) - 2
        else:
            return float(np.interp(v, xs, ys))
        slope = (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i])
        return max(0.0, ys[i] + slope * (v - xs[i]))

    def stall_torque(self, voltage: float) -> float:
        """Stall torque τ_stall(V) in N·m."""
        return self._interp(self.stall_torques, voltage)

    def no_load_speed(self, voltage: float) -> float:
        """No-load speed ω_noload(V) in rad/s."""
        return self._interp(self.no_load_speeds_rpm, voltage) * RPM

    @property
    def back_emf_damping(self) -> float:
        """b = τ_stall/ω_noload (N·m·s/rad), the mean over the datasheet points."""
        return float(
            np.mean(
                [
                    t / (w * RPM)
                    for t, w in zip(self.stall_torques, self.no_load_speeds_rpm, strict=True)
                ]
            )
        )

    @property
    def reflected_inertia(self) -> float:
        """Rotor inertia seen at the joint, I_rotor · N² (kg·m²)."""
        return self.rotor_inertia * self.gear_ratio**2

    def kp(self, voltage: float) -> float:
        """Effective position gain K_p(V) (N·m/rad)."""
        return self.position_gain * self.stall_torque(voltage)

    def stall_current(self, voltage: float) -> float:
        """Current drawn at stall, τ_stall(V)/k_t (A); a current limit above it changes nothing."""
        return self.stall_torque(voltage) / self.torque_constant

    # -- electrical power ---------------------------------------------------
    @property
    def has_electrical_data(self) -> bool:
        """Whether the spec carries the datasheet stall currents the power model needs."""
        return bool(self.stall_currents)

    def datasheet_stall_current(self, voltage: float) -> float:
        """The datasheet's stall current I_stall(V) (A), interpolated as τ_stall."""
        if not self.stall_currents:
            raise ValueError(f"servo {self.name}: no stall_currents for the power model")
        return self._interp(self.stall_currents, voltage)

    def winding_resistance(self, voltage: float) -> float:
        """Terminal resistance R = V / I_stall(V) (Ω): at stall the supply drops across it."""
        return float(voltage) / self.datasheet_stall_current(voltage)

    def electrical_power(self, torque, velocity, voltage, *, regeneration: bool = False):
        """Supply power (W) of servos at output torque ``torque`` (N·m, τ = τ_m − b·v) and
        speed ``velocity`` (rad/s) on supply ``voltage`` (V); numpy broadcasting.

        :func:`morf_drake.metrics.servo_electrical_power` with this spec's datasheet line
        at each voltage (τ_stall, ω_noload and I_stall interpolated as everywhere here).
        """
        v = np.asarray(voltage, dtype=float)
        levels, inverse = np.unique(v.ravel(), return_inverse=True)

        def line(fn):
            return np.array([fn(x) for x in levels])[inverse].reshape(v.shape)

        return servo_electrical_power(
            torque,
            velocity,
            v,
            stall_torque=line(self.stall_torque),
            no_load_speed=line(self.no_load_speed),
            stall_current=line(self.datasheet_stall_current),
            standby_current=self.standby_current,
            regeneration=regeneration,
        )

    def max_torque(self, voltage: float, current_limit: float | None = None) -> float:
        """Torque bound min(τ_stall(V), k_t · I_lim) (N·m)."""
        i_lim = self.current_limit if current_limit is None else current_limit
        return min(self.stall_torque(voltage), self.torque_constant * max(0.0, i_lim))

    def derated(self, speed_scale: float) -> ServoSpec:
        """This servo with its no-load speeds scaled by ``speed_scale`` in (0, 1].

        A top-speed derating: the joint reaches ``speed_scale`` of the
        datasheet no-load speed at every supply (what gear friction, a supply
        drop along the bus or the firmware's headroom would do), while the
        stall torques stay the datasheet's; the torque–speed line gets steeper,
        i.e. the back-EMF damping ``b = τ_stall/ω_noload`` grows by
        ``1/speed_scale``. ``speed_scale = 1`` returns this spec unchanged.
        """
        k = float(speed_scale)
        if not 0.0 < k <= 1.0:
            raise ValueError(f"speed_scale must be in (0, 1], got {speed_scale!r}")
        if k == 1.0:
            return self
        return replace(self, no_load_speeds_rpm=tuple(w * k for w in self.no_load_speeds_rpm))


#: MORF's Dynamixel XM430-W350 (mechanisms §3.1). Datasheet points at 11.1/12/14.8 V
#: plus the physical-robot measurement at 15.5 V (5.0 N·m, 59.6 rpm); 12.8 V then
#: interpolates to 4.3 N·m / 49.1 rpm (mechanisms §3.1: 4.3 / 49.3). Rotor inertia is an
#: estimate (≈ 1e-7 kg·m² coreless rotor → 0.0125 kg·m² reflected); stall
#: current 2.3 A at 12 V gives k_t ≈ 1.78 N·m/A; firmware current limit 3.21 A.
#: Nominal 14.8 V: a 4-cell LiPo, the reference simulation's 4.8 N·m.
#: Electrical data (ROBOTIS e-Manual, XM430-W350 specifications): stall
#: current 2.1 / 2.3 / 2.7 A at 11.1 / 12 / 14.8 V (k_e = 1.81 / 1.78 / 1.78
#: N·m/A; R = V/I_stall = 5.3 / 5.2 / 5.5 Ω), the 15.5 V point extrapolated
#: along the 12-14.8 V segment (2.8 A); standby current 40 mA.
XM430_W350 = ServoSpec(
    name="XM430-W350",
    voltages=(11.1, 12.0, 14.8, 15.5),
    stall_torques=(3.8, 4.1, 4.8, 5.0),
    no_load_speeds_rpm=(43.0, 46.0, 57.0, 59.6),
    gear_ratio=353.5,
    rotor_inertia=1.0e-7,
    position_gain=dynamixel_position_gain(800),
    torque_constant=4.1 / 2.3,
    current_limit=3.21,
    nominal_voltage=14.8,
    voltage_range=(10.0, 16.0),
    mass=0.082,
    stall_currents=(2.1, 2.3, 2.7, 2.7 + 0.7 * 0.4 / 2.8),
    standby_current=0.040,
)

#: MORF's servo top-speed factor (scenario field ``robot.servo_speed_scale``):
#: a **calibrated** number. The speed MORF's XM430s reach at 15.5 V is not
#: published (the datasheet stops at 14.8 V and gives the bare servo's no-load
#: speed); on the stand, the knee of Paper II Fig. 9 (the φ where the BC
#: joint's amplitude error first rises above the bias 0.008) is where the servo
#: stops following the gait, set by its top speed and, through the back-EMF
#: damping b = τ_stall/ω_noload, its position loop's bandwidth.
#: ``studies/calibrate_morf_knee.yaml`` fits this factor on
#: :meth:`ServoSpec.derated` so that the stand knee at 15.5 V is Paper II's
#: 0.27. Physically it stands for what lowers a servo's speed at the joint
#: below its datasheet no-load speed: gear and bearing friction under the
#: leg's load, the drop along the shared supply bus, the firmware's PWM
#: headroom. The fit on the plant of this version (MORF's plant step 1/240 s,
#: :data:`morf_drake.robots.morf.DEFAULT_TIME_STEP`): 0.9567, shipped rounded
#: to 0.957 (57.0 rpm at 15.5 V, the datasheet's 57 rpm at 14.8 V: as if the
#: servo gained no speed above the top of its rated range; on the former 4 ms
#: plant the fit was 0.9611). 1.0 (the datasheet) is the uncalibrated robot,
#: ``robot.servo_speed_scale=1``.
MORF_SERVO_SPEED_SCALE = 0.957

#: Sled legs' Dynamixel MX-106 (mechanisms §3.2). Reflected inertia 0.0266 kg·m² and
#: k_t = 2.19 N·m/A from the identified model (Rhoban BAM); MX(2.0) firmware
#: P = 850; current limit 6.88 A (firmware default). Electrical data (ROBOTIS
#: e-Manual, MX-106(2.0) specifications): stall current 4.8 / 5.2 / 6.3 A at
#: 11.1 / 12 / 14.8 V (R = V/I_stall = 2.3 Ω); standby current 100 mA.
MX_106 = ServoSpec(
    name="MX-106",
    voltages=(11.1, 12.0, 14.8),
    stall_torques=(8.0, 8.4, 10.0),
    no_load_speeds_rpm=(41.0, 45.0, 55.0),
    gear_ratio=225.0,
    rotor_inertia=0.0266 / 225.0**2,
    position_gain=dynamixel_position_gain(850),
    torque_constant=2.19,
    current_limit=6.88,
    nominal_voltage=12.0,
    voltage_range=(10.0, 14.8),
    mass=0.153,
    stall_currents=(4.8, 5.2, 6.3),
    standby_current=0.100,
)

#: GummiArm elbow-class Dynamixel MX-64 (mechanisms §3.3; public datasheet: 5.5/6.0/7.3
#: N·m and 58/63/78 rpm at 11.1/12/14.8 V, 200:1, 126 g, stall current 4.1 A at
#: 12 V). Rotor inertia estimated (0.012 kg·m² reflected). Electrical data
#: (ROBOTIS e-Manual, MX-64(2.0) specifications): stall current 3.9 / 4.1 / 5.2 A
#: at 11.1 / 12 / 14.8 V (R = V/I_stall = 2.8-2.9 Ω); standby current 100 mA.
MX_64 = ServoSpec(
    name="MX-64",
    voltages=(11.1, 12.0, 14.8),
    stall_torques=(5.5, 6.0, 7.3),
    no_load_speeds_rpm=(58.0, 63.0, 78.0),
    gear_ratio=200.0,
    rotor_inertia=0.012 / 200.0**2,
    position_gain=dynamixel_position_gain(850),
    torque_constant=6.0 / 4.1,
    current_limit=6.52,
    nominal_voltage=12.0,
    voltage_range=(10.0, 14.8),
    mass=0.126,
    stall_currents=(3.9, 4.1, 5.2),
    standby_current=0.100,
)

#: GummiArm wrist-class Dynamixel AX-12A (mechanisms §3.3; public datasheet: 1.5 N·m
#: and 59 rpm at 12 V, 254:1, 54.6 g, 1.5 A). Scaled ∝ V. Its compliance slope
#: 32 (≈ 0.164 rad to full torque) gives 6.1 duty/rad. Rotor inertia estimated
#: (0.002 kg·m² reflected).
AX_12 = ServoSpec(
    name="AX-12A",
    voltages=(12.0,),
    stall_torques=(1.5,),
    no_load_speeds_rpm=(59.0,),
    gear_ratio=254.0,
    rotor_inertia=0.002 / 254.0**2,
    position_gain=1.0 / (32 * math.radians(300.0) / 1024.0),
    torque_constant=1.0,
    current_limit=1.5,
    nominal_voltage=12.0,
    voltage_range=(9.0, 12.0),
    mass=0.0546,
)

SERVO_SPECS: dict[str, ServoSpec] = {s.name: s for s in (XM430_W350, MX_106, MX_64, AX_12)}


def servo_motor_torque(
    spec: ServoSpec, q_d, q, v, voltage: float, current_limit: float
) -> np.ndarray:
    """The servo law of mechanisms §3.1 in numpy: what :class:`DynamixelServo` is checked against.

    ``τ_m = clamp(τ_stall(V)·(k_p·(q_d − q) − k_d·v), ±min(τ_stall(V), k_t·max(0, I)))``
    with k_p, k_d the spec's duty-cycle gains (N·m).
    """
    tau_stall = spec.stall_torque(voltage)
    tau_max = min(tau_stall, spec.torque_constant * max(0.0, float(current_limit)))
    u = spec.position_gain * (np.asarray(q_d) - np.asarray(q)) - spec.velocity_gain * np.asarray(v)
    return np.clip(tau_stall * u, -tau_max, tau_max)


def _stall_torque_expression(spec: ServoSpec, voltage):
    """τ_stall(V) of :meth:`ServoSpec.stall_torque` as a symbolic Expression of ``voltage``."""
    xs, ys = spec.voltages, spec.stall_torques
    below = smax(0.0, ys[0] * voltage / xs[0])
    if len(xs) == 1:
        return below
    i = len(xs) - 2
    slope = (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i])
    expr = smax(0.0, ys[i] + slope * (voltage - xs[i]))  # at and above the last point
    for j in range(len(xs) - 2, -1, -1):  # interior segments, as numpy.interp
        seg_slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
        expr = if_then_else(voltage < xs[j + 1], seg_slope * (voltage - xs[j]) + ys[j], expr)
    return if_then_else(voltage <= xs[0], below, expr)


@no_witness_lookup
class _ConnectedSelector(LeafSystem):
    """Port selectors for PortSwitches: the input when it has a value, else the default.

    One probe input and one selector output per name. The selector is
    computed once per Context (no prerequisites): whether the probe (an
    exported Diagram input) is connected or fixed when it is first needed.
    """

    def __init__(self, names: Sequence[str], external: int, default: int):
        super().__init__()
        self._probes = {}
        for name in names:
            probe = self.DeclareVectorInputPort(name, 1)
            self._probes[name] = probe
            self.DeclareAbstractOutputPort(
                f"{name}_selector",
                lambda: AbstractValue.Make(InputPortIndex(default)),
                lambda context, out, probe=probe: out.set_value(
                    InputPortIndex(external if probe.HasValue(context) else default)
                ),
                prerequisites_of_calc={self.nothing_ticket()},
            )


class DynamixelServo(Diagram):
    """n position servos of one type sharing one supply (servo law: mechanisms §3.1), C++ systems.

    .. code-block:: text

                           ┌────────────────┐
        joint_targets ────►│                ├────► actuation (τ_m, to the plant)
        joint_positions ──►│ DynamixelServo │
        joint_velocities ─►│                ├────► torque (τ_net = τ_m − b·v)
        supply_voltage* ──►│                │
        current_limit* ───►│                │
                           └────────────────┘

    A Diagram of Drake's own systems (nothing in Python runs per step):
    ``supply_voltage`` and ``current_limit`` each go through a ``PortSwitch``
    that takes the input when it is connected (or fixed) and else a
    ``ConstantVectorSource`` holding the parameter; an ``envelope``
    ``SymbolicVectorSystem`` turns (V, I) into (τ_stall(V), τ_max); the
    ``law`` ``SymbolicVectorSystem`` gives
    ``τ_m = clamp(τ_stall·(k_p·(q_d − q) − k_d·v), ±τ_max)``; an ``Adder``
    and a ``Gain`` give ``τ_m − b·v``. :func:`servo_motor_torque` is the same
    law in numpy.

    Ports:
        joint_targets (input, n): desired joint angles q_d (rad).
        joint_positions (input, n): measured q (rad).
        joint_velocities (input, n): measured v (rad/s).
        supply_voltage (input, 1, optional): V; unconnected → the
            ``nominal_voltage`` parameter. Read every plant step, so a change
            acts from that moment on. Whether it is connected is decided
            when the output is first evaluated in a Context (connect or fix
            it before that).
        current_limit (input, 1, optional): I_lim (A); unconnected → the
            ``current_limit`` parameter (same rule).
        actuation (output, n): clamped motor torque τ_m (N·m) for the plant's
            actuation input; back-EMF is the plant joint's damping.
        torque (output, n): net torque at the joint τ_m − b·v (N·m), for
            power and cost of transport.

    State: none (feed-through; the firmware loop is much faster than 60 Hz).

    Parameters (Context, of the two default sources):
        nominal_voltage (V, > 0), current_limit (A, > 0).
    """

    def __init__(self, spec: ServoSpec, num_joints: int, nominal_voltage: float | None = None):
        super().__init__()
        if not isinstance(spec, ServoSpec):
            raise ValueError(f"spec must be a ServoSpec, got {type(spec).__name__}")
        n = int(num_joints)
        if n < 1:
            raise ValueError(f"num_joints must be >= 1, got {num_joints!r}")
        v_nom = spec.nominal_voltage if nominal_voltage is None else nominal_voltage
        v_nom = check_positive("nominal_voltage", v_nom)
        self.spec = spec
        self.num_joints = n
        self._b = spec.back_emf_damping
        builder = DiagramBuilder()

        # Supply and current limit: the input if connected, else the parameter.
        self._defaults, self._switches = {}, {}
        selector = builder.AddNamedSystem(
            "connected", _ConnectedSelector(("supply_voltage", "current_limit"), 1, 2)
        )
        for name, value in (("supply_voltage", v_nom), ("current_limit", spec.current_limit)):
            switch = builder.AddNamedSystem(f"{name}_switch", PortSwitch(1))
            external = switch.DeclareInputPort(name)
            default = switch.DeclareInputPort("default")
            assert (external.get_index(), default.get_index()) == (1, 2)
            source = builder.AddNamedSystem(f"{name}_default", ConstantVectorSource([value]))
            builder.Connect(source.get_output_port(), default)
            builder.Connect(
                selector.GetOutputPort(f"{name}_selector"), switch.get_port_selector_input_port()
            )
            builder.ExportInput(external, name)
            builder.ConnectInput(name, selector.GetInputPort(name))
            self._defaults[name], self._switches[name] = source, switch

        # Envelope (τ_stall(V), τ_max(V, I)).
        volts, amps = Variable("V"), Variable("I")
        tau_stall = _stall_torque_expression(spec, volts)
        tau_max = smin(tau_stall, spec.torque_constant * smax(0.0, amps))
        env_in = builder.AddNamedSystem("envelope_inputs", Multiplexer([1, 1]))
        envelope = builder.AddNamedSystem(
            "envelope",
            SymbolicVectorSystem(input=[volts, amps], output=[tau_stall, tau_max]),
        )
        for k, name in enumerate(("supply_voltage", "current_limit")):
            builder.Connect(self._switches[name].get_output_port(), env_in.get_input_port(k))
        builder.Connect(env_in.get_output_port(), envelope.get_input_port())

        # Law.
        q_d = [Variable(f"q_d{i}") for i in range(n)]
        q = [Variable(f"q{i}") for i in range(n)]
        v = [Variable(f"v{i}") for i in range(n)]
        s, m = Variable("tau_stall"), Variable("tau_max")
        kp, kd = spec.position_gain, spec.velocity_gain
        law_out = [smin(smax(s * (kp * (q_d[i] - q[i]) - kd * v[i]), -m), m) for i in range(n)]
        law_in = builder.AddNamedSystem("law_inputs", Multiplexer([n, n, n, 2]))
        law = builder.AddNamedSystem(
            "law", SymbolicVectorSystem(input=[*q_d, *q, *v, s, m], output=law_out)
        )
        builder.Connect(envelope.get_output_port(), law_in.get_input_port(3))
        builder.Connect(law_in.get_output_port(), law.get_input_port())
        builder.ExportInput(law_in.get_input_port(0), "joint_targets")
        builder.ExportInput(law_in.get_input_port(1), "joint_positions")
        builder.ExportInput(law_in.get_input_port(2), "joint_velocities")

        # Net torque τ_m − b·v.
        back_emf = builder.AddNamedSystem("back_emf", Gain(-self._b, n))
        net = builder.AddNamedSystem("net_torque", Adder(2, n))
        builder.ConnectInput("joint_velocities", back_emf.get_input_port())
        builder.Connect(law.get_output_port(), net.get_input_port(0))
        builder.Connect(back_emf.get_output_port(), net.get_input_port(1))
        builder.ExportOutput(law.get_output_port(), "actuation")
        builder.ExportOutput(net.get_output_port(), "torque")
        builder.BuildInto(self)

        self.joint_targets_input_port = self.GetInputPort("joint_targets")
        self.joint_positions_input_port = self.GetInputPort("joint_positions")
        self.joint_velocities_input_port = self.GetInputPort("joint_velocities")
        self.supply_voltage_input_port = self.GetInputPort("supply_voltage")
        self.current_limit_input_port = self.GetInputPort("current_limit")
        self.actuation_output_port = self.GetOutputPort("actuation")
        self.torque_output_port = self.GetOutputPort("torque")

    # -- parameters ---------------------------------------------------------
    def _default_value(self, context, name: str) -> float:
        source = self._defaults[name]
        sub = self.GetSubsystemContext(source, context)
        return float(source.get_source_value(sub).GetAtIndex(0))

    def _set_default_value(self, context, name: str, value: float) -> None:
        source = self._defaults[name]
        sub = self.GetMutableSubsystemContext(source, context)
        source.get_mutable_source_value(sub).SetAtIndex(0, value)

    def get_nominal_voltage(self, context) -> float:
        return self._default_value(context, "supply_voltage")

    def set_nominal_voltage(self, context, voltage: float) -> None:
        voltage = check_positive("nominal_voltage", voltage)
        self._set_default_value(context, "supply_voltage", voltage)

    def get_current_limit(self, context) -> float:
        return self._default_value(context, "current_limit")

    def set_current_limit(self, context, current: float) -> None:
        current = check_positive("current_limit", current)
        self._set_default_value(context, "current_limit", current)

    # -- signals in use -----------------------------------------------------
    def _switched(self, context, name: str) -> float:
        switch = self._switches[name]
        return float(switch.get_output_port().Eval(self.GetSubsystemContext(switch, context))[0])

    def supply(self, context) -> float:
        """Supply voltage in use: the input when connected, else the parameter."""
        return self._switched(context, "supply_voltage")

    def current(self, context) -> float:
        """Current limit in use (A): the input when connected, else the parameter."""
        return self._switched(context, "current_limit")


def _joints(plant, model_instance, joint_names: Sequence[str]):
    joints = []
    for name in joint_names:
        if not plant.HasJointNamed(name, model_instance):
            raise ValueError(
                f"joint_names: no joint named {name!r} in model instance "
                f"{plant.GetModelInstanceName(model_instance)!r}"
            )
        joint = plant.GetJointByName(name, model_instance)
        if joint.num_velocities() != 1:
            raise ValueError(f"joint_names: joint {name!r} is not a 1-DoF joint")
        joints.append(joint)
    return joints


def _all_actuators(plant):
    # GetJointActuatorIndices() is empty before Finalize(); walk all indices instead.
    return [plant.get_joint_actuator(JointActuatorIndex(k)) for k in range(plant.num_actuators())]


def _actuator_of(plant, joint):
    for act in _all_actuators(plant):
        if act.joint().index() == joint.index():
            return act
    return None


def configure_servo_joints(
    plant, model_instance, joint_names: Sequence[str], spec: ServoSpec
) -> None:
    """Give the joints the servo's mechanics; call before ``plant.Finalize()``.

    For each joint: adds a JointActuator if it has none, sets its rotor inertia
    and gear ratio (reflected inertia ``I_rotor·N²`` as armature), sets the
    joint's viscous damping to the back-EMF ``b`` and the actuator's effort
    limit to the stall torque at the top of the spec's voltage range (a safety
    bound; the voltage-dependent limit is applied by :class:`DynamixelServo`).
    """
    if plant.is_finalized():
        raise ValueError("configure_servo_joints must be called before plant.Finalize()")
    effort = spec.stall_torque(max(spec.voltage_range[1], spec.voltages[-1]))
    for joint in _joints(plant, model_instance, joint_names):
        act = _actuator_of(plant, joint)
        if act is None:
            act = plant.AddJointActuator(f"{joint.name()}_servo", joint, effort)
        act.set_default_rotor_inertia(spec.rotor_inertia)
        act.set_default_gear_ratio(spec.gear_ratio)
        act.set_effort_limit(effort)
        joint.set_default_damping(spec.back_emf_damping)


def add_servos(
    builder,
    plant,
    model_instance,
    joint_names: Sequence[str],
    spec: ServoSpec,
    nominal_voltage: float | None = None,
    name: str | None = None,
) -> DynamixelServo:
    """Add a :class:`DynamixelServo` for ``joint_names`` and wire it to ``plant``.

    The plant must be finalized and its joints prepared by
    :func:`configure_servo_joints` (checked). Wires measured q and v from the
    plant's state output (through a C++ Selector) and the servo's
    ``actuation`` into the plant's actuation input of ``model_instance``.
    Every actuator of that model instance must belong to one of ``joint_names``.
    Leaves ``joint_targets``, ``supply_voltage`` and ``current_limit`` for the
    caller to connect or export; returns the servo system.
    """
    if not plant.is_finalized():
        raise ValueError("add_servos needs a finalized plant (call configure_servo_joints first)")
    joints = _joints(plant, model_instance, joint_names)
    b = spec.back_emf_damping
    act_index = {}
    for joint in joints:
        act = _actuator_of(plant, joint)
        if act is None or not math.isclose(joint.default_damping(), b, rel_tol=1e-9):
            raise ValueError(
                f"joint_names: joint {joint.name()!r} was not prepared with "
                "configure_servo_joints(...) before Finalize()"
            )
        act_index[int(act.index())] = joint
    instance_acts = {
        int(a.index()): a.name()
        for a in _all_actuators(plant)
        if a.model_instance() == model_instance
    }
    if sorted(instance_acts) != sorted(act_index):
        extra = [name for i, name in instance_acts.items() if i not in act_index]
        raise ValueError(
            f"joint_names must cover every actuator of the model instance; missing {extra}"
        )
    n = len(joints)
    servo = builder.AddSystem(DynamixelServo(spec, n, nominal_voltage))
    if name:
        servo.set_name(name)
    q, v = add_joint_selectors(builder, plant, joints, f"{servo.get_name()}_measured")
    builder.Connect(q, servo.joint_positions_input_port)
    builder.Connect(v, servo.joint_velocities_input_port)
    # The plant's actuation input of this instance is ordered by actuator index.
    order = sorted(act_index)
    rows = [joints.index(act_index[a]) for a in order]
    to_plant = select_rows(
        builder, servo.actuation_output_port, rows, f"{servo.get_name()}_to_actuators"
    )
    builder.Connect(to_plant, plant.get_actuation_input_port(model_instance))
    return servo
