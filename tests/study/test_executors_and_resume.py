"""A small study under every executor gives one table; interrupted studies resume."""

import csv
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from morf_drake import executors
from morf_drake.study.engine import run_study
from morf_drake.study.spec import load_study, study_points
from morf_drake.study.store import ResultStore

#: 4 φ × 2 conditions = 8 points, 2 seeds each; sensor noise makes the seeds matter.
STUDY = """
description: "small study for executor tests"
base:
  duration: 0.4
  perturbations: {sensor_noise_variance: 0.01, current: []}
axes:
  - {key: controller.phi0, values: "linspace(0.1, 0.4, 4)"}
seeds: 2
seed: 5
conditions:
  - {name: NA, scenario: sled_light_none}
  - name: DIL
    scenario: sled_light_dil
    set: [controller.adaptation.bias=0.02, controller.adaptation.start_delay_steps=0]
record: {timeseries: true}
"""


def _rows(path):
    """results.csv rows without the wall time."""
    with open(path / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r.pop("wall_time")
    return rows


@pytest.fixture(scope="module")
def study_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("study") / "small.yaml"
    p.write_text(textwrap.dedent(STUDY))
    return p


@pytest.fixture(scope="module")
def serial(study_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    outcome = run_study(load_study(study_file), out, workers=1, report=False)
    return out, outcome


def test_serial_run_is_complete(serial):
    out, outcome = serial
    rows = _rows(out)
    assert outcome.total == 16 and outcome.ok == 16 and outcome.ran == 16
    assert [int(r["index"]) for r in rows] == list(range(16))
    assert {r["status"] for r in rows} == {"ok"}
    # Seeds matter (the noise reaches the DIL's φ), conditions matter (DIL moves φ).
    dil0 = [r for r in rows if r["condition"] == "DIL" and r["controller.phi0"] == "0.1"]
    assert dil0[0]["final_phi"] != dil0[1]["final_phi"]
    dil = [r for r in rows if r["condition"] == "DIL"]
    assert any(float(r["final_phi"]) != float(r["controller.phi0"]) for r in dil)
    series = sorted((out / "timeseries").glob("*.csv.gz"))
    assert {p.stem.removesuffix(".csv") for p in series} == {r["point_id"] for r in rows}
    try:
        import pandas as pd
    except ImportError:
        return
    ts = pd.read_csv(series[0])
    assert ts.columns[0] == "time" and "phi" in ts.columns and len(ts) > 10


def test_two_local_workers_give_the_identical_table(serial, study_file, tmp_path):
    out, _ = serial
    outcome = run_study(load_study(study_file), tmp_path, workers=2, report=False)
    assert outcome.ok == 16
    assert _rows(tmp_path) == _rows(out)
    ts = sorted((out / "timeseries").glob("*.csv.gz"))[3]
    assert (tmp_path / "timeseries" / ts.name).read_bytes() == ts.read_bytes()


@pytest.mark.skipif(
    not executors.dask_available(),
    reason='Dask is not installed (pip install "morf-drake[dask]")',
)
def test_dask_local_cluster_gives_the_identical_table(serial, study_file, tmp_path):
    out, _ = serial
    outcome = run_study(load_study(study_file), tmp_path, dask_local=2, report=False)
    assert outcome.ok == 16
    assert _rows(tmp_path) == _rows(out)


def test_interrupted_study_resumes_only_the_missing_points(serial, study_file, tmp_path):
    out, _ = serial
    study = load_study(study_file)
    first = run_study(study, tmp_path, workers=1, limit=6, report=False)
    assert first.ran == 6 and first.ok == 6
    assert len(_rows(tmp_path)) == 6
    # A row cut short by a killed process is dropped and reruns.
    with open(tmp_path / "results.csv", "a") as f:
        f.write("6,deadbeef0000,NA,0.2")
    second = run_study(study, tmp_path, workers=1, resume=True, report=False)
    assert second.ran == 16 - 6
    assert _rows(tmp_path) == _rows(out)
    # Re-running into the same folder runs nothing.
    third = run_study(study, tmp_path, workers=1, report=False)
    assert third.ran == 0 and third.ok == 16


def test_a_different_study_is_refused_in_the_same_folder(serial, study_file):
    out, _ = serial
    before = _rows(out)
    other = load_study(study_file, ["base.duration=0.5"])
    with pytest.raises(ValueError, match="different study .*differs at 'base.duration'"):
        run_study(other, out, workers=1, report=False)
    fewer = load_study(study_file, ["axes[0].values=0.1,0.2"])
    with pytest.raises(ValueError, match="drops points results.csv holds"):
        run_study(fewer, out, workers=1, report=False)
    assert _rows(out) == before


def test_a_study_differing_only_in_its_report_reuses_the_results(study_file, tmp_path):
    study = load_study(study_file, ["axes[0].values=0.1,0.2", "seeds=1"])
    first = run_study(study, tmp_path, workers=1, report=True)
    assert first.ran == 4
    rows = _rows(tmp_path)
    retitled = load_study(
        study_file,
        ["axes[0].values=0.1,0.2", "seeds=1", "report.title=Another title", "report.notes=New"],
    )
    again = run_study(retitled, tmp_path, workers=1, report=True)
    assert again.ran == 0 and again.ok == 4
    assert _rows(tmp_path) == rows
    report = (tmp_path / "report.md").read_text()
    assert report.startswith("# Another title") and "New" in report
    assert "Another title" in (tmp_path / "study.yaml").read_text()


def test_ctrl_c_leaves_a_consistent_table_and_resume_completes_it(
    serial, study_file, tmp_path, capsys
):
    out, _ = serial
    cmd = [
        sys.executable,
        "-m",
        "morf_drake.cli",
        "study",
        str(study_file),
        "--out",
        str(tmp_path),
        "--workers",
        "1",
        "--no-progress",
    ]
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # SIGINT as a terminal has it (a shell's background job inherits it ignored).
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 60
    results = tmp_path / "results.csv"
    while time.monotonic() < deadline:
        if results.is_file() and len(results.read_text().splitlines()) >= 4:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "--resume" in err
    rows = _rows(tmp_path)
    assert 3 <= len(rows) < 16
    assert all(r["status"] == "ok" for r in rows)
    store = ResultStore(tmp_path, ["controller.phi0"])
    assert len(store.done_ids()) == len(rows)
    done = len(rows)
    # The resume needs no process of its own: the command line in this process.
    from morf_drake.cli import main

    capsys.readouterr()
    assert main(cmd[3:] + ["--resume"]) == 0
    assert f"{16 - done} run now" in capsys.readouterr().out
    assert _rows(tmp_path) == _rows(out)
    assert len(study_points(load_study(study_file))) == 16


def test_default_workers_is_the_core_count():
    assert executors.default_workers() == len(os.sched_getaffinity(0))


@pytest.mark.skipif(
    not executors.dask_available(),
    reason='Dask is not installed (pip install "morf-drake[dask]")',
)
def test_scheduler_option_joins_a_running_cluster(serial, study_file, tmp_path):
    import json

    from distributed import Client, LocalCluster

    from morf_drake.cli import main

    out, _ = serial
    with LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    ) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        argv = ["study", str(study_file), "--out", str(tmp_path), "--no-progress"]
        rc = main([*argv, "--scheduler", address])
        with Client(address) as client:
            # The cluster's own workers ran the points (and kept their Diagrams).
            stats = client.run(lambda: __import__("morf_drake.study.worker").study.worker.stats)
        # The cluster outlives the study that joined it.
        assert cluster.status.name == "running"
    assert rc == 0
    assert _rows(tmp_path) == _rows(out)
    prov = json.loads((tmp_path / "provenance.json").read_text())
    assert prov["runs"][-1]["executor"] == "dask"
    assert prov["runs"][-1]["workers"] == address
    assert sum(s["builds"] + s["reuses"] for s in stats.values()) == 16
