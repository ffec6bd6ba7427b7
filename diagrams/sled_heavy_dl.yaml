description: "E4: heavy sled leg with DL; Paper I power reduction (current -1.5 A) from 60 s to 120 s"
duration: 180.0
seed: 1
robot:
  name: sled_heavy
controller:
  pattern: cpg
  phi0: 0.45
  tracking_error:
    form: amplitude
    joints: [BC]
  adaptation: !DualLearner
    parameter_set: paper1
    start_delay_steps: 150
    phi_max: 0.6  # the experiments' ceiling (5.7 Hz), below the adapter's pi/2
perturbations:
  current:
    - {time: 60.0, reduction: 1.5}
    - {time: 120.0, reduction: 0.0}
