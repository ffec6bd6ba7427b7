"""MORF's model file, masses and friction through the plant API, one shared plant, the ground."""

import math

import numpy as np
import pytest
from morf_helpers import reference_base_weights, walk_reference_gait
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from morf_drake.robots.morf import (
    DECODED_BODY_MASS,
    MORF_DECODED_SCENE_SDF_URL,
    MORF_SDF_URL,
    MorfHandles,
    MorfOptions,
    add_morf,
    add_morf_model,
    morf_parser,
    set_morf_mass,
    set_morf_state,
    wire_morf,
)
from morf_drake.robots.terrain import GROUND_SIZE, add_box, add_terrain

G = 9.81


def _parse_alone(url):
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), DiagramBuilder())
    (instance,) = morf_parser(plant).AddModels(url=url)
    plant.Finalize()
    return plant, instance


def _inertias(plant, instance, context):
    out = {}
    for i in plant.GetBodyIndices(instance):
        body = plant.get_body(i)
        M = body.CalcSpatialInertiaInBodyFrame(context)
        out[body.name()] = (
            M.get_mass(),
            M.get_com(),
            M.CalcRotationalInertia().CopyToFullMatrix3(),
        )
    return out


def test_shipped_sdf_is_the_robot_add_morf_builds():
    plant, instance = _parse_alone(MORF_SDF_URL)
    file = _inertias(plant, instance, plant.CreateDefaultContext())
    builder = DiagramBuilder()
    robot = add_morf(builder)
    root = builder.Build().CreateDefaultContext()
    set_morf_state(robot, root)
    built = _inertias(robot.plant, robot.model_instance, robot.plant.GetMyContextFromRoot(root))
    assert file.keys() == built.keys() and len(file) == 19
    for name, (m, com, inertia) in file.items():
        assert built[name][0] == pytest.approx(m, rel=1e-12)
        np.testing.assert_allclose(built[name][1], com, atol=1e-12)
        np.testing.assert_allclose(built[name][2], inertia, rtol=1e-12, atol=1e-15)
    assert sum(m for m, _, _ in file.values()) == pytest.approx(4.2, abs=1e-9)
    # Against the decoded scene: the legs are unchanged, the body takes the
    # rest of 4.2 kg with its inertia (about its COM) scaled by the same factor.
    scene_plant, scene_instance = _parse_alone(MORF_DECODED_SCENE_SDF_URL)
    scene = _inertias(scene_plant, scene_instance, scene_plant.CreateDefaultContext())
    assert sum(m for m, _, _ in scene.values()) == pytest.approx(3.26, abs=0.005)
    assert scene["body"][0] == pytest.approx(DECODED_BODY_MASS)
    for name, (m, com, inertia) in scene.items():
        k = file[name][0] / m
        if name != "body":
            assert k == pytest.approx(1.0, abs=1e-12)
        else:
            legs = sum(scene[n][0] for n in scene if n != "body")
            assert file["body"][0] == pytest.approx(4.2 - legs, abs=1e-9)
        np.testing.assert_allclose(file[name][1], com, atol=1e-9)
        np.testing.assert_allclose(file[name][2], k * inertia, rtol=1e-6, atol=1e-12)


def test_shipped_sdf_carries_the_default_contact_materials():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), builder)
    (instance,) = morf_parser(plant).AddModels(url=MORF_SDF_URL)
    inspector = scene_graph.model_inspector()
    opts = MorfOptions()
    for i in plant.GetBodyIndices(instance):
        for gid in plant.GetCollisionGeometriesForBody(plant.get_body(i)):
            props = inspector.GetProximityProperties(gid)
            mu = props.GetProperty("material", "coulomb_friction").dynamic_friction()
            foot = inspector.GetName(gid).endswith("foot")
            assert mu == (opts.foot_friction if foot else opts.ground_friction)
            k = props.GetProperty("material", "point_contact_stiffness")
            d = props.GetProperty("material", "hunt_crossley_dissipation")
            assert (k, d) == (opts.contact_stiffness, opts.contact_dissipation)


