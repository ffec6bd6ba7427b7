description: "E3: MORF on the stand, DIL (Paper II set) started from a high phi0 = 0.45"
duration: 60.0
seed: 1
robot:
  name: morf
  on_stand: true
controller:
  pattern: cpg
  phi0: 0.45
  tracking_error:
    form: amplitude
    joints: [BC0]
  adaptation: !DualIntegralLearner
    parameter_set: paper2_morf
    start_delay_steps: 150
    phi_max: 0.6  # the experiments' ceiling (5.7 Hz), below the adapter's pi/2
