"""The shipped robot models parsed from their text are the models parsed from their files."""

import os

import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from morf_drake.paths import models_dir
from morf_drake.robots.model_text import add_model_file, model_text

SHIPPED = [
    "morf/morf.sdf",
    "sled_leg/sled_leg_light.sdf",
    "sled_leg/sled_leg_heavy.sdf",
    "gummiarm/gummiarm.sdf",
]


def _value(v):
    if isinstance(v, CoulombFriction):
        return ("friction", v.static_friction(), v.dynamic_friction())
    return repr(v)


def _plant(add):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), builder)
    (instance,) = add(Parser(plant))
    plant.Finalize()
    return plant, scene_graph, instance


def _description(plant, scene_graph, instance):
    """Everything of the model the simulation reads, in plant order."""
    context = plant.CreateDefaultContext()
    inspector = scene_graph.model_inspector()
    bodies = []
    for i in plant.GetBodyIndices(instance):
        body = plant.get_body(i)
        M = body.CalcSpatialInertiaInBodyFrame(context)
        geometries = []
        for role, ids in (
            (Role.kProximity, plant.GetCollisionGeometriesForBody(body)),
            (Role.kIllustration, plant.GetVisualGeometriesForBody(body)),
        ):
            for gid in ids:
                props = inspector.GetProperties(gid, role)
                values = {
                    (g, name): _value(props.GetProperty(g, name))
                    for g in props.GetGroupNames()
                    for name in props.GetPropertiesInGroup(g)
                }
                geometries.append(
                    (
                        inspector.GetName(gid),
                        type(inspector.GetShape(gid)).__name__,
                        repr(inspector.GetShape(gid)),
                        inspector.GetPoseInFrame(gid).GetAsMatrix4().tolist(),
                        values,
                    )
                )
        bodies.append(
            (
                body.name(),
                M.get_mass(),
                M.get_com().tolist(),
                M.CalcRotationalInertia().CopyToFullMatrix3().tolist(),
                geometries,
            )
        )
    joints = []
    for j in plant.GetJointIndices(instance):
        joint = plant.get_joint(j)
        joints.append(
            (
                joint.name(),
                joint.type_name(),
                joint.parent_body().name(),
                joint.child_body().name(),
                joint.frame_on_parent().GetFixedPoseInBodyFrame().GetAsMatrix4().tolist(),
                joint.frame_on_child().GetFixedPoseInBodyFrame().GetAsMatrix4().tolist(),
                np.asarray(joint.position_lower_limits()).tolist(),
                np.asarray(joint.position_upper_limits()).tolist(),
                np.asarray(joint.velocity_upper_limits()).tolist(),
                np.asarray(joint.default_damping_vector()).tolist(),
            )
        )
    actuators = [
        plant.get_joint_actuator(a).name() for a in plant.GetJointActuatorIndices(instance)
    ]
    return bodies, joints, actuators


@pytest.mark.parametrize("relative", SHIPPED)
def test_text_parse_gives_the_file_parse_model(relative):
    path = models_dir() / relative
    from_file = _description(*_plant(lambda parser: parser.AddModels(str(path))))
    from_text = _description(*_plant(lambda parser: add_model_file(parser, path)))
    assert from_text == from_file
    bodies, joints, _ = from_text
    assert len(bodies) >= 2 and len(joints) >= 1


def test_text_is_read_again_when_the_file_changes(tmp_path):
    path = tmp_path / "m.sdf"
    path.write_text((models_dir() / "sled_leg" / "sled_leg_light.sdf").read_text())
    first = model_text(path)
    path.write_text(first.replace('<model name="sled_leg_light"', '<model name="renamed"', 1))
    stat = path.stat()
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 1_000_000))
    plant, _, instance = _plant(lambda parser: add_model_file(parser, path))
    assert plant.GetModelInstanceName(instance) == "renamed"


def test_relative_uris_and_unknown_suffixes_are_refused(tmp_path):
    mesh = tmp_path / "mesh.sdf"
    mesh.write_text(
        '<?xml version="1.0"?><sdf version="1.9"><model name="m"><link name="a">'
        "<visual name='v'><geometry><mesh><uri>part.obj</uri></mesh></geometry></visual>"
        "</link></model></sdf>"
    )
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), DiagramBuilder())
    with pytest.raises(ValueError, match="relative <uri>"):
        add_model_file(Parser(plant), mesh)
    other = tmp_path / "m.obj"
    other.write_text("")
    with pytest.raises(ValueError, match="suffix must be one of"):
        add_model_file(Parser(plant), other)
