"""``robot.plant``: Drake's MultibodyPlantConfig in the scenario schema."""

from __future__ import annotations

import warnings

import pytest
from pydrake.multibody.plant import DiscreteContactApproximation, MultibodyPlantConfig

from morf_drake.build import build_scenario
from morf_drake.robots.gummiarm import GummiArmOptions
from morf_drake.robots.morf import MorfOptions
from morf_drake.robots.registry import own_plant_config
from morf_drake.scenario import (
    ScenarioError,
    apply_overrides,
    dump_scenario,
    resolve_defaults,
    scenario_from_yaml,
)
from morf_drake.scenario.files import parse_scenario_yaml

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
    own = MorfOptions()
    assert built.robot.plant.time_step() == own.time_step
    approx = built.robot.plant.get_discrete_contact_approximation()
    assert approx.name == "k" + own.contact_approximation.capitalize()
    assert built.robot.plant.has_sampled_output_ports() is own.use_sampled_output_ports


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


# --------------------------------------------------------------------------- unset fields


def _fields(config) -> dict:
    """Every field of a MultibodyPlantConfig, by name."""
    return {f.name: getattr(config, f.name) for f in config.__fields__}


def _plant_block(text: str) -> dict:
    """The ``robot.plant`` mapping of a written scenario."""
    return parse_scenario_yaml(text, "<written>")["robot"]["plant"]


def test_plant_without_time_step_keeps_the_robots_own_step():
    # Drake's MultibodyPlantConfig() steps at 1 ms; MORF's own options at their own step.
    own = MorfOptions().plant_config()
    assert MultibodyPlantConfig().time_step != own.time_step
    built = _build("plant: {discrete_contact_approximation: sap}")
    assert built.robot.plant.time_step() == own.time_step
    assert built.robot.plant.get_discrete_contact_approximation() == (
        DiscreteContactApproximation.kSap
    )
    written = _plant_block(dump_scenario(built.scenario))
    assert written["time_step"] == own.time_step
    assert written["contact_model"] == own.contact_model
    assert written["discrete_contact_approximation"] == "sap"


def test_gummiarm_plant_without_time_step_keeps_the_arms_own_step():
    sc = scenario_from_yaml(
        "robot: {name: gummiarm, plant: {penetration_allowance: 0.002}}\n" + JOINTS["gummiarm"]
    )
    used = resolve_defaults(sc).robot
    assert used.time_step == GummiArmOptions().time_step
    assert used.plant.time_step == GummiArmOptions().time_step
    assert used.plant.penetration_allowance == 0.002


@pytest.mark.parametrize(
    "item, field, value",
    [
        (
            "robot.plant.discrete_contact_approximation=sap",
            "discrete_contact_approximation",
            "sap",
        ),
        ("robot.plant.penetration_allowance=0.003", "penetration_allowance", 0.003),
        ("robot.plant={stiction_tolerance: 0.001}", "stiction_tolerance", 0.001),
    ],
)
def test_a_dotted_plant_override_changes_that_field_only(item, field, value):
    sc = apply_overrides(scenario_from_yaml("robot: {name: morf}"), [item])
    expected = _fields(MorfOptions().plant_config())
    expected[field] = value
    assert _fields(sc.robot.plant) == expected
    assert _plant_block(dump_scenario(sc)) == expected


def test_a_dotted_plant_override_edits_the_files_plant_config():
    sc = scenario_from_yaml(BASE.format(robot="plant: {penetration_allowance: 0.002}"))
    sc = apply_overrides(sc, ["robot.plant.use_sampled_output_ports=false"])
    expected = _fields(MorfOptions().plant_config())
    expected.update(penetration_allowance=0.002, use_sampled_output_ports=False)
    assert _fields(resolve_defaults(sc).robot.plant) == expected


#: A tracking-error joint of each robot (a scenario names one of its own).
JOINTS = {
    "morf": "",
    "sled_light": "controller: {tracking_error: {joints: [BC]}}",
    "gummiarm": "controller: {tracking_error: {joints: [elbow]}}",
}


@pytest.mark.parametrize("name", ["morf", "sled_light", "gummiarm"])
def test_written_scenario_shows_every_plant_setting_used(name):
    sc = scenario_from_yaml(f"robot: {{name: {name}, time_step: 0.002}}\n{JOINTS[name]}")
    written = _plant_block(dump_scenario(sc))
    assert set(written) == {f.name for f in MultibodyPlantConfig.__fields__}
    expected = _fields(own_plant_config(name))
    expected["time_step"] = 0.002
    assert written == expected