def _stand(mass_in_context=None, **options):
    """Stand 0.5 s on constant targets; returns the body pose log (7 × N)."""
    builder = DiagramBuilder()
    robot = add_morf(builder, MorfOptions(**options))
    src = builder.AddSystem(ConstantVectorSource(robot.options.joint_positions0()))
    builder.Connect(src.get_output_port(), robot.joint_targets)
    log = LogVectorOutput(robot.body_pose, builder, 0.01)
    sim = Simulator(builder.Build())
    robot.set_initial_state(sim.get_mutable_context())
    if mass_in_context is not None:
        set_morf_mass(robot, sim.get_mutable_context(), mass_in_context)
    sim.AdvanceTo(0.5)
    return log.FindLog(sim.get_context()).data()


def test_mass_set_in_the_context_matches_a_rebuild():
    rebuilt = _stand(total_mass=5.5)
    swept = _stand(mass_in_context=5.5)  # the default 4.2 kg diagram, mass changed in its Context
    default = _stand()
    np.testing.assert_allclose(swept, rebuilt, rtol=0, atol=1e-9)
    # ... and the mass matters: the heavier body sinks further into the contacts.
    assert default[6, -1] - rebuilt[6, -1] > 1e-4


def test_set_morf_mass_distributions_and_bad_mass():
    builder = DiagramBuilder()
    robot = add_morf(builder)
    root = builder.Build().CreateDefaultContext()
    ctx = robot.plant.GetMyContextFromRoot(root)
    assert robot.total_mass_in(root) == pytest.approx(4.2)
    masses = set_morf_mass(robot, root, 3.0, "uniform")
    assert sum(masses.values()) == pytest.approx(3.0)
    assert robot.total_mass_in(root) == pytest.approx(3.0)
    assert robot.body.get_mass(ctx) == pytest.approx(DECODED_BODY_MASS * 3.0 / 3.26, rel=2e-3)
    with pytest.raises(ValueError, match="total_mass"):
        set_morf_mass(robot, root, 1.2, "body")


def _slide(tan_incline=0.3, duration=1.0, **options):
    """MORF standing on a ground tilted by gravity (tan θ = 0.3); body x over time."""
    opts = MorfOptions(**options)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(opts.plant_config(), builder)
    model = add_morf_model(plant, scene_graph, opts)
    add_terrain(plant, "flat", opts.ground_material())
    th = math.atan(tan_incline)
    plant.mutable_gravity_field().set_gravity_vector([G * math.sin(th), 0, -G * math.cos(th)])
    plant.Finalize()
    robot = wire_morf(builder, plant, scene_graph, model)
    src = builder.AddSystem(ConstantVectorSource(opts.joint_positions0()))
    builder.Connect(src.get_output_port(), robot.joint_targets)
    log = LogVectorOutput(robot.body_pose, builder, 0.01)
    sim = Simulator(builder.Build())
    robot.set_initial_state(sim.get_mutable_context())
    sim.AdvanceTo(duration)
    data = log.FindLog(sim.get_context())
    return data.sample_times(), data.data()[4] - data.data()[4, 0], th


@pytest.mark.parametrize(
    "options", [{}, {"ground_friction": 0.05}, {"foot_friction": 0.05}, {"ground_friction": 0.1}]
)
def test_foot_and_ground_friction_reach_the_plant(options):
    """On an incline (tan θ = 0.3) MORF holds with μ = 1.75 and slides with the low ones.

    Sliding accelerates at g (sin θ − μ cos θ) with Drake's combined
    μ = 2 μ_foot μ_ground / (μ_foot + μ_ground).
    """
    t, x, th = _slide(**options)
    mu_f, mu_g = options.get("foot_friction", 7.0), options.get("ground_friction", 1.0)
    mu = 2 * mu_f * mu_g / (mu_f + mu_g)
    a = G * (math.sin(th) - mu * math.cos(th))
    if a < 0:
        assert abs(x[-1]) < 0.002
        return
    # Steady sliding from 0.5 s to 1 s: x(1) − x(0.5) = a (1 − 0.25) / 2.
    k = int(np.searchsorted(t, 0.5))
    fitted = 2 * (x[-1] - x[k]) / (t[-1] ** 2 - t[k] ** 2)
    assert fitted == pytest.approx(a, rel=0.05)


def test_add_robot_shares_one_plant_with_the_scene():
    from morf_drake.robots.registry import add_robot
    from morf_drake.scenario import RobotConfig

    builder = DiagramBuilder()
    added = []

    def scene(plant, scene_graph):
        add_box(plant, "block", (0.05, 0.05, 0.05), (0.5, 0.0, 0.025))
        added.append(plant)

    robot = add_robot(builder, RobotConfig(name="morf"), add_scene=scene)
    assert isinstance(robot, MorfHandles)
    assert added == [robot.plant]
    # Ground + block in the robot's plant, beside MORF's 8 collision geometries.
    world = robot.plant.GetCollisionGeometriesForBody(robot.plant.world_body())
    assert len(world) == 2
    assert robot.current_limit is not None and robot.foot_positions.size() == 18


