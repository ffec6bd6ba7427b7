"""Every public system's docstring names each of its input and output ports.

Each LeafSystem / Diagram class exported by ``morf_drake.systems`` and
``morf_drake.robots`` is instantiated (with defaults, or the smallest
arguments it needs, and with its optional ports switched on) and its port
names are looked up in the class docstring as whole words. A docstring may
name a family of ports with a placeholder, e.g. ``enable_<module>``.
"""

import inspect
import re

import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.framework import System

import morf_drake.robots as robots
import morf_drake.systems as systems


def _body_hold(cls):
    plant = MultibodyPlant(0.001)
    body = plant.AddRigidBody("box", SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
    plant.Finalize()
    return cls(plant, body, 0.0, 1.0)


#: Systems whose constructor needs arguments, or has optional ports, and how to make them.
MAKERS = {
    "BodyHold": [_body_hold],
    "JointSensorNoise": [lambda cls: cls(3, 0.01)],
    "DynamixelServo": [lambda cls: cls(robots.XM430_W350, 3)],
    "SO2Oscillator": [lambda cls: cls(), lambda cls: cls(phi_input=True)],
    "MotorLayer": [lambda cls: cls(), lambda cls: cls(modules=["obstacle", "tilt"])],
    "ObstacleSensing": [lambda cls: cls(), lambda cls: cls(distance_input=True)],
}


def _public_systems():
    for module in (systems, robots):
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.isclass(obj) and issubclass(obj, System):
                yield name, obj


PUBLIC = dict(_public_systems())


def _port_names(system) -> list[str]:
    inputs = [system.get_input_port(i).get_name() for i in range(system.num_input_ports())]
    outputs = [system.get_output_port(i).get_name() for i in range(system.num_output_ports())]
    return inputs + outputs


def _named(port: str, doc: str) -> bool:
    if re.search(rf"(?<![\w<]){re.escape(port)}(?![\w>])", doc):
        return True
    # Placeholders: ``enable_<module>`` names every enable_xxx port.
    for template in re.findall(r"[\w]*<\w+>[\w]*", doc):
        pattern = re.sub(r"<\w+>", r"[a-z0-9_]+", template)
        if re.fullmatch(pattern, port):
            return True
    return False


def test_every_public_system_is_checked():
    assert len(PUBLIC) >= 20
    assert {"SO2Oscillator", "DualIntegralLearner", "MotorLayer", "DynamixelServo"} <= set(PUBLIC)


@pytest.mark.parametrize("name", sorted(PUBLIC))
def test_docstring_names_every_port(name):
    cls = PUBLIC[name]
    doc = inspect.getdoc(cls) or ""
    for make in MAKERS.get(name, [lambda c: c()]):
        system = make(cls)
        ports = _port_names(system)
        missing = [p for p in ports if not _named(p, doc)]
        assert not missing, f"{name}'s docstring does not name its port(s) {missing}"


def test_the_check_can_fail():
    class Undocumented(systems.SO2Oscillator):
        """An oscillator."""

    doc = inspect.getdoc(Undocumented)
    assert not _named("cpg", doc)
    assert _named("enable_tilt", "enable_<module> (input, 1)")
    assert not _named("cpg", "the cpg_rbf pattern")


def _plant_with_box():
    plant = MultibodyPlant(0.001)
    body = plant.AddRigidBody("box", SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
    plant.Finalize()
    return plant, body


def _meshcat():
    from pydrake.geometry import Meshcat, MeshcatParams

    return Meshcat(MeshcatParams(host="localhost"))


def _extra_systems():
    """Public systems that live outside the two packages' ``__all__`` (sensors, controls)."""
    from pydrake.geometry import SceneGraph

    from morf_drake.interactive.controls import MeshcatSliderSource, MeshcatToggleSource
    from morf_drake.robots.switched_hold import SwitchedBodyHold
    from morf_drake.systems import module_sensors as ms

    def head(cls):
        return cls(SceneGraph.world_frame_id())

    return {
        "HeadDistanceSensor": (ms.HeadDistanceSensor, head),
        "BodyOrientation": (ms.BodyOrientation, lambda c: c()),
        "TargetBearing": (ms.TargetBearing, lambda c: c()),
        "FootContacts": (ms.FootContacts, lambda c: c([_plant_with_box()[1]])),
        "SwitchedBodyHold": (SwitchedBodyHold, lambda c: c(*_plant_with_box())),
        "MeshcatSliderSource": (
            MeshcatSliderSource,
            lambda c: c(_meshcat(), "supply", 10.0, 16.0, 0.1, 15.5),
        ),
        "MeshcatToggleSource": (MeshcatToggleSource, lambda c: c(_meshcat(), "hold")),
    }


@pytest.mark.parametrize("name", sorted(_extra_systems()))
def test_docstrings_of_sensor_and_control_systems_name_every_port(name):
    cls, make = _extra_systems()[name]
    doc = inspect.getdoc(cls) or ""
    system = make(cls)
    missing = [p for p in _port_names(system) if not _named(p, doc)]
    assert not missing, f"{name}'s docstring does not name its port(s) {missing}"
