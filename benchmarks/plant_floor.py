"""MORF's plant floor and each bundled MORF controller as a ratio of it, per plant step.

    morf-drake bench plant_floor [--duration 10] [--reps 30] [--steps 0.004 0.0166...]
        [--controllers NAME ...] [--layers fused python cxx] [--isolate] [--instructions]

Variants, per plant step (default MORF's default step and 16.7 ms, the steps with targets):

* ``floor``: MORF walking (``add_morf``: the plant and the servo model) with
  its CPG tripod gait precomputed in numpy at 60 Hz and replayed through a
  zero-order-hold ``TrajectorySource`` (C++), supply from a constant source;
  nothing else in the Diagram;
* ``floor (again)``: the same Diagram built a second time and measured as a
  variant of its own: its ratio to ``floor`` (the A/A ratio) is 1 but for the
  measurement's error, so it shows the resolution of every other ratio;
* ``floor (4 ms lagged, sampled)`` (at MORF's default step only): the same
  Diagram with the plant configuration MORF had before its plant settings
  were chosen by measurement (:data:`FORMER_PLANT`); ``floor`` / it is the
  new default's gain (target <= 0.80, printed with the targets);
* ``builtin_pd``: the same model, same step, with Drake's built-in joint PD
  (``PdControllerGains`` with the servo's K_p at the nominal supply, effort
  limit as ``configure_servo_joints`` sets it) instead of the servo model,
  fed by the same targets through the plant's desired-state input;
* each bundled MORF scenario (``quickstart``, ``morf_reference_policy`` when
  the reference material is present, ``morf_supply_drop_afdc``,
  ``morf_supply_drop_dl``) built by ``build_scenario`` with ``robot.time_step``
  set and run through ``run.simulate`` (what a user's run does);
  ``--layers`` adds the CPG-RBF scenario built with each named implementation;
* ``<scenario> replay``: that scenario's own plant floor: the joint targets,
  supply and current-limit schedules it produced (recorded once at 60 Hz) replayed
  through ``TrajectorySource`` into the same robot with the same body holds,
  no controller and no logs. ``scenario / replay`` is the controller's and the
  logging's own cost; the ratio to ``floor`` also contains the plant's cost of
  a different motion.

How it measures (CPU time of the process, ``time.process_time``; the rounds,
the estimators and the ranges are ``harness.py``'s, shared by the other
timing benchmarks): every
variant is built once (build excluded) and run once untimed; then ``--reps``
rounds each run every variant once, in an order shuffled per round, each
run in a fresh Simulator and Context. A sample is the CPU seconds of three
phases: ``setup`` (initial state, ``Initialize``), ``advance``
(``AdvanceTo``, called once per simulated second as ``run.simulate`` does,
each call timed), ``post`` (after the run: table, feet, derived columns;
nothing for the variants without logs), and their ``total``. On this kind
of machine the noise only slows a run (slow episodes of seconds), so a
variant's estimate is a minimum over the rounds: by default
(``--estimator segments``) the sum over the pieces of a run (setup, each
one-second ``AdvanceTo``, the rest of the loop, post) of each piece's
minimum, so that each simulated second needs only one fast sample;
``--estimator min`` takes the minimum of the whole runs. A ratio is the
ratio of two estimates. Its range is printed beside it: from the lowest to the
highest of the 5 % and 95 % quantiles of the ratio over bootstrap resamples
of whole rounds (rounds drawn with replacement, the same rounds for both
variants) and the ratios of the even and of the odd rounds alone (also
printed, "halves"). A ratio is *resolved* against a target when its whole
range lies on one side of it. ``--isolate`` runs each variant in a
process of its own (same interleaving, driven from this one); ``--rebuild``
builds every variant again before each of its runs (not timed).

The A/A row is printed for both estimators.

``--instructions`` also counts the instructions inside ``Simulator.AdvanceTo``
of one run of each variant (``--instructions-duration``, default 3 s
simulated) under ``valgrind --tool=callgrind --collect-atstart=no
"--toggle-collect=*Simulator*AdvanceTo*"``, one subprocess per variant
(``--instructions-jobs`` at once, default 2), and prints the instruction
ratios beside the CPU ones (load-independent, but blind to instructions per
cycle: Python and the framework run at a far lower rate than SAP's linear
algebra). Only ``AdvanceTo`` is counted, not the setup or the work after the
run.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import contextlib
import dataclasses
import functools
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import harness
import numpy as np
from harness import fmt_halves, fmt_spread, met
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from morf_drake.robots.morf import DEFAULT_TIME_STEP as MORF_TIME_STEP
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


#: The plant configuration MORF's floor had before the plant-settings study
#: (4 ms, point contact, ``lagged``, sampled output ports): the ``floor (4 ms
#: lagged, sampled)`` variant, the denominator of the new floor's target.
FORMER_PLANT = {
    "time_step": 4e-3,
    "contact_model": "point",
    "discrete_contact_approximation": "lagged",
    "use_sampled_output_ports": True,
}
#: The former floor's variant label and the new floor's target against it.
FORMER_FLOOR = "floor (4 ms lagged, sampled)"
FORMER_FLOOR_TARGET = 0.80


def build_floor(time_step: float, times, q, plant_config=None):
    """(diagram, initialiser) of the floor: add_morf driven by the replayed targets.

    ``plant_config``: a ``MultibodyPlantConfig`` instead of MORF's own (then
    its own step, not ``time_step``).
    """
    from morf_drake.robots import registry
    from morf_drake.scenario import RobotConfig

    builder = DiagramBuilder()
    cfg = RobotConfig(name="morf", time_step=time_step)
    robot = registry.add_robot(builder, cfg, plant_config)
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
    """Build with the CPG-RBF ``layers`` ("fused"/"cxx"/"python"; None: the builder's choice)."""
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
    from morf_drake.simulation import simulate

    sc, built = _build_bundled(name, time_step, duration, layers)
    if sc is None:
        return None, built

    def run(timings: dict):
        w0, c0 = time.perf_counter(), time.process_time()
        sim = harness.LapSimulator(Simulator(built.diagram))
        made = (time.perf_counter() - w0, time.process_time() - c0)
        table = simulate(built, timings=timings, simulator=sim)
        if "setup" in timings:  # the Simulator's construction is part of the setup
            timings["setup"] = tuple(a + b for a, b in zip(timings["setup"], made, strict=True))
        timings["segments"] = sim.laps
        return table

    return run, ""


def record_controller(name: str, time_step: float, duration: float):
    """Run a bundled scenario once; return (scenario, logged table) or (None, reason)."""
    from morf_drake.simulation import simulate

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

    # The stops of run.simulate's loop (one AdvanceTo per simulated second).
    chunks = max(1, min(100, int(duration)))
    stops = [duration * i / chunks for i in range(1, chunks + 1)]

    def run(timings: dict) -> None:
        w0, c0 = time.perf_counter(), time.process_time()
        sim = harness.LapSimulator(Simulator(diagram))
        init(sim.get_mutable_context())
        sim.Initialize()
        w1, c1 = time.perf_counter(), time.process_time()
        for stop in stops:
            sim.AdvanceTo(stop)
        w2, c2 = time.perf_counter(), time.process_time()
        timings.update(setup=(w1 - w0, c1 - c0), advance=(w2 - w1, c2 - c1), post=(0.0, 0.0))
        timings["segments"] = sim.laps

    return run


#: Scenarios with the CPG-RBF network (``--layers`` adds rows built with other layers).
CPG_RBF_SCENARIOS = ("morf_reference_policy",)

#: Plant steps measured by default: the steps with targets (MORF's default and 1/60 s).
DEFAULT_STEPS = (MORF_TIME_STEP, 1 / 60)
#: Rounds by default (about 12 min for the default steps, every controller and
#: ``--layers python cxx`` on the quiet reference machine).
DEFAULT_REPS = 30
#: The A/A variant: the floor built a second time.
AGAIN = "floor (again)"


@dataclasses.dataclass(frozen=True)
class Variant:
    """One timed variant: ``kind`` floor | builtin_pd | scenario | replay."""

    label: str
    kind: str
    step: float
    scenario: str | None = None
    layers: str | None = None

    def to_json(self) -> str:
        return json.dumps(dataclasses.asdict(self))

    @classmethod
    def from_json(cls, text: str) -> Variant:
        return cls(**json.loads(text))


def variants(step: float, controllers, layers=()) -> list[Variant]:
    """The variants at ``step`` in table order (replays only for controllers that run)."""
    out = [
        Variant("floor", "floor", step),
        Variant(AGAIN, "floor", step),
        Variant("builtin_pd", "builtin_pd", step),
    ]
    if abs(step - MORF_TIME_STEP) < 1e-12:
        out.insert(2, Variant(FORMER_FLOOR, "former_floor", step))
    for name in controllers:
        out.append(Variant(name, "scenario", step, name))
        if name in CPG_RBF_SCENARIOS:
            for lay in layers:
                out.append(Variant(f"{name} [{lay} layers]", "scenario", step, name, lay))
        out.append(Variant(f"{name} replay", "replay", step, name))
    return out


@functools.lru_cache(maxsize=4)
def _gait(duration: float):
    return gait_targets(duration)


def make_run(v: Variant, duration: float, table: dict | None = None):
    """(``run(timings)``, "") of a variant, built now; (None, reason) when it cannot run.

    A replay needs ``table``, its scenario's logged table (:func:`record_controller`).
    """
    if v.kind in ("floor", "builtin_pd"):
        times, q = _gait(duration)
        build = build_floor if v.kind == "floor" else build_builtin_pd
        return plant_run(*build(v.step, times, q), duration), ""
    if v.kind == "former_floor":
        from pydrake.multibody.plant import MultibodyPlantConfig

        times, q = _gait(duration)
        former = MultibodyPlantConfig(**FORMER_PLANT)
        return plant_run(*build_floor(v.step, times, q, former), duration), ""
    if v.kind == "scenario":
        return build_controller(v.scenario, v.step, duration, v.layers)
    if v.kind == "replay":
        if table is None:
            return None, f"{v.scenario} did not run"
        sc = _scenario(v.scenario, v.step, duration)
        diagram, init, _ = build_replay(sc, table)
        return plant_run(diagram, init, duration), ""
    raise ValueError(f"variant kind must be floor, builtin_pd, scenario or replay, not {v.kind}")


def _scenario(name: str, time_step: float, duration: float):
    from morf_drake.paths import scenarios_dir
    from morf_drake.scenario import load_scenario

    return load_scenario(
        scenarios_dir() / f"{name}.yaml", [f"duration={duration}", f"robot.time_step={time_step}"]
    )


class InProcess:
    """A variant built and run in this process (``rebuild``: built again before each run,
    the build not timed)."""

    def __init__(self, v: Variant, duration: float, table: dict | None, rebuild: bool = False):
        self.run, self.why = make_run(v, duration, table)
        self._remake = (lambda: make_run(v, duration, table)[0]) if rebuild else None

    def warm(self) -> dict | None:
        """One untimed run; a scenario's logged table (None for the plant-only variants)."""
        return self.run({})

    def sample(self) -> dict:
        if self._remake is not None:
            self.run = self._remake()
        return harness.time_run(self.run)

    def close(self) -> None:
        self.run = None


class Worker:
    """A variant built and run in a subprocess of its own (``--isolate``).

    The subprocess (this script with ``--worker``) builds the variant, runs it
    once untimed, then runs it on each request and returns its timings.
    """

    def __init__(self, v: Variant, duration: float, table: dict | None, folder: Path):
        cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", v.to_json()]
        cmd += ["--duration", repr(duration)]
        if table is not None:
            path = folder / f"table_{abs(hash(v))}.npz"
            np.savez(path, **table)
            cmd += ["--table", str(path)]
        self.proc = subprocess.Popen(
            cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1
        )
        self.run, self.why = None, ""
        self.variant, self.duration = v, duration
        reply = json.loads(self.proc.stdout.readline() or '{"error": "worker died"}')
        if "error" in reply:
            self.why = reply["error"]
            self.close()
        else:
            self.run = True

    def warm(self) -> dict | None:
        """The worker ran the variant once; a scenario's table recorded here."""
        if self.variant.kind != "scenario" or self.variant.layers is not None:
            return None
        recorded, _ = record_controller(self.variant.scenario, self.variant.step, self.duration)
        return None if recorded is None else recorded[1]

    def sample(self) -> dict:
        self.proc.stdin.write("run\n")
        self.proc.stdin.flush()
        return {k: tuple(x) for k, x in json.loads(self.proc.stdout.readline()).items()}

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.stdin.close()
            self.proc.wait(timeout=60)


def worker_main(variant: str, duration: float, table_path: str | None) -> None:
    """The ``--worker`` loop: protocol lines on the original stdout, prints to stderr."""
    import os

    proto = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)
    table = None
    if table_path:
        with np.load(table_path) as data:
            table = {k: data[k] for k in data.files}
    try:
        run, why = make_run(Variant.from_json(variant), duration, table)
        if run is None:
            proto.write(json.dumps({"error": why}) + "\n")
            return
        harness.time_run(run)  # untimed first run
    except Exception as exc:  # reported to the driving process, which skips the variant
        proto.write(json.dumps({"error": f"{type(exc).__name__}: {exc}"}) + "\n")
        return
    proto.write(json.dumps({"ready": True}) + "\n")
    for line in sys.stdin:
        if line.strip() != "run":
            break
        proto.write(json.dumps(harness.time_run(run)) + "\n")


