import inspect
import math

import pytest
import yaml

from morf_drake.robots.morf import MorfOptions
from morf_drake.scenario import (
    Afdc,
    DualIntegralLearner,
    DualLearner,
    NoAdaptation,
    Scenario,
    ScenarioError,
    ScenarioWarning,
    apply_overrides,
    dump_scenario,
    load_scenario,
    resolve_defaults,
    resolve_policy_path,
    robot_facts,
    scenario_from_yaml,
)
from morf_drake.typed_yaml import TaggedLoader

BASE = """
description: a test scenario
duration: 5
seed: 3
robot: {name: morf, on_stand: true}
controller:
  phi0: 0.2
  adaptation: !DualIntegralLearner {parameter_set: paper5}
perturbations:
  supply: [{time: 1.0, voltage: 12.8}, {time: 3.0, voltage: 15.5}]
"""


@pytest.fixture
def scenario_file(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text(BASE)
    return p


def _write(tmp_path, text, name="t.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_reads_typed_values(scenario_file):
    s = load_scenario(scenario_file)
    assert isinstance(s, Scenario)
    assert s.duration == 5.0 and s.seed == 3
    assert s.robot.on_stand is True
    assert isinstance(s.controller.adaptation, DualIntegralLearner)
    assert s.controller.adaptation.parameter_set == "paper5"
    assert [x.voltage for x in s.perturbations.supply] == [12.8, 15.5]
    # Unspecified fields keep their defaults; None: the owning system's default.
    assert s.controller.alpha == 1.01
    assert s.robot.supply_voltage is None and s.controller.adaptation.bias is None


def test_dump_states_the_values_used_and_reloads_exactly(scenario_file, tmp_path):
    s = load_scenario(scenario_file, ["controller.phi0=0.123456789", "robot.friction=0.7"])
    text = dump_scenario(s)
    raw = yaml.safe_load(text.replace("!DualIntegralLearner", ""))
    # MORF's own supply and plant step, the paper5 set's bias, the identified delay.
    assert raw["robot"]["supply_voltage"] == 14.8
    assert raw["robot"]["time_step"] == MorfOptions().time_step
    assert raw["controller"]["adaptation"]["bias"] == 0.02
    assert raw["controller"]["tracking_error"]["forward_model_delay"] == 2
    assert "null" not in text and "-1" not in text
    out = tmp_path / "resolved.yaml"
    dump_scenario(s, out)
    again = load_scenario(out)
    again.base_dir = s.base_dir
    used = resolve_defaults(s)
    # Drake's config structs compare by identity: the plant config by its fields.
    assert repr(again.robot.plant) == repr(used.robot.plant)
    again.robot.plant = used.robot.plant
    assert again == used
    assert dump_scenario(again) == text


def test_dump_tags_every_mechanism(tmp_path):
    s = scenario_from_yaml("controller: {phi0: 0.3}")
    assert "adaptation: !NoAdaptation {}" in dump_scenario(s)
    afdc = scenario_from_yaml("controller: {adaptation: !Afdc {phase_shift: -0.5}}")
    again = scenario_from_yaml(dump_scenario(afdc))
    assert again.controller.adaptation == Afdc(phase_shift=-0.5)


@pytest.mark.parametrize("name", ["morf", "sled_light", "sled_heavy", "gummiarm"])
def test_resolved_robot_values_are_what_the_built_robot_uses(name):
    from morf_drake.build import build_scenario
    from morf_drake.robots import registry

    joint = {"morf": "BC0", "gummiarm": "shoulder_pitch"}.get(name, "BC")
    s = scenario_from_yaml(
        f"robot: {{name: {name}}}\ncontroller: {{tracking_error: {{joints: [{joint}]}}}}"
    )
    built = build_scenario(s)
    used = resolve_defaults(s).robot
    assert built.robot.plant.time_step() == used.time_step
    assert registry.nominal_voltage(built.robot) == used.supply_voltage
    if name != "gummiarm":
        from morf_drake.scenario import nominal_current

        assert registry.nominal_current_limit(built.robot) == pytest.approx(
            nominal_current(name, used.supply_voltage)
        )
    else:
        assert used.total_mass is None and used.friction is None


def test_overrides_apply_nested_values_on_top_of_the_file(scenario_file):
    with pytest.warns(ScenarioWarning, match=r"supply\[1\]\.time = 3 s"):
        s = load_scenario(scenario_file, ["controller.adaptation.bias=0.03", "duration=2"])
    assert s.controller.adaptation == DualIntegralLearner(parameter_set="paper5", bias=0.03)
    assert s.duration == 2.0
    # A tag switches the mechanism; its untouched fields take the new type's defaults.
    s = load_scenario(scenario_file, ["controller.adaptation=!DualLearner {bias: 0.01}"])
    assert s.controller.adaptation == DualLearner(bias=0.01)
    # A list replaces the whole list.
    s = load_scenario(scenario_file, ["perturbations.supply=[{time: 2, voltage: 11}]"])
    assert [(x.time, x.voltage) for x in s.perturbations.supply] == [(2.0, 11.0)]


def test_a_tagged_value_replaces_the_mechanism_and_a_dotted_key_edits_it(tmp_path):
    """Same tag as the file's: only the given fields plus the tag's defaults survive."""
    path = _write(
        tmp_path,
        "robot: {name: sled_light}\n"
        "controller:\n"
        "  tracking_error: {joints: [BC]}\n"
        "  adaptation: !DualIntegralLearner\n"
        "    {parameter_set: paper1, bias: 0.05, start_delay_steps: 150, phi_max: 0.6}\n",
    )
    same = load_scenario(path, ["controller.adaptation=!DualIntegralLearner {bias: 0.1}"])
    assert same.controller.adaptation == DualIntegralLearner(bias=0.1)
    # Also when the tagged value sits inside a larger mapping.
    nested = load_scenario(path, ["controller={adaptation: !DualIntegralLearner {}}"])
    assert nested.controller.adaptation == DualIntegralLearner()
    # A dotted key, or an untagged mapping, edits one field of the file's mechanism.
    edited = DualIntegralLearner(
        parameter_set="paper1", bias=0.1, start_delay_steps=150, phi_max=0.6
    )
    for item in ("controller.adaptation.bias=0.1", "controller.adaptation={bias: 0.1}"):
        assert load_scenario(path, [item]).controller.adaptation == edited, item
    # The same through apply_overrides (the study and learning layers' entry).
    s = apply_overrides(load_scenario(path), ["controller.adaptation=!DualIntegralLearner {}"])
    assert s.controller.adaptation == DualIntegralLearner()
    s = apply_overrides(load_scenario(path), ["controller.adaptation.phi_max=0.5"])
    assert s.controller.adaptation.start_delay_steps == 150
    assert s.controller.adaptation.phi_max == 0.5


def test_overrides_reach_into_list_items(scenario_file):
    s = load_scenario(
        scenario_file,
        ["perturbations.supply[1].voltage=14", "controller.tracking_error.joints[0]=CF0"],
    )
    assert [(x.time, x.voltage) for x in s.perturbations.supply] == [(1.0, 12.8), (3.0, 14.0)]
    assert s.controller.tracking_error.joints == ["CF0"]
    with pytest.raises(ScenarioError, match=r"'perturbations\.supply\[2\]' does not exist"):
        load_scenario(scenario_file, ["perturbations.supply[2].voltage=14"])
    with pytest.raises(ScenarioError, match=r"--set perturbations\.supply\[0\]\.voltage=3: "):
        load_scenario(scenario_file, ["perturbations.supply[0].voltage=3"])
    with pytest.raises(ScenarioError, match=r"'robot' is not a list"):
        load_scenario(scenario_file, ["robot[0]=1"])


def test_negative_bias_is_honoured():
    from morf_drake.build import build_scenario

    s = scenario_from_yaml(
        "controller: {phi0: 0.2, adaptation: !DualIntegralLearner {parameter_set: paper5, "
        "bias: -0.05}}"
    )
    built = build_scenario(s)
    adapter = built.adapter
    ctx = adapter.CreateDefaultContext()
    assert adapter.get_bias(ctx) == -0.05


def test_yaml_12_floats_are_numbers(tmp_path):
    p = _write(tmp_path, "robot: {time_step: 1e-3}\nlogging: {period: 2E-2}\n")
    s = load_scenario(p, ["controller.phi0=5e-1"])
    assert s.robot.time_step == 1e-3 and s.logging.period == 0.02 and s.controller.phi0 == 0.5
    assert isinstance(s.seed, int)


def test_bundled_names_are_accepted():
    s = load_scenario("quickstart")
    assert s.description and isinstance(s.controller.adaptation, DualIntegralLearner)
    assert load_scenario("quickstart.yaml") == s


def test_unknown_key_names_key_and_file(scenario_file):
    with pytest.raises(ScenarioError) as e:
        load_scenario(scenario_file, ["controller.adaptation.parameter_sett=paper1"])
    msg = str(e.value)
    assert "controller.adaptation.parameter_sett" in msg and str(scenario_file) in msg
    assert "!DualIntegralLearner" in msg


def test_unknown_key_in_file(tmp_path):
    p = _write(tmp_path, "robot: {name: morf, wings: 2}\n")
    with pytest.raises(ScenarioError, match=r"robot\.wings.*allowed keys"):
        load_scenario(p)


def test_mechanism_fields_live_in_their_variant(scenario_file):
    with pytest.raises(ScenarioError, match=r"controller\.adaptation\.phase_shift' of !Dual"):
        load_scenario(scenario_file, ["controller.adaptation.phase_shift=0.3"])


def test_old_flat_adaptation_says_what_to_write(tmp_path):
    p = _write(
        tmp_path,
        "controller:\n  adaptation:\n    mechanism: dl\n    parameter_set: paper1\n"
        "    bias: -1\n    error: amplitude\n    feedback_joints: [BC0]\n",
    )
    with pytest.raises(ScenarioError) as e:
        load_scenario(p)
    msg = str(e.value)
    assert "adaptation: !DualLearner {parameter_set: paper1}" in msg
    assert "tracking_error: {form: amplitude, joints: [BC0]}" in msg
    # The text it proposes loads.
    new = "controller:\n  adaptation: !DualLearner {parameter_set: paper1}\n"
    new += "  tracking_error: {form: amplitude, joints: [BC0]}\n"
    s = load_scenario(_write(tmp_path, new, "new.yaml"))
    assert s.controller.adaptation == DualLearner(parameter_set="paper1")


@pytest.mark.parametrize(
    "override, field",
    [
        ("controller.phi0=4", "controller.phi0"),
        ("duration=-1", "duration"),
        ("robot.name=quadcopter", "robot.name"),
        ("controller.tracking_error.filter=1.5", "controller.tracking_error.filter"),
        ("perturbations.supply=[{time: 1, voltage: -3}]", "perturbations.supply[0].voltage"),
        ("controller.adaptation.phi_min=1.7", "controller.adaptation.phi_min"),
        ("controller.adaptation.parameter_set=paper9", "controller.adaptation.parameter_set"),
        ("controller.adaptation.bias=5", "controller.adaptation.bias"),
        ("controller.tracking_error.form=squared", "controller.tracking_error.form"),
        ("controller.policy.encoding=diagonal", "controller.policy.encoding"),
        ("robot.terrain=moon", "robot.terrain"),
        ("logging.period=0.0001", "logging.period"),
        ("perturbations.sensor_noise_variance=2", "perturbations.sensor_noise_variance"),
        ("controller.phi0=0.01", "controller.phi0"),  # below the DIL's phi_min 0.03
    ],
)
def test_out_of_range_names_field_file_and_override(scenario_file, override, field):
    with pytest.raises(ScenarioError) as e:
        load_scenario(scenario_file, [override])
    msg = str(e.value)
    assert field in msg and str(scenario_file) in msg and f"--set {override}" in msg
    assert e.value.field == field


def test_afdc_phase_shift_names_the_dotted_field():
    with pytest.raises(ScenarioError, match=r"controller\.adaptation\.phase_shift must be in"):
        scenario_from_yaml("controller: {adaptation: !Afdc {phase_shift: 4}}")


def test_duration_option_is_named_not_set(scenario_file):
    with pytest.raises(ScenarioError, match=r"--duration -3.*duration must be in \(0"):
        load_scenario(scenario_file, duration=-3)


def test_wrong_type_names_field(scenario_file):
    with pytest.raises(ScenarioError, match="'duration' must be a number"):
        load_scenario(scenario_file, ["duration=abc"])


def test_empty_file_is_refused_and_an_empty_mapping_is_every_default(tmp_path):
    with pytest.raises(ScenarioError, match="empty"):
        load_scenario(_write(tmp_path, "# only a comment\n"))
    assert load_scenario(_write(tmp_path, "{}\n", "d.yaml")).robot == Scenario().robot


def test_duplicate_key_names_key_and_file(tmp_path):
    p = _write(tmp_path, "robot:\n  name: morf\n  name: sled_light\n")
    with pytest.raises(ScenarioError, match=r"t\.yaml: duplicate key 'robot\.name'"):
        load_scenario(p)


def test_time_step_no_larger_than_the_controller_period(scenario_file):
    for bad in ("5", "0.5", "0.02"):
        with pytest.raises(ScenarioError, match=r"robot\.time_step must be in \[1e-05, 0\.01666"):
            load_scenario(scenario_file, [f"robot.time_step={bad}"])
    assert load_scenario(scenario_file, ["robot.time_step=0.016"]).robot.time_step == 0.016


def test_supply_within_the_servo_range(scenario_file):
    with pytest.raises(ScenarioError, match=r"robot\.supply_voltage must be in \[10, 16\]"):
        load_scenario(scenario_file, ["robot.supply_voltage=3"])
    with pytest.raises(ScenarioError, match=r"supply\[0\]\.voltage must be in \[10, 16\]"):
        load_scenario(scenario_file, ["perturbations.supply=[{time: 1, voltage: 3}]"])
    # The sled legs' MX-106 stops at 14.8 V.
    with pytest.raises(ScenarioError, match=r"\[10, 14\.8\].*MX-106"):
        scenario_from_yaml("robot: {name: sled_light, supply_voltage: 15.5}")


def test_current_reduction_below_the_stall_current():
    limit = min(3.21, robot_facts("morf").stall_current(14.8))
    with pytest.raises(
        ScenarioError, match=r"current\[0\]\.reduction must be in \[0, 2\.69.*14\.8 V"
    ):
        scenario_from_yaml("perturbations: {current: [{time: 1, reduction: 10}]}")
    with pytest.raises(ScenarioError, match="reduction"):
        scenario_from_yaml(f"perturbations: {{current: [{{time: 1, reduction: {limit}}}]}}")
    s = scenario_from_yaml("perturbations: {current: [{time: 1, reduction: 1.5}]}")
    assert s.perturbations.current[0].reduction == 1.5
    with pytest.raises(ScenarioError, match="perturbations.current.*gummiarm"):
        scenario_from_yaml(
            "robot: {name: gummiarm}\ncontroller: {tracking_error: {joints: [elbow]}}\n"
            "perturbations: {current: [{time: 1, reduction: 0.5}]}"
        )


def test_alpha_must_keep_the_cpg_running():
    with pytest.raises(ScenarioError, match=r"controller\.alpha must be in \(1, 2\].*dies out"):
        scenario_from_yaml("controller: {alpha: 0.5}")
    with pytest.raises(ScenarioError, match=r"controller\.alpha"):
        scenario_from_yaml("controller: {alpha: 1.0}")


def test_events_in_time_order_without_ties():
    with pytest.raises(ScenarioError, match=r"supply\[1\]\.time is 2 s, the same as"):
        scenario_from_yaml(
            "perturbations: {supply: [{time: 2, voltage: 12}, {time: 2, voltage: 13}]}"
        )
    with pytest.raises(ScenarioError, match=r"current\[1\]\.time is 1 s, before.*time order"):
        scenario_from_yaml(
            "perturbations: {current: [{time: 3, reduction: 1}, {time: 1, reduction: 0}]}"
        )
    with pytest.raises(ScenarioError, match=r"blocks\[1\]\.start.*same body 'foot0'"):
        scenario_from_yaml(
            "perturbations: {blocks: [{body: foot0, start: 1, end: 3}, "
            "{body: foot0, start: 2, end: 4}]}"
        )


def test_events_after_the_end_are_warned():
    with pytest.warns(ScenarioWarning, match=r"supply\[0\]\.time = 12 s .*after the end"):
        scenario_from_yaml("duration: 5\nperturbations: {supply: [{time: 12, voltage: 12}]}")


def test_a_learner_starting_after_the_end_is_warned():
    text = "duration: 2\ncontroller: {adaptation: !DualIntegralLearner {start_delay_steps: 150}}"
    with pytest.warns(
        ScenarioWarning, match=r"start_delay_steps = 150 starts the learner at 2\.5 s"
    ):
        scenario_from_yaml(text)


def test_friction_zero_is_a_frictionless_morf_ground():
    from pydrake.geometry import Role

    from morf_drake.build import build_scenario

    s = scenario_from_yaml("robot: {friction: 0}")
    assert s.robot.friction == 0.0
    built = build_scenario(s)
    sg = built.robot.scene_graph
    inspector = sg.model_inspector()
    plant = built.robot.plant
    world = plant.GetBodyFrameIdOrThrow(plant.world_body().index())
    frictions = [
        inspector.GetProximityProperties(g).GetProperty("material", "coulomb_friction")
        for g in inspector.GetGeometries(world, Role.kProximity)
    ]
    assert frictions and all(f.static_friction() == 0.0 for f in frictions)


def test_warmup_needs_an_so2_mechanism_at_load_time():
    with pytest.raises(ScenarioError, match=r"controller\.warmup_steps.*!Afdc"):
        scenario_from_yaml("controller: {warmup_steps: 5, adaptation: !Afdc {}}")


def test_feedback_joints_are_the_robots():
    with pytest.raises(ScenarioError, match=r"tracking_error\.joints\[1\] must be one of \['BC'"):
        scenario_from_yaml(
            "robot: {name: sled_heavy}\ncontroller: {tracking_error: {joints: [BC, BC0]}}"
        )


def test_robot_option_the_robot_lacks_is_named_at_load_time():
    with pytest.raises(ScenarioError, match=r"robot\.friction is not an option of robot"):
        scenario_from_yaml("robot: {name: gummiarm, friction: 0.5}")


def test_missing_file_is_reported(tmp_path):
    with pytest.raises(ScenarioError, match="not found"):
        load_scenario(tmp_path / "absent.yaml")


def test_policy_path_relative_to_scenario(tmp_path):
    s = scenario_from_yaml("controller: {policy: {file: weights/p.json}}", base_dir=str(tmp_path))
    assert resolve_policy_path(s) == tmp_path / "weights" / "p.json"


def test_default_phi_is_reference():
    assert math.isclose(Scenario().controller.phi0, 0.015 * math.pi)


def test_learner_defaults_are_the_adapters():
    from morf_drake.systems.frequency_adapter import FrequencyAdapter

    sig = inspect.signature(FrequencyAdapter.__init__).parameters
    dil = DualIntegralLearner()
    assert dil.parameter_set == sig["parameters"].default
    assert (dil.phi_min, dil.phi_max) == (sig["phi_min"].default, sig["phi_max"].default)
    assert dil.start_delay_steps == sig["start_delay_steps"].default
    assert isinstance(Scenario().controller.adaptation, NoAdaptation)


def _readme_block(marker: str) -> str:
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    after = text.split(f"<!-- {marker} -->", 1)[1]
    return after.split("```yaml\n", 1)[1].split("```", 1)[0]


def _dotted_fields(schema, prefix=""):
    import dataclasses
    import typing

    out = set()
    hints = typing.get_type_hints(schema)
    for f in dataclasses.fields(schema):
        if f.name in ("base_dir", "source"):
            continue
        name = f"{prefix}{f.name}"
        out.add(name)
        if dataclasses.is_dataclass(hints[f.name]):
            out |= _dotted_fields(hints[f.name], name + ".")
    return out


def _dotted_keys(raw, prefix=""):
    out = set()
    for k, v in raw.items():
        if k == "_tag":
            continue
        out.add(f"{prefix}{k}")
        if isinstance(v, dict):
            out |= _dotted_keys(v, f"{prefix}{k}.")
    return out


def test_readme_defaults_block_is_the_schema_defaults():
    block = _readme_block("scenario-defaults")
    assert scenario_from_yaml(block) == Scenario()
    raw = yaml.load(block, Loader=TaggedLoader)
    assert _dotted_keys(raw) == _dotted_fields(Scenario)


def test_readme_mechanism_blocks_are_each_mechanisms_defaults():
    import dataclasses

    from morf_drake.scenario import ADAPTATIONS

    docs = _readme_block("scenario-mechanisms").split("\n---\n")
    seen = set()
    for doc in docs:
        indented = "".join(f"  {line}\n" for line in doc.splitlines())
        s = scenario_from_yaml(f"controller:\n{indented}")
        adapt = s.controller.adaptation
        assert adapt == type(adapt)(), doc
        raw = yaml.load(doc, Loader=TaggedLoader)["adaptation"]
        assert set(raw) - {"_tag"} == {f.name for f in dataclasses.fields(adapt)}
        seen.add(type(adapt))
    # DualLearner shares DualIntegralLearner's block; NoAdaptation is in the defaults.
    assert seen | {DualLearner, NoAdaptation} == set(ADAPTATIONS)


def test_every_bundled_description_reads():
    from morf_drake.paths import scenarios_dir
    from morf_drake.scenario import scenario_description

    for p in sorted(scenarios_dir().glob("*.yaml")):
        desc = scenario_description(p.stem)
        assert desc and desc == load_scenario(p).description.splitlines()[0], p.name


def test_unknown_block_body_is_refused_at_load_naming_the_file_and_field(tmp_path):
    p = _write(tmp_path, "perturbations: {blocks: [{body: foot9, start: 0.1, end: 0.2}]}\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)  # before any build
    assert info.value.field == "perturbations.blocks[0].body"
    text = str(info.value)
    assert text.startswith(str(p)) and "got 'foot9'" in text and "foot5" in text
    for robot, ok in (("sled_light", "foot"), ("gummiarm", "forearm")):
        joint = "BC" if robot.startswith("sled") else "elbow"
        good = (
            f"robot: {{name: {robot}}}\ncontroller: {{tracking_error: {{joints: [{joint}]}}}}\n"
            f"perturbations: {{blocks: [{{body: {ok}, start: 0.1, end: 0.2}}]}}\n"
        )
        load_scenario(_write(tmp_path, good))
        with pytest.raises(ScenarioError, match=r"must name a body of robot"):
            load_scenario(_write(tmp_path, good.replace(f"body: {ok}", "body: foot9")))


def test_afdc_and_hopf_phi_bounds_reach_the_oscillator():
    from morf_drake.build import build_scenario

    for tag in ("Afdc", "HopfAfo"):
        s = scenario_from_yaml(
            f"controller: {{phi0: 0.3, adaptation: !{tag} {{phi_min: 0.1, phi_max: 1.0}}}}"
        )
        cpg = build_scenario(s).cpg
        ctx = cpg.CreateDefaultContext()
        assert cpg.get_parameter(ctx, "phi_min") == 0.1, tag
        assert cpg.get_parameter(ctx, "phi_max") == 1.0, tag
        with pytest.raises(ScenarioError, match=r"controller\.phi0 must be in \[0\.1, 1\]"):
            scenario_from_yaml(
                f"controller: {{phi0: 1.2, adaptation: !{tag} {{phi_min: 0.1, phi_max: 1}}}}"
            )


def test_the_schema_imports_no_wiring():
    import subprocess
    import sys

    code = (
        "import sys, morf_drake.scenario\n"
        "print(sorted(m for m in sys.modules if m.startswith('morf_drake.')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = eval(out.stdout)
    wiring = ("build", "simulation", "runner", "run", "policy", "learning", "study", "cli")
    assert not [m for m in loaded if m.split(".")[1] in wiring]


def test_the_same_key_set_twice_takes_the_last_value(scenario_file):
    """``--set k=a --set k=b``: b, whichever way the key is written (the CLI keeps the order)."""
    from morf_drake.cli.main import make_parser

    args = make_parser().parse_args(
        ["run", str(scenario_file), "--out", "o", "--set", "controller.phi0=0.1"]
        + ["--set", "controller.phi0=0.3"]
    )
    assert args.set == ["controller.phi0=0.1", "controller.phi0=0.3"]
    assert load_scenario(scenario_file, args.set).controller.phi0 == 0.3
    assert load_scenario(scenario_file, args.set[::-1]).controller.phi0 == 0.1
    # A dotted key after a whole mapping edits it; a tagged value after a dotted key replaces it.
    s = load_scenario(
        scenario_file,
        ["controller.adaptation=!DualLearner {bias: 0.01}", "controller.adaptation.bias=0.02"],
    )
    assert s.controller.adaptation == DualLearner(bias=0.02)
    s = load_scenario(
        scenario_file,
        ["controller.adaptation.bias=0.02", "controller.adaptation=!DualLearner {bias: 0.01}"],
    )
    assert s.controller.adaptation == DualLearner(bias=0.01)
    # The same through apply_overrides (the study and learning layers' entry).
    twice = apply_overrides(load_scenario(scenario_file), args.set)
    assert twice.controller.phi0 == 0.3
    # The error names the last setting of the key.
    with pytest.raises(ScenarioError, match=r"--set controller\.alpha=0\.5"):
        load_scenario(scenario_file, ["controller.alpha=1.1", "controller.alpha=0.5"])
