# Diagnostic study for E4 (not a thesis study): how the DIL on the light sled
# responds to the joint-sensor noise level.
#   morf-drake study benchmarks/e4_noise_levels.yaml --out results/e4_noise --workers 2
description: "light sled: DIL and NA under joint-sensor noise of variance 0, 0.0025 (sigma 0.05 rad) and 0.05 rad^2 (sigma 0.224 rad); Paper I protocol shortened to 150 s (cut 50-100 s)"
base:
  scenario: sled_light_none
  duration: 150.0
  set:
    - "perturbations.current=[{time: 50.0, reduction: 1.5}, {time: 100.0, reduction: 0.0}]"
    - "controller.tracking_error={joints: [BC], form: amplitude}"
    - controller.phi0=0.28
axes:
  - {key: perturbations.sensor_noise_variance, values: [0.0, 0.0025, 0.05]}
seeds: 1
seed: 4
conditions:
  - name: DIL
    set: ["controller.adaptation=!DualIntegralLearner {parameter_set: paper1, bias: 0.05, start_delay_steps: 150, phi_max: 0.6}"]
  - name: NA
    set: ["controller.adaptation=!NoAdaptation {}"]
record:
  window: 150.0
