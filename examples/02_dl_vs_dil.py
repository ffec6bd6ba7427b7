# %% [markdown]
# # 2. Dual learner vs dual integral learner on a setpoint (E1)
#
# Each learner runs in `SetpointDemo` (learner + the feedback e = f − x),
# fed a square-wave setpoint from a piecewise-constant source. The DL keeps
# a steady-state error; the DIL's integral term removes it (SPEC 2.4, E1).

# %%
import os
from pathlib import Path

import matplotlib.pyplot as plt
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from morf_drake.robots.perturbations import piecewise_constant_source
from morf_drake.runner import Runner
from morf_drake.systems import SetpointDemo

QUICK = os.environ.get("MORF_DRAKE_QUICK") == "1"
OUT = Path("results/examples/02_dl_vs_dil")
OUT.mkdir(parents=True, exist_ok=True)
PLATEAU = 5.0 if QUICK else 20.0  # s per setpoint level
LEVELS = [0.0, 1.0, -1.0, 1.0]


# %% One Diagram per learner: setpoint source → SetpointDemo → logs.
def setpoint_run(kind: str, parameters: str = "paper1") -> dict:
    builder = DiagramBuilder()
    times = [i * PLATEAU for i in range(len(LEVELS))]
    source = builder.AddSystem(piecewise_constant_source(times, LEVELS))
    demo = builder.AddSystem(SetpointDemo(kind, parameters))
    builder.Connect(source.get_output_port(), demo.GetInputPort("setpoint"))
    logs = {
        name: LogVectorOutput(demo.GetOutputPort(name), builder, 1 / 60) for name in ("x", "error")
    }
    logs["setpoint"] = LogVectorOutput(source.get_output_port(), builder, 1 / 60)
    return Runner(builder.Build(), logs).run(PLATEAU * len(LEVELS))


runs = {kind: setpoint_run(kind) for kind in ("dl", "dil")}
end = 2 * int(PLATEAU * 60) - 1  # sample index: end of the first +1 plateau
for kind, r in runs.items():
    print(f"{kind}: error at the end of the first +1 plateau {r['error'][0, end]:+.4f}")

# %% Figure: output x and error e of both learners.
fig, (ax0, ax1) = plt.subplots(2, 1, sharex=True, figsize=(8, 5), constrained_layout=True)
t = runs["dl"]["t"]
ax0.plot(t, runs["dl"]["setpoint"][0], "k:", label="setpoint f")
for kind, r in runs.items():
    ax0.plot(t, r["x"][0], label=f"{kind.upper()} output x")
    ax1.plot(t, r["error"][0], label=f"{kind.upper()} error e")
ax0.set(ylabel="x", title="E1: DL vs DIL on a square-wave setpoint (Paper I set)")
ax1.set(xlabel="time (s)", ylabel="e = f − x")
ax0.legend()
ax1.legend()
fig.savefig(OUT / "dl_vs_dil.png", dpi=120)
print(f"wrote {OUT / 'dl_vs_dil.png'}")
