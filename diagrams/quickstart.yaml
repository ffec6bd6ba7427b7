description: MORF walks with DIL frequency adaptation through a supply drop 15.5 -> 12.8 V (the main job)
duration: 30.0
seed: 1
robot:
  name: morf
  supply_voltage: 15.5
controller:
  pattern: cpg
  # Started above the frequency the servos can follow; the DIL (Paper II set,
  # bias 0.03 rad on the delayed forward-model error) brings it down, lowers it
  # further while the supply is low and raises it again after.
  phi0: 0.45
  tracking_error:
    form: forward_model
    joints: [BC0]
  adaptation: !DualIntegralLearner
    parameter_set: paper2_morf
    bias: 0.03
    start_delay_steps: 150
    phi_max: 0.6  # the experiments' ceiling (5.7 Hz), below the adapter's pi/2
perturbations:
  supply:
    - {time: 10.0, voltage: 12.8}
    - {time: 20.0, voltage: 15.5}
