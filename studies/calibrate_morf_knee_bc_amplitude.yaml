# The calibration candidate that was not chosen: MORF's walking-gait BC
# amplitude against Paper II's stand knee. Supply: 15.5 V.
#
#   morf-drake study studies/calibrate_morf_knee_bc_amplitude.yaml --out results/calibrate_morf_knee_bc_amplitude --workers 2
#
# (85 points of 12 s.) The BC swing A is the other robot number the thesis
# never gives (0.30 rad is our own choice). This sweep shows it cannot put the
# stand knee (phi*(0.008)) at the published 0.27 inside the reference
# controller's +-22 deg BC target limit (0.384 rad): the knee falls ever more
# slowly as A grows, because at the bias 0.008 most of the amplitude error
# comes from the servo's position-loop bandwidth, not from its speed limit.
# The servos' top speed is calibrated instead: studies/calibrate_morf_knee.yaml.
# Short variant (CI, a few seconds):
#   morf-drake study studies/calibrate_morf_knee_bc_amplitude.yaml --out OUT \
#     --set "axes[0].values=0.30,0.38" --set "axes[1].values=0.2,0.3,0.4" --set base.duration=3
description: >-
  Calibration of MORF's walking-gait BC amplitude (robot.bc_amplitude) to
  Paper II's stand knee: MORF on the stand at 15.5 V, no adaptation, a sweep
  of phi for each BC amplitude, and the amplitude at which phi*(0.008) (the phi
  where the amplitude error rises above the bias 0.008) is 0.27.
  Supply: 15.5 V.
base:
  scenario: morf_stand_dil_high_phi
  duration: 12.0
  set:
    - "controller.adaptation=!NoAdaptation {}"
    - robot.supply_voltage=15.5
    - robot.servo_speed_scale=1.0   # the datasheet servo speed
axes:
  - {key: robot.bc_amplitude, values: [0.30, 0.34, 0.36, 0.37, 0.38]}
  - {key: controller.phi0, values: "0.20:0.36:0.01"}
seeds: 1
seed: 2
record:
  metrics: [mean_tracking_error]
  derived: []
  window: 0.0   # the last half of each run
  timeseries: false
report:
  title: "The BC amplitude against the stand knee 0.27 at 15.5 V (Paper II Fig. 9): the candidate not chosen"
  figures:
    - {kind: curve, x: controller.phi0, y: amplitude_error, group: robot.bc_amplitude}
    - {kind: curve, x: controller.phi0, y: sensor_amplitude, group: robot.bc_amplitude}
  tables:
    - {kind: knee, x: controller.phi0, by: robot.bc_amplitude, biases: [0.008]}
  published:
    - quantity: "BC amplitude A (rad) at which the stand knee phi*(0.008) at 15.5 V is the published 0.27"
      published: "knee 0.27 (Paper II Fig. 9; A not published; at most 0.384 rad inside the BC target limit)"
      value: 0.27
      metric: amplitude_error
      stat: fit
      fit: robot.bc_amplitude
      x: controller.phi0
      bias: 0.008
      digits: 4
    - quantity: "stand knee phi*(0.008) at 15.5 V (rad/step)"
      published: "0.27"
      value: 0.27
      metric: amplitude_error
      stat: set_point
      x: controller.phi0
      bias: 0.008
      group_by: [robot.bc_amplitude]
      digits: 4
  notes: |
    **Why the BC amplitude is not the calibrated parameter.** Without
    adaptation the stand knee at the bias 0.008 (the φ where the amplitude
    error of BC0 first rises above it) falls as the gait's BC swing A grows,
    but ever more slowly (the per-A rows above): a larger swing asks for more
    speed, while at this small bias most of the error comes from the servo's
    position-loop bandwidth, whose relative error does not depend on A. If
    the fit row finds no value, no swing up to 0.38 rad, at the reference
    controller's ±22° BC target limit (0.384 rad; beyond it the gait's
    targets are clipped), brings the knee to 0.27. The servos' top speed at
    15.5 V is fitted instead (`studies/calibrate_morf_knee.yaml`); A stays
    0.30 rad. This study runs on the datasheet servo speed.
