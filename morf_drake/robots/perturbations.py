"""Perturbation hooks for robot plants: blocking a body, joint-sensor noise, supply schedules.

* :class:`BodyHold` — a "hand" that holds a point of a body (a foot, the arm's
  wrist, MORF's body) in place during a time window: a spring–damper to where
  the point was when the window opened, applied through the plant's
  ``applied_spatial_force`` input; optionally also holds the orientation.
* :class:`BushingHold` — the same hold as a C++ force element of the plant
  (Drake's ``LinearBushingRollPitchYaw`` between a world anchor frame and the
  point), added before Finalize and switched on and off between simulation
  segments: no Python at the plant rate, nothing evaluated outside the window.
* :func:`connect_spatial_forces` — feed several such sources into the plant's
  one ``applied_spatial_force`` input (Drake's multiplexer).
* :class:`JointSensorNoise` — additive Gaussian noise of a given variance on a
  vector signal (joint-angle sensors), sampled every controller step from a
  seed stored in the Context (one seed → one result, also after a reset).
* :func:`supply_voltage_schedule` — piecewise-constant V(t) as a TrajectorySource.

mechanisms §4 (E4 sensor noise and power drop, E5 voltage 15.5 → 12.8 V, E6/E7 blocking).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis, Quaternion
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    ExternallyAppliedSpatialForce,
    ExternallyAppliedSpatialForceMultiplexer,
)
from pydrake.multibody.tree import FixedOffsetFrame, LinearBushingRollPitchYaw
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_array, check_int, check_nonnegative, check_positive

#: Period of a one-shot event (s): the event fires at its offset and never again in a run.
_ONE_SHOT = 1.0e9


def _first_multiple_at_or_after(period: float, t: float) -> float:
    """The smallest ``k·period`` (k integer ≥ 0, computed as a product) that is ≥ t."""
    k = max(0, int(np.ceil(t / period)))
    while k > 0 and (k - 1) * period >= t:
        k -= 1
    while k * period < t:
        k += 1
    return k * period


#: BodyHold's and BushingHold's default gains: N/m, N·s/m, N·m/rad, N·m·s/rad.
HOLD_DEFAULT_GAINS = dict(
    stiffness=1.0e4, damping=50.0, rotational_stiffness=0.0, rotational_damping=0.0
)


def _checked_window(start: float, end: float) -> tuple[float, float]:
    start = check_nonnegative("start", start)
    end = check_positive("end", end)
    if end <= start:
        raise ValueError(f"end must be > start ({start}), got {end!r}")
    return float(start), float(end)


@no_witness_lookup
class BodyHold(LeafSystem):
    """Hold a point of one body in place from ``start`` to ``end`` (s) with a spring–damper.

    While active the system applies at the point Q (``point_in_body``, m, in
    the body frame) the world force ``F = −k (p_WQ − p_anchor) − d v_WQ`` and
    the torque ``τ = −k_r θ·u − d_r ω`` (θ·u the axis-angle of the body's
    rotation since the window opened; zero with the default k_r = d_r = 0).
    The anchor is the point's position (and the body's orientation) at the
    first multiple of ``update_period`` at or after ``start``; the force acts
    at the plant steps after that and before ``end``. Outside the window the
    force list is empty.

    Cost: the anchor is captured and released by two discrete-update events
    (at the first multiples of ``update_period`` at or after ``start`` and
    ``end``), not by an update every plant step; outside the window the
    ``spatial_forces`` output returns the empty list after two reads from the
    Context (no allocation, no plant query).

    The force is computed from the last plant state (explicit): on a mass m
    alone, plant step h, it is stable only while ``k·h²/m + 2·d·h/m < 4``, and
    the damping term counts as much as the spring. Keep both well inside that
    bound for the body's effective mass (the same with k_r, d_r and the
    inertia). Measured on a MORF foot (the leg's joints add their own implicit
    damping): the defaults (1e4 N/m, 50 N·s/m, a firm hand: the BC joint moves
    < 10 % of its stroke) and 2e4 N/m are stable up to h = 1/60 s; 5e4 N/m is
    not at 1/60 s.

    .. code-block:: text

                                 ┌──────────┐
        body_poses ─────────────►│ BodyHold ├────► spatial_forces
        body_spatial_velocities ►│          ├────► active (1)
                                 └──────────┘

    Ports:
        body_poses (input, abstract): the plant's ``body_poses`` output.
        body_spatial_velocities (input, abstract): the plant's
            ``body_spatial_velocities`` output.
        spatial_forces (output, abstract list of ExternallyAppliedSpatialForce):
            for the plant's ``applied_spatial_force`` input.
        active (output, 1): 1 while holding, else 0.

    State:
        discrete (8): anchor position (3, m), anchor orientation quaternion
        (4, wxyz), captured flag (1); set by the capture event, the flag
        cleared by the release event.

    Parameters (Context):
        stiffness (N/m), damping (N·s/m), rotational_stiffness (N·m/rad),
        rotational_damping (N·m·s/rad). The window (start, end) is fixed at
        construction (the event times are declared from it).
    """

    def __init__(
        self,
        plant,
        body,
        start: float,
        end: float,
        point_in_body=(0.0, 0.0, 0.0),
        stiffness: float = 1.0e4,
        damping: float = 50.0,
        rotational_stiffness: float = 0.0,
        rotational_damping: float = 0.0,
        update_period: float | None = None,
    ):
        super().__init__()
        start, end = _checked_window(start, end)
        self._k = self.DeclareNumericParameter(
            BasicVector(
                [
                    check_nonnegative("stiffness", stiffness),
                    check_nonnegative("damping", damping),
                    check_nonnegative("rotational_stiffness", rotational_stiffness),
                    check_nonnegative("rotational_damping", rotational_damping),
                ]
            )
        )
        self.start, self.end = float(start), float(end)
        self._body_index = body.index()
        self._body_int = int(body.index())
        self._p_BQ = check_array("point_in_body", point_in_body, (3,))
        period = plant.time_step() if update_period is None else update_period
        period = check_positive("update_period", period)
        x0 = np.array([0, 0, 0, 1, 0, 0, 0, 0], float)
        self._state = self.DeclareDiscreteState(BasicVector(x0))
        # One-shot events at the first update-period multiples at or after
        # start and end, computed as k·period like the plant's own step times.
        self.capture_time = _first_multiple_at_or_after(period, start)
        self.release_time = _first_multiple_at_or_after(period, end)
        self.DeclarePeriodicDiscreteUpdateEvent(_ONE_SHOT, self.capture_time, self.Capture)
        self.DeclarePeriodicDiscreteUpdateEvent(_ONE_SHOT, self.release_time, self.Release)
        self.body_poses_input_port = self.DeclareAbstractInputPort(
            "body_poses", plant.get_body_poses_output_port().Allocate()
        )
        self.body_spatial_velocities_input_port = self.DeclareAbstractInputPort(
            "body_spatial_velocities", plant.get_body_spatial_velocities_output_port().Allocate()
        )
        prereq = {
            self.all_input_ports_ticket(),
            self.xd_ticket(),
            self.all_parameters_ticket(),
            self.time_ticket(),
        }
        self.spatial_forces_output_port = self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self.CalcForces,
            prerequisites_of_calc=prereq,
        )
        self.active_output_port = self.DeclareVectorOutputPort(
            "active", 1, self.CalcActive, prerequisites_of_calc=prereq
        )

    @classmethod
    def connect(cls, builder, plant, body, start, end, **kwargs) -> BodyHold:
        """Add a BodyHold to ``builder`` and connect its inputs from ``plant``.

        The ``spatial_forces`` output is left for the caller (connect it to
        ``plant.get_applied_spatial_force_input_port()`` directly or through
        :func:`connect_spatial_forces`).
        """
        hold = builder.AddSystem(cls(plant, body, start, end, **kwargs))
        builder.Connect(plant.get_body_poses_output_port(), hold.body_poses_input_port)
        builder.Connect(
            plant.get_body_spatial_velocities_output_port(),
            hold.body_spatial_velocities_input_port,
        )
        return hold

    # -- parameters ---------------------------------------------------------
    def set_stiffness(self, context, stiffness: float, damping: float) -> None:
        p = context.get_mutable_numeric_parameter(self._k)
        p.SetAtIndex(0, check_nonnegative("stiffness", stiffness))
        p.SetAtIndex(1, check_nonnegative("damping", damping))

    def _holding(self, context) -> bool:
        """Captured and inside the window (the force acts)."""
        t = context.get_time()
        if not (self.start <= t < self.end):
            return False
        return context.get_discrete_state(self._state).GetAtIndex(7) > 0.5

    # -- dynamics -----------------------------------------------------------
    def _pose(self, context):
        return self.body_poses_input_port.Eval(context)[self._body_int]

    def Capture(self, context, discrete_state):
        x = context.get_discrete_state(self._state).get_value().copy()
        if x[7] < 0.5:
            X_WB = self._pose(context)
            x[:3] = X_WB.multiply(self._p_BQ)
            x[3:7] = X_WB.rotation().ToQuaternion().wxyz()
            x[7] = 1.0
        discrete_state.get_mutable_vector(self._state).SetFromVector(x)

    def Release(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._state).SetAtIndex(7, 0.0)

    def CalcActive(self, context, output):
        output.SetAtIndex(0, 1.0 if self._holding(context) else 0.0)

    def CalcForces(self, context, output):
        if not self._holding(context):
            if output.get_value():
                output.set_value([])
            return
        x = context.get_discrete_state(self._state).get_value()
        k, d, kr, dr = context.get_numeric_parameter(self._k).get_value().tolist()
        X_WB = self._pose(context)
        V_WB = self.body_spatial_velocities_input_port.Eval(context)[self._body_int]
        R_WB = X_WB.rotation()
        p_BQ_W = R_WB.multiply(self._p_BQ)
        w = V_WB.rotational()
        # v_WQ = v_WBo + w × p_BoQ_W, written out (numpy.cross costs more than the rest).
        wx, wy, wz = w.tolist()
        px, py, pz = p_BQ_W.tolist()
        v_WQ = V_WB.translational() + np.array(
            [wy * pz - wz * py, wz * px - wx * pz, wx * py - wy * px]
        )
        f = -k * (X_WB.translation() + p_BQ_W - x[:3]) - d * v_WQ
        tau = -dr * w
        if kr > 0.0:
            q = x[3:7] / np.linalg.norm(x[3:7])
            R_err = R_WB.multiply(RotationMatrix(Quaternion(q)).inverse())
            aa = AngleAxis(R_err.matrix())
            tau = tau - kr * aa.angle() * aa.axis()
        force = ExternallyAppliedSpatialForce()
        force.body_index = self._body_index
        force.p_BoBq_B = self._p_BQ
        force.F_Bq_W = SpatialForce(tau=tau, f=f)
        output.set_value([force])


class BushingHold:
    """A :class:`BodyHold` made of the plant's own C++ force element, switched by the run.

    Adds to a plant **before Finalize** a frame ``A`` fixed to the world (the
    anchor) and, between ``A`` and the point Q of ``body`` (``point_in_body``,
    m, a frame ``C`` with the body's orientation), Drake's
    ``LinearBushingRollPitchYaw`` with force stiffness/damping ``stiffness``,
    ``damping`` on each axis and torque stiffness/damping
    ``rotational_stiffness``, ``rotational_damping`` on each roll-pitch-yaw
    angle (keyword gains, :class:`BodyHold`'s defaults
    :data:`HOLD_DEFAULT_GAINS`; ``update_period`` and ``name``, a prefix of
    its frames' names, as further keywords). Its gains are Context
    parameters of the plant, zero (no force) in the default Context. The run
    stops at the hold's event times (:meth:`events`, as for policy swaps) and
    calls each event's function on the root Context:

    * just after the plant's step at ``capture_time`` (the first multiple of
      ``update_period``, default the plant step h, at or after ``start``), at
      ``capture_time + h/2``: the anchor frame's pose (a Context parameter)
      becomes the point's pose X_WC, and the gains are set;
    * at ``release_time`` (the first multiple at or after ``end``), before
      the plant's step there: the gains go back to zero.

    These are :class:`BodyHold`'s instants: its capture event runs after the
    plant's step at the capture time (Drake handles the plant's unrestricted
    update before the discrete ones), so the force acts at the steps from
    ``capture_time + h`` to the last one before ``release_time``. :meth:`reset`
    (gains zero) puts a reused Context back to the start of a run. The force
    is computed in C++ by the plant, explicitly from the last state like
    BodyHold's (same stability bound); outside the window it costs one
    zero-gain force element per step. What differs from BodyHold: the torque
    comes from the roll-pitch-yaw angles of the rotation since the capture
    (not the axis-angle), and the force is expressed in the bushing's
    half-angle frame and applied midway between anchor and point; both agree
    to first order in the small rotation and displacement the hold allows.
    On MORF's 1 s base hold at 8 ms the body at the release is within
    ``tests/robots/test_bushing_hold.py``'s tolerance of BodyHold's.
    """

    def __init__(self, plant, body, start: float, end: float, point_in_body=(0, 0, 0), **options):
        # options: the gains, update_period (s, default the plant step), name (frames' prefix).
        update_period = options.pop("update_period", None)
        name = str(options.pop("name", ""))
        gains = options
        if plant.is_finalized():
            raise ValueError("BushingHold: add it to the plant before Finalize")
        unknown = sorted(set(gains) - set(HOLD_DEFAULT_GAINS))
        if unknown:
            raise TypeError(
                f"BushingHold: unknown gains {unknown}; it takes {list(HOLD_DEFAULT_GAINS)}"
            )
        self.start, self.end = _checked_window(start, end)
        self.body = body
        gains = {**HOLD_DEFAULT_GAINS, **gains}
        self.gains = tuple(check_nonnegative(k, float(gains[k])) for k in HOLD_DEFAULT_GAINS)
        p_BQ = check_array("point_in_body", np.asarray(point_in_body, float), (3,))
        period = plant.time_step() if update_period is None else update_period
        period = check_positive("update_period", period)
        self.capture_time = _first_multiple_at_or_after(period, start)
        self.release_time = _first_multiple_at_or_after(period, end)
        #: When the run captures the anchor: after the plant's step at capture_time.
        self.anchor_time = self.capture_time + 0.5 * plant.time_step()
        label = name or f"{body.name()}_hold_{len(plant.GetFrameIndices(body.model_instance()))}"
        self.plant = plant
        self.anchor = plant.AddFrame(
            FixedOffsetFrame(f"{label}_anchor", plant.world_frame(), RigidTransform())
        )
        self.point = plant.AddFrame(FixedOffsetFrame(f"{label}_point", body, RigidTransform(p_BQ)))
        zero = np.zeros(3)
        self.bushing = plant.AddForceElement(
            LinearBushingRollPitchYaw(self.anchor, self.point, zero, zero, zero, zero)
        )

    @classmethod
    def for_base(cls, plant, body, start: float, end: float, **kwargs) -> BushingHold:
        """A hold of ``body``'s origin with :data:`BASE_HOLD_GAINS` (the base hold)."""
        return cls(plant, body, start, end, **{**BASE_HOLD_GAINS, **kwargs})

    def _set_gains(self, plant_context, k: float, d: float, kr: float, kr_d: float) -> None:
        b = self.bushing
        b.SetForceStiffnessConstants(plant_context, np.full(3, k))
        b.SetForceDampingConstants(plant_context, np.full(3, d))
        b.SetTorqueStiffnessConstants(plant_context, np.full(3, kr))
        b.SetTorqueDampingConstants(plant_context, np.full(3, kr_d))

    def _plant_context(self, root_context):
        return self.plant.GetMyMutableContextFromRoot(root_context)

    def reset(self, root_context) -> None:
        """Released (gains zero): the state of a Context at the start of a run."""
        self._set_gains(self._plant_context(root_context), 0.0, 0.0, 0.0, 0.0)

    def capture(self, root_context) -> None:
        """Anchor at the point's present pose and switch the gains on."""
        ctx = self._plant_context(root_context)
        self.anchor.SetPoseInParentFrame(ctx, self.point.CalcPoseInWorld(ctx))
        self._set_gains(ctx, *self.gains)

    def release(self, root_context) -> None:
        """Switch the gains off (the force stops)."""
        self.reset(root_context)

    def is_active(self, root_context) -> bool:
        ctx = self.plant.GetMyContextFromRoot(root_context)
        return bool(np.any(self.bushing.GetForceStiffnessConstants(ctx) > 0)) or bool(
            np.any(self.bushing.GetTorqueStiffnessConstants(ctx) > 0)
        )

    def events(self) -> list[tuple[float, Callable]]:
        """[(time, function of the root Context)]: capture, then release."""
        return [(self.anchor_time, self.capture), (self.release_time, self.release)]


