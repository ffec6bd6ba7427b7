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
#     --set 'conditions[1].set=[duration=6, "controller.adaptation=!NoAdaptation {}"]' \
#     --set 'conditions[2].set=[duration=6, "controller.adaptation=!NoAdaptation {}"]' \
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
  notes: |
    ## Published vs ours

    Figures below are from the full study (`morf-drake study
    studies/e3_dil_convergence.yaml --out results/e3`, one seed, no noise,
    14.8 V); the tables above are those of the run this report belongs to.

    | | published (Paper II Fig. 8) | ours |
    |---|---|---|
    | converged φ (rad/step) | ≈ 0.27 | final φ 0.289 (mean of the six final values; range 0.280–0.297); mean of the last 30 s 0.291 |
    | spread over the six φ0 | std 0.003 | final φ: std 0.0053, range 5.7 % of the mean; mean of the last 30 s: std 0.0010, range 1.0 % |
    | steady ripple of φ | not reported | ±0.013–0.017 rad/step (half peak-to-peak over the last 30 s, ≈ ±5 %) |
    | time to converge | not reported | 0–8 s (φ0 = 0.05: 7.9 s; φ0 near φ*: 0, the learner starts at 2.5 s) |
    | predicted φ*(β = 0.008) from the NA sweep, 14.8 V | — | 0.2907 ± 0.0075 (knee of the sensor amplitude 0.31 ± 0.015) |

    **Converged φ beside φ\*(β).** The DIL settles where the NA curve's
    amplitude error reaches the bias: 0.291 (mean of its last 30 s over the
    six φ0) against φ*(0.008) = 0.291 ± 0.0075 read off the NA sweep at the
    same supply (`morf_drake.sweeps.analysis.predicted_set_point`). At E2's
    15.5 V the NA sweep gives φ*(0.008) = 0.320 ± 0.0075 (knee 0.33); a run of
    the DIL at 15.5 V (this study with `--set base.set=[robot.supply_voltage=15.5]`)
    averaged 0.317 over its last 30 s, so the set point follows the knee with
    the supply. The knee table's `DIL` row is not a curve (φ0 is only the DIL's
    start) and is to be ignored.

    **Where we differ, and why.** Our mean φ is ≈ 7 % above the published 0.27
    (a different simulator and servo model; the knee and so φ* sit where our
    servo's amplitude starts to fall). The acceptance target "final φ spread
    below 2 % of the mean" is **not met**: the six final values spread 5.7 %
    (std 0.0053 against the published 0.003). The mean of each run's last 30 s
    spreads 1.0 %, so the runs do converge to the same set point; what spreads
    the final values is a steady ripple of φ of ±0.013–0.017 rad/step that does
    not decay. Its cause (`benchmarks/e3_phi_ripple.py`): the amplitude
    extraction takes each cycle's extrema from the 60 Hz samples, so the
    extracted amplitude ripples ≈ ±0.0022–0.003 rad at the beat between the
    stepping frequency and the sampling (≈ 0.5–1.1 Hz); the DIL's proportional
    gain B_f/(1−A_f) + B_s/(1−A_s) = 6 rad/step per rad turns that into the
    ±0.015 of φ. The final value of a run is a sample of that ripple at an
    arbitrary phase, hence the spread. With each extremum refined by a parabola
    through three samples (the benchmark's `interp` counterfactual, `python
    benchmarks/e3_phi_ripple.py --variants interp`) φ's ripple halves to ±0.009
    (φ0 0.45 and 0.05, 90 s) but does not vanish; that extractor is a
    diagnostic, not a setting of the model, and was not applied here.
    Re-running this study into an existing folder after editing this text is
    refused (the stored `study.yaml` differs); use a new `--out`.
