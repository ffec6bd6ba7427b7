"""Sled-leg robots (SPEC 3.2): walking on the sled, frequency response, servos, options."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.geometry import MeshcatParams
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    LogVectorOutput,
    MatrixGain,
)

from morf_drake.measures import measure_amplitude, measure_frequency
from morf_drake.paths import models_dir
from morf_drake.robots.servo import MX_106
from morf_drake.robots.sled_leg import (
    SLED_LEG_JOINT_NAMES,
    SLED_LEG_VARIANTS,
    SledLegOptions,
    add_sled_leg,
    reduced_current_limit,
)
from morf_drake.systems.so2 import SO2Oscillator
from morf_drake.timing import hz_to_phi, phi_to_hz
from morf_drake.viz.meshcat import add_meshcat_visualizer, record_html_replay, start_meshcat

CPG_AMPLITUDE = 0.198  # SO(2) limit-cycle amplitude at alpha = 1.01 (SPEC 2.1)
CF_STANCE, FT_STANCE = -0.05, -0.3  # rad: foot pressed slightly down, tibia splayed out
CF_LIFT_GAIN = -1.5  # CF = CF_STANCE + gain * o1: foot lifts while BC swings forward


class CpgSledLeg:
    """SO(2) CPG → (BC, CF, FT) targets → sled leg, with 60 Hz logs.

    BC = bc_amplitude · o0 / 0.198; CF = CF_STANCE + cf_gain · o1 (the
    quadrature output lifts the foot during swing); FT = FT_STANCE.
    """

    def __init__(self, variant: str, *, on_stand: bool = False, cf_gain: float = CF_LIFT_GAIN):
        builder = DiagramBuilder()
        self.handles = h = add_sled_leg(
            builder, SledLegOptions(variant=variant, on_stand=on_stand)
        )
        self.cpg = builder.AddSystem(SO2Oscillator(phi=hz_to_phi(0.5)))
        a_bc = h.bc_amplitude / CPG_AMPLITUDE
        gain = builder.AddSystem(MatrixGain(np.array([[a_bc, 0.0], [0.0, cf_gain], [0.0, 0.0]])))
        offset = builder.AddSystem(ConstantVectorSource(np.array([0.0, CF_STANCE, FT_STANCE])))
        targets = builder.AddSystem(Adder(2, 3))
        builder.Connect(self.cpg.cpg_output_port, gain.get_input_port())
        builder.Connect(gain.get_output_port(), targets.get_input_port(0))
        builder.Connect(offset.get_output_port(), targets.get_input_port(1))
        builder.Connect(targets.get_output_port(), h.joint_targets)
        period = 1.0 / 60.0
        self.logs = {
            "pose": LogVectorOutput(h.body_pose, builder, period),
            "q": LogVectorOutput(h.joint_positions, builder, period),
            "target": LogVectorOutput(targets.get_output_port(), builder, period),
            "torque": LogVectorOutput(h.joint_torques, builder, period),
        }
        self.diagram = builder.Build()
        self.simulator = Simulator(self.diagram)
        self.context = self.simulator.get_mutable_context()
        plant_context = h.plant.GetMyMutableContextFromRoot(self.context)
        h.plant.GetJointByName("CF").set_angle(plant_context, CF_STANCE)
        h.plant.GetJointByName("FT").set_angle(plant_context, FT_STANCE)
        self.initial = self.context.Clone()

    def run(self, duration: float, phi: float | None = None) -> dict[str, np.ndarray]:
        """Reset, set φ, simulate ``duration`` s; return the logs as arrays (rows = time)."""
        self.context.SetTimeStateAndParametersFrom(self.initial)
        if phi is not None:
            self.cpg.set_phi(self.cpg.GetMyMutableContextFromRoot(self.context), phi)
        for log in self.logs.values():
            log.FindMutableLog(self.context).Clear()
        self.simulator.Initialize()
        self.simulator.AdvanceTo(duration)
        out = {k: log.FindLog(self.context).data().T for k, log in self.logs.items()}
        out["t"] = self.logs["q"].FindLog(self.context).sample_times()
        return out


# --------------------------------------------------------------------------- walking


@pytest.mark.parametrize("variant", ["light", "heavy"])
def test_cpg_driven_sled_leg_advances_and_stays_upright(variant):
    robot = CpgSledLeg(variant)
    log = robot.run(10.0)
    t, pose, q = log["t"], log["pose"], log["q"]
    steady = t >= 2.0
    speed = (pose[-1, 4] - pose[steady][0, 4]) / (t[-1] - t[steady][0])
    print(f"\n{variant} sled leg at 0.5 Hz: forward speed {speed:.4f} m/s")
    assert speed >= 0.02
    # The CPG drives the BC joint at 0.5 Hz with an amplitude inside the range of motion.
    bc = q[steady, 0]
    assert measure_frequency(t[steady], bc) == pytest.approx(0.5, abs=0.02)
    bc_amp = measure_amplitude(bc)
    assert 0.9 * robot.handles.bc_amplitude < bc_amp
    assert 2 * bc_amp <= SLED_LEG_VARIANTS[variant].bc_range * 1.05
    # Upright: orientation stays the identity, the body neither sinks nor flies off.
    assert np.max(np.abs(pose[:, :4] - [1.0, 0.0, 0.0, 0.0])) < 1e-6
    h0 = pose[0, 6]
    assert np.min(pose[:, 6]) > h0 - 0.005
    assert np.max(pose[:, 6]) < h0 + 0.05
    assert np.max(np.abs(pose[:, 5])) < 0.1  # small sideways drift


def test_foot_lift_phase_sets_walking_direction():
    """With the CF pattern in the opposite phase the foot lifts during the backward
    stroke, and the same BC oscillation drives the sled backwards."""
    log = CpgSledLeg("light", cf_gain=-CF_LIFT_GAIN).run(6.0)
    t, x = log["t"], log["pose"][:, 4]
    speed = (x[-1] - x[t >= 2.0][0]) / (t[-1] - 2.0)
    assert speed <= -0.02


# --------------------------------------------------------------------------- frequency response


KNEE_RATIO = 0.9  # the knee: BC amplitude falls below 90 % of the commanded amplitude
#: Every 0.05 rad/step: the knees (light ≈ 0.36, heavy ≈ 0.31) fall in different
#: intervals, with three or more φ below each and one or more 0.1 above it.
PHI_GRID = np.round(np.arange(0.10, 0.5001, 0.05), 4)


def frequency_response(variant: str) -> dict[str, np.ndarray]:
    """BC amplitude and tracking errors while walking on the sled, against φ."""
    robot = CpgSledLeg(variant)
    amp, cmd, err = [], [], []
    for phi in PHI_GRID:
        log = robot.run(3.0, phi)
        keep = log["t"] >= 1.5
        q, target = log["q"][keep, 0], log["target"][keep, 0]
        amp.append(measure_amplitude(q))
        cmd.append(measure_amplitude(target))
        err.append(np.mean(np.abs(target - q)))
    amp, cmd = np.array(amp), np.array(cmd)
    ratio = amp / cmd
    below = np.nonzero(ratio < KNEE_RATIO)[0]
    assert below.size, f"{variant}: no knee up to phi = {PHI_GRID[-1]}"
    i = int(below[0])
    assert i > 0, f"{variant}: amplitude already low at phi = {PHI_GRID[0]}"
    # Interpolate where the ratio crosses the threshold.
    r0, r1 = ratio[i - 1], ratio[i]
    knee = PHI_GRID[i - 1] + (r0 - KNEE_RATIO) / (r0 - r1) * (PHI_GRID[i] - PHI_GRID[i - 1])
    return {
        "ratio": ratio,
        "amplitude_error": cmd - amp,  # Papers I/II error (SPEC 2.3)
        "abs_error": np.array(err),  # sample-wise mean |target - measured|
        "knee": float(knee),
        "cmd": cmd,
    }


@pytest.fixture(scope="module")
def responses():
    return {v: frequency_response(v) for v in ("light", "heavy")}


@pytest.mark.parametrize("variant", ["light", "heavy"])
def test_frequency_response_has_a_knee(responses, variant):
    r = responses[variant]
    knee = r["knee"]
    print(f"\n{variant}: knee at phi = {knee:.3f} ({phi_to_hz(knee):.2f} Hz)")
    print("  phi   ratio  amp_err  abs_err")
    for phi, ratio, ae, e in zip(
        PHI_GRID, r["ratio"], r["amplitude_error"], r["abs_error"], strict=True
    ):
        print(f"  {phi:.3f} {ratio:.3f} {ae:+.4f} {e:.4f}")
    low = PHI_GRID < knee - 0.025
    high = PHI_GRID >= knee + 0.1
    assert low.sum() >= 3 and high.sum() >= 1
    # Below the knee the joint follows the CPG ...
    assert np.all(np.abs(r["ratio"][low] - 1.0) < 0.1)
    assert np.all(np.abs(r["amplitude_error"][low]) < 0.1 * r["cmd"][low])
    # ... above it the amplitude drops by more than 20 % and the error grows.
    assert np.all(r["ratio"][high] < 0.8)
    assert np.all(r["amplitude_error"][high] > 0.2 * r["cmd"][high])
    assert r["abs_error"][high].min() > 2 * r["abs_error"][PHI_GRID <= 0.15].max()


def test_heavy_leg_knee_is_below_light_leg_knee(responses):
    light, heavy = responses["light"]["knee"], responses["heavy"]["knee"]
    print(f"\nknee phi: light {light:.3f}, heavy {heavy:.3f}")
    assert heavy < light


# --------------------------------------------------------------------------- servos, model


def test_current_limit_input_bounds_the_servo_torque():
    """Paper I's power drop: the current limit (stall current - 1.5 A) caps the torque."""
    i_low = reduced_current_limit(12.0)
    assert i_low == pytest.approx(8.4 / 2.19 - 1.5)
    peaks = []
    for current in (None, i_low):
        builder = DiagramBuilder()
        h = add_sled_leg(builder, SledLegOptions(on_stand=True))
        log = LogVectorOutput(h.servo.actuation_output_port, builder, 1e-3)
        diagram = builder.Build()
        context = diagram.CreateDefaultContext()
        h.joint_targets.FixValue(h.joint_targets.get_system().GetMyContextFromRoot(context),
                                 [0.5, 1.0, 0.0])  # fmt: skip
        if current is not None:
            port = h.current_limit
            port.FixValue(port.get_system().GetMyContextFromRoot(context), [current])
        sim = Simulator(diagram, context)
        sim.AdvanceTo(0.02)
        peaks.append(np.abs(log.FindLog(context).data()).max())
    assert peaks[0] == pytest.approx(MX_106.stall_torque(12.0), rel=1e-6)
    assert peaks[1] == pytest.approx(MX_106.torque_constant * i_low, rel=1e-6)


