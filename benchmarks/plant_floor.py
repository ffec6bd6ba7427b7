"""MORF's plant floor and each bundled MORF controller as a ratio of it, per plant step.

    morf-drake bench plant_floor [--duration 10] [--reps 3] [--steps 0.001 0.004 ...]

For each plant step (1, 4, 8, 16.7 ms) the script times, interleaved (one
repetition of every variant, then the next repetition; medians of ``--reps``):

* ``floor``: MORF walking (``add_morf``: the plant and the servo model) with
  its CPG tripod gait precomputed in numpy at 60 Hz and replayed through a
  zero-order-hold ``TrajectorySource`` (C++), supply from a constant source;
  nothing else in the Diagram;
* ``builtin_pd``: the same model, same step, with Drake's built-in joint PD
  (``PdControllerGains`` with the servo's K_p at the nominal supply, effort
  limit as ``configure_servo_joints`` sets it) instead of the servo model,
  fed by the same targets through the plant's desired-state input;
* each bundled MORF scenario (``quickstart``, ``morf_reference_policy`` when
  the reference material is present, ``morf_supply_drop_afdc``,
  ``morf_supply_drop_dl``) built by ``build_scenario`` with ``robot.time_step``
  set, simulated for the same duration (build excluded);
* ``<scenario> replay``: that scenario's own plant floor: the joint targets,
  supply and current-limit schedules it produced (recorded once at 60 Hz) replayed
  through ``TrajectorySource`` into the same robot with the same body holds,
  no controller and no logs. The plant then moves as in the scenario (the
  body position after 3 s of quickstart agrees within 0.1 mm), so
  ``scenario / replay`` is the controller's and the logging's own cost; the
  ratio to ``floor`` also contains the plant's cost of a different motion
  (a slower gait or a held body makes fewer contact changes).

Printed: per variant the CPU (process) seconds of three phases and their
total — ``setup`` (initial state, ``Initialize``), ``advance``
(``AdvanceTo``, the simulation) and ``post`` (after the run: the table, the
feet, the derived columns; the scenarios run through ``run.simulate``, so
what a user's run does is timed; nothing for the floor, the built-in PD and
the replays, which have no logs) — the ratios to the floor's of ``advance``
alone and of the total (the targets' ratio), the ratio to the scenario's
own replay, and of the floor to the built-in PD plant; then each target and
whether it is met. CPU time is less sensitive to other load on shared
cores; wall and CPU of every phase are written to the JSON.
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from morf_drake.timing import CONTROL_PERIOD

STEPS = (1e-3, 4e-3, 8e-3, 1 / 60)
CONTROLLERS = (
    "quickstart",
    "morf_reference_policy",
    "morf_supply_drop_afdc",
    "morf_supply_drop_dl",
)
#: φ (rad per controller step) of the replayed gait: ≈ 1.9 Hz, a walking frequency
#: the adaptive controllers settle near.
FLOOR_PHI = 0.2


def gait_targets(duration: float, phi: float = FLOOR_PHI) -> tuple[np.ndarray, np.ndarray]:
    """MORF's CPG gait (SO(2) at ``phi``, the registry's affine map, joint-limit clip) at 60 Hz."""
    from morf_drake.robots import registry
    from morf_drake.scenario import RobotConfig
    from morf_drake.systems.so2 import SO2_REFERENCE_INITIAL_STATE, so2_step

    builder = DiagramBuilder()
    cfg = RobotConfig(name="morf")
    robot = registry.add_robot(builder, cfg)
    D, y0 = registry.cpg_gait(cfg, robot)
    lower, upper = registry.joint_limits(robot)
    n = int(np.ceil(duration / CONTROL_PERIOD)) + 2
    o = np.array(SO2_REFERENCE_INITIAL_STATE, float)
    q = np.empty((len(y0), n))
    for k in range(n):
        q[:, k] = np.clip(np.asarray(D) @ o + np.asarray(y0), lower, upper)
        o = so2_step(o, phi, 1.01)
    return np.arange(n) * CONTROL_PERIOD, q


def _targets_source(builder, times, q, rows: int | None = None):
    values = q if rows is None else np.vstack([q, np.zeros((rows - q.shape[0], q.shape[1]))])
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(times, values)))
    src.set_name("replayed_targets")
    return src.get_output_port()


def build_floor(time_step: float, times, q):
    """(diagram, initialiser) of the floor: add_morf driven by the replayed targets."""
    from morf_drake.robots import registry
    from morf_drake.scenario import RobotConfig

    builder = DiagramBuilder()
    cfg = RobotConfig(name="morf", time_step=time_step)
    robot = registry.add_robot(builder, cfg)
    builder.Connect(_targets_source(builder, times, q), robot.joint_targets)
    supply = builder.AddSystem(ConstantVectorSource([registry.nominal_voltage(robot)]))
    builder.Connect(supply.get_output_port(), robot.supply_voltage)
    diagram = builder.Build()
    return diagram, lambda ctx: registry.set_initial_state(cfg, robot, ctx)


def build_builtin_pd(time_step: float, times, q):
    """(diagram, initialiser): the same MORF model with Drake's joint PD instead of the servos."""
    from pydrake.math import RigidTransform, RollPitchYaw
    from pydrake.multibody.plant import AddMultibodyPlant
    from pydrake.multibody.tree import PdControllerGains

    from morf_drake.robots import morf as morf_module
    from morf_drake.robots.terrain import add_terrain

    options = morf_module.MorfOptions(time_step=time_step).validate()
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(options.plant_config(), builder)
    # The model as add_morf adds it (joints prepared for the servos), then PD gains.
    model = morf_module.add_morf_model(plant, scene_graph, options)
    instance = model.instance
    add_terrain(plant, options.terrain, options.ground_material())
    spec = options.servo
    names = morf_module.MORF_JOINT_NAMES
    kp = spec.kp(options.nominal_voltage)
    kd = spec.velocity_gain * spec.stall_torque(options.nominal_voltage)
    for name in names:
        joint = plant.GetJointByName(name, instance)
        for act in (plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()):
            if act.joint().index() == joint.index():
                act.set_controller_gains(PdControllerGains(p=kp, d=kd))
    plant.Finalize()
    # Desired state in the instance's actuator order (q_d for each actuated joint, then v_d).
    acts = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices(instance)]
    order = [names.index(a.joint().name()) for a in acts]
    builder.Connect(
        _targets_source(builder, times, q[order], rows=2 * len(order)),
        plant.get_desired_state_input_port(instance),
    )
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(len(order))))
    builder.Connect(zero.get_output_port(), plant.get_actuation_input_port(instance))
    diagram = builder.Build()
    q0 = options.joint_positions0()
    height = morf_module.standing_height(plant, instance, q0, model.foot_offsets)
    body = model.body

    def init(root):
        ctx = plant.GetMyMutableContextFromRoot(root)
        for name, qi in zip(names, q0, strict=True):
            plant.GetJointByName(name, instance).set_angle(ctx, float(qi))
        plant.SetFreeBodyPose(ctx, body, RigidTransform(RollPitchYaw(0, 0, 0), [0, 0, height]))

    return diagram, init


