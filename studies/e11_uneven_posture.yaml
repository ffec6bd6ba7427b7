# E11 (Paper III supplement): the body posture (tilt) module with the right
# legs on a platform of 0.035-0.075 m, learned on the flat 0.04 m platform
# (as E10) and on E11's random platforms, both judged on E11's terrain
# (report: e11_uneven_posture.md). Full run:
#   morf-drake study studies/e11_uneven_posture.yaml --out results/e11 --workers 2
# Supply: 14.8 V (MORF's nominal, the roll-outs' and trials' default; the paper simulates no supply).
id: E11
description: >-
  MORF body posture module on uneven terrain: learned on the 0.04 m platform
  and on random platform heights, each judged over 10 trials (trial k's
  platform height drawn from seed k in [0.035, 0.075] m) of the base alone
  and of base + the learned module; the base-alone trials are shared.
  31 iterations (the baseline and 30 PIBB updates), 3 seeds per condition.
seeds: [1, 2, 3]
conditions:
  - {name: tilt_module, task: tilt_module}
  - {name: tilt_module_uneven, task: tilt_module_uneven}
evaluate_policy_file: policy_final.json
evaluate_time_step: 0.008
evaluate_trials: 10
evaluate_random_heights: true
published: >-
  A body posture policy with half the body on a platform of 0.035-0.075 m:
  mean roll 0.01 rad (0.57 deg), an 86.6 % decrease. Acceptance (issue 9):
  the posture module lowers the mean roll on the platform by at least 50 %.
published_rows:
  # The paper gives the residual (0.01 rad) and the decrease (86.6 %), so its
  # base alone rolled 0.57 / (1 - 0.866) = 4.25 deg on its terrain.
  - quantity: 'mean \|roll\| (deg), base alone'
    published: "4.25 deg (implied: 0.57 deg / (1 - 0.866))"
    value: 4.25
    metric: eval_base_roll_mean
    group_by: [condition]
  - quantity: 'mean \|roll\| (deg), base + module'
    published: "0.01 rad (0.57 deg)"
    value: 0.57
    metric: eval_module_roll_mean
    group_by: [condition]
  - quantity: 'mean \|roll\| lowered by (%)'
    published: "86.6 % (acceptance: >= 50 %)"
    value: 86.6
    metric: eval_roll_reduction_percent
    group_by: [condition]
# The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
scoreboard:
  id: E11
  title: "body posture on uneven terrain"
  verdict: reproduced in kind
  reason: "one run of 31 iterations, 10/10 trials: the module cuts our base's roll 6.94° -> 1.45° (79.1 %, published 86.6 %); our base rolls more than the paper's implied 4.25°; 2 of 3 seeds not run yet (studies/e11_uneven_posture.md)"
  published: "mean roll 0.01 rad, an 86.6 % decrease (Paper III, supplementary)"
  command: "morf-drake study studies/e11_uneven_posture.yaml --out results/e11 --workers 2"