def measure(
    steps,
    controllers,
    duration: float,
    reps: int,
    layers=(),
    isolate: bool = False,
    seed: int = 0,
    rebuild: bool = False,
    progress=None,
    estimator: str = "min",
) -> dict:
    """Interleaved timings of every variant at every step (see the module doc).

    ``layers`` adds ``<scenario> [<layers> layers]`` rows for the CPG-RBF
    scenarios; ``isolate`` runs each variant in a subprocess of its own.
    """
    rng = np.random.default_rng(seed)
    results: dict = {
        "duration": duration,
        "reps": reps,
        "estimator": estimator,
        "isolate": isolate,
        "rebuild": rebuild,
        "range_quantiles": list(harness.RANGE_QUANTILES),
        "steps": {},
    }
    for h in steps:
        w0 = time.perf_counter()
        tables: dict[str, dict | None] = {}
        skipped: dict[str, str] = {}
        runners: dict[str, InProcess | Worker] = {}
        with tempfile.TemporaryDirectory() as folder:
            for v in variants(h, controllers, layers):
                if v.kind == "replay":
                    if v.scenario not in tables:
                        skipped[v.label] = f"{v.scenario} did not run"
                        continue
                    table = tables[v.scenario]
                else:
                    table = None
                if isolate:
                    runner = Worker(v, duration, table, Path(folder))
                else:
                    runner = InProcess(v, duration, table, rebuild)
                if runner.run is None:
                    skipped[v.label] = runner.why
                    continue
                # The untimed first run; a scenario's (builder's layers) gives its replay's
                # table (a worker records its scenario here once more).
                table = runner.warm()
                if v.kind == "scenario" and v.layers is None and table is not None:
                    tables[v.scenario] = table
                runners[v.label] = runner
            built_s = time.perf_counter() - w0
            samples = harness.interleave(
                {k: runner.sample for k, runner in runners.items()},
                reps,
                rng,
                (lambda done, total, h=h: progress(h, done, total)) if progress else None,
            )
            for runner in runners.values():
                runner.close()
        label = f"{h * 1e3:.1f} ms"
        results["steps"][label] = _summarise(h, samples, skipped, duration, rng, estimator)
        results["steps"][label]["wall_s"] = {
            "build": built_s,
            "all": time.perf_counter() - w0,
        }
    return results


