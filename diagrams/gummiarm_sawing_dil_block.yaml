description: "E7: GummiArm sawing on shoulder and elbow with DIL; the forearm is blocked from 20 s to 30 s"
duration: 45.0
seed: 1
robot:
  name: gummiarm
controller:
  pattern: cpg
  phi0: 0.0314
  tracking_error:
    form: amplitude
    # The compliant arm sags: the forward model expects 93 % of the commanded
    # amplitude (measured at 0.3 Hz), so the error is ~0 when it follows.
    forward_model_gain: 0.93
    joints: [shoulder_pitch]
  adaptation: !DualIntegralLearner
    parameter_set: paper2_gummiarm
    start_delay_steps: 150
    phi_max: 0.6  # the experiments' ceiling (5.7 Hz), below the adapter's pi/2
perturbations:
  blocks:
    - {body: forearm, start: 20.0, end: 30.0, stiffness: 2000.0}
