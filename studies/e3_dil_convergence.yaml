# E3 (SPEC 4; Paper II Fig. 8): the DIL (Paper II set, amplitude error) on MORF
# on the stand from many phi0, beside a phi sweep without adaptation (NA),
# whose knee and crossing of the DIL's bias give the predicted set point
# phi*(beta). A prediction of the calibrated MORF
# (studies/calibrate_morf_knee.yaml fits the servos' top speed to the stand
# knee); DIL_uncalibrated is the same run with the datasheet servo speed, as
# before the calibration (robot.servo_speed_scale=1.0), side by side.
#
# Supply: the DIL runs at 15.5 V (Paper II's supply, the calibration's; like
# with like with the published 0.27); NA at 14.8 V (MORF's nominal) and at
# 15.5 V.
#
#   morf-drake study studies/e3_dil_convergence.yaml --out results/e3
#
# Bounded run (the six phi0 of Paper II only; the NA curves then have six
# points, the calibration study has the fine 15.5 V curve):
#   morf-drake study studies/e3_dil_convergence.yaml --out results/e3_six \
#     --set "axes[0].values=0.05,0.14,0.23,0.32,0.41,0.5"
#
# Short variant (CI): two phi0, short runs:
#   morf-drake study studies/e3_dil_convergence.yaml --out /tmp/e3 \
#     --set axes[0].values=0.05,0.5 --set base.duration=12 \
#     --set 'conditions[1].set=[duration=4, "controller.adaptation=!NoAdaptation {}"]' \
#     --set 'conditions[2].set=[duration=4, "controller.adaptation=!NoAdaptation {}", robot.supply_voltage=15.5]' \
#     --set 'conditions[3].set=[duration=2, robot.supply_voltage=15.5, robot.servo_speed_scale=1.0]' \
#     --set record.window=4
description: "E3: DIL (Paper II set) on the calibrated MORF on the stand at 15.5 V from 16 phi0 (the six 0.05, 0.14, 0.23, 0.32, 0.41, 0.50 among them), beside the uncalibrated MORF (datasheet servo speed) and NA phi sweeps at 14.8 V and 15.5 V. Supply: 15.5 V (DIL), 14.8 V and 15.5 V (NA)."
base:
  scenario: morf_stand_dil_high_phi   # MORF's nominal supply, 14.8 V (each condition sets its own)
  duration: 90.0
axes:
  # 0.05 + 0.03 k, k = 0..15: holds the six phi0 of E3 (k = 0, 3, 6, 9, 12, 15)
  # and is fine enough (0.03 rad/step) for the NA curve's knee and crossing.
  - {key: controller.phi0, values: "0.05:0.5:0.03"}
seeds: 1
seed: 3
conditions:
  - {name: DIL, set: [robot.supply_voltage=15.5]}
  - {name: NA, set: [duration=40, "controller.adaptation=!NoAdaptation {}"]}
  - {name: NA_15.5V, set: [duration=40, "controller.adaptation=!NoAdaptation {}", robot.supply_voltage=15.5]}
  - {name: DIL_uncalibrated, set: [robot.supply_voltage=15.5, robot.servo_speed_scale=1.0]}
record:
  window: 30.0          # the last 30 s: phi_mean, phi_ripple, amplitudes, errors
  timeseries: true
