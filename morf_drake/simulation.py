"""The one ``simulate``: run a built scenario (or read a hand-built Diagram's logs).

:func:`simulate` runs a :class:`~morf_drake.build.BuiltScenario` for its
duration: it puts the robot in its start posture (and warms the CPG up),
watches the run (:mod:`morf_drake.monitor`), applies timed policy swaps and
bushing holds, reads the logs into a table (``time`` and one 1-D column per
logged signal), adds the derived columns (frequency in Hz, foot contact and
slip, body Euler angles) and frames the Meshcat replay when the scenario
has a visualizer. Writing a run's outputs is :mod:`morf_drake.run`;
reusing one Diagram for many runs is :class:`morf_drake.runner.Runner`.

For a hand-built Diagram, :func:`collect_logs` reads named VectorLogSinks
and :func:`run_and_collect` simulates once from the default Context (a
Diagram simulated many times: ``Runner(diagram, logs)``).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping

import numpy as np
from pydrake.systems.analysis import Simulator

from morf_drake.build import BuiltScenario, add_computed_columns, apply_policy_weights
from morf_drake.monitor import RunAborted, RunMonitor, RunStatus, is_solver_failure
from morf_drake.robots import registry as robots_registry
from morf_drake.rotations import normalized_wxyz, roll_pitch_yaw
from morf_drake.systems.cpg_rbf import refresh_networks
from morf_drake.systems.so2 import so2_step
from morf_drake.timing import phi_to_hz
from morf_drake.viz.meshcat import frame_replay, robot_extent

#: Horizontal foot speed above which a foot in contact counts as slipping (m/s, mechanisms §2.10).
SLIP_SPEED = 0.025

#: Joint types that let a robot's base move over the ground.
# --------------------------------------------------------------------------- hand-built Diagrams


def collect_logs(simulator, logs: Mapping[str, object]) -> dict[str, np.ndarray]:
    """Read named VectorLogSinks from a simulator's Context.

    Returns ``{"t": sample times, name: data (size × N), ...}``; all sinks are
    assumed to share one publish period (their times are those of the last).
    """
    out: dict[str, np.ndarray] = {}
    for name, sink in logs.items():
        log = sink.FindLog(simulator.get_context())
        out["t"] = np.array(log.sample_times())
        out[name] = np.array(log.data())
    return out


def run_and_collect(diagram, logs: Mapping[str, object], t_end: float) -> dict[str, np.ndarray]:
    """Simulate ``diagram`` once from its default Context to ``t_end`` and collect ``logs``.

    A one-off run of a hand-built Diagram; to run one Diagram many times
    (parameters set between runs) use ``Runner(diagram, logs).run(t_end)``.
    """
    simulator = Simulator(diagram)
    simulator.AdvanceTo(t_end)
    return collect_logs(simulator, logs)


# --------------------------------------------------------------------------- built scenarios


def set_initial_conditions(built: BuiltScenario, context) -> None:
    """The scenario's start of run in ``context``: the robot's initial state, the CPG warm-up."""
    sc = built.scenario
    robots_registry.set_initial_state(sc.robot, built.robot, context)
    warm = sc.controller.warmup_steps
    if warm:
        # Run the SO(2) map ahead (the reference warmed the CPG up before a
        # roll-out); build_scenario allows warm-up with the SO(2) CPG only.
        cpg = built.cpg
        cctx = cpg.GetMyMutableContextFromRoot(context)
        o = np.array(cpg.cpg_output_port.Eval(cctx))
        for _ in range(warm):
            o = so2_step(o, sc.controller.phi0, sc.controller.alpha)
        cpg.set_state(cctx, o)


def simulate(
    built: BuiltScenario,
    progress: bool = False,
    context=None,
    run_loop=None,
    simulator=None,
    timings: dict | None = None,
) -> dict[str, np.ndarray]:
    """Run the built scenario for its duration; return the logged table.

    ``run_loop(simulator, monitor)``, if given, advances the initialized
    Simulator instead of the fixed-duration loop (an interactive session runs
    until its user stops it); the table, the replay and the status checks
    are the same.

    Raises :class:`~morf_drake.monitor.RunAborted` (status ``fallen``,
    ``left_terrain`` or ``diverged``, a message, the time, and the table
    logged up to the last healthy step) when the robot falls, leaves the
    terrain or the state blows up, including when Drake's solver fails.

    ``timings`` (a dict, optional) receives the (wall s, CPU s) of each
    phase: ``setup`` (initial conditions and ``Initialize``), ``advance``
    (the ``AdvanceTo`` loop) and ``post`` (the table, the columns computed
    from it, the replay's framing).
    """
    clock = _PhaseClock(timings)
    sc = built.scenario
    # context: a Context of built.diagram to run in (a study sets parameters
    # in it to reuse the Diagram for another point); by default a new one.
    # simulator: a Simulator of built.diagram to run in, its Context at t = 0
    # (morf_drake.runner.Runner keeps one across runs).
    if simulator is not None:
        sim = simulator
    else:
        sim = Simulator(built.diagram) if context is None else Simulator(built.diagram, context)
    context = sim.get_mutable_context()
    set_initial_conditions(built, context)
    system = built.run_monitor
    if system is not None:
        system.reset()
        monitor = system.monitor
    else:
        monitor = RunMonitor.for_robot(built.robot, sc.robot.name, sc.robot.on_stand)
        monitor.install(sim)
    # Policy swaps (perturbations.policy_swaps; not in an interactive loop):
    # the simulation stops at each swap time and the motor layer's weight
    # parameters are replaced in the Context; the weights the run started
    # with are restored when it ends (a Runner reuses the Context).
    swaps = built.policy_swaps if run_loop is None else []
    start_weights = _motor_weights(built, context) if swaps else None
    for t, base, modules in swaps:
        if t <= 0.0:
            apply_policy_weights(built, context, base, modules)
    # Timed holds made of the plant's bushings (perturbations.BushingHold):
    # released at the start, switched at their event times between segments.
    events = sorted(
        (e for hold in built.timed_holds for e in hold.events()),
        key=lambda e: e[0],
    )
    for hold in built.timed_holds:
        hold.reset(context)
    for t, apply in events:
        if t <= 0.0:
            apply(context)
    # A fused CPG-RBF network registers its outputs: recompute them for the
    # Context's initial CPG state (a warm-up sets it) and parameters.
    refresh_networks((built.rbf, built.motor), context)
    sim.Initialize()
    clock.lap("setup")
    viz = built.visualizer
    if viz is not None:
        framed = robot_extent(built.robot.plant, built.robot.model_instance, context)
        # A scene that frames itself (a course): its view, held still (no follow).
        scene_frames = [s.replay_frame() for s in built.scenes if hasattr(s, "replay_frame")]
        if scene_frames:
            framed = scene_frames[0]
        viz.StartRecording()
    # Frames only on a terminal: a redirected log gets one line instead.
    on_terminal = sys.stderr.isatty()
    show = progress and on_terminal and sc.duration >= 3.0
    if progress and not on_terminal:
        print(f"morf-drake: simulating {sc.duration:g} s", file=sys.stderr, flush=True)
    chunks = max(1, min(100, int(sc.duration)))
    stops = sorted(
        {sc.duration * i / chunks for i in range(1, chunks + 1)}
        | {t for t, _, _ in swaps if 0.0 < t < sc.duration}
        | {t for t, _ in events if 0.0 < t < sc.duration}
    )
    t0 = time.monotonic()
    try:
        if run_loop is not None:
            run_loop(sim, monitor)
            stops = []
        for stop in stops:
            sim.AdvanceTo(stop)
            if monitor.status is not RunStatus.OK:
                break
            for t, base, modules in swaps:
                if t == stop:
                    apply_policy_weights(built, context, base, modules)
            for t, apply in events:
                if t == stop:
                    apply(context)
            if show:
                _progress_bar(stop / sc.duration, time.monotonic() - t0, stop)
    except RuntimeError as e:
        if not is_solver_failure(e):
            raise
        monitor.status, monitor.time = RunStatus.DIVERGED, context.get_time()
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        monitor.message = f"Drake's solver failed: {first[:300]}"
    finally:
        if start_weights is not None:
            apply_policy_weights(built, context, *start_weights)
    clock.lap("advance")
    if show:
        sys.stderr.write("\n")
    table = built.logged_table(context)
    aborted = None
    if monitor.status is not RunStatus.OK:
        keep = table["time"] <= monitor.last_ok_time
        table = {k: v[keep] for k, v in table.items()}
        aborted = RunAborted(monitor.status, monitor.message, monitor.time, monitor.last_ok_time)
    add_computed_columns(built, table)
    if len(table["time"]) >= 2:
        derive_columns(table, built)
    if viz is not None:
        viz.StopRecording()
        if len(table["time"]) >= 2:
            track = None if scene_frames else body_track(built, table)
            frame_replay(viz, table["time"], track, *framed)
        viz.PublishRecording()
    clock.lap("post")
    if aborted is not None:
        aborted.table = table
        raise aborted
    return table


class _PhaseClock:
    """(wall s, CPU s) since the previous lap, written into ``timings[name]`` (if a dict)."""

    def __init__(self, timings: dict | None):
        self.timings = timings
        self._last = (time.perf_counter(), time.process_time())

    def lap(self, name: str) -> None:
        if self.timings is None:
            return
        now = (time.perf_counter(), time.process_time())
        self.timings[name] = (now[0] - self._last[0], now[1] - self._last[1])
        self._last = now


def _motor_weights(built: BuiltScenario, context) -> tuple[np.ndarray, dict]:
    """(base weights, {module: weights}) of the motor layer in ``context``."""
    motor = built.motor
    mctx = motor.GetMyContextFromRoot(context)
    modules = {m: motor.get_module_weights(mctx, m) for m in motor.modules}
    return motor.get_base_weights(mctx), modules


def body_track(built: BuiltScenario, table: dict) -> np.ndarray | None:
    """The body's horizontal path (k×2, m) in ``table`` for a robot that walks, else None.

    What a replay's camera follows (:func:`morf_drake.viz.meshcat.frame_replay`).
    """
    if built.walks and {"body_x", "body_y"} <= table.keys():
        return np.column_stack([table["body_x"], table["body_y"]])
    return None


def _progress_bar(frac: float, wall: float, t_sim: float) -> None:
    width = 30
    done = int(round(frac * width))
    sys.stderr.write(
        f"\r[{'#' * done}{'.' * (width - done)}] {frac * 100:5.1f}%  "
        f"t = {t_sim:7.2f} s  wall {wall:6.1f} s"
    )
    sys.stderr.flush()


def derive_columns(table: dict, built: BuiltScenario) -> None:
    """Add the columns derived from a logged table: frequency in Hz, foot contact and slip,
    body Euler angles (and the body quaternion normalised)."""
    if "phi" in table:
        table["frequency_hz"] = phi_to_hz(table["phi"])
    radius = robots_registry.foot_radius(built.robot)
    leg = 0
    while f"foot{leg}_z" in table and radius is not None:
        # A foot is in contact when its sphere centre is within 1 mm of touching
        # the ground; it slips when it then moves faster than 0.025 m/s
        # horizontally (mechanisms §2.10).
        contact = table[f"foot{leg}_z"] < radius + 1e-3
        t = table["time"]
        vx = np.gradient(table[f"foot{leg}_x"], t)
        vy = np.gradient(table[f"foot{leg}_y"], t)
        table[f"foot_contact_{leg}"] = contact.astype(float)
        table[f"foot_slip_{leg}"] = (contact & (np.hypot(vx, vy) > SLIP_SPEED)).astype(float)
        leg += 1
    if "body_qw" in table:
        # The plant's quaternion drifts off unit norm (morf_drake.rotations):
        # log it normalised, and derive the angles from the unit quaternion.
        cols = [f"body_q{c}" for c in "wxyz"]
        q = normalized_wxyz(np.column_stack([table[c] for c in cols]))
        for k, c in enumerate(cols):
            table[c] = q[:, k]
        table["body_roll"], table["body_pitch"], table["body_yaw"] = roll_pitch_yaw(q).T


def electrical_power(table: Mapping[str, np.ndarray], built: BuiltScenario) -> np.ndarray | None:
    """The robot's servos' total supply power at each logged sample (W), or None.

    Sums :meth:`~morf_drake.robots.servo.ServoSpec.electrical_power` over the
    robot's joints from the logged ``torque_<joint>`` and ``velocity_<joint>``
    columns, at the logged ``supply_voltage`` (else the robot's nominal
    supply). None when the robot's servo type carries no electrical data (the
    GummiArm's mixed servos) or the torques or speeds were not logged.
    """
    robot = built.robot
    spec = getattr(robot, "servo_spec", None)
    if spec is None or not spec.has_electrical_data:
        return None
    names = list(robot.joint_names)
    if not all(f"torque_{j}" in table and f"velocity_{j}" in table for j in names):
        return None
    t = np.asarray(table["time"], dtype=float)
    voltage = (
        np.asarray(table["supply_voltage"], dtype=float)
        if "supply_voltage" in table
        else np.full(t.shape, float(robot.nominal_voltage))
    )
    tau = np.column_stack([np.asarray(table[f"torque_{j}"], dtype=float) for j in names])
    vel = np.column_stack([np.asarray(table[f"velocity_{j}"], dtype=float) for j in names])
    return spec.electrical_power(tau, vel, voltage[:, None]).sum(axis=1)
