# E2: one command: morf-drake study studies/e2_frequency_sweep.yaml --out results/e2
# (115 points, ~100 s on 2 cores). Short variant: see the notes at the end.
# Supply: MORF 15.5 V and 12.8 V (Paper II's supplies); sled legs 12 V and GummiArm 12 V (their nominal).
# E2 is the calibration's check, not a reproduction: the servos' top speed of
# the MORF model is fitted so that its 15.5 V knee is the published 0.27
# (studies/calibrate_morf_knee.yaml).
description: >-
  E2 (Paper II Fig. 9): sweep the CPG frequency phi with no adaptation (NA) on
  MORF on the stand at 15.5 V and 12.8 V, on the light and heavy sled legs and
  on the GummiArm; the sensor amplitude, target amplitude and tracking error
  against phi, and the knee per robot and supply.
base:
  scenario: morf_stand_dil_high_phi
  duration: 12.0
  set:
    - "controller.adaptation=!NoAdaptation {}"
axes:
  - {key: controller.phi0, values: "linspace(0.05, 0.6, 23)"}
seeds: 1        # no sensor noise: every trial would be identical (see the notes)
seed: 2
conditions:
  - name: morf_15.5V
    scenario: morf_stand_dil_high_phi
    set:
      - "controller.adaptation=!NoAdaptation {}"
      - robot.supply_voltage=15.5
  - name: morf_12.8V
    scenario: morf_stand_dil_high_phi
    set:
      - "controller.adaptation=!NoAdaptation {}"
      - robot.supply_voltage=12.8
  - name: sled_light
    scenario: sled_light_none
    set:
      - perturbations.current=[]
  - name: sled_heavy
    scenario: sled_heavy_none
    set:
      - perturbations.current=[]
  - name: gummiarm
    scenario: gummiarm_sawing_dil_block
    set:
      - "controller.adaptation=!NoAdaptation {}"
      - perturbations.blocks=[]
record:
  metrics: [mean_tracking_error]
  derived: []
  window: 0.0   # the last half of each run
  timeseries: false
report:
  # The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
  scoreboard:
    id: E2
    title: "φ sweep on the stand: where amplitude falls and error rises"
    verdict: calibration
    reason: "the MORF model's one calibrated number, the servos' top speed (robot.servo_speed_scale), is fitted so that the 15.5 V stand knee is the published 0.27 (studies/calibrate_morf_knee.yaml): this is the fit's check, not a prediction; the 12.8 V knee and the sled legs and GummiArm are predictions"
    published: "amplitude falls, error rises above the bias beyond φ 0.27 (physical MORF, Paper II Fig. 9)"
    command: "morf-drake study studies/e2_frequency_sweep.yaml --out results/e2"
  title: "E2: frequency sweep (NA) on MORF on the stand, the sled legs and the GummiArm"
  figures:
    - {kind: curve, x: controller.phi0, y: sensor_amplitude, group: condition}
    - {kind: curve, x: controller.phi0, y: target_amplitude, group: condition}
    - {kind: curve, x: controller.phi0, y: amplitude_error, group: condition}
    - {kind: curve, x: controller.phi0, y: forward_model_error, group: condition}
  published:
    - {quantity: "MORF's stand knee φ*(0.008) at 15.5 V (the calibration's check)", published: "0.27 (Paper II Fig. 9)", value: 0.27, metric: amplitude_error, where: [condition=morf_15.5V], stat: set_point, x: controller.phi0, bias: 0.008, digits: 4, note: "calibrated: studies/calibrate_morf_knee.yaml"}
    - {quantity: "MORF's stand knee φ*(0.008) at 12.8 V (a prediction)", published: "not shown", metric: amplitude_error, where: [condition=morf_12.8V], stat: set_point, x: controller.phi0, bias: 0.008, digits: 4}
  tables:
    - {kind: knee, x: controller.phi0, by: condition, biases: [0.008, 0.02, 0.05]}
    - {kind: curve, metric: sensor_amplitude, x: controller.phi0, by: condition}
    - {kind: curve, metric: amplitude_error, x: controller.phi0, by: condition}
  notes: |
    ## Published vs ours

    **Published** (SPEC §4 E2, Paper II Fig. 9): on the physical MORF, legs
    free on a stand, the sensor amplitude falls and the tracking error rises
    above the bias beyond a robot-specific φ — 0.27 rad/step (2.58 Hz) — which
    is also where the DIL (Paper II set, β = 0.008) converges (E3: 0.27,
    std 0.003). The paper shows the sweep for MORF only and at one supply.

    **MORF's 15.5 V knee is the calibration, not a reproduction.** The
    thesis does not give the servos' top speed at 15.5 V; it is fitted
    (`studies/calibrate_morf_knee.yaml`, `robot.servo_speed_scale`) so that
    this knee — the φ where the amplitude error rises above the bias 0.008 —
    is the published 0.27. The 12.8 V knee, the sled legs and the GummiArm
    are not fitted.

    **Ours** (the knee table above; with this file as it is: 23 φ from 0.05
    to 0.6, 12 s runs averaged over the last 6 s, one trial, no sensor noise,
    NA so φ = φ0): on MORF (BC0) the knee is lower at 12.8 V than at 15.5 V —
    the servos' no-load speed falls with the supply, so the joint stops
    following the CPG at a lower frequency. The knees' ± is half the
    grid step (one noise-free trial: a bootstrap over seeds has nothing to
    resample); with `perturbations.sensor_noise_variance=0.05` added to
    `base.set` and `seeds: 3` it would also carry the bootstrap SD over trials.

    **Where the curves are not plateau-then-fall.** The knee is a
    plateau-then-straight-fall fit, which suits MORF and the light sled leg.
    The heavy sled leg resonates first (its amplitude rises above the target
    between φ ≈ 0.1 and 0.225), so its knee marks the end of that bump. The
    GummiArm's shoulder resonates near φ ≈ 0.2, then collapses between 0.225
    and 0.325 onto a floor of ≈ 0.06 rad; a single straight fall does not
    fit that shape and the fitted knee lands near the low end of the grid —
    for the GummiArm read the φ*(β) columns (where the error reaches the
    bias) rather than the knee column.

    Short variant (CI, a few seconds):
    `morf-drake study studies/e2_frequency_sweep.yaml --out OUT --set "axes[0].values=0.1,0.3,0.5" --set base.duration=3`
