# Calibration (not a reproduction): MORF's walking-gait BC amplitude fitted to
# Paper II's stand knee. Supply: 15.5 V (Paper II's full supply).
#
#   morf-drake study studies/calibrate_morf_knee.yaml --out results/calibrate_morf_knee
#
# (85 points of 12 s; re-run it whenever the plant -- contact solver, step --
# or MORF's body changes: the fit holds for the plant it was run on.)
# Short variant (CI, a few seconds):
#   morf-drake study studies/calibrate_morf_knee.yaml --out OUT \
#     --set "axes[0].values=0.30,0.38" --set "axes[1].values=0.2,0.3,0.4" --set base.duration=3
#
# The one parameter: robot.bc_amplitude, the BC swing A of the tripod gait.
# Why this one (morf_drake.robots.gaits.MORF_BC_AMPLITUDE): without
# adaptation, the stand knee (where the amplitude error first rises above the
# bias 0.008) sits where the peak speed the gait asks of the BC servo,
# A * phi * 60 rad/s, meets the joint's top speed. The top speed comes from
# the XM430-W350 datasheet (its torque-speed line, 46 / 57 rpm at 12 / 14.8 V,
# scaled to 15.5 V by the DC-motor law); the thesis says the physical servos
# ran in position mode with the built-in PID (no profile-velocity limit is
# stated). A is the number the physical experiment set and never published
# (0.30 rad was our own choice), so A is fitted and the servo stays the
# datasheet's (robot.servo_speed_scale stays 1). The fitted A must stay inside
# the reference's +-22 deg BC target limit (0.384 rad).
#
# The grid: A from 0.30 (the uncalibrated value) to 0.38, phi from 0.20 to
# 0.36 in steps of 0.01 around the published 0.27, MORF on the stand at 15.5 V
# without adaptation (NA, phi = phi0), 12 s runs averaged over the last 6 s,
# one noise-free trial per point (E2's protocol). The report's "fit" row
# interpolates A where phi*(0.008) = 0.27; the value shipped as MORF's default
# is that fit rounded to 0.001 rad, and E2 (studies/e2_frequency_sweep.yaml)
# re-run on the default is the check that its 15.5 V knee is 0.27 +- 0.01.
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
  title: "Calibration: MORF's BC amplitude fitted to the stand knee 0.27 at 15.5 V (Paper II Fig. 9)"
  figures:
    - {kind: curve, x: controller.phi0, y: amplitude_error, group: robot.bc_amplitude}
    - {kind: curve, x: controller.phi0, y: sensor_amplitude, group: robot.bc_amplitude}
  tables:
    - {kind: knee, x: controller.phi0, by: robot.bc_amplitude, biases: [0.008]}
  published:
    - quantity: "BC amplitude A (rad) at which the stand knee phi*(0.008) at 15.5 V is the published 0.27"
      published: "knee 0.27 (Paper II Fig. 9; A not published)"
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
    **This study is the calibration, not a reproduction.** It fits one
    number the thesis never gives, MORF's BC swing A, to one published
    measurement, the stand knee of Paper II Fig. 9 (0.27 rad/step at 15.5 V).
    The "fit" row above gives A; MORF's default (`robot.bc_amplitude`, i.e.
    `morf_drake.robots.gaits.MORF_BC_AMPLITUDE`) is that value rounded to
    0.001 rad, and E2 counts as this calibration's check. E3, E5 and E6 on
    the calibrated robot, with nothing else changed, are predictions.

    **Why A and not the servo.** Inside the model the knee is where the
    gait's peak BC speed A·φ·60 reaches the joint's top speed, so the knee
    fixes only the ratio of the two. The top speed is the XM430-W350
    datasheet's torque–speed line (scaled 4.7 % beyond its last point, 14.8
    V, by the DC-motor law); A is the one number of the physical experiment
    that is not published. Fitting A keeps every datasheet number; derating
    the servo (`robot.servo_speed_scale`, kept at 1) would bend a datasheet
    number to keep a value we chose ourselves. The two differ in their
    predictions where the load differs (walking) and where the supply
    differs (12.8 V): a fitted A scales every speed demand, a derating
    every speed capacity.

    **Re-run it** after any change of the plant (contact solver, plant step)
    or of MORF's body: the fit holds for the plant it was run on.
