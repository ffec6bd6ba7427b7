description: "E6: MORF walking with DIL from phi0 = 0.35 (learner from 5 s); supply 15.5 -> 12.8 V from 60 s to 80 s; the front-left foot held from 120 s to 130 s"
duration: 150.0
seed: 1
robot:
  name: morf
  supply_voltage: 15.5
controller:
  pattern: cpg
  phi0: 0.35
  tracking_error:
    form: forward_model
    joints: [BC0]
  adaptation: !DualIntegralLearner
    parameter_set: paper2_morf
    bias: 0.03
    start_delay_steps: 300  # Paper II: the DIL starts after 5 s
    phi_max: 0.6  # the experiments' ceiling (5.7 Hz), below the adapter's pi/2
perturbations:
  supply:
    - {time: 60.0, voltage: 12.8}
    - {time: 80.0, voltage: 15.5}
  blocks:
    - {body: foot0, start: 120.0, end: 130.0, stiffness: 2000.0}
