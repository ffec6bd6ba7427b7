# %% [markdown]
# # 6. Learning a base gait with PIBB, saving and reloading the policy
#
# The bundled `base_walking` task (MORF, indirect encoding, the reference's
# no-prior initial weights, Paper IV's reward) run for a few PIBB iterations
# from Python. The best roll-out's weights go into a project policy file,
# which a scenario then loads (`controller.policy.file`) and walks with.
# Without QUICK: 11 iterations × 8 roll-outs of 6 s (about 75 s serially); a
# full run is `pibb.iterations=100` (101 iterations).

# %%
import os
from pathlib import Path

import matplotlib.pyplot as plt

from morf_drake.build import build_scenario
from morf_drake.learning import learn, load_task, read_learning_csv, read_policy, write_policy
from morf_drake.learning.figures import per_iteration
from morf_drake.scenario import load_scenario
from morf_drake.simulation import simulate

QUICK = os.environ.get("MORF_DRAKE_QUICK") == "1"
OUT = Path("results/examples/06_learn_base_gait")
OUT.mkdir(parents=True, exist_ok=True)
# QUICK: 2 iterations (the σ = 0 baseline and one exploring) × 4 roll-outs of 2 s.
SETTINGS = (
    ["pibb.iterations=1", "pibb.rollouts=4", "rollout.duration=2"]
    if QUICK
    else ["pibb.iterations=10"]
)

# %% Learn: one call; the run folder gets learning.csv, checkpoints, policy.json, figures.
# Serially in this process (the same table as any worker count). workers=2 or
# None (one process per core) spawns worker processes, which re-import this
# script: a script that asks for them keeps its top-level code under
# `if __name__ == "__main__":`.
task = load_task("base_walking", SETTINGS)
run_dir = OUT / "run"
outcome = learn(task, run_dir, workers=1, resume=(run_dir / "checkpoint.json").is_file())
print(
    f"{outcome.iterations_done} iterations, best reward {outcome.best_reward:+.3f} "
    f"(iteration {outcome.best_iteration}), {outcome.wall_time:.0f} s wall"
)

# %% Save the best policy as the project's own policy file, and reload it.
policy_file = write_policy(OUT / "base_gait_policy.json", read_policy(run_dir / "policy.json"))
policy = read_policy(policy_file)
print(
    f"{policy_file}: {policy.encoding}, weights {policy.base_weights.shape}, "
    f"reward {policy.metadata['reward_value']:+.3f}"
)

# %% Run the reloaded policy in a scenario (the body held for the first second).
scenario = load_scenario(
    "morf_reference_policy",
    [f"controller.policy.file={policy_file.resolve()}"],
    duration=3.0 if QUICK else 6.0,
)
table = simulate(build_scenario(scenario))
distance = table["body_x"][-1] - table["body_x"][0]
print(f"reloaded policy: {distance:+.3f} m in {scenario.duration:g} s")

# %% The learning curve and the reloaded run.
columns = read_learning_csv(run_dir / "learning.csv")
its, mean = per_iteration(columns, "reward")
_, best = per_iteration(columns, "reward", max)
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.6))
ax1.plot(its, mean, "o-", label="mean")
ax1.plot(its, best, "s--", label="best")
ax1.set(xlabel="PIBB iteration", ylabel="reward", title="learning curve")
ax1.legend()
ax2.plot(table["time"], table["body_x"] - table["body_x"][0])
ax2.set(xlabel="time (s)", ylabel="body x (m)", title=f"reloaded policy: {distance:+.3f} m")
fig.tight_layout()
fig.savefig(OUT / "learn_base_gait.png", dpi=120)
(OUT / "distance.txt").write_text(f"{distance:.6f}\n")
print(f"wrote {OUT / 'learn_base_gait.png'}")
