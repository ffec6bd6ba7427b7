# E3 (SPEC 4; Paper II Fig. 8): the DIL (Paper II set, amplitude error) on MORF
# on the stand from many phi0, beside a phi sweep without adaptation (NA),
# whose knee and crossing of the DIL's bias give the predicted set point
# phi*(beta). A prediction of the calibrated MORF
# (studies/calibrate_morf_knee.yaml fits the servos' top speed to the stand
# knee); DIL_uncalibrated is the same run with the datasheet servo speed, as
# before the calibration (robot.servo_speed_scale=1.0), side by side.
# DIL_4ms_plant is the calibrated DIL on MORF's former plant step (4 ms, which
# does not divide the 1/60 s controller period; output ports sampled; the
# servo factor 0.961 fitted on that plant): kept to show the sampling lock
# that spread its finals (the notes, "Why the finals spread on the 4 ms plant").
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
#     --set 'conditions[4].set=[duration=2, robot.supply_voltage=15.5, robot.time_step=0.004]' \
#     --set record.window=4
description: "E3: DIL (Paper II set) on the calibrated MORF on the stand at 15.5 V from 16 phi0 (the six 0.05, 0.14, 0.23, 0.32, 0.41, 0.50 among them), beside the uncalibrated MORF (datasheet servo speed), the calibrated DIL on the former 4 ms plant step, and NA phi sweeps at 14.8 V and 15.5 V. Supply: 15.5 V (DIL), 14.8 V and 15.5 V (NA)."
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
  - {name: DIL_4ms_plant, set: [robot.supply_voltage=15.5, robot.time_step=0.004, robot.plant.use_sampled_output_ports=true, robot.servo_speed_scale=0.961]}
record:
  window: 30.0          # the last 30 s: phi_mean, phi_ripple, amplitudes, errors
  timeseries: true
report:
  # The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
  scoreboard:
    id: E3
    title: "DIL from six φ0 on the stand"
    verdict: reproduced
    reason: "on the calibrated MORF the DIL converges from every φ0 to one φ, 0.2702 (six φ0: range 0.011 % of the mean, SD 1e-5; noise-free, one seed); that the value is 0.27 follows from the calibration of the stand knee (E2), the convergence from every start is the prediction; on the former 4 ms plant step the finals split (range 9.2 %: a sampling lock at φ = π/12, studies/e3_dil_convergence.yaml notes); uncalibrated: 0.318"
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
    - {quantity: "former plant step (4 ms, 0.961): converged φ, final φ over the six φ0", published: "≈ 0.27", value: 0.27, metric: final_phi, where: [condition=DIL_4ms_plant, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: mean, digits: 4}
    - {quantity: "former plant step: spread of the final φ over the six φ0, range in % of the mean", published: "(target < 2 %)", value: 2.0, metric: final_phi, where: [condition=DIL_4ms_plant, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: range_pct, digits: 2}
    - {quantity: "former plant step: spread of the final φ over all 16 φ0, range in % of the mean", published: "—", metric: final_phi, where: [condition=DIL_4ms_plant], stat: range_pct, digits: 2}
    - {quantity: "former plant step: steady ripple of φ, largest of the six", published: "not reported", metric: phi_ripple, where: [condition=DIL_4ms_plant, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: max, digits: 2}
    - {quantity: "former plant step: lowest last-30-s mean φ over all 16 φ0 (π/12 = 0.2618: 24 ticks per CPG period)", published: "—", metric: phi_mean, where: [condition=DIL_4ms_plant], stat: min, digits: 4}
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

    **Why the finals spread on the 4 ms plant (`DIL_4ms_plant`).** MORF's
    plant used to step every 4 ms, which does not divide the controller's
    1/60 s period (4.17 plant steps per tick): the ticks fell 0, 0.67, …,
    3.33 ms after the last plant step, in a pattern that repeats every 6
    ticks (0.1 s). Each tick read a joint angle that old (output ports
    sampled), and its new target reached the plant the rest of a plant step
    later. The DIL's post-processing values each extremum from three samples
    it takes to be 1/60 s apart, so the jitter misreads the joint's
    amplitude by an amount that depends on where the pattern falls against
    the joint's extrema. (1) Off any lock the pattern drifts through the
    gait and the per-cycle error ripples; the DIL's gain turns that into
    φ's ripple (the "steady ripple" rows). (2) Where the CPG period is a
    multiple of 6 ticks the pattern stands still against the gait: 24 ticks
    at φ = 2π/24 = π/12 = 0.2618, right under the calibrated set point. The
    misreading is then a constant set by the phase, the error curve has a
    notch there, and a DIL passing through can lock with the phase at which
    the error reads the bias: some runs from below stay at 0.2618 for the
    whole run, the others settle near the smooth curve's crossing (the
    "former plant step" rows: the lowest last-30-s mean, the spread of the
    finals). That was the "flat stretch" of the 15.5 V error curve. It is
    not the servo: the motor torque stays below the stall torque and the
    joint speed below the no-load speed over the whole stretch, and the
    error from the fundamental amplitudes (independent of where samples
    fall) has no notch (`python benchmarks/e3_plant_step_lock.py` prints
    both plant steps side by side: error, its SD over cycles, the torque
    and speed peaks). The physical robot reads its servos when it ticks.
    MORF's plant now steps at 1/240 s, a quarter of the controller period
    (`morf_drake.robots.morf.DEFAULT_TIME_STEP`), so every tick reads the
    state at its own time and every target reaches the plant one step
    later, tick after tick alike; the calibration was re-fitted on it
    (`studies/calibrate_morf_knee.yaml`), and `DIL` is that robot.

    **Converged φ beside φ\*(β).** The DIL settles where the NA curve's
    amplitude error reaches the bias: compare the table's "mean φ of the last
    30 s" with "predicted set point φ*(β = 0.008)" read off the NA sweep at
    the same supply (`morf_drake.study.statistics.predicted_set_point`). The
    knee table's `DIL` row is not a curve (φ0 is only the DIL's start) and is
    to be ignored.

    **The steady ripple, and the amplitude extraction.** The DIL's
    proportional gain B_f/(1−A_f) + B_s/(1−A_s) = 6 rad/step per rad turns
    any ripple of the amplitude error into six times that in φ. With the
    papers' post-processing unit as written (each cycle's extremum taken as
    the largest 60 Hz sample, `AmplitudeExtractor(peak="sample")`), a joint
    stepping at 2.8 Hz (21 samples per period) is read up to 1.1 % low, by an
    amount that changes from cycle to cycle (`python
    benchmarks/e3_phi_ripple.py --variants sample parabolic` prints both side
    by side). The extractor values each extremum at the vertex of the
    parabola through the three samples around it (`peak="parabolic"`, the
    default): the amplitude of the continuous joint motion, to 1.7e−4 of it
    at 21 samples per period, with no added delay, when the samples are
    evenly spaced. The ripple that remained on the 4 ms plant came from
    their uneven spacing (above); compare the "steady ripple" rows of `DIL`
    and `DIL_4ms_plant`. The spread of the final values depends on where each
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
