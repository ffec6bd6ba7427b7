# %% [markdown]
# # 1. The SO(2) CPG and its frequency, with φ changed online
#
# One `SO2Oscillator` in a Diagram. φ is a Context parameter, so the running
# simulation changes frequency when φ changes in its Context: no rebuild.
# The measured frequency of each segment is compared with f ≈ φ·60/2π Hz.

# %%
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from morf_drake.measures import measure_frequency
from morf_drake.systems import SO2Oscillator
from morf_drake.timing import phi_to_hz

QUICK = os.environ.get("MORF_DRAKE_QUICK") == "1"  # seconds instead of a minute
OUT = Path("results/examples/01_so2_frequency")
OUT.mkdir(parents=True, exist_ok=True)
SEGMENT = 3.0 if QUICK else 10.0  # s of simulated time per φ
PHIS = [0.1, 0.2, 0.4, 0.15]  # rad per 1/60 s step

# %% The Diagram: the oscillator and a logger at the controller rate.
builder = DiagramBuilder()
cpg = builder.AddSystem(SO2Oscillator(phi=PHIS[0]))
log = LogVectorOutput(cpg.GetOutputPort("cpg"), builder, 1 / 60)
simulator = Simulator(builder.Build())
context = simulator.get_mutable_context()

# %% Run, setting φ in the Context at the start of every segment.
for i, phi in enumerate(PHIS):
    cpg.set_phi(cpg.GetMyMutableContextFromRoot(context), phi)
    simulator.AdvanceTo((i + 1) * SEGMENT)
t, o = log.FindLog(context).sample_times(), log.FindLog(context).data()

# %% The frequency of each segment (after a quarter segment to settle).
rows = []
for i, phi in enumerate(PHIS):
    m = (t >= (i + 0.25) * SEGMENT) & (t < (i + 1) * SEGMENT)
    rows.append((phi, phi_to_hz(phi), measure_frequency(t[m], o[0, m], 0.0)))
    print(f"phi = {phi:.3f}: expected {rows[-1][1]:.3f} Hz, measured {rows[-1][2]:.3f} Hz")
np.savetxt(OUT / "frequency.csv", rows, delimiter=",", header="phi,expected_hz,measured_hz")

# %% Figure: the two outputs and the frequency per segment.
fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(8, 5), constrained_layout=True)
ax0.plot(t, o[0], lw=0.8, label="o0")
ax0.plot(t, o[1], lw=0.8, label="o1 (leads o0 by π/2)")
ax0.set(xlabel="time (s)", ylabel="CPG output", title="SO(2) CPG, φ changed online")
ax0.legend(loc="upper right")
starts = SEGMENT * np.arange(len(PHIS))
expected = [r[1] for r in rows]
ax1.step([*starts, len(PHIS) * SEGMENT], [*expected, expected[-1]], where="post", label="φ·60/2π")
ax1.plot(starts + SEGMENT / 2, [r[2] for r in rows], "o", label="measured")
ax1.set(xlabel="time (s)", ylabel="frequency (Hz)")
ax1.legend(loc="upper left")
fig.savefig(OUT / "so2_frequency.png", dpi=120)
print(f"wrote {OUT / 'so2_frequency.png'}")