report:
  # The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
  scoreboard:
    id: E3
    title: "DIL from six φ0 on the stand"
    verdict: reproduced in kind
    reason: "on the calibrated MORF the DIL converges near the published 0.27 (mean of six φ0 0.273), but the finals spread 9.2 %, not < 2 %: the 15.5 V error curve has a flat stretch at the set point (studies/e3_dil_convergence.yaml notes); uncalibrated: 0.312, spread 0.63 %"
    published: "all converge to φ 0.27, SD 0.003 (Paper II Fig. 8)"
    rows: ["converged φ: final φ over the six φ0", "spread of the final φ over the six φ0: SD", "predicted set point φ*(β = 0.008) from the NA sweep at 14.8 V"]
    command: "morf-drake study studies/e3_dil_convergence.yaml --out results/e3"
  title: "E3 — DIL convergence from many phi0 on the stand, against the NA knee"
  tables:
    - {kind: curve, metric: final_phi, x: controller.phi0, by: condition}
    - {kind: curve, metric: phi_mean, x: controller.phi0, by: condition}
    - {kind: curve, metric: phi_ripple, x: controller.phi0, by: condition}
    - {kind: curve, metric: phi_converge_time, x: controller.phi0, by: condition}
    - {kind: curve, metric: sensor_amplitude, x: controller.phi0, by: condition}
    - {kind: curve, metric: amplitude_error, x: controller.phi0, by: condition}
    - {kind: knee, metric: sensor_amplitude, error: amplitude_error, x: controller.phi0, by: condition, biases: [0.008]}
  figures:
    - {kind: timeseries, y: phi, group: condition, file: phi_against_time}
    - {kind: curve, x: controller.phi0, y: final_phi, group: condition, file: final_phi}
    - {kind: curve, x: controller.phi0, y: sensor_amplitude, group: condition, file: na_sensor_amplitude}
    - {kind: curve, x: controller.phi0, y: amplitude_error, group: condition, file: na_amplitude_error}
  published:
    - {quantity: "converged φ: final φ over the six φ0 (rad/step)", published: "≈ 0.27", value: 0.27, metric: final_phi, where: [condition=DIL, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: mean, digits: 4}
    - {quantity: "spread of the final φ over the six φ0: SD", published: "0.003", value: 0.003, metric: final_phi, where: [condition=DIL, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: sd, digits: 2}
    - {quantity: "spread of the final φ over the six φ0: range in % of the mean", published: "(target < 2 %)", value: 2.0, metric: final_phi, where: [condition=DIL, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: range_pct, digits: 2}
    - {quantity: "uncalibrated (datasheet servo speed): converged φ, final φ over the six φ0", published: "≈ 0.27", value: 0.27, metric: final_phi, where: [condition=DIL_uncalibrated, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: mean, digits: 4}
    - {quantity: "uncalibrated: spread of the final φ over the six φ0, range in % of the mean", published: "(target < 2 %)", value: 2.0, metric: final_phi, where: [condition=DIL_uncalibrated, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: range_pct, digits: 2}
    - {quantity: "uncalibrated: mean φ of the last 30 s over the six φ0", published: "—", metric: phi_mean, where: [condition=DIL_uncalibrated, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: mean_sd, digits: 4}
    - {quantity: "spread of the final φ over all 16 φ0: range in % of the mean", published: "—", metric: final_phi, where: [condition=DIL], stat: range_pct, digits: 2}
    - {quantity: "mean φ of the last 30 s over the six φ0", published: "—", metric: phi_mean, where: [condition=DIL, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: mean_sd, digits: 4}
    - {quantity: "spread of the last-30-s mean φ over the six φ0: range in %", published: "—", metric: phi_mean, where: [condition=DIL, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: range_pct, digits: 2}
    - {quantity: "steady ripple of φ (half peak-to-peak, last 30 s), largest of the six", published: "not reported", metric: phi_ripple, where: [condition=DIL, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: max, digits: 2}
    - {quantity: "time to converge (s), longest of the six", published: "not reported", metric: phi_converge_time, where: [condition=DIL, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: max, digits: 2}
    - {quantity: "predicted set point φ*(β = 0.008) from the NA sweep at 14.8 V", published: "—", metric: amplitude_error, where: [condition=NA], stat: set_point, x: controller.phi0, bias: 0.008, digits: 4}
    - {quantity: "knee of the sensor amplitude, NA sweep at 14.8 V", published: "—", metric: sensor_amplitude, where: [condition=NA], stat: knee, x: controller.phi0, digits: 3}
    - {quantity: "predicted set point φ*(β = 0.008) from the NA sweep at E2's 15.5 V", published: "—", metric: amplitude_error, where: [condition=NA_15.5V], stat: set_point, x: controller.phi0, bias: 0.008, digits: 4}
  notes: |
    **A prediction of the calibrated MORF.** The servos' top speed was
    fitted once, to the stand knee of Paper II Fig. 9 at 15.5 V
    (`studies/calibrate_morf_knee.yaml`); nothing else was changed for this
    study. `DIL` runs the calibrated robot, `DIL_uncalibrated` the datasheet
    servo speed as before the calibration, both at 15.5 V, the supply
    of the calibration and of Paper II's experiments (the thesis does not
    state the stand's supply; its walking experiments start at 15.5 V). Read
    the converged φ rows of the two side by side: the calibration moves the
    knee, and the DIL settles where the NA error curve reaches its bias, so
    the calibrated DIL is predicted near the fitted knee.

    **Why the calibrated finals spread more.** On the calibrated robot the
    DIL's set point falls where our NA error curve at 15.5 V has a step and
    a flat stretch (between φ ≈ 0.25 and 0.28 the sensor amplitude drops a
    little and then holds, at every servo speed: the per-factor curves of
    `studies/calibrate_morf_knee.yaml`; at the shipped factor the error
    stays close to the bias over that stretch, see that study run with
    `--set "axes[0].values=0.961"`). A DIL coming from below stops at the
    step's lower edge, one coming from above at its upper edge: a band of
    set points rather than one, which shows in the spread of the finals
    (and of the last-30-s means) against the published SD 0.003. Before the
    calibration the set point lay on the steep part of the curve and the
    finals agreed closely (`DIL_uncalibrated`).

    **Converged φ beside φ\*(β).** The DIL settles where the NA curve's
    amplitude error reaches the bias: compare the table's "mean φ of the last
    30 s" with "predicted set point φ*(β = 0.008)" read off the NA sweep at
    the same supply (`morf_drake.study.statistics.predicted_set_point`). The
    knee table's `DIL` row is not a curve (φ0 is only the DIL's start) and is
    to be ignored.

    **The steady ripple, and the amplitude extraction.** φ does not come to
    rest: it ripples at the beat between the stepping frequency and the 60 Hz
    controller (`python benchmarks/e3_phi_ripple.py`). The DIL's
    proportional gain B_f/(1−A_f) + B_s/(1−A_s) = 6 rad/step per rad turns
    any ripple of the amplitude error into six times that in φ. With the
    papers' post-processing unit as written (each cycle's extremum taken as
    the largest 60 Hz sample, `AmplitudeExtractor(peak="sample")`), a joint
    stepping at 2.8 Hz (21 samples per period) is read up to 1.1 % low, by an
    amount that changes from cycle to cycle: a ripple of the error that φ
    carries six-fold (`python benchmarks/e3_phi_ripple.py --variants sample
    parabolic` prints both side by side). The extractor now values each
    extremum at the vertex of the parabola through the three samples around
    it (`peak="parabolic"`, the default): the amplitude of the continuous
    joint motion, to 1.7e−4 of it at 21 samples per period, with no added
    delay. About half of φ's ripple remains (the table's "steady ripple"):
    it comes from the joint's own motion under 60 Hz commands, not from the
    measurement, and the final φ of a run is a sample of it at an arbitrary
    phase. The spread of the final values therefore depends on where each
    run's ripple is at 90 s; the spread of the last-30-s means is the
    measure of convergence that does not.

    **Where we differ, and why.** Before the calibration our converged φ sat
    above the published 0.27 (`DIL_uncalibrated`): φ* sits where our servo's
    amplitude starts to fall (the knee row), and with the datasheet speed
    extrapolated to 15.5 V that is at a higher φ than on the physical robot. The published
    spread (SD 0.003) is compared in the table. One seed, no noise; DIL at
    15.5 V.
    Changing only this report section re-renders the report from the stored
    results (`morf-drake study ... --out` the same folder); any other change
    needs a new folder.