#: Gains of the hand that holds a walking robot's base still at the start of a
#: run (the reference code fixed the body for the first 1.0 s): firm in
#: translation and rotation, stable at plant steps up to 1/60 s on MORF.
BASE_HOLD_GAINS = dict(
    stiffness=5000.0, damping=100.0, rotational_stiffness=20.0, rotational_damping=0.5
)


def hold_base(builder, plant, body, start: float, end: float) -> BodyHold:
    """A :class:`BodyHold` with :data:`BASE_HOLD_GAINS` on a robot's base body."""
    return BodyHold.connect(builder, plant, body, start, end, **BASE_HOLD_GAINS)


def connect_spatial_forces(builder, plant, ports: Sequence) -> None:
    """Connect one or more ``spatial_forces`` outputs to the plant's applied-force input."""
    ports = list(ports)
    if not ports:
        raise ValueError("ports must name at least one spatial-force output")
    if len(ports) == 1:
        builder.Connect(ports[0], plant.get_applied_spatial_force_input_port())
        return
    mux = builder.AddSystem(ExternallyAppliedSpatialForceMultiplexer(len(ports)))
    for i, port in enumerate(ports):
        builder.Connect(port, mux.get_input_port(i))
    builder.Connect(mux.get_output_port(), plant.get_applied_spatial_force_input_port())


