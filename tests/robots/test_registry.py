"""The robot registry's facts: stated without building a robot, and true of the built plant."""

import pytest
from pydrake.systems.framework import DiagramBuilder

from morf_drake.robots import gummiarm, morf, registry, sled_leg
from morf_drake.scenario import RobotConfig, ScenarioError, load_scenario, scenario_from_yaml


@pytest.mark.parametrize("name", registry.ROBOTS)
def test_declared_body_names_are_the_built_plants_bodies(name):
    handles = registry.add_robot(DiagramBuilder(), RobotConfig(name=name))
    plant = handles.plant
    bodies = tuple(plant.get_body(i).name() for i in plant.GetBodyIndices(handles.model_instance))
    assert registry.BODY_NAMES[name] == bodies
    special, links = registry.block_names(name)
    assert links == bodies
    assert "body" in special


@pytest.fixture
def no_plant(monkeypatch):
    """Any MultibodyPlant or model parsing during the test fails it."""

    def refuse(*args, **kwargs):
        raise AssertionError("a MultibodyPlant was created")

    for module in (registry, morf, sled_leg, gummiarm):
        for name in ("AddMultibodyPlant", "MultibodyPlant", "Parser"):
            if hasattr(module, name):
                monkeypatch.setattr(module, name, refuse)
    registry.block_names.cache_clear()
    yield
    registry.block_names.cache_clear()


@pytest.mark.parametrize(
    "bundled", ["morf_blocked_leg", "gummiarm_sawing_dil_block", "morf_walk_dil_events"]
)
def test_loading_a_scenario_with_a_block_window_builds_no_plant(no_plant, bundled):
    scenario = load_scenario(bundled)
    assert scenario.perturbations.blocks


def test_an_unknown_block_body_is_refused_without_building_a_plant(no_plant):
    text = (
        "robot: {name: sled_light}\ncontroller: {tracking_error: {joints: [BC]}}\n"
        "perturbations: {blocks: [{body: hand, start: 0, end: 1}]}"
    )
    with pytest.raises(ScenarioError, match="must name a body of robot 'sled_light'"):
        scenario_from_yaml(text)
