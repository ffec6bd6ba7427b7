# E13 (Paper IV Fig. 5 and supplement S2): the five advanced behaviours, each
# learned by PIBB on top of the fixed base gait with the module's activation
# at 1, each run then judged over 10 trials of the base alone and of base +
# the learned module by the behaviour's own success measure (report:
# e13_advanced.md). Full run (5 behaviours x 5 seeds x 100 iterations):
#   morf-drake study studies/e13_advanced.yaml --out results/e13 --workers 2
# Generalisation sweeps of the learned modules: studies/e13_generalisation.py.
id: E13
description: >-
  MORF advanced behaviour modules learned by PIBB on the bundled learned
  base gait (base_walking, seed 1): pipe climbing, wall climbing, high, low
  and narrow locomotion, each in its environment (pipe 0.7 m, walls 0.41 m
  apart over a gap, bars 0.08 m high, ceiling 0.146 m, passage 0.40 m),
  five runs each, each run judged over 10 trials of the base alone and of
  base + the learned module.
seeds: [1, 2, 3, 4, 5]
conditions:
  - {name: pipe_module, task: pipe_module}
  - {name: wall_module, task: wall_module}
  - {name: high_module, task: high_module}
  - {name: low_module, task: low_module}
  - {name: narrow_module, task: narrow_module}
# The final mean of the search (policy_final.json), at the learning step (8 ms).
evaluate_policy_file: policy_final.json
evaluate_time_step: 0.008
evaluate_trials: 10
# Trials of 30 s, longer than the roll-outs: at the base's ~0.08 m/s a 6 s
# roll-out ends before the body can pass the bars, the ceiling or the
# passage, and the wall's gap cleared is bounded by the trial, not a fall.
evaluate_duration: 30.0
# Each behaviour has its own reward: each is timed to 90 % of its own rise.
reach_own_fraction: 0.9
published: >-
  Each advanced module's reward converges within 28 minutes of simulated
  time on average (mean and SD over five learning sessions of 100
  iterations). Pipe: learned on 0.7 m, generalises to diameters above 0.6 m
  and to 5 % less friction. Wall: clears a 1.2 m gap on average with the
  walls 0.41 m apart, generalises up to 0.435 m; 20 % less friction on both
  walls 0.82 m, on one wall 0.5 m. High: clears obstacles 0.08 m high (the
  base 0.035 m). Low: passes under 0.146 m. Narrow: passes 0.40 m, 17.5 %
  narrower than the base.
published_rows:
  - quantity: "wall: gap cleared (m), base + module"
    published: "1.2 m on average"
    value: 1.2
    metric: eval_module_measure_mean
    where: [condition=wall_module]
  - quantity: "high: 0.08 m bars passed (of 3), base + module"
    published: "clears 0.08 m (the base 0.035 m)"
    value: 3
    metric: eval_module_measure_mean
    where: [condition=high_module]
  - quantity: "high: 0.08 m bars passed (of 3), base alone"
    published: "the base clears 0.035 m only"
    value: 0
    metric: eval_base_measure_mean
    where: [condition=high_module]
  - quantity: "low: passes under the 0.146 m ceiling (fraction of trials), base + module"
    published: "passes 0.146 m"
    value: 1
    metric: eval_module_measure_mean
    where: [condition=low_module]
  - quantity: "narrow: passes the 0.40 m passage (fraction of trials), base + module"
    published: "passes 0.40 m"
    value: 1
    metric: eval_module_measure_mean
    where: [condition=narrow_module]
  - quantity: "pipe: distance along the pipe without falling off (m), base + module"
    published: "walks along the 0.7 m pipe (no distance given)"
    value: .nan
    metric: eval_module_measure_mean
    where: [condition=pipe_module]
# The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
scoreboard:
  id: E13
  title: "advanced modules: pipe, wall climbing, high and low obstacles, narrow gap"
  verdict: not reproduced
  reason: "5 behaviours x 5 runs x 100 iterations, each run judged over 10 trials of 30 s: the pipe module is learned in 4 of 5 runs (4.4-5.0 m along the pipe, the base alone 0); wall, high, low and narrow are not: with Paper IV's rewards and 6 s roll-outs on our base, standing still or narrowing is cheaper than the behaviour (wall 0 m gap, high 0.2 of 3 bars, low 2 of 5 runs pass where the base alone already passes, narrow 0); the sub-reward tables show what each reward paid for (studies/e13_advanced.md)"
  published: "each learned in about 28 min simulated time on average; pipe, wall (1.2 m gap), 0.08 m obstacles, 0.146 m ceiling, 0.40 m passage (Paper IV Fig. 5)"
  command: "morf-drake study studies/e13_advanced.yaml --out results/e13 --workers 2"
