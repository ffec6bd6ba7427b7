# %% [markdown]
# # 7. Watching a run live in Meshcat and saving the replay
#
# A bundled scenario built with a Meshcat server attached: open the URL it
# prints while the run goes (at real time, unless MORF_DRAKE_QUICK=1), then
# replay the recording from Meshcat's animation controls, or open the saved
# `replay.html` in any browser (self-contained, works offline).

# %%
import os
import sys
from pathlib import Path

from pydrake.geometry import MeshcatParams

from morf_drake.build import build_scenario
from morf_drake.runner import Runner
from morf_drake.scenario import load_scenario
from morf_drake.viz.meshcat import start_meshcat

QUICK = os.environ.get("MORF_DRAKE_QUICK") == "1"
OUT = Path("results/examples/07_meshcat_replay")
OUT.mkdir(parents=True, exist_ok=True)

# %% A Meshcat server on a free localhost port, and the scenario built with it.
meshcat = start_meshcat(MeshcatParams(host="localhost", port=0))
print(f"Meshcat: {meshcat.web_url()}")
scenario = load_scenario("morf_open_loop", duration=2.0 if QUICK else 15.0)
built = build_scenario(scenario, meshcat=meshcat)

# %% Run at real time (the replay's camera follows the body), then save the replay.
runner = Runner(built)
runner.simulator.set_target_realtime_rate(0.0 if QUICK else 1.0)
table = runner.run()
print(f"walked {table['body_x'][-1] - table['body_x'][0]:.2f} m in {scenario.duration:g} s")
replay = OUT / "replay.html"
replay.write_text(meshcat.StaticHtml(), encoding="utf-8")
print(f"wrote {replay}")

# %% Keep the server up for the live viewer when run by hand.
if not QUICK and sys.stdin.isatty():
    input("Press Enter to stop the Meshcat server. ")