def _summarise(h, samples, skipped, duration, rng, estimator: str = "min") -> dict:
    row: dict = {}
    for name, s in samples.items():
        r: dict = {}
        for phase in (*harness.PHASES, "total"):
            cpu = [x[phase][1] for x in s]
            r[phase] = {
                "wall": min(x[phase][0] for x in s),
                "cpu": min(cpu),
                "cpu_median": statistics.median(cpu),
                "cpu_samples": cpu,
            }
        # setup, each AdvanceTo, the rest, post (whole runs if the rounds differ in segments)
        r["pieces"] = harness.pieces_array(s)
        r["total"]["cpu_min"] = r["total"]["cpu"]
        r["total"]["cpu_segments"] = harness.ESTIMATORS["segments"](r["pieces"])
        r["total"]["cpu"] = harness.ESTIMATORS[estimator](r["pieces"])
        # Kept under the previous keys: the whole run.
        r["wall"], r["cpu"] = r["total"]["wall"], r["total"]["cpu"]
        row[name] = r

    def spread(a: str, b: str, phase: str = "total", how: str = estimator) -> dict:
        if phase == "total":
            return harness.ratio_spread(row[a]["pieces"], row[b]["pieces"], rng, how)
        return harness.ratio_spread(
            np.array(row[a][phase]["cpu_samples"]), np.array(row[b][phase]["cpu_samples"]), rng
        )

    floor = row["floor"]
    for name, r in row.items():
        r["real_time_factor"] = duration / r["advance"]["wall"]
        for phase in ("advance", "total"):
            s = spread(name, "floor", phase)
            r[f"cpu_ratio_to_floor_{phase}"] = s["ratio"]
            r[f"cpu_ratio_to_floor_{phase}_spread"] = s
            r[f"wall_ratio_to_floor_{phase}"] = r[phase]["wall"] / floor[phase]["wall"]
        r["cpu_ratio_to_floor"] = r["cpu_ratio_to_floor_total"]
        r["wall_ratio_to_floor"] = r["wall_ratio_to_floor_total"]
        replay = f"{name.split(' [')[0]} replay"
        if replay in row and replay != name:
            s = spread(name, replay)
            r["cpu_ratio_to_replay"] = s["ratio"]
            r["cpu_ratio_to_replay_spread"] = s
            r["wall_ratio_to_replay"] = r["wall"] / row[replay]["wall"]
    if "builtin_pd" in row:
        s = spread("floor", "builtin_pd")
        floor["cpu_ratio_to_builtin_pd"] = s["ratio"]
        floor["cpu_ratio_to_builtin_pd_spread"] = s
        floor["wall_ratio_to_builtin_pd"] = floor["wall"] / row["builtin_pd"]["wall"]
    if FORMER_FLOOR in row:
        s = spread("floor", FORMER_FLOOR)
        floor["cpu_ratio_to_former_floor"] = s["ratio"]
        floor["cpu_ratio_to_former_floor_spread"] = s
    if AGAIN in row:  # the A/A ratio by every estimator
        row[AGAIN]["a_a"] = {how: spread(AGAIN, "floor", how=how) for how in harness.ESTIMATORS}
    for r in row.values():
        r["pieces"] = r["pieces"].tolist()
    return {"time_step": h, "runs": row, "skipped": skipped}


