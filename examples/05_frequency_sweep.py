# %% [markdown]
# # 5. A frequency–tracking-error sweep from Python, through the study engine
#
# The study is plain data (what a study file holds): MORF on its stand with
# no adaptation, φ swept over a grid. `run_study` runs the points (serially,
# in worker processes, or on Dask), reusing one Diagram per worker and
# resetting its Context per point, and writes `results.csv`; pandas reads it.
# Past the knee the servos cannot follow: the sensor amplitude falls and the
# forward-model tracking error rises (SPEC 4, E2).

# %%
import os
import shutil
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from morf_drake.study.engine import run_study
from morf_drake.study.spec import study_from_raw
from morf_drake.timing import phi_to_hz

QUICK = os.environ.get("MORF_DRAKE_QUICK") == "1"
OUT = Path("results/examples/05_frequency_sweep")
shutil.rmtree(OUT, ignore_errors=True)  # a fresh study each time
POINTS, DURATION = (4, 2.0) if QUICK else (15, 12.0)

# %% The study: base scenario (a bundled name), one axis, what to record.
study = study_from_raw(
    {
        "description": "phi sweep, MORF on the stand, no adaptation",
        "base": {
            "scenario": "morf_stand_dil_high_phi",
            "duration": DURATION,
            "set": ["controller.adaptation=!NoAdaptation {}"],
        },
        "axes": [{"key": "controller.phi0", "values": f"linspace(0.05, 0.6, {POINTS})"}],
        "seeds": 1,
        "record": {
            "metrics": ["mean_tracking_error"],
            "derived": ["sensor_amplitude", "target_amplitude", "forward_model_error"],
        },
    },
    "example 5",
)
# Serially in this process. workers=None runs one process per core; those
# processes start by importing the calling script (spawn), so a script that
# asks for them keeps its top-level code under `if __name__ == "__main__":`.
outcome = run_study(study, OUT, workers=1, report=False, progress=False)
print(f"{outcome.ok} of {outcome.total} points ok in {outcome.wall_time:.1f} s")

# %% The table, as a DataFrame.
table = pd.read_csv(OUT / "results.csv").sort_values("controller.phi0")
table["frequency_hz"] = phi_to_hz(table["controller.phi0"])
columns = ["controller.phi0", "frequency_hz", "sensor_amplitude", "forward_model_error"]
print(table[columns].to_string(index=False))

# %% Figure: amplitudes and tracking error against the CPG frequency.
fig, (ax0, ax1) = plt.subplots(2, 1, sharex=True, figsize=(7, 5), constrained_layout=True)
ax0.plot(table["frequency_hz"], table["target_amplitude"], "o-", label="target BC0")
ax0.plot(table["frequency_hz"], table["sensor_amplitude"], "o-", label="measured BC0")
ax0.set(ylabel="amplitude (rad)", title="MORF on the stand: frequency sweep (NA)")
ax0.legend()
ax1.plot(table["frequency_hz"], table["forward_model_error"], "o-")
ax1.set(xlabel="CPG frequency (Hz)", ylabel="forward-model error (rad)")
fig.savefig(OUT / "frequency_sweep.png", dpi=120)
print(f"wrote {OUT / 'frequency_sweep.png'}")
