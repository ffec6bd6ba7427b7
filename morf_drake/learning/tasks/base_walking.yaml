description: >-
  MORF base walking (Paper IV eq. 6 reward), indirect encoding, from the
  reference implementation's no-prior initial weights (BC 0, CF a standing
  posture, FT -0.04); reference protocol: CPG warm-up, body held for 1 s,
  statistics after 1.3 s, 6 s roll-outs, 100 PIBB iterations of 8 roll-outs.
seed: 1
encoding: indirect
kernels: 20
sigma2: 0.04
rollout:
  robot: morf
  duration: 6.0
  hold_time: 1.0
  warmup_steps: 300
  phi: 0.0471238898038469
  # Plant step 1/120 s: the largest step dividing the controller period whose
  # learning roll-outs stay within 2 % of a 1 ms run in distance and reward
  # for the reference and the bundled learned policy
  # (`python benchmarks/time_step.py --rollouts`; 1/90 s: -2.2 % reward); the
  # robot's own contact settings apply. A --set "rollout.set=[...]" replaces
  # this list (so give the step again there, or the robot's default applies).
  set: ["robot.time_step=0.008333333333333333"]
pibb:
  iterations: 100
  rollouts: 8
  h: 10.0
  sigma: 0.02
  decay: 0.995
  first_boost: 2.0
reward:
  name: base_walking
initial:
  # Rows BC, CF, FT over the 20 kernels: the initial base weights of the
  # reference implementation (its module jobs start from this set).
  weights:
    - [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    - [0.5044372080402942, 0.11179573179088269, 0.22336131133168322, 0.5238323908959595,
       0.4897837537401469, 0.23336879209210276, 0.156900132397411, 0.2705401047539295,
       0.5045759819857375, 0.4904423579823461, 0.2409376907772342, 0.1710147855545038,
       0.2840915832472842, 0.5079500341720962, 0.4593346845127408, 0.21835216964225468,
       0.1690032511888188, 0.3258838945822318, 0.5074750373643965, 0.2620683981985637]
    - [-0.04, -0.04, -0.04, -0.04, -0.04, -0.04, -0.04, -0.04, -0.04, -0.04,
       -0.04, -0.04, -0.04, -0.04, -0.04, -0.04, -0.04, -0.04, -0.04, -0.04]
