description: >-
  Paper V's step-climbing module Wb2 (eq. 9 reward): the obstacle module fed
  by the binary optic distance sensor on the head, learned at the fixed
  0.30 Hz (phi = 0.01 pi) on top of a fixed base: a 0.04 m step (a plate)
  0.5 m ahead, module weights from 0, exploration 0.02, 14 s roll-outs, 100
  PIBB iterations; the body height measured above the step where the body
  is over it. The base is the bundled learned base gait (base_walking_s1,
  learned at 0.45 Hz) until a Wb0 learned at 0.30 Hz is given with
  --set module.base_policy=<paper5_base run>/policy_final.json.
seed: 1
encoding: indirect
kernels: 20
sigma2: 0.04
rollout:
  robot: morf
  duration: 14.0
  hold_time: 1.0
  phi: 0.031415926535897934
  set: [robot.time_step=0.008]
pibb:
  iterations: 100
  rollouts: 8
  h: 10.0
  sigma: 0.02
  decay: 0.995
  first_boost: 2.0
reward:
  name: paper5_step
module:
  name: obstacle
  base_policy: base_walking_s1
  environment: {preset: plate, height: 0.04}
  warmup: [301, 600]
  terrain_height: true