# --- instruction counts ------------------------------------------------------------------


def callgrind_command(out_file: str | Path) -> list[str]:
    """valgrind's command line that counts the instructions inside ``Simulator::AdvanceTo``."""
    return [
        "valgrind",
        "--tool=callgrind",
        "--collect-atstart=no",
        "--toggle-collect=*Simulator*AdvanceTo*",
        f"--callgrind-out-file={out_file}",
    ]


def callgrind_total(path: str | Path) -> int:
    """The instruction count (``Ir``) a callgrind output file records in all."""
    for line in Path(path).read_text(encoding="utf-8", errors="replace").splitlines():
        if line.startswith(("summary:", "totals:")):
            return int(line.split()[1])
    raise ValueError(f"{path}: no 'summary:' or 'totals:' line (is it a callgrind output?)")


def count_instructions(steps, controllers, duration: float, layers=(), jobs: int = 2) -> dict:
    """{step label: {variant: instructions inside AdvanceTo}} of one run of each variant.

    Each variant runs in a subprocess under callgrind (``jobs`` at once; the counts do
    not depend on the load). With ``callgrind_control`` on the PATH, valgrind starts
    with instrumentation off (``--instr-atstart=no``) and the subprocess switches it
    on after the build, which makes a run about 5 times faster (the counts inside
    ``AdvanceTo`` are the same within 0.05 %).
    """
    control = shutil.which("callgrind_control") is not None
    out: dict = {}
    with tempfile.TemporaryDirectory() as folder:
        commands: list[tuple[str, str, list[str], Path]] = []
        for h in steps:
            label = f"{h * 1e3:.1f} ms"
            out[label] = {}
            for i, v in enumerate(variants(h, controllers, layers)):
                cmd = [sys.executable, str(Path(__file__).resolve()), "--callgrind-worker"]
                cmd += [v.to_json(), "--duration", repr(duration)]
                table = Path(folder) / f"{label} {v.scenario}.npz"
                if v.kind == "replay":
                    if not table.exists():
                        continue
                    cmd += ["--table", str(table)]
                elif v.kind == "scenario" and v.layers is None:
                    recorded, _ = record_controller(v.scenario, h, duration)
                    if recorded is None:
                        continue
                    np.savez(table, **recorded[1])
                cg = Path(folder) / f"callgrind {label} {i}.out"
                valgrind = callgrind_command(cg)
                if control:
                    valgrind.insert(2, "--instr-atstart=no")
                    cmd.append("--instrument-on")
                commands.append((label, v.label, valgrind + cmd, cg))

        def count(item):
            label, name, cmd, cg = item
            done = subprocess.run(cmd, capture_output=True, text=True, check=False)
            if done.returncode != 0 or not cg.exists():
                tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
                raise RuntimeError(f"callgrind run of {name} ({label}) failed: {tail}")
            return label, name, callgrind_total(cg)

        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            for label, name, n in pool.map(count, commands):
                out[label][name] = n
    return out


