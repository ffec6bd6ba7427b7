"""Paths and names: where relative paths resolve, how bundled files are named, what lists them."""

import argparse
import json
import shutil

import pytest

from morf_drake import bench
from morf_drake.cli import main
from morf_drake.paths import policies_dir, scenarios_dir, studies_dir, tasks_dir
from morf_drake.scenario import ScenarioError, load_scenario, resolve_policy_path


def test_a_relative_policy_path_on_the_command_line_is_from_the_working_directory(
    tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    # A bundled scenario: its folder inside the package is not where the user's file is.
    sc = load_scenario(
        "morf_reference_policy",
        [
            "controller.policy.file=mine.json",
            "perturbations.policy_swaps=[{time: 1.0, file: other.json}]",
        ],
    )
    assert resolve_policy_path(sc) == tmp_path / "mine.json"
    swap = sc.perturbations.policy_swaps[0].file
    assert resolve_policy_path(sc, swap) == tmp_path / "other.json"


def test_a_relative_policy_path_in_a_scenario_file_is_from_the_files_folder(tmp_path, monkeypatch):
    folder = tmp_path / "project"
    folder.mkdir()
    text = (scenarios_dir() / "morf_reference_policy.yaml").read_text()
    text = text.replace("reference:cpg_rbfn_framework/RL_job_base.json", "weights/base.json")
    (folder / "walk.yaml").write_text(text)
    monkeypatch.chdir(tmp_path)
    sc = load_scenario(folder / "walk.yaml")
    assert resolve_policy_path(sc) == folder / "weights" / "base.json"


def test_messages_name_a_bundled_file_by_its_name(tmp_path):
    with pytest.raises(ScenarioError) as e:
        load_scenario("quickstart", ["controller.phi0=9"])
    msg = str(e.value)
    assert msg.startswith("quickstart (bundled): --set controller.phi0=9:"), msg
    assert str(scenarios_dir()) not in msg and "site-packages" not in msg


def test_list_shows_scenarios_studies_and_learning_tasks(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for folder in (scenarios_dir(), studies_dir(), tasks_dir()):
        for p in folder.glob("*.yaml"):
            if p.stem.startswith("_"):  # not a scenario, study or task (the scoreboard's registry)
                assert f"  {p.stem} " not in out, p.stem
                continue
            assert f"  {p.stem} " in out, p.stem
    assert "studies (morf-drake study NAME" in out and "learning tasks (" in out


@pytest.mark.parametrize(
    ("command", "names"),
    [
        (["run", "nope", "--out", "{out}"], ["quickstart", "sled_light_none"]),
        (["study", "nope", "--out", "{out}"], ["e2_frequency_sweep", "e5_supply_drop"]),
        (["learn", "nope", "--out", "{out}"], ["base_walking", "tilt_module"]),
    ],
)
def test_not_found_lists_the_names(tmp_path, capsys, command, names):
    out = tmp_path / "out"
    assert main([c.replace("{out}", str(out)) for c in command]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    for name in names:
        assert name in err, err
    assert not out.exists()


def test_bench_finds_the_checkout_after_a_plain_install(tmp_path, monkeypatch, capsys):
    """After ``pip install .`` the package lives in site-packages, without benchmarks/."""
    checkout = bench.benchmarks_dir().parent
    installed = tmp_path / "site-packages" / "morf_drake" / "bench.py"
    monkeypatch.setattr(bench, "__file__", str(installed))
    monkeypatch.chdir(checkout / "docs")
    assert bench.benchmarks_dir() == checkout / "benchmarks"
    assert "plant_floor" in bench.available()
    monkeypatch.chdir(tmp_path)
    args = argparse.Namespace(names=["plant_floor"], duration=None, reps=None, out=str(tmp_path))
    assert bench.run_bench(args) == 2
    assert "run `morf-drake bench` inside the checkout" in capsys.readouterr().err


def test_policy_show_reads_what_policy_export_writes(tmp_path, capsys):
    policy = policies_dir() / "base_walking_s1.json"  # an indirect 3 × 20 policy
    shutil.copy(policy, tmp_path / "p.json")
    exported = tmp_path / "reference.json"
    assert (
        main(
            [
                "policy",
                "export",
                str(tmp_path / "p.json"),
                "--format",
                "reference",
                "--out",
                str(exported),
            ]
        )
        == 0
    )
    assert main(["policy", "show", str(tmp_path / "p.json")]) == 0
    capsys.readouterr()
    assert main(["policy", "show", str(exported)]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert shown["format"].startswith("reference")
    assert shown["encoding"] == "indirect" and shown["shape"] == [3, 20]
