description: "E6: MORF on the stand with DIL; the front-left foot is held from 20 s to 30 s"
duration: 45.0
seed: 1
robot:
  name: morf
  on_stand: true
controller:
  pattern: cpg
  phi0: 0.25
  tracking_error:
    form: amplitude
    joints: [BC0]
  adaptation: !DualIntegralLearner
    parameter_set: paper2_morf
    start_delay_steps: 150
    phi_max: 0.6  # the experiments' ceiling (5.7 Hz), below the adapter's pi/2
perturbations:
  blocks:
    - {body: foot0, start: 20.0, end: 30.0, stiffness: 2000.0}