def callgrind_worker_main(
    variant: str, duration: float, table_path: str | None, instrument_on: bool = False
) -> None:
    """One run of a variant (under callgrind: only AdvanceTo is counted).

    ``instrument_on``: switch callgrind's instrumentation on after the build
    (valgrind started with ``--instr-atstart=no``).
    """
    import os

    table = None
    if table_path:
        with np.load(table_path) as data:
            table = {k: data[k] for k in data.files}
    run, why = make_run(Variant.from_json(variant), duration, table)
    if run is None:
        raise SystemExit(f"cannot run: {why}")
    if instrument_on:
        subprocess.run(
            ["callgrind_control", "-i", "on", str(os.getpid())], check=True, capture_output=True
        )
    harness.time_run(run)


def _instruction_ratios(results: dict, counts: dict, duration: float) -> None:
    results["instructions"] = {"duration": duration, "counts": counts}
    for label, step in results["steps"].items():
        c = counts.get(label, {})
        for name, r in step["runs"].items():
            if name in c and "floor" in c:
                r["instructions"] = c[name]
                r["instruction_ratio_to_floor"] = c[name] / c["floor"]
            replay = f"{name.split(' [')[0]} replay"
            if name in c and replay in c and replay != name:
                r["instruction_ratio_to_replay"] = c[name] / c[replay]
        if "floor" in c and "builtin_pd" in c:
            step["runs"]["floor"]["instruction_ratio_to_builtin_pd"] = c["floor"] / c["builtin_pd"]


