description: >-
  MORF body posture (tilt) module (Paper IV eq. 8 reward) learned on top of
  the bundled learned base gait (base_walking, seed 1): the right legs on a
  0.04 m platform, the IMU roll, module weights from 0, sigma 0.1, 6 s
  roll-outs, CPG warm-up 301-600 steps drawn per iteration.
seed: 1
encoding: indirect
kernels: 20
sigma2: 0.04
rollout:
  robot: morf
  duration: 6.0
  hold_time: 1.0
  phi: 0.0471238898038469
  # Plant step 1/120 s, as base_walking (benchmarks/time_step.py --rollouts).
  set: [robot.time_step=0.008333333333333333]
pibb:
  iterations: 30
  rollouts: 8
  h: 10.0
  sigma: 0.1
  decay: 0.995
  first_boost: 2.0
reward:
  name: tilt
module:
  name: tilt
  base_policy: base_walking_s1
  environment: {preset: platform, height: 0.04}
  warmup: [301, 600]
