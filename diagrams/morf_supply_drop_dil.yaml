description: "E5: MORF walking with DIL through a supply drop 15.5 -> 12.8 V from 10 s to 30 s"
duration: 45.0
seed: 1
robot:
  name: morf
  supply_voltage: 15.5
controller:
  pattern: cpg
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
    - {time: 30.0, voltage: 15.5}