def test_ground_holds_a_run_past_the_old_edge(reference):
    """MORF walks from x = 49.95 m across x = 50 m, where the old 100 m ground ended.

    On the default ground it keeps walking; on a 100 m ground made for the
    test it falls off.
    """
    assert GROUND_SIZE / 2 > 0.33 * 3600 * 10  # ten hours at MORF's fastest speed
    weights = reference_base_weights(reference)
    start = dict(initial_xy_yaw=(49.95, 0.0, 0.0), duration=4.0)
    walked = walk_reference_gait(weights, 4e-3, **start)
    assert walked["final_x"] > 50.15 and walked["min_height"] > 0.04, walked
    fell = walk_reference_gait(weights, 4e-3, ground_size=100.0, **start)
    assert fell["min_height"] < 0.0 or max(fell["max_roll"], fell["max_pitch"]) > 0.5, fell


def test_two_robots_and_an_obstacle_in_one_plant():
    """The split builders compose: two MORFs side by side on one ground, one plant."""
    builder = DiagramBuilder()
    a_opts = MorfOptions(name="morf_a")
    b_opts = MorfOptions(name="morf_b", initial_xy_yaw=(0.0, 1.0, 0.0), total_mass=5.0)
    plant, scene_graph = AddMultibodyPlant(a_opts.plant_config(), builder)
    a = add_morf_model(plant, scene_graph, a_opts)
    b = add_morf_model(plant, scene_graph, b_opts)
    add_terrain(plant, "flat", a_opts.ground_material())
    add_box(plant, "block", (0.05, 0.05, 0.05), (0.5, 0.5, 0.025))
    with pytest.raises(ValueError, match="finalized"):
        wire_morf(builder, plant, scene_graph, a)
    plant.Finalize()
    ha = wire_morf(builder, plant, scene_graph, a)
    hb = wire_morf(builder, plant, scene_graph, b)
    with pytest.raises(ValueError, match="finalized"):
        add_morf_model(plant, scene_graph, MorfOptions(name="late"))
    for h in (ha, hb):
        src = builder.AddSystem(ConstantVectorSource(h.options.joint_positions0()))
        builder.Connect(src.get_output_port(), h.joint_targets)
    diagram = builder.Build()
    root = diagram.CreateDefaultContext()
    for h in (ha, hb):
        h.set_initial_state(root)
    feet = [h.foot_positions.Eval(h.foot_positions.get_system().GetMyContextFromRoot(root))
            for h in (ha, hb)]  # fmt: skip
    np.testing.assert_allclose(feet[1][1::3] - feet[0][1::3], 1.0, atol=1e-9)
    ctx = plant.GetMyContextFromRoot(root)
    masses = [
        sum(plant.get_body(i).get_mass(ctx) for i in plant.GetBodyIndices(h.model_instance))
        for h in (ha, hb)
    ]
    assert masses == pytest.approx([4.2, 5.0])


def test_contact_options_replace_the_files_materials():
    opts = MorfOptions(foot_friction=0.3, ground_friction=0.6, contact_stiffness=3e4)
    robot = add_morf(DiagramBuilder(), opts)
    inspector = robot.scene_graph.model_inspector()
    plant = robot.plant
    seen = set()
    for i in [*plant.GetBodyIndices(robot.model_instance), plant.world_body().index()]:
        for gid in plant.GetCollisionGeometriesForBody(plant.get_body(i)):
            props = inspector.GetProximityProperties(gid)
            f = props.GetProperty("material", "coulomb_friction")
            name = inspector.GetName(gid)
            mu = 0.3 if name.endswith("foot") else 0.6
            assert (f.static_friction(), f.dynamic_friction()) == (mu, mu), name
            assert props.GetProperty("material", "point_contact_stiffness") == 3e4
            assert props.GetProperty("material", "hunt_crossley_dissipation") == 10.0
            seen.add("foot" if name.endswith("foot") else name.split("::")[-1])
    assert seen == {"foot", "main_box", "body_box", "ground"}
