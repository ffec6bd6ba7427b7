"""Study files: value specs, grids and zips, seeds, conditions, errors naming keys."""

import textwrap

import pytest

from morf_drake.study.spec import (
    StudyError,
    load_study,
    parse_values,
    study_from_raw,
    study_points,
    trial_seed,
)


def _study(text: str, tmp_path, name="s.yaml", overrides=None):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return load_study(p, overrides)


def test_value_specs():
    assert parse_values("0.1,0.2, 0.3", "k") == [0.1, 0.2, 0.3]
    assert parse_values("0.1:0.5:0.1", "k") == [0.1, 0.2, 0.3, 0.4, 0.5]
    assert parse_values("1:10:4", "k") == [1.0, 5.0, 9.0]
    assert parse_values("linspace(0, 1, 5)", "k") == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert parse_values("none,dl,dil", "k") == ["none", "dl", "dil"]
    assert parse_values([0.5, "afdc", True], "k") == [0.5, "afdc", True]
    with pytest.raises(StudyError, match="k: range '0:1:-1' is empty"):
        parse_values("0:1:-1", "k")
    with pytest.raises(StudyError, match="linspace needs n >= 1"):
        parse_values("linspace(0,1,0)", "k")


def test_grid_zip_conditions_and_seeds(tmp_path):
    s = _study(
        """
        base: {scenario: sled_light_none, duration: 0.5}
        seeds: 3
        seed: 11
        axes:
          - {key: controller.phi0, values: "linspace(0.1, 0.3, 3)"}
          - {key: robot.supply_voltage, values: [15.5, 12.8], zip: v}
          - {key: robot.friction, values: [0.5, 0.6], zip: v}
        conditions:
          - {name: NA, set: [controller.alpha=1.02]}
          - {name: DIL, scenario: sled_light_dil}
        """,
        tmp_path,
    )
    pts = study_points(s)
    assert len(pts) == 2 * 3 * 2 * 3
    combos = {p.values for p in pts}
    # Zipped axes vary together: 12.8 V always with friction 0.6.
    assert all(
        dict(v)["robot.friction"] == {15.5: 0.5, 12.8: 0.6}[dict(v)["robot.supply_voltage"]]
        for v in combos
    )
    # Seeds depend on the study seed and the trial only (paired across points).
    assert {p.seed for p in pts if p.seed_index == 1} == {trial_seed(11, 1)}
    assert len({trial_seed(11, k) for k in range(3)}) == 3
    assert trial_seed(12, 0) != trial_seed(11, 0)
    assert len({p.point_id for p in pts}) == len(pts)
    na = next(p for p in pts if p.condition == "NA")
    ov = na.overrides(s)
    assert ov[0] == "controller.alpha=1.02" and ov[-1] == f"seed={na.seed}"
    # The base is the bundled file with the inline keys, resolved by the scenario layer;
    # the DIL condition starts from its own file with the same inline keys.
    assert "duration: 0.5" in s.base_yaml and "name: sled_light" in s.base_yaml
    assert s.condition_yaml("NA") == s.base_yaml
    dil = s.condition_yaml("DIL")
    assert dil != s.base_yaml and "duration: 0.5" in dil


def test_set_overrides_the_study_file(tmp_path):
    text = """
        base: {scenario: sled_light_none}
        seeds: 4
        axes: [{key: controller.phi0, values: "0.1,0.2"}]
        """
    s = _study(text, tmp_path, overrides=["seeds=2", "base.duration=0.25"])
    assert s.seeds == 2 and "duration: 0.25" in s.base_yaml
    assert len(study_points(s)) == 4


@pytest.mark.parametrize(
    "text, message",
    [
        ("seeds: 2\nfoo: 1\n", "unknown key 'foo'; allowed keys here: base, description"),
        ("axes: [{key: a.b, valuez: [1]}]\n", "unknown key 'axes[0].valuez'"),
        ("record: {timeseries: 3}\n", "'record.timeseries' must be true or false"),
        ("seeds: 0\n", "'seeds' must be an integer >= 1"),
        ("seeds: 1.5\n", "'seeds' must be an integer"),
        ("axes: [{key: 'a..b', values: [1]}]\n", "'a..b' is not a dotted key"),
        (
            "axes: [{key: a, values: [1, 2], zip: z}, {key: b, values: [1], zip: z}]\n",
            "zipped axes 'z' must have equal lengths",
        ),
        ("report: {figures: [{kind: pie, y: x}]}\n", "'report.figures[0].kind' must be one of"),
        ("conditions: [{name: A}, {name: A}]\n", "names must be unique"),
        ("base: {scenario: no_such_scenario}\n", "scenario file not found: no_such_scenario"),
    ],
)
def test_errors_name_the_key_and_the_file(tmp_path, text, message):
    with pytest.raises(StudyError) as e:
        _study(text, tmp_path, name="bad_study.yaml")
    assert message in str(e.value)
    if "scenario file" not in message:
        assert "bad_study.yaml" in str(e.value)


def test_inline_base_without_file():
    s = study_from_raw({"base": {"duration": 0.2, "robot": {"on_stand": True}}}, "<inline>")
    assert "duration: 0.2" in s.base_yaml and "on_stand: true" in s.base_yaml
    assert [p.condition for p in study_points(s)] == ["base"]


def test_base_values_are_checked_by_the_scenario_layer(tmp_path):
    with pytest.raises(StudyError) as e:
        _study(
            "base: {scenario: sled_light_none, controller: {phi0: 7.0}}\n",
            tmp_path,
            name="bad_base.yaml",
        )
    assert "bad_base.yaml: base" in str(e.value) and "controller.phi0" in str(e.value)


@pytest.mark.filterwarnings("ignore::morf_drake.scenario.ScenarioWarning")
def test_an_axis_overrides_its_conditions_set_on_the_same_key(tmp_path):
    """A condition's ``set:`` comes first, the axis value after it: the axis wins."""
    from morf_drake.study.worker import make_scenario

    s = _study(
        """
        base: {scenario: sled_light_none, duration: 0.5}
        axes:
          - {key: controller.phi0, values: [0.31, 0.37]}
        conditions:
          - {name: low, set: [controller.phi0=0.05, controller.alpha=1.03]}
        """,
        tmp_path,
    )
    got = {}
    for p in study_points(s):
        sc = make_scenario(s.condition_yaml(p.condition), p.overrides(s))
        got[dict(p.values)["controller.phi0"]] = (sc.controller.phi0, sc.controller.alpha)
    # The condition's other key still applies; its phi0 does not.
    assert got == {0.31: (0.31, 1.03), 0.37: (0.37, 1.03)}