@contextlib.contextmanager
def cpg_rbf_layers(layers: str | None):
    """Build with the CPG-RBF layers ``layers`` ("cxx"/"python"; None: the builder's choice)."""
    from morf_drake.systems import cpg_rbf

    if layers is None:
        yield
        return
    chosen = cpg_rbf.layers_for_plant_step
    cpg_rbf.layers_for_plant_step = lambda *args, **kwargs: layers
    try:
        yield
    finally:
        cpg_rbf.layers_for_plant_step = chosen


def _build_bundled(name: str, time_step: float, duration: float, layers: str | None = None):
    """(scenario, BuiltScenario) of a bundled scenario, or (None, reason) when it cannot run.

    ``layers`` forces the CPG-RBF layers' implementation (see :func:`cpg_rbf_layers`).
    """
    from morf_drake.build import ScenarioSkipped, build_scenario
    from morf_drake.paths import reference_dir, scenarios_dir
    from morf_drake.scenario import load_scenario

    if name == "morf_reference_policy" and reference_dir() is None:
        return None, "reference material absent"
    sc = load_scenario(
        scenarios_dir() / f"{name}.yaml", [f"duration={duration}", f"robot.time_step={time_step}"]
    )
    try:
        with cpg_rbf_layers(layers):
            return sc, build_scenario(sc)
    except ScenarioSkipped as exc:
        return None, str(exc)


