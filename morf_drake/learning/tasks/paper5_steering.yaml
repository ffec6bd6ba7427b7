description: >-
  Paper V's steering module Wb1 (eq. 8 reward): the directional module fed
  by the IMU heading error, learned at the fixed 0.30 Hz (phi = 0.01 pi) on
  top of a fixed base: a target 45 degrees to the right at 1.5 m appearing at
  2 s, module weights from 0, exploration 0.02, 10 s roll-outs, 100 PIBB
  iterations. The base is the bundled learned base gait (base_walking_s1,
  learned at 0.45 Hz) until a Wb0 learned at 0.30 Hz is given with
  --set module.base_policy=<paper5_base run>/policy_final.json.
seed: 1
encoding: indirect
kernels: 20
sigma2: 0.04
rollout:
  robot: morf
  duration: 10.0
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
  name: paper5_steering
module:
  name: direction
  base_policy: base_walking_s1
  environment: {preset: target_right}
  warmup: [301, 600]
