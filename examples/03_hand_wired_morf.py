# %% [markdown]
# # 3. A hand-wired Diagram: MORF + SO(2) + DIL, a supply drop, no scenario file
#
# The quickstart's controller built from the systems: the SO(2) CPG drives
# MORF through its gait map; BC0's command, delayed by the forward model,
# is compared with the measured BC0; the low-passed error feeds the dual
# integral learner, whose φ drives the CPG. The supply drops 15.5 → 12.8 V
# from 10 s to 20 s. Same settings as `morf-drake quickstart`, same φ.

# %%
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from morf_drake.robots import MorfOptions, add_morf
from morf_drake.robots.gaits import cpg_gait
from morf_drake.robots.perturbations import piecewise_constant_source
from morf_drake.runner import Runner
from morf_drake.systems import ForwardModel, FrequencyAdapter, SO2Oscillator, TrackingError

QUICK = os.environ.get("MORF_DRAKE_QUICK") == "1"
OUT = Path("results/examples/03_hand_wired_morf")
OUT.mkdir(parents=True, exist_ok=True)
DURATION = 12.0 if QUICK else 30.0  # s

# %% Robot, CPG and gait: o = (o0, o1) → 18 joint targets, clipped to the joint limits.
builder = DiagramBuilder()
morf = add_morf(builder, MorfOptions(nominal_voltage=15.5))
cpg = builder.AddSystem(SO2Oscillator(phi=0.45, phi_input=True))
targets = cpg_gait(morf).add_to(builder, cpg.GetOutputPort("cpg"), morf)
builder.Connect(targets, morf.joint_targets)

# %% Feedback from BC0: forward model (2-step delay) → tracking error → DIL → φ.
bc0 = np.eye(18)[[morf.joint_names.index("BC0")]]
command, measured = builder.AddSystem(MatrixGain(bc0)), builder.AddSystem(MatrixGain(bc0))
builder.Connect(targets, command.get_input_port())
builder.Connect(morf.joint_positions, measured.get_input_port())
forward_model = builder.AddSystem(ForwardModel(gain=1.0, delay_steps=2))
error = builder.AddSystem(TrackingError(1))
dil = dict(kind="dil", phi0=0.45, phi_max=0.6, bias=0.03, start_delay_steps=150)  # quickstart's
adapter = builder.AddSystem(FrequencyAdapter("paper2_morf", **dil))
builder.Connect(command.get_output_port(), forward_model.GetInputPort("command"))
builder.Connect(forward_model.GetOutputPort("expected"), error.GetInputPort("expected"))
builder.Connect(measured.get_output_port(), error.GetInputPort("actual"))
builder.Connect(error.GetOutputPort("error"), adapter.GetInputPort("tracking_error"))
builder.Connect(adapter.GetOutputPort("phi"), cpg.GetInputPort("phi"))

# %% The supply drop, and logs of φ, the error and the body's pose.
supply = builder.AddSystem(piecewise_constant_source([0.0, 10.0, 20.0], [15.5, 12.8, 15.5]))
builder.Connect(supply.get_output_port(), morf.supply_voltage)
logs = {
    "phi": LogVectorOutput(adapter.GetOutputPort("phi"), builder, 1 / 60),
    "error": LogVectorOutput(error.GetOutputPort("error"), builder, 1 / 60),
    "pose": LogVectorOutput(morf.body_pose, builder, 1 / 60),
}
runner = Runner(builder.Build(), logs, initialize=morf.set_initial_state)  # start posture
run = runner.run(DURATION)
table = np.column_stack([run["t"], run["phi"][0]])
np.savetxt(OUT / "phi.csv", table, delimiter=",", header="time,phi", comments="")
print(f"final phi {run['phi'][0, -1]:.4f} rad/step, walked {run['pose'][4, -1]:.2f} m")

# %% Figure: φ, the filtered error and the forward position.
panels = {"φ (rad/step)": run["phi"][0], "ε filtered (rad)": run["error"][0]}
panels["body x (m)"] = run["pose"][4]  # pose: (qw, qx, qy, qz, x, y, z)
fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 6), constrained_layout=True)
for ax, (label, y) in zip(axes, panels.items(), strict=True):
    ax.plot(run["t"], y)
    ax.axvspan(10, min(20, DURATION), color="0.9")  # the 12.8 V supply
    ax.set(ylabel=label)
axes[0].set(title="Hand-wired MORF + SO(2) + DIL through a supply drop")
axes[-1].set(xlabel="time (s)")
fig.savefig(OUT / "hand_wired_morf.png", dpi=120)
print(f"wrote {OUT / 'hand_wired_morf.png'}")
