# E14's motor patterns (Paper V Sect. 3.1): the base pattern Wb0, the steering
# module Wb1 and the step-climbing module Wb2, each learned by PIBB at the
# fixed 0.30 Hz with Paper V's rewards (eqs. 7-9) by the bundled tasks
# paper5_base, paper5_steering, paper5_step; 5 runs x 100 iterations each.
# The modules learn on top of the base of seed 1 (policy_final.json: the
# search's final mean), so the output folder must be results/e14_patterns
# (the module.base_policy paths below are relative to this file). Full run:
#   morf-drake learn studies/e14_patterns.yaml --out results/e14_patterns --workers 2
# The conditions run in order (base first); one chain alone (the policy E14 needs):
#   morf-drake learn studies/e14_patterns.yaml --out results/e14_patterns --workers 2 --seeds 1
# Report the runs there (learning curves mean +- SD, module trials) without learning:
#   python -m morf_drake.study.learning report studies/e14_patterns.yaml \
#     --out results/e14_patterns --workers 2
# Each module is judged over evaluate_trials trials of the base alone and of
# base + module (morf_drake.learning.module_eval: the steering module by the
# final |heading error| to the target 45 degrees right, the step module by
# whether all feet end on the 0.04 m plate), at the learning step (8 ms) and
# the learning frequency (0.30 Hz).
id: E14_patterns
description: >-
  Paper V's three motor patterns learned by PIBB at the fixed 0.30 Hz:
  base Wb0 (eq. 7), steering Wb1 on the IMU heading error (eq. 8), step
  climbing Wb2 on the binary optic distance sensor (eq. 9), the modules on
  the learned base of seed 1; 5 seeds x 100 iterations each.
seeds: [1, 2, 3, 4, 5]
conditions:
  - {name: base, task: paper5_base}
  - name: steering
    task: paper5_steering
    set: [module.base_policy=../results/e14_patterns/base/seed_1/policy_final.json]
  - name: step
    task: paper5_step
    set: [module.base_policy=../results/e14_patterns/base/seed_1/policy_final.json]
evaluate_policy_file: policy_final.json
evaluate_time_step: 0.008
evaluate_trials: 10
published: >-
  Paper V learns the three patterns at 0.30 Hz (phi = 0.01 pi) with
  exploration 0.02 and roll-outs of 6 / 10 / 14 s; 5 learning runs x 100
  iterations give the mean +- SD of the return (Paper V Fig. 2).