@no_witness_lookup
class JointSensorNoise(LeafSystem):
    """Add zero-mean Gaussian noise of variance σ² to a vector signal, resampled every period.

    .. code-block:: text

                   ┌──────────────────┐
        signal ───►│ JointSensorNoise ├────► noisy  (signal + n(k))
                   └──────────────────┘

    Ports:
        signal (input, n): e.g. measured joint angles (rad).
        noisy (output, n): ``signal + n(k)``, ``n(k) ~ N(0, σ² I)`` held
            between samples.

    State:
        discrete (n + 1): the current noise sample and the sample index k,
        updated every ``period`` s (default 1/60 s).

    Parameters (Context):
        variance σ² (≥ 0, rad²), seed (integer ≥ 0). The sample k is drawn
        from ``numpy.random.default_rng([seed, k])``, so the same seed gives
        the same sequence after a Context reset and in any worker.
    """

    def __init__(self, size: int, variance: float, seed: int = 0, period: float = CONTROL_PERIOD):
        super().__init__()
        n = check_int("size", size, low=1)
        self.size = n
        self._params = self.DeclareNumericParameter(
            BasicVector([check_nonnegative("variance", variance), check_int("seed", seed, low=0)])
        )
        self._state = self.DeclareDiscreteState(n + 1)
        self.DeclarePeriodicDiscreteUpdateEvent(check_positive("period", period), 0.0, self.Update)
        self.signal_input_port = self.DeclareVectorInputPort("signal", n)
        self.noisy_output_port = self.DeclareVectorOutputPort(
            "noisy",
            n,
            self.CalcNoisy,
            prerequisites_of_calc={self.signal_input_port.ticket(), self.xd_ticket()},
        )

    def set_variance(self, context, variance: float) -> None:
        context.get_mutable_numeric_parameter(self._params).SetAtIndex(
            0, check_nonnegative("variance", variance)
        )

    def set_seed(self, context, seed: int) -> None:
        context.get_mutable_numeric_parameter(self._params).SetAtIndex(
            1, check_int("seed", seed, low=0)
        )

    def Update(self, context, discrete_state):
        x = context.get_discrete_state(self._state).get_value()
        variance, seed = context.get_numeric_parameter(self._params).get_value()
        k = int(x[-1]) + 1
        rng = np.random.default_rng([int(seed), k])
        out = np.empty(self.size + 1)
        out[:-1] = rng.normal(0.0, np.sqrt(variance), self.size)
        out[-1] = k
        discrete_state.get_mutable_vector(self._state).SetFromVector(out)

    def CalcNoisy(self, context, output):
        x = context.get_discrete_state(self._state).get_value()
        output.SetFromVector(self.signal_input_port.Eval(context) + x[:-1])


