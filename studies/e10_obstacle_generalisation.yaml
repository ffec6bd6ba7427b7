# E10 (Paper IV supplement S2): the obstacle reflex learned on the 0.04 m
# plate (on the reference's base, as in e10_modules.yaml), 5 seeds, each
# run's final mean judged over 10 trials on the 0.04 m and the 0.07 m plate
# (published: it generalises to 0.07 m). Full run:
#   morf-drake learn studies/e10_obstacle_generalisation.yaml --out results/e10_obstacle --workers 2
id: E10-obstacle
description: >-
  MORF obstacle reflex learned on the 0.04 m plate (the reference's base),
  5 seeds, judged on the 0.04 m and the 0.07 m plate.
seeds: [1, 2, 3, 4, 5]
conditions:
  - {name: obstacle_module, task: obstacle_module_reference_base}
evaluate_policy_file: policy_final.json
evaluate_time_step: 0.008
evaluate_trials: 10
evaluate_heights: [0.04, 0.07]
published: >-
  The obstacle reflex learned on 0.04 m obstacles generalises to obstacles
  of at most 0.07 m (a 75 % increase; Paper IV supplement S2).
