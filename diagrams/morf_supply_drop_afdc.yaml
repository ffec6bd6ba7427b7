description: "E5: MORF walking with AFDC (phase shift 0.2 pi) through a supply drop 15.5 -> 12.8 V from 10 s to 30 s"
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
  adaptation: !Afdc
    phase_shift: 0.6283185307179586  # 0.2 pi
    phi_min: 0.03  # the experiments' phi range (the first version's, shared with DIL)
    phi_max: 0.6
perturbations:
  supply:
    - {time: 10.0, voltage: 12.8}
    - {time: 30.0, voltage: 15.5}
