"""Run health: end a simulation that falls, leaves the terrain or diverges, with a status.

:func:`add_run_monitor` adds a :class:`RunMonitorSystem` to a Diagram (the
scenario builder does); a periodic publish event looks at the plant every
``check_period``. A :class:`RunMonitor` can instead be installed on any
``Simulator`` (``simulator.set_monitor``), which calls it after every step.
When the robot has fallen, left the terrain or the state is no longer finite
either records a :class:`RunStatus` and a message naming the time and the
quantity, and returns ``EventStatus.ReachedTermination`` so that
``AdvanceTo`` stops at once.
``morf_drake.simulation.simulate`` then raises :class:`RunAborted` (catch it to record
a failed point); a solver failure inside Drake (e.g. SAP's "Hessian of the
momentum cost … is NaN") is turned into the same exception with status
``diverged``.

Checks, once per ``check_period`` of simulated time (default the controller
period, 1/60 s; the scenario Diagrams check every
:data:`SCENARIO_CHECK_PERIOD`, 0.5 s; a Simulator monitor is called after every step and returns
at once in between, which costs a Python call per plant step). A Drake
solver failure between two checks still ends the run as ``diverged``; the
logged table is cut at the last healthy check. Cost:
``benchmarks/monitor_cost.py`` (figures in docs/performance.md).

* ``diverged``: a non-finite plant position or velocity, or a plant state
  whose Euclidean norm exceeds :attr:`FallLimits.max_abs_state` (1e6, in the
  state's SI units: m, rad, m/s, rad/s).
* ``left_terrain``: the body origin's (x, y) is outside every terrain box's
  footprint, when the terrain is finite (the world's proximity geometry is
  boxes only; a HalfSpace or any other shape counts as unbounded, and then
  this check is off).
* ``fallen``: the body origin is more than :attr:`FallLimits.below_ground`
  below the highest terrain top surface under it, or the body's z axis is
  tilted more than :attr:`FallLimits.max_tilt` from the vertical.

Thresholds per robot (:data:`ROBOT_FALL_LIMITS`), and why:

* MORF: ``below_ground`` 0.05 m. The body origin stands ≈ 0.080 m high and
  the body's collision box is 0.069 m tall, so while the body rests on (or
  walks over) a surface its origin stays ≥ 0.035 m above it; 0.05 m below
  the surface it can only have fallen off (or through) it. ``max_tilt`` 60°:
  walking on flat ground tilts the body by less than 3° (``morf_open_loop``
  over 234 s: |pitch| ≤ 2.9°, |roll| ≤ 1.3°), a step or plate of the bundled
  obstacles by a few tens of degrees at most; at 60° the body is on its side
  or nose and no gait rights it.
* Sled legs: guide rails remove roll, pitch and yaw, so only the height (the
  sled cannot leave the floor but the check still catches a fall through it,
  0.05 m) and the terrain extent apply; ``max_tilt`` 60° never triggers.
* GummiArm: its base is welded to the world; only ``diverged`` can trigger.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from pydrake.geometry import Box, HalfSpace, Role
from pydrake.systems.framework import EventStatus, LeafSystem

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_positive


class RunStatus(StrEnum):
    """How a run ended. ``ok``: it reached its duration."""

    OK = "ok"
    FALLEN = "fallen"
    LEFT_TERRAIN = "left_terrain"
    DIVERGED = "diverged"


class RunAborted(RuntimeError):
    """A run ended early: ``status`` (a :class:`RunStatus`), ``message``, ``time`` (s).

    ``table`` is the logged table up to ``last_ok_time`` (the last step the
    monitor found healthy), or None; ``morf_drake.simulation.simulate`` fills it.
    """

    def __init__(
        self,
        status: RunStatus,
        message: str,
        time: float,
        last_ok_time: float = 0.0,
        table: dict | None = None,
    ):
        super().__init__(f"{status.value} at t = {time:.3f} s: {message}")
        self.status = RunStatus(status)
        self.message = message
        self.time = float(time)
        self.last_ok_time = float(last_ok_time)
        self.table = table


@dataclass(frozen=True)
class FallLimits:
    """Thresholds of the ``fallen`` and ``diverged`` checks (see the module docstring).

    Attributes:
        below_ground: m, > 0; fallen when the body origin is this far below the
            terrain surface under it. ``None``: no height check.
        max_tilt: rad, in (0, π]; fallen when the body z axis is tilted more.
            ``None``: no tilt check.
        max_abs_state: diverged when the norm of the plant state exceeds it.
    """

    below_ground: float | None = 0.05
    max_tilt: float | None = math.radians(60.0)
    max_abs_state: float = 1.0e6


#: Limits per robot name (reasons in the module docstring); unknown names get the default.
ROBOT_FALL_LIMITS: dict[str, FallLimits] = {
    "morf": FallLimits(below_ground=0.05, max_tilt=math.radians(60.0)),
    "sled_light": FallLimits(below_ground=0.05, max_tilt=math.radians(60.0)),
    "sled_heavy": FallLimits(below_ground=0.05, max_tilt=math.radians(60.0)),
    "gummiarm": FallLimits(below_ground=None, max_tilt=None),
}


@dataclass(frozen=True)
class TerrainExtent:
    """Footprints of the terrain boxes welded to the world.

    ``boxes``: rows (cx, cy, cos yaw, sin yaw, half x, half y, top z) of each
    box whose axes are level (a tilted box's footprint is not a rectangle and
    it is left out). ``bounded``: False when some world geometry is unbounded
    or not a box (then ``left_terrain`` is not checked). ``floor``: the top of
    the highest HalfSpace, or None. ``other_shapes``: some world geometry is
    neither a level box nor a HalfSpace (then its support is unknown and
    :meth:`support_height` may be None where the robot stands on it).
    """

    boxes: np.ndarray
    bounded: bool
    floor: float | None
    other_shapes: bool = False

    def support_height(self, x: float, y: float) -> float | None:
        """Highest terrain top surface under (x, y), or None if there is none.

        With no terrain geometry at all, the world's ground level z = 0.
        """
        if not len(self.boxes) and self.floor is None and not self.other_shapes:
            return 0.0
        best = self.floor
        for cx, cy, c, s, hx, hy, top in self._rows:
            dx, dy = x - cx, y - cy
            if abs(c * dx + s * dy) <= hx and abs(c * dy - s * dx) <= hy:
                best = top if best is None or top > best else best
        return best

    @property
    def _rows(self) -> list[tuple[float, ...]]:
        rows = self.__dict__.get("_rows_cache")
        if rows is None:
            rows = [tuple(float(v) for v in r) for r in self.boxes]
            object.__setattr__(self, "_rows_cache", rows)
        return rows

    def describe(self) -> str:
        if not len(self.boxes):
            return "no terrain box"
        b = self.boxes
        c, s = np.abs(b[:, 2]), np.abs(b[:, 3])
        hx, hy = c * b[:, 4] + s * b[:, 5], s * b[:, 4] + c * b[:, 5]
        return (
            f"terrain boxes span x [{(b[:, 0] - hx).min():.2f}, {(b[:, 0] + hx).max():.2f}] m, "
            f"y [{(b[:, 1] - hy).min():.2f}, {(b[:, 1] + hy).max():.2f}] m"
        )


def terrain_extent(scene_graph) -> TerrainExtent:
    """The :class:`TerrainExtent` of the proximity geometry anchored to the world."""
    inspector = scene_graph.model_inspector()
    rows, bounded, floor, other = [], True, None, False
    for gid in inspector.GetGeometries(inspector.world_frame_id(), Role.kProximity):
        shape = inspector.GetShape(gid)
        X = inspector.GetPoseInFrame(gid)
        R = X.rotation().matrix()
        if isinstance(shape, Box) and abs(R[2, 2]) > 1.0 - 1e-9:
            c = X.translation()
            rows.append(
                [c[0], c[1], R[0, 0], R[1, 0], shape.width() / 2, shape.depth() / 2]
                + [c[2] + shape.height() / 2]
            )
        elif isinstance(shape, HalfSpace):
            bounded = False
            top = float(X.translation()[2]) if abs(R[2, 2]) > 1.0 - 1e-9 else None
            if top is not None:
                floor = top if floor is None else max(floor, top)
        else:
            bounded, other = False, True
    boxes = np.array(rows, float).reshape(-1, 7)
    return TerrainExtent(boxes, bounded and bool(rows), floor, other)


class RunMonitor:
    """A Simulator monitor that ends a run that falls, leaves the terrain or diverges.

    ``plant``: the MultibodyPlant; ``body``: the base body whose pose is
    checked, or None (only ``diverged`` then); ``terrain``: the
    :class:`TerrainExtent` (None: no terrain checks); ``limits``:
    :class:`FallLimits`; ``check_period``: s of simulated time between checks.
    After a stop, :attr:`status`, :attr:`message` and :attr:`time` say why;
    :attr:`last_ok_time` is the last healthy check.
    """

    def __init__(
        self,
        plant,
        body=None,
        terrain: TerrainExtent | None = None,
        limits: FallLimits | None = None,
        check_period: float = CONTROL_PERIOD,
    ):
        self._plant = plant
        self.check_period = check_positive("check_period", check_period)
        self._body = body
        self.terrain = terrain
        self.limits = limits or FallLimits()
        self._max_sq = self.limits.max_abs_state**2
        self._cos_tilt = math.cos(self.limits.max_tilt) if self.limits.max_tilt else None
        self.reset()

    @classmethod
    def for_robot(
        cls,
        robot,
        robot_name: str,
        body_fixed: bool = False,
        check_period: float = CONTROL_PERIOD,
    ) -> RunMonitor:
        """The monitor for a robot's :class:`RobotHandles` (limits by ``robot_name``).

        The base body is the handles' ``body``; ``body_fixed`` (on a stand), or a
        robot whose limits check neither height nor tilt (a welded base): only
        ``diverged`` applies.
        """
        limits = ROBOT_FALL_LIMITS.get(robot_name, FallLimits())
        fixed = body_fixed or (limits.below_ground is None and limits.max_tilt is None)
        body = None if fixed else base_body(robot)
        terrain = terrain_extent(robot.scene_graph) if body is not None else None
        return cls(robot.plant, body, terrain, limits, check_period)

    def reset(self) -> None:
        self._next_check = -math.inf
        self.status = RunStatus.OK
        self.message = ""
        self.time = math.nan
        self.last_ok_time = 0.0

    def install(self, simulator) -> RunMonitor:
        simulator.set_monitor(self)
        return self

    def __call__(self, root_context) -> EventStatus:
        t = root_context.get_time()
        if t < self._next_check:
            return EventStatus.DidNothing()
        self._next_check = t + self.check_period * (1.0 - 1e-9)
        if self.record(self.check(root_context), t):
            return EventStatus.DidNothing()
        return EventStatus.ReachedTermination(None, f"{self.status.value}: {self.message}")

    def record(self, problem: tuple[RunStatus, str] | None, t: float) -> bool:
        """Keep the outcome of a check made at time ``t``; True when healthy."""
        if problem is None:
            self.last_ok_time = t
            return True
        self.status, self.message = problem
        self.time = t
        return False

    def check(self, root_context) -> tuple[RunStatus, str] | None:
        """(status, message) of the first failed check, or None when healthy."""
        plant_context = self._plant.GetMyContextFromRoot(root_context)
        x = self._plant.GetPositionsAndVelocities(plant_context)
        return self.check_state(x) or self.check_pose(plant_context)

    def check_state(self, x: np.ndarray) -> tuple[RunStatus, str] | None:
        """The ``diverged`` check on a plant state vector."""
        lim = self.limits
        # One BLAS pass: NaN and inf propagate into the sum of squares.
        if not float(x.dot(x)) <= self._max_sq:
            if not np.isfinite(x).all():
                i = int(np.flatnonzero(~np.isfinite(x))[0])
                return RunStatus.DIVERGED, f"plant state entry {i} is {x[i]} (non-finite)"
            i = int(np.argmax(np.abs(x)))
            return (
                RunStatus.DIVERGED,
                f"plant state norm exceeds {lim.max_abs_state:.3g} (entry {i} is {x[i]:.4g})",
            )
        return None

    def check_pose(self, plant_context) -> tuple[RunStatus, str] | None:
        """The ``left_terrain`` and ``fallen`` checks on a (finite) plant context."""
        if self._body is None:
            return None
        X_WB = self._plant.EvalBodyPoseInWorld(plant_context, self._body)
        px, py, pz = X_WB.translation()
        return self.check_position_and_tilt(px, py, pz, X_WB.rotation().matrix()[2, 2])

    def check_body_pose(self, pose) -> tuple[RunStatus, str] | None:
        """The same checks on a (finite) body pose vector (qw, qx, qy, qz, x, y, z).

        The quaternion need not be of unit norm (the plant's drifts): the
        tilt is that of the normalised one, ``z_B · z_W = 1 − 2 (qx² + qy²) / |q|²``.
        """
        if self._body is None:
            return None
        qw, qx, qy, qz, px, py, pz = (float(v) for v in pose)
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy) / (qw * qw + qx * qx + qy * qy + qz * qz)
        return self.check_position_and_tilt(px, py, pz, cos_tilt)

    def check_position_and_tilt(
        self, px: float, py: float, pz: float, cos_tilt: float
    ) -> tuple[RunStatus, str] | None:
        """``left_terrain`` and ``fallen`` from the body origin (m) and ``z_B · z_W``."""
        lim = self.limits
        terrain = self.terrain
        if terrain is not None:
            support = terrain.support_height(px, py)
            if support is None and terrain.bounded:
                return (
                    RunStatus.LEFT_TERRAIN,
                    f"body at (x, y) = ({px:.3f}, {py:.3f}) m is outside the terrain "
                    f"({terrain.describe()})",
                )
            if (
                support is not None
                and lim.below_ground is not None
                and pz < support - lim.below_ground
            ):
                return (
                    RunStatus.FALLEN,
                    f"body height z = {pz:.3f} m is more than {lim.below_ground:.3g} m below "
                    f"the terrain surface z = {support:.3f} m under it",
                )
        if self._cos_tilt is not None:
            if cos_tilt < self._cos_tilt:
                tilt = math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt))))
                return (
                    RunStatus.FALLEN,
                    f"body tilt {tilt:.1f}° from vertical exceeds "
                    f"{math.degrees(lim.max_tilt):.0f}°",
                )
        return None


@no_witness_lookup
class RunMonitorSystem(LeafSystem):
    """The :class:`RunMonitor` checks as a periodic publish event inside a Diagram.

    Called from C++ only once per ``check_period`` (not after every simulator
    step, as a Simulator monitor is), so it costs one Python call per
    check. On a failed check the event returns
    ``EventStatus.ReachedTermination`` and ``AdvanceTo`` returns at that time.

    Ports:
        state (input, plant states): the plant's state output (``diverged``).
        body_pose (input, 7): the base body's pose (qw, qx, qy, qz, x, y, z),
            e.g. the robot handles' ``body_pose`` (``fallen``,
            ``left_terrain``); unconnected, those checks evaluate the body's
            pose in a Context of the plant of this system's own.

    State: none (the outcome is kept in :attr:`monitor`: ``status``,
    ``message``, ``time``, ``last_ok_time``; :meth:`reset` it before reusing
    the Diagram for another run, as ``morf_drake.simulation.simulate`` does). The
    outcome lives in this object, not in a Context: run one Simulator at a
    time per built Diagram (one Diagram per worker thread or process).
    """

    def __init__(self, monitor: RunMonitor):
        super().__init__()
        self.monitor = monitor
        plant = monitor._plant
        self._plant_context = None
        self.state_input_port = self.DeclareVectorInputPort("state", plant.num_multibody_states())
        self.body_pose_input_port = self.DeclareVectorInputPort("body_pose", 7)
        self.DeclarePeriodicPublishEvent(monitor.check_period, 0.0, self.Check)

    def reset(self) -> None:
        self.monitor.reset()

    def Check(self, context) -> EventStatus:
        m = self.monitor
        problem = m.check_state(self.state_input_port.Eval(context))
        if problem is None and m._body is not None:
            if self.body_pose_input_port.HasValue(context):
                problem = m.check_body_pose(self.body_pose_input_port.Eval(context))
            else:
                if self._plant_context is None:
                    self._plant_context = m._plant.CreateDefaultContext()
                x = self.state_input_port.Eval(context)
                m._plant.SetPositionsAndVelocities(self._plant_context, x)
                problem = m.check_pose(self._plant_context)
        if m.record(problem, context.get_time()):
            return EventStatus.Succeeded()
        return EventStatus.ReachedTermination(self, f"{m.status.value}: {m.message}")


#: Check period of the scenario Diagrams' monitor (s): 2 Hz, off the controller rate.
#: A fallen robot stays fallen and a robot off the terrain stays off it, so a
#: check every 0.5 s ends such a run at most 0.5 s of simulated time late
#: (the table is cut at the last healthy check); a blow-up between checks
#: ends the run through the solver (``diverged``) or at the next check. Each
#: check is a Python call between two contact solves, ≈ 85–200 µs there (cold
#: caches; ≈ 6 µs in a hot loop): at 10 Hz that was ≈ 0.1 of a controller's
#: ratio to its replay at a 16.7 ms plant step, at 2 Hz a fifth of it.
SCENARIO_CHECK_PERIOD = 0.5


def add_run_monitor(
    builder,
    robot,
    robot_name: str,
    body_fixed: bool = False,
    check_period: float = SCENARIO_CHECK_PERIOD,
):
    """Add a :class:`RunMonitorSystem` for ``robot`` (its plant's state, its body pose)."""
    system = builder.AddSystem(
        RunMonitorSystem(RunMonitor.for_robot(robot, robot_name, body_fixed, check_period))
    )
    system.set_name("run_monitor")
    builder.Connect(robot.plant.get_state_output_port(), system.state_input_port)
    if system.monitor._body is not None and robot.body_pose is not None:
        builder.Connect(robot.body_pose, system.body_pose_input_port)
    return system


def base_body(robot):
    """The robot's base body (its handles' ``body``)."""
    return robot.body


#: Substrings of Drake's messages when the discrete solver fails on a blown-up state.
SOLVER_FAILURE_MARKERS: tuple[str, ...] = (
    "NaN",
    "nan",
    "SAP",
    "Sap",
    "converge",
    "not finite",
    "non-finite",
)


def is_solver_failure(error: BaseException) -> bool:
    """Whether a RuntimeError from ``AdvanceTo`` is Drake's solver giving up on the state."""
    text = str(error)
    return isinstance(error, RuntimeError) and any(m in text for m in SOLVER_FAILURE_MARKERS)


__all__ = [
    "ROBOT_FALL_LIMITS",
    "FallLimits",
    "RunAborted",
    "RunMonitor",
    "RunMonitorSystem",
    "RunStatus",
    "add_run_monitor",
    "TerrainExtent",
    "is_solver_failure",
    "terrain_extent",
]