# --- tables ------------------------------------------------------------------------------


#: The targets (issue: each bundled controller / floor, whole run, CPU time).
TARGETS = {MORF_TIME_STEP: 1.10, 1 / 60: 1.25}
#: The servo target: floor / builtin_pd.
SERVO_TARGET = 1.15


def _instr(r: dict, key: str) -> str:
    return f"{r[key]:.3f}" if key in r else ""


def print_table(results: dict) -> None:
    lo, hi = (f"{100 * q:.0f} %" for q in results.get("range_quantiles", harness.RANGE_QUANTILES))
    print(
        f"{results['duration']:g} s simulated; process CPU seconds, "
        f"{harness.ESTIMATOR_TEXT[results.get('estimator', 'min')]} of "
        f"{results['reps']} interleaved rounds (order shuffled per round; build excluded"
        f"{'; each variant in its own process' if results.get('isolate') else ''}). "
        "setup: initial state + Initialize; advance: AdvanceTo; post: table, feet and "
        "derived columns after the run (run.simulate; none for the floors, builtin_pd and "
        "the replays). Ratios: CPU minimum / floor's; in brackets the ratio's range: "
        f"its {lo} and {hi} quantiles over bootstrap resamples of the rounds and the "
        "halves; 'halves': the ratio of the even and of the odd rounds alone. "
        f"'{AGAIN} / floor' is the same Diagram "
        "measured as a second variant: the resolution."
    )
    instr = "instructions" in results
    head = "| plant step | variant | setup | advance | post | total | median total "
    head += "| ratio advance | **ratio total** [range] | halves | / own replay [range] |"
    sep = "|---|---|---|---|---|---|---|---|---|---|---|"
    if instr:
        head += " instr. / floor | instr. / own replay |"
        sep += "---|---|"
    print(head)
    print(sep)
    for label, step in results["steps"].items():
        for name, r in step["runs"].items():
            line = (
                f"| {label} | {name} | {r['setup']['cpu']:.3f} | {r['advance']['cpu']:.3f} | "
                f"{r['post']['cpu']:.3f} | {r['total']['cpu']:.3f} | "
                f"{r['total']['cpu_median']:.3f} | {r['cpu_ratio_to_floor_advance']:.3f} | "
                f"**{fmt_spread(r['cpu_ratio_to_floor_total_spread'])}** | "
                f"{fmt_halves(r['cpu_ratio_to_floor_total_spread'])} | "
                f"{fmt_spread(r.get('cpu_ratio_to_replay_spread'))} |"
            )
            if instr:
                line += f" {_instr(r, 'instruction_ratio_to_floor')} |"
                line += f" {_instr(r, 'instruction_ratio_to_replay')} |"
            print(line)
        fl = step["runs"]["floor"]
        if "cpu_ratio_to_builtin_pd_spread" in fl:
            s = fl["cpu_ratio_to_builtin_pd_spread"]
            line = f"| {label} | floor / builtin_pd | | | | | | | **{fmt_spread(s)}** | "
            line += f"{fmt_halves(s)} | |"
            if instr:
                line += f" {_instr(fl, 'instruction_ratio_to_builtin_pd')} | |"
            print(line)
        for name, why in step["skipped"].items():
            print(f"| {label} | {name} | skipped: {why} | | | | | | | | |")
    print()
    print(
        f"Targets: controller / floor (whole run, CPU) and floor / builtin_pd <= {SERVO_TARGET}. "
        "Both ratios are printed: to the common floor (the issue's definition: the "
        "phi = 0.2 tripod replayed) and to the scenario's own replay (the same motion's "
        "targets replayed; the plant's cost of a different motion is taken out). "
        "'met' is judged on the ratio to the own replay; 'met (floor)' on the floor's; "
        "'(unresolved)' when the ratio's range straddles the target. A/A: "
        f"'{AGAIN} / floor', which should be 1."
    )
    print(
        "| plant step | controller | / floor [range] | / own replay [range] | target "
        "| met | met (floor) |"
    )
    print("|---|---|---|---|---|---|---|")
    for label, step in results["steps"].items():
        runs = step["runs"]
        if AGAIN in runs:
            for how, s in runs[AGAIN]["a_a"].items():
                print(
                    f"| {label} | A/A: {AGAIN} / floor (estimator {how}) | {fmt_spread(s)} "
                    "| | 1 | | |"
                )
        target = next((v for h, v in TARGETS.items() if abs(h - step["time_step"]) < 1e-9), None)
        if target is None:
            continue
        for name, r in runs.items():
            if name in ("floor", AGAIN, FORMER_FLOOR, "builtin_pd") or name.endswith(" replay"):
                continue
            s_floor = r["cpu_ratio_to_floor_total_spread"]
            s_own = r.get("cpu_ratio_to_replay_spread")
            print(
                f"| {label} | {name} | {fmt_spread(s_floor)} | {fmt_spread(s_own)} | "
                f"{target:.2f} | "
                f"{met(s_own, target)} | {met(s_floor, target)} |"
            )
        s = runs["floor"].get("cpu_ratio_to_former_floor_spread")
        if s is not None:
            print(
                f"| {label} | floor / {FORMER_FLOOR} | {fmt_spread(s)} | | "
                f"{FORMER_FLOOR_TARGET:.2f} | {met(s, FORMER_FLOOR_TARGET)} | |"
            )
        s = runs["floor"].get("cpu_ratio_to_builtin_pd_spread")
        if s is not None:
            print(
                f"| {label} | floor / builtin_pd | {fmt_spread(s)} | | {SERVO_TARGET:.2f} | "
                f"{met(s, SERVO_TARGET)} | |"
            )