def supply_voltage_schedule(times: Sequence[float], voltages: Sequence[float]) -> TrajectorySource:
    """Piecewise-constant supply V(t): ``voltages[i]`` from ``times[i]`` until ``times[i+1]``.

    ``times`` must start at 0 and increase; the last voltage holds forever.
    Returns a (C++) TrajectorySource with one output (V); add it to a builder
    and connect it to the robot's ``supply_voltage`` input. E5's profile is
    ``supply_voltage_schedule([0, 10, 30], [15.5, 12.8, 15.5])``.
    """
    t = np.asarray(times, float).ravel()
    v = np.asarray(voltages, float).ravel()
    if t.size == 0 or t.size != v.size:
        raise ValueError(
            f"times and voltages must be non-empty and of equal length, got {t.size}, {v.size}"
        )
    if t[0] != 0.0 or np.any(np.diff(t) <= 0):
        raise ValueError(f"times must start at 0 and increase strictly, got {t.tolist()}")
    for x in v:
        check_nonnegative("voltages", x)
    return piecewise_constant_source(t, v)


def piecewise_constant_source(times: Sequence[float], values: Sequence) -> TrajectorySource:
    """A (C++) TrajectorySource holding ``values[i]`` from ``times[i]`` until ``times[i+1]``.

    ``times`` increase strictly; each value is a scalar or a vector (all of one
    size); the last value holds forever (a final break 1e6 s later, since a
    zero-order hold needs two breaks). The one piecewise-constant schedule of
    the package: supply, current-limit and module-enable schedules use it.
    """
    t = [float(x) for x in times]
    if not t or len(t) != len(values):
        raise ValueError(
            f"times and values must be non-empty and of equal length, got {len(t)}, {len(values)}"
        )
    if any(b <= a for a, b in zip(t, t[1:], strict=False)):
        raise ValueError(f"times must increase strictly, got {t}")
    columns = [np.atleast_1d(np.asarray(v, dtype=float)) for v in values]
    breaks = np.append(t, t[-1] + 1e6)
    samples = np.column_stack([*columns, columns[-1]])
    return TrajectorySource(PiecewisePolynomial.ZeroOrderHold(breaks, samples))
