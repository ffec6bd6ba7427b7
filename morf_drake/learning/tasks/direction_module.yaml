description: >-
  MORF directional module (Paper IV eq. 9 reward) learned on top of the
  bundled learned base gait (base_walking, seed 1): a target 45 degrees to the
  right at 1.5 m appearing at 2 s, the heading error, module weights from 0,
  sigma 0.02, 10 s roll-outs, CPG warm-up 301-600 steps drawn per iteration.
seed: 1
encoding: indirect
kernels: 20
sigma2: 0.04
rollout:
  robot: morf
  duration: 10.0
  hold_time: 1.0
  phi: 0.0471238898038469
  # Plant step 1/120 s, as base_walking (benchmarks/time_step.py --rollouts).
  set: [robot.time_step=0.008333333333333333]
pibb:
  iterations: 30
  rollouts: 8
  h: 10.0
  sigma: 0.02
  decay: 0.995
  first_boost: 2.0
reward:
  name: direction
module:
  name: direction
  base_policy: base_walking_s1
  environment: {preset: target_right}
  warmup: [301, 600]
