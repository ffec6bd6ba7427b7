# E10 (Paper IV supplement S2, Fig. S1): the body posture (tilt) module
# learned on the 0.04 m platform (on our base, as in e10_modules.yaml), 5
# seeds, each run's final mean judged over 10 trials with the right legs on
# platforms of 0.04-0.10 m (published limit about 0.08 m, where the tilt
# begins to rise rapidly). Full run:
#   morf-drake learn studies/e10_posture_limit.yaml --out results/e10_posture --workers 2
id: E10-posture
description: >-
  MORF body posture module learned on the 0.04 m platform, 5 seeds, judged
  with the right legs on platforms of 0.04 to 0.10 m.
seeds: [1, 2, 3, 4, 5]
conditions:
  - {name: tilt_module, task: tilt_module}
evaluate_policy_file: policy_final.json
evaluate_time_step: 0.008
evaluate_trials: 10
evaluate_heights: [0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10]
published: >-
  Learned with a height difference of 0.04 m, the posture module keeps the
  tilt low over other height differences; at about 0.08 m the tilt begins
  to increase rapidly and MORF struggles to walk straight: the controller's
  limit (Paper IV supplement Fig. S1).
