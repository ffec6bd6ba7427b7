"""Bundled scenario and study names work wherever a file name does, from any folder."""

import pytest

from morf_drake.paths import scenarios_dir, studies_dir
from morf_drake.scenario import load_scenario, scenario_description
from morf_drake.study.spec import StudyError, load_study, resolve_scenario_file


def test_bundled_names_load_outside_the_checkout(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert load_scenario("quickstart").robot.name == "morf"
    assert load_scenario("quickstart.yaml").duration == 30.0
    assert scenario_description("morf_open_loop")
    assert resolve_scenario_file("quickstart") == scenarios_dir() / "quickstart.yaml"
    # studies/ also holds learning-study files (morf-drake learn); these two are sweeps.
    names = ["e2_frequency_sweep", "e3_dil_convergence"]
    assert all((studies_dir() / f"{n}.yaml").is_file() for n in names)
    for name in names:
        assert load_study(name) == load_study(f"{name}.yaml")
        assert load_study(name).base_yaml
    with pytest.raises(StudyError, match="nor a bundled study"):
        load_study("no_such_study")
