# E10 (Paper IV Figs. 2-3): sub-behaviour modules learned on top of a fixed
# base gait, each judged over trials beside the base alone (report:
# e10_modules.md). Full run:
#   morf-drake study studies/e10_modules.yaml --out results/e10 --workers 2
# Supply: 14.8 V (MORF's nominal, the roll-outs' and trials' default; Paper IV simulates no supply).
id: E10
description: >-
  MORF sub-behaviour modules learned by PIBB on top of a fixed base gait:
  the obstacle reflex (on the reference's base), body posture (tilt) and
  directional locomotion (on our learned base), each judged over 10 trials
  of the base alone and of base + the learned module.
seeds: [1]
conditions:
  # Our base already climbs the 0.04 m plate in most warm-ups on its own; the
  # reference's base stalls at the edge, so "the base alone fails" holds there.
  - {name: obstacle_module, task: obstacle_module_reference_base}
  - {name: tilt_module, task: tilt_module}
  - {name: direction_module, task: direction_module}
# The final mean of the search (policy_final.json), at the learning step (8 ms).
evaluate_policy_file: policy_final.json
evaluate_time_step: 0.008
evaluate_trials: 10
published: >-
  The base converges in about 20 iterations (16 min); then, with the base
  fixed, the obstacle reflex in about 10 iterations, body posture in about
  20, directional locomotion in about 20 (24 min); the reflex generalises to
  0.07 m. Acceptance (issue 9): with the learned obstacle module MORF
  crosses the 0.04 m plate in at least 8 of 10 trials where the base alone
  fails in most; the posture module lowers the mean roll on the platform by
  at least 50 %; the directional module's final heading error is under 15
  degrees.
published_rows:
  - quantity: "obstacle: trials with all feet on the plate, base + module"
    published: ">= 8 of 10 (acceptance); the reference module 5/10"
    value: 8
    metric: eval_module_all_on
    where: [condition=obstacle_module]
    digits: 2
  - quantity: "obstacle: trials with all feet on the plate, base alone"
    published: "fails in most (the reference base with no module: 0/10)"
    value: 0
    metric: eval_base_all_on
    where: [condition=obstacle_module]
    digits: 2
  - quantity: 'tilt: mean \|roll\| lowered by (%)'
    published: ">= 50 % (acceptance); the reference module 72.0 %"
    value: 50
    metric: eval_roll_reduction_percent
    where: [condition=tilt_module]
  - quantity: 'direction: final \|heading error\| (deg), base + module'
    published: "< 15 deg (acceptance); the reference module 0.4 deg"
    value: 15
    metric: eval_module_heading_mean
    where: [condition=direction_module]
# The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
scoreboard:
  id: E10
  title: "obstacle, posture and directional modules on a fixed base"
  verdict: reproduced in kind
  reason: "the posture and directional modules meet their acceptance within the published iterations; the obstacle reflex fails on the 0.07 m plate (studies/e10_modules.md)"
  published: "base ≈ 20 iterations; obstacle ≈ 10, posture ≈ 20, directional ≈ 20; the reflex generalises to 0.07 m; posture limit ≈ 0.08 m (Paper IV Figs. 2–3)"
  rows: ["obstacle: trials with all feet on the plate"]
  command: "morf-drake study studies/e10_modules.yaml --out results/e10 --workers 2"
