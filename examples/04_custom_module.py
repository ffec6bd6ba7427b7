# %% [markdown]
# # 4. A custom sub-behaviour module in the CPG-RBF motor layer, switched off online
#
# A new sensor, written here as a small LeafSystem, reads MORF's forward
# speed and reports how far below a wanted speed the robot walks (0 … 1,
# the same for every leg). A motor-layer module named `speed` adds a copy of
# the base BC pattern scaled by that value (longer strides when slow). Its
# `enable_speed` input switches it off halfway through the run: from then
# on the joint targets are the base pattern's exactly.

# %%
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from morf_drake.policy.designed_gait import designed_base_weights
from morf_drake.robots import add_morf
from morf_drake.robots.perturbations import piecewise_constant_source
from morf_drake.runner import Runner
from morf_drake.systems import SO2Oscillator, add_cpg_rbf
from morf_drake.systems.signal import lpf_step

QUICK = os.environ.get("MORF_DRAKE_QUICK") == "1"
OUT = Path("results/examples/04_custom_module")
OUT.mkdir(parents=True, exist_ok=True)
DURATION = 4.0 if QUICK else 20.0  # s; the module is switched off at DURATION / 2


# %% The new sensor.
class SpeedDeficitSensing(LeafSystem):
    """S = clip((v_wanted − v̄) / v_wanted, 0, 1) for every leg; v̄ the low-passed speed.

    Ports:
        body_velocity (input, 6): (ωx, ωy, ωz, vx, vy, vz) in world (rad/s, m/s).
        sensor (output, 6): S per leg, read from state.

    State: discrete (7): v̄ (m/s, low-pass a = 0.95 of vx at 60 Hz) and S (6).
    """

    def __init__(self, wanted_speed: float = 0.3, a: float = 0.95):
        super().__init__()
        self.wanted, self.a = wanted_speed, a
        self.DeclareVectorInputPort("body_velocity", 6)
        self.DeclareDiscreteState(7)
        self.DeclarePeriodicDiscreteUpdateEvent(1 / 60, 0.0, self.Update)
        self.DeclareVectorOutputPort("sensor", 6, self.CalcSensor, {self.xd_ticket()})

    def Update(self, context, discrete_state):
        vx = self.get_input_port().Eval(context)[3]
        v = lpf_step(context.get_discrete_state_vector()[0], vx, self.a)
        deficit = np.clip((self.wanted - v) / self.wanted, 0.0, 1.0)
        discrete_state.set_value(np.r_[v, np.full(6, deficit)])

    def CalcSensor(self, context, output):
        output.SetFromVector(context.get_discrete_state_vector().value()[1:])


# %% MORF, CPG, RBF premotor layer and motor layer with the module.
builder = DiagramBuilder()
morf = add_morf(builder)
cpg = builder.AddSystem(SO2Oscillator(phi=0.2))
base = designed_base_weights()  # (3, H): BC, CF, FT rows of the CPG tripod gait
speed_weights = np.zeros_like(base)
speed_weights[0] = 0.8 * base[0]  # S = 1 makes the BC swing 80 % larger
rbf, motor = add_cpg_rbf(
    builder,
    cpg.GetOutputPort("cpg"),
    base,
    modules=["speed"],
    module_weights={"speed": speed_weights},
)
builder.Connect(motor.GetOutputPort("joint_targets"), morf.joint_targets)
sensor = builder.AddSystem(SpeedDeficitSensing())
builder.Connect(morf.body_velocity, sensor.get_input_port())
builder.Connect(sensor.GetOutputPort("sensor"), motor.GetInputPort("speed"))
switch = builder.AddSystem(piecewise_constant_source([0.0, DURATION / 2], [1.0, 0.0]))
builder.Connect(switch.get_output_port(), motor.GetInputPort("enable_speed"))

# %% Run and plot.
logs = {
    "sensor": LogVectorOutput(sensor.GetOutputPort("sensor"), builder, 1 / 60),
    "targets": LogVectorOutput(motor.GetOutputPort("joint_targets"), builder, 1 / 60),
    "velocity": LogVectorOutput(morf.body_velocity, builder, 1 / 60),
}
run = Runner(builder.Build(), logs, initialize=morf.set_initial_state).run(DURATION)
t, on = run["t"], run["t"] < DURATION / 2
for label, m in (("on", on), ("off", ~on)):
    bc = run["targets"][0, m]
    speed = run["velocity"][3, m].mean()
    print(f"module {label}: BC0 swing ±{(bc.max() - bc.min()) / 2:.3f} rad, speed {speed:.3f} m/s")
fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 6), constrained_layout=True)
axes[0].plot(t, run["sensor"][0])
axes[0].set(ylabel="speed deficit S", title="A custom 'speed' module, switched off at the line")
axes[1].plot(t, run["targets"][0])
axes[1].set(ylabel="BC0 target (rad)")
axes[2].plot(t, run["velocity"][3])
axes[2].set(ylabel="forward speed (m/s)", xlabel="time (s)")
for ax in axes:
    ax.axvline(DURATION / 2, color="k", ls=":")
fig.savefig(OUT / "custom_module.png", dpi=120)
print(f"wrote {OUT / 'custom_module.png'}")