def build_controller(name: str, time_step: float, duration: float, layers: str | None = None):
    """A ``run(timings)`` of a bundled scenario (``run.simulate``), or None with a reason."""
    from morf_drake.run import simulate

    sc, built = _build_bundled(name, time_step, duration, layers)
    if sc is None:
        return None, built
    return (lambda timings: simulate(built, timings=timings)), ""


def record_controller(name: str, time_step: float, duration: float):
    """Run a bundled scenario once; return (scenario, logged table) or (None, reason)."""
    from morf_drake.run import simulate

    sc, built = _build_bundled(name, time_step, duration)
    if sc is None:
        return None, built
    return (sc, simulate(built)), ""


def build_replay(sc, table):
    """(diagram, initialiser, body-x port) of a scenario's own floor (see the module doc)."""
    from morf_drake.robots import registry

    builder = DiagramBuilder()
    robot = registry.add_robot(builder, sc.robot)
    t = np.asarray(table["time"])
    # A 60 Hz log sample at t_k is published before the updates at t_k: it holds the
    # value set at t_{k-1}, which a plant step at tau in (t_{k-1}, t_k] reads (a step
    # at t_{k-1} itself is simultaneous with that update and reads the one before).
    # So sample k is replayed from the next double after t_{k-1}.
    breaks = np.concatenate([[-1.0], np.nextafter(t[:-1], np.inf)])

    def source(columns):
        values = np.vstack([np.asarray(table[c]) for c in columns])
        traj = PiecewisePolynomial.ZeroOrderHold(breaks, values)
        src = builder.AddSystem(TrajectorySource(traj))
        return src.get_output_port()

    builder.Connect(source([f"target_{j}" for j in robot.joint_names]), robot.joint_targets)
    builder.Connect(source(["supply_voltage"]), robot.supply_voltage)
    if "current_limit" in table:
        builder.Connect(source(["current_limit"]), robot.current_limit)
    windows = [(b.body, b.start, b.end, b.stiffness) for b in sc.perturbations.blocks]
    if sc.controller.hold_time > 0 and robot.body_pose is not None:
        windows.append(("body", 0.0, sc.controller.hold_time, None))
    if windows:
        registry.add_blocks(builder, robot, windows)
    diagram = builder.Build()
    return diagram, lambda ctx: registry.set_initial_state(sc.robot, robot, ctx), robot.body_pose


def plant_run(diagram, init, duration: float):
    """A ``run(timings)`` of a Diagram without logs: initialise, ``Initialize``, ``AdvanceTo``."""

    def run(timings: dict) -> None:
        w0, c0 = time.perf_counter(), time.process_time()
        sim = Simulator(diagram)
        init(sim.get_mutable_context())
        sim.Initialize()
        w1, c1 = time.perf_counter(), time.process_time()
        sim.AdvanceTo(duration)
        w2, c2 = time.perf_counter(), time.process_time()
        timings.update(setup=(w1 - w0, c1 - c0), advance=(w2 - w1, c2 - c1), post=(0.0, 0.0))

    return run


#: Phases of a timed run: ``setup`` (initial state, ``Initialize``), ``advance``
#: (``AdvanceTo``, the simulation), ``post`` (after the run: the table from the
#: logs, the feet and the derived columns; nothing for the plant-only variants).
PHASES = ("setup", "advance", "post")