def test_models_load_from_the_package_and_options_apply():
    for var in SLED_LEG_VARIANTS.values():
        assert (models_dir() / "sled_leg" / var.model_file).is_file()
    builder = DiagramBuilder()
    default = add_sled_leg(builder, SledLegOptions(variant="heavy"))
    builder = DiagramBuilder()
    h = add_sled_leg(builder, SledLegOptions(variant="heavy", body_mass=3.0, sled_friction=0.05))
    assert h.joint_names == list(SLED_LEG_JOINT_NAMES)
    assert h.total_mass - default.total_mass == pytest.approx(0.5)
    # The body mass is a Context parameter, written by set_initial_state.
    root = builder.Build().CreateDefaultContext()
    assert h.body.get_mass(h.plant.GetMyContextFromRoot(root)) == pytest.approx(2.5)
    h.set_initial_state(root)
    assert h.body.get_mass(h.plant.GetMyContextFromRoot(root)) == pytest.approx(3.0)
    assert h.total_mass_in(root) == pytest.approx(h.total_mass)
    # The effective skid-floor friction is the requested one.
    inspector = h.scene_graph.model_inspector()
    plant = h.plant
    body_geoms = plant.GetCollisionGeometriesForBody(h.body)
    ground = plant.GetCollisionGeometriesForBody(plant.world_body())
    assert len(body_geoms) == 4 and len(ground) == 1

    def mu(g) -> float:
        f = inspector.GetProximityProperties(g).GetProperty("material", "coulomb_friction")
        return f.dynamic_friction()

    # The floor is terrain.add_flat_ground's box (a HalfSpace warns about deformable contact).
    assert type(inspector.GetShape(ground[0])).__name__ == "Box"
    assert inspector.GetPoseInFrame(ground[0]).translation()[2] == pytest.approx(-0.5)
    mu_ground = mu(ground[0])
    assert mu_ground == pytest.approx(1.0)
    for g in body_geoms:
        # Drake's combination rule for two touching geometries: 2 mu1 mu2 / (mu1 + mu2).
        assert 2 * mu(g) * mu_ground / (mu(g) + mu_ground) == pytest.approx(0.05)