def main(argv=None) -> dict:
    from morf_drake.bench import write_json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    parser.add_argument(
        "--reps", type=int, default=DEFAULT_REPS, help="interleaved rounds (see --estimator)"
    )
    parser.add_argument(
        "--steps", type=float, nargs="+", default=list(DEFAULT_STEPS), help="plant steps (s)"
    )
    parser.add_argument("--controllers", nargs="*", default=list(CONTROLLERS))
    parser.add_argument(
        "--layers",
        nargs="*",
        default=[],
        choices=["fused", "cxx", "python"],
        help="also time the CPG-RBF scenarios with these layers (rows '<scenario> [cxx layers]')",
    )
    parser.add_argument(
        "--isolate", action="store_true", help="run each variant in a subprocess of its own"
    )
    parser.add_argument(
        "--rebuild",
        action="store_true",
        help="build every variant again before each timed run (in this process)",
    )
    parser.add_argument(
        "--instructions",
        action="store_true",
        help="also count instructions inside AdvanceTo (valgrind callgrind, one run per variant)",
    )
    parser.add_argument(
        "--instructions-duration",
        type=float,
        default=3.0,
        help="simulated seconds of the callgrind runs",
    )
    parser.add_argument("--instructions-jobs", type=int, default=2, help="callgrind runs at once")
    parser.add_argument(
        "--estimator",
        choices=list(harness.ESTIMATORS),
        default=harness.DEFAULT_ESTIMATOR,
        help="a variant's estimate: the minimum of its whole runs, or the sum of each "
        "simulated second's minimum (segments)",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the round order")
    parser.add_argument("--json", default=None, help="where to write the JSON results")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument("--callgrind-worker", help=argparse.SUPPRESS)
    parser.add_argument("--table", help=argparse.SUPPRESS)
    parser.add_argument("--instrument-on", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        worker_main(args.worker, args.duration, args.table)
        return {}
    if args.callgrind_worker:
        callgrind_worker_main(args.callgrind_worker, args.duration, args.table, args.instrument_on)
        return {}
    for name, value, low in (
        ("--duration", args.duration, "> 0"),
        ("--instructions-duration", args.instructions_duration, "> 0"),
    ):
        if not value > 0:
            parser.error(f"{name} must be {low}, got {value}")
    if args.rebuild and args.isolate:
        parser.error("--rebuild runs in this process: give --rebuild or --isolate, not both")
    if args.instructions_jobs < 1:
        parser.error(f"--instructions-jobs must be >= 1, got {args.instructions_jobs}")
    if args.reps < 1:
        parser.error(f"--reps must be >= 1, got {args.reps}")
    if any(not h > 0 for h in args.steps):
        parser.error(f"--steps must be > 0, got {args.steps}")
    if args.instructions and shutil.which("valgrind") is None:
        parser.error("--instructions needs valgrind on the PATH")
    w0 = time.perf_counter()

    def progress(h, done, total):
        if sys.stderr.isatty():
            print(f"\r{h * 1e3:.1f} ms: round {done}/{total}", end="", file=sys.stderr)
            if done == total:
                print(file=sys.stderr)

    results = measure(
        args.steps,
        args.controllers,
        args.duration,
        args.reps,
        args.layers,
        isolate=args.isolate,
        seed=args.seed,
        progress=progress,
        estimator=args.estimator,
        rebuild=args.rebuild,
    )
    if args.instructions:
        w1 = time.perf_counter()
        counts = count_instructions(
            args.steps,
            args.controllers,
            args.instructions_duration,
            args.layers,
            jobs=args.instructions_jobs,
        )
        _instruction_ratios(results, counts, args.instructions_duration)
        results["instructions"]["wall_s"] = time.perf_counter() - w1
    results["wall_s"] = time.perf_counter() - w0
    print_table(results)
    print(f"wall time {results['wall_s']:.0f} s")
    write_json("plant_floor", results, args.json)
    return results


if __name__ == "__main__":
    main()