def time_run(run) -> dict:
    """{phase: (wall s, CPU s)} of one ``run(timings)``, plus ``total``."""
    timings: dict = {}
    run(timings)
    timings["total"] = tuple(sum(timings[p][i] for p in PHASES) for i in (0, 1))
    return timings


#: Scenarios with the CPG-RBF network (``--layers`` adds rows built with other layers).
CPG_RBF_SCENARIOS = ("morf_reference_policy",)


def measure(steps, controllers, duration: float, reps: int, layers=()) -> dict:
    """Interleaved timings; ``layers`` adds ``<scenario> [<layers> layers]`` rows for the
    CPG-RBF scenarios, built with those layers ("cxx", "python") instead of the builder's
    choice."""
    times, q = gait_targets(duration)
    results: dict = {"duration": duration, "reps": reps, "steps": {}}
    for h in steps:
        builders = {
            "floor": lambda h=h: (plant_run(*build_floor(h, times, q), duration), ""),
            "builtin_pd": lambda h=h: (plant_run(*build_builtin_pd(h, times, q), duration), ""),
        }
        for name in controllers:
            builders[name] = lambda name=name, h=h: build_controller(name, h, duration)
            if name in CPG_RBF_SCENARIOS:
                for lay in layers:
                    builders[f"{name} [{lay} layers]"] = lambda name=name, h=h, lay=lay: (
                        build_controller(name, h, duration, lay)
                    )
            recorded, why = record_controller(name, h, duration)
            if recorded is None:
                continue
            sc, table = recorded

            def make_replay(sc=sc, table=table):
                diagram, init, _ = build_replay(sc, table)
                return plant_run(diagram, init, duration), ""

            builders[f"{name} replay"] = make_replay
        samples: dict[str, list] = {k: [] for k in builders}
        skipped: dict[str, str] = {}
        for _ in range(reps):
            for name, make in builders.items():
                if name in skipped:
                    continue
                run, why = make()  # build excluded from the timings
                if run is None:
                    skipped[name] = why
                    continue
                samples[name].append(time_run(run))
        row = {}
        for name, s in samples.items():
            if not s:
                continue
            r: dict = {}
            for phase in (*PHASES, "total"):
                r[phase] = {
                    "wall": statistics.median(x[phase][0] for x in s),
                    "cpu": statistics.median(x[phase][1] for x in s),
                    "cpu_samples": [x[phase][1] for x in s],
                }
            # Kept under the previous keys: the whole run.
            r["wall"], r["cpu"] = r["total"]["wall"], r["total"]["cpu"]
            row[name] = r
        floor = row["floor"]
        for name, r in row.items():
            r["real_time_factor"] = duration / r["advance"]["wall"]
            for phase in ("advance", "total"):
                r[f"cpu_ratio_to_floor_{phase}"] = r[phase]["cpu"] / floor[phase]["cpu"]
                r[f"wall_ratio_to_floor_{phase}"] = r[phase]["wall"] / floor[phase]["wall"]
            r["cpu_ratio_to_floor"] = r["cpu_ratio_to_floor_total"]
            r["wall_ratio_to_floor"] = r["wall_ratio_to_floor_total"]
            replay = row.get(f"{name.split(' [')[0]} replay")
            if replay is not None:
                r["cpu_ratio_to_replay"] = r["cpu"] / replay["cpu"]
                r["wall_ratio_to_replay"] = r["wall"] / replay["wall"]
        pd = row["builtin_pd"]
        floor["cpu_ratio_to_builtin_pd"] = floor["cpu"] / pd["cpu"]
        floor["wall_ratio_to_builtin_pd"] = floor["wall"] / pd["wall"]
        results["steps"][f"{h * 1e3:.1f} ms"] = {"time_step": h, "runs": row, "skipped": skipped}
    return results


#: The targets (issue: each bundled controller / floor, whole run, CPU time).
TARGETS = {4e-3: 1.10, 1 / 60: 1.25}


