description: >-
  E13: MORF advanced module for pipe climbing (walking along the top of a pipe 0.7 m in diameter, friction 1.0), Paper IV eq. 13 reward, learned on
  top of the bundled learned base gait (base_walking, seed 1) with the
  module's activation at 1; module weights from 0, exploration sigma 0.06 as
  published, 14 s roll-outs as published, CPG warm-up 301-600 steps drawn
  per iteration, 100 PIBB iterations of 8 roll-outs (Paper IV).
seed: 1
encoding: indirect
kernels: 20
sigma2: 0.04
rollout:
  robot: morf
  duration: 14.0
  hold_time: 1.0
  phi: 0.0471238898038469
  set: [robot.time_step=0.008]
pibb:
  iterations: 100
  rollouts: 8
  h: 10.0
  sigma: 0.06
  decay: 0.995
  first_boost: 2.0
reward:
  name: pipe
module:
  name: pipe
  base_policy: base_walking_s1
  warmup: [301, 600]
