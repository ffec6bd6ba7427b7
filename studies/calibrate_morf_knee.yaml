# Calibration (not a reproduction): the top speed of MORF's XM430 servos
# fitted to Paper II's stand knee. Supply: 15.5 V (Paper II's full supply).
#
#   morf-drake study studies/calibrate_morf_knee.yaml --out results/calibrate_morf_knee --workers 2
#
# (65 points of 12 s; re-run it whenever the plant -- contact solver, step --
# or MORF's body changes: the fit holds for the plant it was run on, and the
# fitted value then goes into morf_drake.robots.servo.MORF_SERVO_SPEED_SCALE.)
# The check of the shipped value (its knee, the "stand knee" row; 13 points):
#   morf-drake study studies/calibrate_morf_knee.yaml --out results/calibrate_shipped \
#     --set "axes[0].values=0.957"
# Short variant (CI, a few seconds):
#   morf-drake study studies/calibrate_morf_knee.yaml --out OUT \
#     --set "axes[0].values=1.0,0.9" --set "axes[1].values=0.2,0.3,0.4" --set base.duration=3
#
# The one parameter: robot.servo_speed_scale, the servos' top speed as a
# fraction of the XM430-W350 datasheet's no-load speed (stall torque kept).
# Why this one (morf_drake.robots.servo.MORF_SERVO_SPEED_SCALE):
# * the knee -- where the amplitude error of the BC joint first rises above
#   the bias 0.008 -- is set by how fast the servo can follow the gait: its
#   top speed and, through the back-EMF damping b = stall torque / no-load
#   speed, its position loop's bandwidth;
# * the top speed at 15.5 V is the one servo number the model does not have
#   from a measurement: the datasheet stops at 14.8 V, and its no-load speed
#   is the bare servo's; the thesis says only that the servos ran in position
#   mode with the built-in PID (no profile-velocity limit is stated, so none
#   is modelled);
# * the other candidate, the gait's BC amplitude (not published either),
#   cannot reach the knee inside the reference controller's +-22 deg BC target
#   limit: studies/calibrate_morf_knee_bc_amplitude.yaml sweeps it up to
#   0.38 rad and its knee stays above 0.27. So the BC amplitude stays 0.30 rad.
#
# The grid: the scale from 1.0 (the datasheet, the uncalibrated robot) to
# 0.9 (a first sweep to 0.75 put the knee below 0.21 already at 0.9: the
# knee is steep in the servo's speed), phi from 0.21 to 0.33 in steps of 0.01
# around the published 0.27,
# MORF on the stand at 15.5 V without adaptation (NA, phi = phi0), 12 s runs
# averaged over the last 6 s, one noise-free trial per point (E2's protocol).
# The report's "fit" row interpolates the scale where phi*(0.008) = 0.27; the
# value shipped as MORF's default is that fit rounded to 0.001, and E2
# (studies/e2_frequency_sweep.yaml) re-run on the default is the check that
# its 15.5 V knee is 0.27 +- 0.01.
description: >-
  Calibration of the top speed of MORF's servos (robot.servo_speed_scale, a
  factor on the XM430-W350 datasheet's no-load speed) to Paper II's stand
  knee: MORF on the stand at 15.5 V, no adaptation, a sweep of phi for each
  factor, and the factor at which phi*(0.008) (the phi where the amplitude
  error rises above the bias 0.008) is 0.27. Supply: 15.5 V.
base:
  scenario: morf_stand_dil_high_phi
  duration: 12.0
  set:
    - "controller.adaptation=!NoAdaptation {}"
    - robot.supply_voltage=15.5
    - robot.servo_speed_scale=1.0   # the datasheet's; each point's axis value replaces it
axes:
  - {key: robot.servo_speed_scale, values: [1.0, 0.97, 0.955, 0.94, 0.9]}
  - {key: controller.phi0, values: "0.21:0.33:0.01"}
seeds: 1
seed: 2
record:
  metrics: [mean_tracking_error]
  derived: []
  window: 0.0   # the last half of each run
  timeseries: false
report:
  title: "Calibration: the servos' top speed fitted to the stand knee 0.27 at 15.5 V (Paper II Fig. 9)"
  figures:
    - {kind: curve, x: controller.phi0, y: amplitude_error, group: robot.servo_speed_scale}
    - {kind: curve, x: controller.phi0, y: sensor_amplitude, group: robot.servo_speed_scale}
  tables:
    - {kind: knee, x: controller.phi0, by: robot.servo_speed_scale, biases: [0.008]}
  published:
    - quantity: "servo top-speed factor at which the stand knee phi*(0.008) at 15.5 V is the published 0.27"
      published: "knee 0.27 (Paper II Fig. 9; the servos' speed at 15.5 V not published)"
      value: 0.27
      metric: amplitude_error
      stat: fit
      fit: robot.servo_speed_scale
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
      group_by: [robot.servo_speed_scale]
      digits: 4
  notes: |
    **This study is the calibration, not a reproduction.** It fits one
    number the thesis never gives, the top speed of MORF's servos at 15.5 V
    (as a factor on the XM430-W350 datasheet's no-load speed), to one
    published measurement, the stand knee of Paper II Fig. 9 (0.27 rad/step
    at 15.5 V). The "fit" row above gives the factor; MORF's default
    (`robot.servo_speed_scale`, i.e.
    `morf_drake.robots.servo.MORF_SERVO_SPEED_SCALE`) is that value rounded
    to 0.001, and E2 counts as this calibration's check. E3, E5 and E6 on
    the calibrated robot, with nothing else changed, are predictions.

    **Why the servo's speed and not the gait's BC amplitude.** The knee at
    the bias 0.008 sits where the servo stops following the gait: its top
    speed, and below it the bandwidth of its position loop, whose damping is
    the back-EMF b = τ_stall/ω_noload. A larger BC swing asks for more speed,
    but `studies/calibrate_morf_knee_bc_amplitude.yaml` shows that even a
    swing of 0.38 rad, at the reference controller's ±22° BC target limit,
    leaves the knee above 0.27: at this bias most of the error comes from
    the loop's bandwidth, which scales with the swing only weakly. The top
    speed at 15.5 V is a number the model extrapolates (the datasheet stops
    at 14.8 V and states the bare servo's no-load speed); a derated speed is
    what gear friction under the leg's load, the drop along the supply bus
    and the firmware's PWM headroom do to it.

    **Re-run it** after any change of the plant (contact solver, plant step)
    or of MORF's body: the fit holds for the plant it was run on.