def print_table(results: dict) -> None:
    print(
        f"{results['duration']:.0f} s simulated, medians of {results['reps']} interleaved "
        "repetitions, process CPU seconds (build excluded). setup: initial state + "
        "Initialize; advance: AdvanceTo; post: table, feet and derived columns after the run "
        "(run.simulate; none for floor, builtin_pd and the replays). Ratios are CPU time / "
        "floor's: 'advance' compares the simulations alone, 'total' the whole runs "
        "(the targets' ratio)."
    )
    print(
        "| plant step | variant | setup | advance | post | total | wall total "
        "| ratio advance | **ratio total** | / own replay (total) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for label, step in results["steps"].items():
        for name, r in step["runs"].items():
            own = f"{r['cpu_ratio_to_replay']:.3f}" if "cpu_ratio_to_replay" in r else ""
            print(
                f"| {label} | {name} | {r['setup']['cpu']:.3f} | {r['advance']['cpu']:.3f} | "
                f"{r['post']['cpu']:.3f} | {r['total']['cpu']:.3f} | {r['total']['wall']:.3f} | "
                f"{r['cpu_ratio_to_floor_advance']:.3f} | **{r['cpu_ratio_to_floor_total']:.3f}** "
                f"| {own} |"
            )
        fl = step["runs"]["floor"]
        pd_ratio = fl["cpu_ratio_to_builtin_pd"]
        print(f"| {label} | floor / builtin_pd | | | | | | | **{pd_ratio:.3f}** | |")
        for name, why in step["skipped"].items():
            print(f"| {label} | {name} | skipped: {why} | | | | | | | |")
    print()
    print(
        "Targets: controller / floor (whole run, CPU) and floor / builtin_pd <= 1.15. "
        "Both ratios are printed: to the common floor (the issue's definition: the "
        "phi = 0.2 tripod replayed) and to the scenario's own replay (the same motion's "
        "targets replayed; the plant's cost of a different motion is taken out). "
        "'met' is judged on the ratio to the own replay; 'met (floor)' on the floor's."
    )
    print("| plant step | controller | / floor | / own replay | target | met | met (floor) |")
    print("|---|---|---|---|---|---|---|")
    for label, step in results["steps"].items():
        target = next((v for h, v in TARGETS.items() if abs(h - step["time_step"]) < 1e-9), None)
        if target is None:
            continue
        for name, r in step["runs"].items():
            if name in ("floor", "builtin_pd") or name.endswith(" replay"):
                continue
            ratio = r["cpu_ratio_to_floor_total"]
            own = r.get("cpu_ratio_to_replay")
            own_text = f"{own:.3f}" if own is not None else ""
            met = "" if own is None else str(own <= target)
            print(
                f"| {label} | {name} | {ratio:.3f} | {own_text} | {target:.2f} | {met} "
                f"| {ratio <= target} |"
            )
        ratio = step["runs"]["floor"]["cpu_ratio_to_builtin_pd"]
        print(f"| {label} | floor / builtin_pd | {ratio:.3f} | | 1.15 | {ratio <= 1.15} | |")


def main(argv=None) -> dict:
    from morf_drake.bench import write_json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    parser.add_argument("--reps", type=int, default=3, help="interleaved repetitions (median)")
    parser.add_argument(
        "--steps", type=float, nargs="+", default=list(STEPS), help="plant steps (s)"
    )
    parser.add_argument("--controllers", nargs="*", default=list(CONTROLLERS))
    parser.add_argument(
        "--layers",
        nargs="*",
        default=[],
        choices=["cxx", "python"],
        help="also time the CPG-RBF scenarios with these layers (rows '<scenario> [cxx layers]')",
    )
    parser.add_argument("--json", default=None, help="where to write the JSON results")
    args = parser.parse_args(argv)
    results = measure(args.steps, args.controllers, args.duration, args.reps, args.layers)
    print_table(results)
    write_json("plant_floor", results, args.json)
    return results


if __name__ == "__main__":
    main()
