"""``robot.plant``: Drake's MultibodyPlantConfig in the scenario schema."""

from __future__ import annotations

import warnings

import pytest
from pydrake.multibody.plant import DiscreteContactApproximation

from morf_drake.build import build_scenario
from morf_drake.scenario import (
    ScenarioError,
    dump_scenario,
    resolve_defaults,
    scenario_from_yaml,
)

BASE = "duration: 0.2\nrobot: {{name: morf, {robot}}}\n"


def _build(robot: str):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build_scenario(scenario_from_yaml(BASE.format(robot=robot)))


def test_plant_config_reaches_the_plant():
    built = _build("plant: {time_step: 0.008, discrete_contact_approximation: similar}")
    plant = built.robot.plant
    assert plant.time_step() == 0.008
    assert plant.get_discrete_contact_approximation() == DiscreteContactApproximation.kSimilar
    assert resolve_defaults(built.scenario).robot.time_step == 0.008


def test_robot_time_step_takes_precedence_over_the_plant_config():
    built = _build("time_step: 0.002, plant: {time_step: 0.008}")
    assert built.robot.plant.time_step() == 0.002


def test_without_plant_config_the_robot_default_is_used():
    built = _build("on_stand: false")
    assert built.robot.plant.time_step() == 0.004
    approx = built.robot.plant.get_discrete_contact_approximation()
    assert approx == DiscreteContactApproximation.kLagged


def test_written_plant_config_reloads_identically():
    sc = scenario_from_yaml(
        BASE.format(robot="plant: {time_step: 0.01, penetration_allowance: 0.002}")
    )
    text = dump_scenario(sc)
    assert "penetration_allowance: 0.002" in text
    again = scenario_from_yaml(text)
    assert dump_scenario(again) == text
    assert again.robot.plant.penetration_allowance == 0.002


@pytest.mark.parametrize(
    "robot, field",
    [
        ("plant: {time_step: 0.5}", "robot.plant.time_step"),
        ("plant: {time_step: 0.0}", "robot.plant.time_step"),
        ("plant: {tme_step: 0.01}", "robot.plant.tme_step"),
        ("plant: 3", "robot.plant"),
    ],
)
def test_bad_plant_config_names_the_field(robot, field):
    with pytest.raises(ScenarioError) as info:
        scenario_from_yaml(BASE.format(robot=robot))
    assert info.value.field == field
    assert field in str(info.value)
