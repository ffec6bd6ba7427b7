# E3 (SPEC 4; Paper II Fig. 8): the DIL (Paper II set, amplitude error) on MORF
# on the stand from many phi0, beside a phi sweep without adaptation (NA) at the
# same supply (and at E2's 15.5 V), whose knee and crossing of the DIL's bias give the predicted set
# point phi*(beta).
#
#   morf-drake study studies/e3_dil_convergence.yaml --out results/e3
#
# Short variant (CI): two phi0, short runs:
#   morf-drake study studies/e3_dil_convergence.yaml --out /tmp/e3 \
#     --set axes[0].values=0.05,0.5 --set base.duration=12 \
#     --set 'conditions[1].set=[duration=4, "controller.adaptation=!NoAdaptation {}"]' \
#     --set 'conditions[2].set=[duration=4, "controller.adaptation=!NoAdaptation {}"]' \
#     --set record.window=4
description: "E3: DIL (Paper II set) on MORF on the stand from 16 phi0 (the six 0.05, 0.14, 0.23, 0.32, 0.41, 0.50 among them), beside NA phi sweeps at the same supply (MORF's nominal 14.8 V) and at E2's 15.5 V"
base:
  scenario: morf_stand_dil_high_phi   # MORF's nominal supply, 14.8 V
  duration: 90.0
axes:
  # 0.05 + 0.03 k, k = 0..15: holds the six phi0 of E3 (k = 0, 3, 6, 9, 12, 15)
  # and is fine enough (0.03 rad/step) for the NA curve's knee and crossing.
  - {key: controller.phi0, values: "0.05:0.5:0.03"}
seeds: 1
seed: 3
conditions:
  - {name: DIL}
  - {name: NA, set: [duration=40, "controller.adaptation=!NoAdaptation {}"]}
  - {name: NA_15.5V, set: [duration=40, "controller.adaptation=!NoAdaptation {}", robot.supply_voltage=15.5]}
record:
  window: 30.0          # the last 30 s: phi_mean, phi_ripple, amplitudes, errors
  timeseries: true
report:
  # The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
  scoreboard:
    id: E3
    title: "DIL from six φ0 on the stand"
    verdict: reproduced in kind
    reason: "every φ0 converges to one φ, but at the model's knee (E2), not the physical robot's"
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
    - {quantity: "spread of the final φ over all 16 φ0: range in % of the mean", published: "—", metric: final_phi, where: [condition=DIL], stat: range_pct, digits: 2}
    - {quantity: "mean φ of the last 30 s over the six φ0", published: "—", metric: phi_mean, where: [condition=DIL, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: mean_sd, digits: 4}
    - {quantity: "spread of the last-30-s mean φ over the six φ0: range in %", published: "—", metric: phi_mean, where: [condition=DIL, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: range_pct, digits: 2}
    - {quantity: "steady ripple of φ (half peak-to-peak, last 30 s), largest of the six", published: "not reported", metric: phi_ripple, where: [condition=DIL, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: max, digits: 2}
    - {quantity: "time to converge (s), longest of the six", published: "not reported", metric: phi_converge_time, where: [condition=DIL, "controller.phi0=0.05,0.14,0.23,0.32,0.41,0.5"], stat: max, digits: 2}
    - {quantity: "predicted set point φ*(β = 0.008) from the NA sweep at 14.8 V", published: "—", metric: amplitude_error, where: [condition=NA], stat: set_point, x: controller.phi0, bias: 0.008, digits: 4}
    - {quantity: "knee of the sensor amplitude, NA sweep at 14.8 V", published: "—", metric: sensor_amplitude, where: [condition=NA], stat: knee, x: controller.phi0, digits: 3}
    - {quantity: "predicted set point φ*(β = 0.008) from the NA sweep at E2's 15.5 V", published: "—", metric: amplitude_error, where: [condition=NA_15.5V], stat: set_point, x: controller.phi0, bias: 0.008, digits: 4}
  notes: |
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

    **Where we differ, and why.** Our converged φ sits above the published
    0.27 (a different simulator and servo model; φ* sits where our servo's
    amplitude starts to fall: the knee row). The published spread (SD 0.003)
    is compared in the table. One seed, no noise, MORF's nominal 14.8 V.
    Changing only this report section re-renders the report from the stored
    results (`morf-drake study ... --out` the same folder); any other change
    needs a new folder.
