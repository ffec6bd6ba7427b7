"""Worker failure paths, derived quantities and the progress line."""

import gzip
import io

import numpy as np

from morf_drake.scenario import dump_scenario
from morf_drake.study import worker
from morf_drake.study.engine import Progress
from morf_drake.study.spec import resolve_scenario_file


def _task(overrides, **kw):
    base = dump_scenario(worker.load_point_scenario(resolve_scenario_file("sled_light_none"), []))
    return {"base": base, "overrides": overrides, "label": "p", **kw}


def test_a_diverging_run_is_a_failed_row(monkeypatch):
    real = worker.simulate_point

    def blow_up(scenario, reuse=True):
        table, built = real(scenario, reuse)
        table["body_z"] = table["body_z"].copy()
        table["body_z"][5:] = np.nan
        return table, built

    monkeypatch.setattr(worker, "simulate_point", blow_up)
    res = worker.run_task(_task(["duration=0.2"]))
    assert res["row"]["status"] == "failed"
    msg = res["row"]["error"]
    assert msg.startswith("diverged: logged signal 'body_z' is not finite from t =")
    assert res["row"]["wall_time"] > 0


def test_metrics_derived_quantities_units_and_timeseries():
    res = worker.run_task(_task(["duration=1.0", "controller.phi0=0.3"], timeseries=True))
    row, units = res["row"], res["units"]
    assert row["status"] == "ok"
    assert units["sensor_amplitude"] == "rad" and units["cpg_frequency"] == "Hz"
    assert abs(row["phi_mean"] - 0.3) < 1e-12 and row["phi_ripple"] == 0.0
    # φ = 0.3 rad/step at 60 Hz: 60 · 0.3 / 2π ≈ 2.86 Hz.
    assert abs(row["cpg_frequency"] - 60 * 0.3 / (2 * np.pi)) < 0.1
    assert row["target_amplitude"] > row["sensor_amplitude"] > 0
    assert row["amplitude_error"] == row["target_amplitude"] - row["sensor_amplitude"]
    text = gzip.decompress(res["timeseries"]).decode()
    data = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1)
    header = text.splitlines()[0].split(",")
    assert header[0] == "time" and data.shape[1] == len(header) and data.shape[0] > 50
    # Only the metrics asked for.
    res = worker.run_task(_task(["duration=0.2"], metrics=["final_phi"], derived=["phi_mean"]))
    assert set(res["row"]) == {"status", "error", "wall_time", "final_phi", "phi_mean"}


def test_progress_line_shows_done_failed_running_and_eta(capsys):
    bar = Progress(4, enabled=True)
    bar.start(None)
    bar.start(None)
    bar.finish(failed=False)
    bar.finish(failed=True)
    bar.close()
    err = capsys.readouterr().err
    last = err.strip().split("\r")[-1]
    assert "2/4 done, 1 failed, 0 running, ETA" in last
    assert "?" not in last
    quiet = Progress(4, enabled=False)
    quiet.start(None)
    quiet.finish(False)
    assert capsys.readouterr().err == ""
