description: >-
  MORF obstacle reflex module (Paper IV eq. 7 reward) learned on top of the
  reference implementation's learned base gait (RL_job_base.json, needs the
  reference folder), which stalls at the 0.04 m plate: the plate 0.5 m ahead,
  the binary head distance sensor, module weights from 0, sigma 0.02, 14 s
  roll-outs, CPG warm-up 301-600 steps drawn per iteration; body height
  measured above the terrain under the body.
seed: 1
encoding: indirect
kernels: 20
sigma2: 0.04
rollout:
  robot: morf
  duration: 14.0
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
  name: obstacle
module:
  name: obstacle
  base_policy: reference:cpg_rbfn_framework/RL_job_base.json
  environment: {preset: plate, height: 0.04}
  warmup: [301, 600]
  # The body height in the reward's instability (std) and height error is
  # measured above the plate where the body is over it: with heights above
  # the floor, the 0.04 m climb itself costs more instability than the
  # distance it gains earns, and PIBB learns to stall at the edge.
  terrain_height: true