def test_sled_leg_renders_in_meshcat(tmp_path):
    meshcat = start_meshcat(MeshcatParams(host="localhost", port=0))
    builder = DiagramBuilder()
    h = add_sled_leg(builder, SledLegOptions(variant="heavy"))
    viz = add_meshcat_visualizer(builder, h.scene_graph, meshcat)
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(3)))
    builder.Connect(zero.get_output_port(), h.joint_targets)
    simulator = Simulator(builder.Build())
    html = record_html_replay(simulator, viz, meshcat, 0.1, tmp_path / "sled.html")
    name = h.plant.GetModelInstanceName(h.model_instance)
    for body in ("body", "coxa", "femur", "tibia"):
        assert meshcat.HasPath(f"/drake/visualizer/{name}/{body}")
    assert not meshcat.HasPath(f"/drake/visualizer/{name}/no_such_body")
    assert html.stat().st_size > 10_000


@pytest.mark.parametrize(
    "field, value",
    [
        ("variant", "medium"),
        ("time_step", 0.0),
        ("time_step", -1e-3),
        ("body_mass", -1.0),
        ("body_mass", 0.0),
        ("sled_friction", -0.05),
        ("sled_friction", 0.0),
        ("sled_friction", 5.0),
        ("foot_friction", -1.0),
        ("ground_friction", 0.0),
        ("supply_voltage", 0.0),
        ("stand_clearance", -0.01),
    ],
)
def test_bad_options_raise_value_error_naming_the_option(field, value):
    with pytest.raises(ValueError, match=field):
        add_sled_leg(DiagramBuilder(), SledLegOptions(**{field: value}))


def test_reduced_current_limit_checks_its_inputs():
    with pytest.raises(ValueError, match="voltage"):
        reduced_current_limit(0.0)
    with pytest.raises(ValueError, match="drop"):
        reduced_current_limit(12.0, drop=-1.0)
    assert reduced_current_limit(12.0, drop=100.0) == 0.0
    assert math.isfinite(reduced_current_limit(14.8))
