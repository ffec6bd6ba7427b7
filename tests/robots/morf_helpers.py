"""Shared drivers for the MORF tests (stand sweeps, reference gait walks)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from morf_drake.layout import MORF_START_POSTURE
from morf_drake.robots.morf import (
    MorfOptions,
    add_morf,
    add_morf_model,
    body_roll_pitch_yaw,
    wire_morf,
)
from morf_drake.robots.perturbations import BodyHold, connect_spatial_forces, hold_base
from morf_drake.robots.terrain import add_flat_ground
from morf_drake.timing import CONTROL_PERIOD


def bc_sine_targets(phi: float, amplitude: float, duration: float):
    """(times, 18 × N) targets: BC = A sin(φ n) at 60 Hz, CF/FT at the start posture."""
    n = int(round(duration / CONTROL_PERIOD)) + 2
    t = np.arange(n) * CONTROL_PERIOD
    q = np.tile(np.asarray(MORF_START_POSTURE)[:, None], (6, n))
    q[0::3] = amplitude * np.sin(phi * np.arange(n))
    return t, q


def run_stand(phi, volts, duration=4.0, amplitude=0.38, time_step=None, block=None):
    """MORF on the stand, BC driven by a 60 Hz sine; returns (t, targets, q) logs at 60 Hz.

    ``block``: optional (leg, start, end) to hold that foot with a BodyHold.
    """
    builder = DiagramBuilder()
    opts = MorfOptions(on_stand=True)
    if time_step is not None:
        opts.time_step = time_step
    robot = add_morf(builder, opts)
    t, q = bc_sine_targets(phi, amplitude, duration)
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(t, q)))
    builder.Connect(src.get_output_port(), robot.joint_targets)
    volt = builder.AddSystem(ConstantVectorSource([volts]))
    builder.Connect(volt.get_output_port(), robot.supply_voltage)
    if block is not None:
        leg, t0, t1 = block
        hold = BodyHold.connect(
            builder,
            robot.plant,
            robot.foot_bodies[leg],
            t0,
            t1,
            point_in_body=robot.foot_offsets[leg],
        )
        connect_spatial_forces(builder, robot.plant, [hold.spatial_forces_output_port])
    qlog = LogVectorOutput(robot.joint_positions, builder, CONTROL_PERIOD)
    sim = Simulator(builder.Build())
    sim.AdvanceTo(duration)
    log = qlog.FindLog(sim.get_context())
    m = min(log.data().shape[1], q.shape[1])
    return log.sample_times()[:m], q[:, :m], log.data()[:, :m]


def bc_amplitude_and_error(phi, volts, amplitude=0.38, duration=4.0, settle=1.5):
    t, target, q = run_stand(phi, volts, duration, amplitude)
    k = t >= settle
    qb, tb = q[0::3, k], target[0::3, k]
    amp = float(np.mean((qb.max(axis=1) - qb.min(axis=1)) / 2))
    err = float(np.mean(np.abs(tb - qb)))
    return amp, err


def reference_base_weights(reference) -> np.ndarray:
    from morf_drake.policy.files import read_reference_job

    return read_reference_job(reference / "cpg_rbfn_framework" / "RL_job_base.json").base_weights


def walk_reference_gait(
    weights, time_step, hold_until=1.0, duration=6.0, ground_size=None, **options
):
    """MORF walking the learned base gait (SO2 → RbfLayer → MotorLayer), body held at first.

    ``options``: more :class:`MorfOptions` fields. ``ground_size``: a flat
    ground of that side (m) instead of the default one, composed with
    ``add_morf_model`` / ``wire_morf`` on one plant.

    Returns dict with distance (forward, after the hold), lateral, heading drift
    (deg), min body height, max |roll|, |pitch| after the hold.
    """
    from morf_drake.systems.cpg_rbf import add_cpg_rbf
    from morf_drake.systems.so2 import SO2Oscillator

    builder = DiagramBuilder()
    opts = MorfOptions(time_step=time_step, **options)
    if ground_size is None:
        robot = add_morf(builder, opts)
    else:
        plant, scene_graph = AddMultibodyPlant(opts.plant_config(), builder)
        model = add_morf_model(plant, scene_graph, opts)
        add_flat_ground(plant, opts.ground_material(), size=ground_size)
        plant.Finalize()
        robot = wire_morf(builder, plant, scene_graph, model)
    cpg = builder.AddSystem(SO2Oscillator(phi=0.015 * math.pi))
    _, motor = add_cpg_rbf(builder, cpg.cpg_output_port, weights)
    builder.Connect(motor.GetOutputPort("joint_targets"), robot.joint_targets)
    hold = hold_base(builder, robot.plant, robot.body, 0.0, hold_until)
    connect_spatial_forces(builder, robot.plant, [hold.spatial_forces_output_port])
    plog = LogVectorOutput(robot.body_pose, builder, CONTROL_PERIOD)
    sim = Simulator(builder.Build())
    robot.set_initial_state(sim.get_mutable_context())
    sim.AdvanceTo(duration)
    log = plog.FindLog(sim.get_context())
    x, t = log.data(), log.sample_times()
    i = int(np.searchsorted(t, hold_until))
    rpy = np.array([body_roll_pitch_yaw(x[:, k]) for k in range(i, x.shape[1])])
    return {
        "distance": float(x[4, -1] - x[4, i]),
        "final_x": float(x[4, -1]),
        "lateral": float(x[5, -1] - x[5, i]),
        "heading_drift_deg": float(np.degrees(abs(rpy[-1, 2] - rpy[0, 2]))),
        "min_height": float(x[6, i:].min()),
        "max_roll": float(np.abs(rpy[:, 0]).max()),
        "max_pitch": float(np.abs(rpy[:, 1]).max()),
    }
