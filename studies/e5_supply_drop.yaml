# E5 (SPEC 4; Paper II Fig. 10): MORF walking, supply 15.5 V -> 12.8 V from
# 10 s to 30 s, DIL against AFDC, 5 trials.
#
# Supply: 15.5 V, 12.8 V from 10 s to 30 s, then 15.5 V again (Paper II).
# A prediction of the calibrated MORF (studies/calibrate_morf_knee.yaml fits
# the servos' top speed to the stand knee); the *_uncalibrated conditions are
# the same runs with the datasheet servo speed, as before the calibration
# (robot.servo_speed_scale=1.0), side by side. AFDC runs with Paper II's learning
# rate 8 (controller.adaptation.learning_rate; the model's default is 2).
#
#   morf-drake study studies/e5_supply_drop.yaml --out results/e5 --workers 2
#
# Bounded run (3 trials per condition instead of 5, for a shared machine; the
# trials differ only by one encoder count of noise):
#   morf-drake study studies/e5_supply_drop.yaml --out results/e5_3 --workers 2 --set seeds=3
#
# Short variant (CI, tests/studies/test_e5.py): two trials of the two Paper II
# conditions, 5 s with the drop at 2.5-4 s:
#   morf-drake study studies/e5_supply_drop.yaml --out /tmp/e5 --workers 1 \
#     --set seeds=2 --set base.duration=5 \
#     --set 'base.set=[perturbations.sensor_noise_variance=2.4e-6, "controller.tracking_error={joints: [BC0], form: amplitude}", "perturbations.supply=[{time: 2.5, voltage: 12.8}, {time: 4.0, voltage: 15.5}]"]' \
#     --set 'conditions=[{name: DIL, set: ["controller.adaptation=!DualIntegralLearner {parameter_set: paper2_morf, bias: 0.008, start_delay_steps: 150, phi_max: 0.6}", controller.phi0=0.33]}, {name: AFDC, set: ["controller.adaptation=!Afdc {phase_shift: 0.6283185307179586, phi_min: 0.03, phi_max: 0.6, learning_rate: 8}", controller.phi0=0.33]}]' \
#     --set record.window=5
#
# The protocol as Paper II states it, and where we had to choose:
# * the DIL with the Paper II set (SPEC 2.4) and its bias 0.008, on the
#   amplitude error of one BC joint (BC0: Paper II says "a BC joint");
#   AFDC with the phase shift 0.2 pi and Paper II's learning rate 8 (the
#   other AFDC numbers are the model's);
# * "the initial adaptation of the two mechanisms was not included": each
#   starts near the phi it reaches walking at 15.5 V: AFDC's (mean over
#   10-30 s of a 30 s run from phi0 = 0.3) is 0.33, and the DIL starts there
#   too (its learner starts after 2.5 s, so it adapts before the drop); these
#   starts were read off the uncalibrated robot and are kept unchanged for the
#   calibrated one (no other change);
#   DIL_fm at 0.38, where the bundled scenario's DIL settles at 15.5 V;
# * a tagged condition value replaces the base file's learner whole (its
#   bias 0.03 and other fields do not survive), so every field that differs
#   from the tag's defaults is written out;
# * the physical robot's trials differ by its sensor noise; ours would be
#   identical without noise, so the joint angles carry noise of one encoder
#   count (XM430: 2 pi / 4096 = 0.0015 rad, variance 2.4e-6 rad^2), small
#   enough to leave the amplitude extraction unchanged
#   (`python benchmarks/e4_noise_amplitude.py` prints the effect of noise);
# * DIL_fm is the bundled scenario's setting (`morf_supply_drop_dil`):
#   forward-model error with the identified delay (Paper V's form) and bias
#   0.03, shown beside Paper II's because it is what the toolkit ships.
# Metrics over the whole run: amplitude_error (Paper II's tracking error,
# from the true BC0 angle), forward_model_error, cost_of_transport
# (mechanical, sum |tau*omega|), electrical_cost_of_transport (Paper II's
# kind: the servos' supply power V*I from the XM430-W350 datasheet model,
# morf_drake.robots.servo: copper loss, back-EMF power, 40 mA standby each),
# phi_mean, phi_ripple, final_phi (at 45 s, walking at 15.5 V again).
description: "E5: the calibrated MORF walking, supply 15.5 -> 12.8 V from 10 s to 30 s; DIL (Paper II set, bias 0.008, amplitude error) against AFDC (0.2 pi, learning rate 8), the bundled DIL setting, and DIL and AFDC on the uncalibrated MORF (datasheet servo speed); 5 trials. Supply: 15.5 V, 12.8 V from 10 s to 30 s."
base:
  scenario: morf_supply_drop_dil
  duration: 45.0
  set:
    - perturbations.sensor_noise_variance=2.4e-6
    - "controller.tracking_error={joints: [BC0], form: amplitude}"
seeds: 5
seed: 5
conditions:
  - name: DIL
    set: ["controller.adaptation=!DualIntegralLearner {parameter_set: paper2_morf, bias: 0.008, start_delay_steps: 150, phi_max: 0.6}", controller.phi0=0.33]
  - name: AFDC
    set: ["controller.adaptation=!Afdc {phase_shift: 0.6283185307179586, phi_min: 0.03, phi_max: 0.6, learning_rate: 8}", controller.phi0=0.33]
  - name: DIL_fm
    set: ["controller.tracking_error={joints: [BC0], form: forward_model}", "controller.adaptation=!DualIntegralLearner {parameter_set: paper2_morf, bias: 0.03, start_delay_steps: 150, phi_max: 0.6}", controller.phi0=0.38]
  - name: DIL_uncalibrated
    set: ["controller.adaptation=!DualIntegralLearner {parameter_set: paper2_morf, bias: 0.008, start_delay_steps: 150, phi_max: 0.6}", controller.phi0=0.33, robot.servo_speed_scale=1.0]
  - name: AFDC_uncalibrated
    set: ["controller.adaptation=!Afdc {phase_shift: 0.6283185307179586, phi_min: 0.03, phi_max: 0.6, learning_rate: 8}", controller.phi0=0.33, robot.servo_speed_scale=1.0]
record:
  window: 45.0
  timeseries: true
  columns: [phi, supply_voltage, tracking_error_filtered]
report:
  # The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
  scoreboard:
    id: E5
    title: "DIL against AFDC, walking through a supply drop"
    verdict: not reproduced
    reason: "the DIL's amplitude error is its bias as published, but its φ swings about 0.30 (published ≈ 0.25) instead of settling, and after the drop 1 of 5 trials (uncalibrated: 2 of 5) falls to the φ floor and stops; AFDC's error is negative (its joint swings more than commanded); electrical CoT DIL 3.53 (2.85 without the stopped trial) against AFDC 2.38, published 2.75 / 2.90: the order is reversed, electrical and mechanical alike (studies/e5_supply_drop.yaml notes)"
    published: "error 0.008 (DIL) vs 0.010 (AFDC); electrical CoT 2.75 vs 2.90; φ ≈ 0.25 (Paper II Fig. 10)"
    rows: ["electrical CoT, DIL", "electrical CoT, AFDC", "ordering of the electrical CoT", "mean φ, DIL", "amplitude error, DIL", "amplitude error, AFDC", "mechanical CoT, DIL", "mechanical CoT, AFDC", "DIL runs that ended at the φ floor"]
    command: "morf-drake study studies/e5_supply_drop.yaml --out results/e5 --workers 2"
  title: "E5 — DIL against AFDC on walking MORF through a supply drop (Paper II protocol)"
  tables:
    - kind: summary
      by: condition
      metrics: [amplitude_error, forward_model_error, cost_of_transport, electrical_cost_of_transport, mean_electrical_power, phi_mean, phi_ripple, final_phi, phi_stopped, mean_speed]
  # Published vs ours (Paper II Fig. 10 and Sect. IV-B), computed from results.csv.
  published:
    - {quantity: "amplitude error, DIL", published: "0.008 (Paper II Fig. 10)", value: 0.008, metric: amplitude_error, where: [condition=DIL], stat: mean_sd}
    - {quantity: "amplitude error, AFDC", published: "0.010 (Paper II Fig. 10)", value: 0.010, metric: amplitude_error, where: [condition=AFDC], stat: mean_sd}
    - {quantity: "ordering of the amplitude error", published: "AFDC > DIL", metric: amplitude_error, stat: order, order: [AFDC, DIL]}
    - {quantity: "electrical CoT, DIL", published: "2.75 (Paper II Fig. 10; P = V·I)", value: 2.75, metric: electrical_cost_of_transport, where: [condition=DIL], stat: mean_sd}
    - {quantity: "electrical CoT, AFDC", published: "2.90 (Paper II Fig. 10; P = V·I)", value: 2.90, metric: electrical_cost_of_transport, where: [condition=AFDC], stat: mean_sd}
    - {quantity: "ordering of the electrical CoT", published: "AFDC > DIL", metric: electrical_cost_of_transport, stat: order, order: [AFDC, DIL]}
    - {quantity: "DIL runs that ended at the φ floor (fraction of the trials)", published: "none (Paper II: the DIL walks through the drop)", metric: phi_stopped, stat: mean, where: ["condition=DIL,DIL_uncalibrated,DIL_fm"], group_by: [condition], digits: 2}
    - {quantity: "electrical CoT, DIL, trials that kept walking", published: "2.75 (Paper II Fig. 10; P = V·I)", value: 2.75, metric: electrical_cost_of_transport, where: [condition=DIL], exclude: [phi_stopped=1], stat: mean_sd}
    - {quantity: "ordering of the electrical CoT, trials that kept walking", published: "AFDC > DIL", metric: electrical_cost_of_transport, stat: order, order: [AFDC, DIL], where: ["condition=AFDC,DIL"], exclude: [phi_stopped=1]}
    - {quantity: "mechanical CoT, DIL", published: "not published (Paper II's CoT is electrical: 2.75)", metric: cost_of_transport, where: [condition=DIL], stat: mean_sd}
    - {quantity: "mechanical CoT, AFDC", published: "not published (Paper II's: electrical 2.90)", metric: cost_of_transport, where: [condition=AFDC], stat: mean_sd}
    - {quantity: "ordering of the mechanical CoT", published: "AFDC > DIL (electrical)", metric: cost_of_transport, stat: order, order: [AFDC, DIL]}
    - {quantity: "final φ, DIL (rad/step)", published: "≈ 0.25 (Paper II Sect. IV-B)", value: 0.25, metric: final_phi, where: [condition=DIL], stat: mean_sd, digits: 3}
    - {quantity: "mechanical CoT, DIL, trials that kept walking", published: "not published", metric: cost_of_transport, where: [condition=DIL], exclude: [phi_stopped=1], stat: mean_sd}
    - {quantity: "ordering of the mechanical CoT, trials that kept walking", published: "AFDC > DIL (electrical)", metric: cost_of_transport, stat: order, order: [AFDC, DIL], where: ["condition=AFDC,DIL"], exclude: [phi_stopped=1]}
    - {quantity: "mean φ, DIL, trials that kept walking (rad/step)", published: "≈ 0.25 (Paper II Sect. IV-B)", value: 0.25, metric: phi_mean, where: [condition=DIL], exclude: [phi_stopped=1], stat: mean_sd, digits: 3}
    - {quantity: "mean φ, DIL (rad/step)", published: "≈ 0.25 (Paper II Sect. IV-B)", value: 0.25, metric: phi_mean, where: [condition=DIL], stat: mean_sd, digits: 3}
    - {quantity: "final φ, DIL, uncalibrated (rad/step)", published: "≈ 0.25 (Paper II Sect. IV-B)", value: 0.25, metric: final_phi, where: [condition=DIL_uncalibrated], stat: mean_sd, digits: 3}
    - {quantity: "mean φ, DIL, uncalibrated (rad/step)", published: "≈ 0.25 (Paper II Sect. IV-B)", value: 0.25, metric: phi_mean, where: [condition=DIL_uncalibrated], stat: mean_sd, digits: 3}
    - {quantity: "mean φ, AFDC (rad/step)", published: "—", metric: phi_mean, where: [condition=AFDC], stat: mean_sd, digits: 3}
    - {quantity: "mean φ, AFDC, uncalibrated (rad/step)", published: "—", metric: phi_mean, where: [condition=AFDC_uncalibrated], stat: mean_sd, digits: 3}
    - {quantity: "amplitude error, DIL, uncalibrated", published: "0.008 (Paper II Fig. 10)", value: 0.008, metric: amplitude_error, where: [condition=DIL_uncalibrated], stat: mean_sd}
    - {quantity: "amplitude error, AFDC, uncalibrated", published: "0.010 (Paper II Fig. 10)", value: 0.010, metric: amplitude_error, where: [condition=AFDC_uncalibrated], stat: mean_sd}
  figures:
    - {kind: timeseries, y: phi, file: phi_against_time, title: "phi (mean ± SD over trials); supply drop shaded"}
    - {kind: timeseries, y: tracking_error_filtered, file: error_against_time, title: "the adapter's tracking error (each condition's own form)"}
    - {kind: bars, y: cost_of_transport, file: cot, title: "CoT (mechanical)"}
    - {kind: bars, y: electrical_cost_of_transport, file: cot_electrical, title: "CoT (electrical, V·I of the servo model)"}
  notes: |
    **A prediction of the calibrated MORF.** The servos' top speed was
    fitted once, to the stand knee at 15.5 V (`studies/calibrate_morf_knee.yaml`);
    nothing else changed. `DIL`, `AFDC` and `DIL_fm` run the calibrated
    robot, `DIL_uncalibrated` and `AFDC_uncalibrated` the datasheet servo
    speed as before the calibration; AFDC runs with Paper II's learning rate 8 in
    both.

    **What the stance load changes.** The calibration moves the stand knee
    (E2, E3) but hardly moves walking φ (compare `DIL` with
    `DIL_uncalibrated` and `AFDC` with `AFDC_uncalibrated` above). On the
    stand, the error that reaches the bias first is the position loop's
    attenuation, which grows with the servo's back-EMF damping, the number
    the calibration changes. Walking, the stance load pushes the other way:
    below its knee the walking BC joint swings *more* than commanded (AFDC's
    negative amplitude error above; `python benchmarks/na_error_curves.py
    --preset e5` prints the walking error curve), so the error reaches the
    bias only where the gait's peak speed meets the servo's top speed under
    load, which the calibration lowers by a few per cent only. Our walking φ
    therefore stays above the stand's, where Paper II's falls below it
    (0.25 against 0.27): in the model the ground helps the BC swing in
    stance instead of loading it. Walking, the stance load is what separates the published 0.25 from
    the stand's 0.27: the summary table and the φ rows above show how far
    our walking φ falls below our stand knee.

    **Trials that stop at the φ floor.** The Paper II DIL does not settle
    on walking MORF: φ swings about its mean by a large fraction of it (the
    `phi_ripple` column). After the drop to 12.8 V a swing can reach the
    learner's floor φ_min = 0.03; there the BC joint moves only A·φ ≈ 0.009
    rad per step, the one-count sensor noise makes extrema of its own, the
    extracted amplitude collapses and the error stays far above the bias, so
    φ stays at the floor for the rest of the run and MORF all but stops
    (`phi_stopped` = 1; the extremum detector has no hysteresis). Which
    trials do so depends on their noise only (the "DIL runs that ended at
    the φ floor" row). A stopped trial walks a fraction of the distance at
    most of the power, so it dominates the DIL's mean CoT; the rows "…,
    trials that kept walking" leave those trials out, and say so in their
    row counts.

    **Electrical against mechanical CoT.** Paper II's CoT is electrical (the
    supply's V·I): 2.75 for the DIL and 2.90 for AFDC, AFDC the higher. Ours
    is computed both ways, `electrical_cost_of_transport` from the
    XM430-W350 datasheet model (copper loss, back-EMF power, standby) and
    the mechanical Σ|τ·ω| (`cost_of_transport`), each over the whole run.
    The "ordering of the … CoT" rows say whether AFDC's is above the DIL's.
    In our runs the DIL's φ swings (above) where AFDC's holds, and a
    swinging gait costs more per metre than a steady one near the same mean
    φ: that, not the mechanisms' error, sets our order (compare
    `mean_speed` and `mean_electrical_power` in the table).

    **The CoT depends on the plant step.** Power is computed from the
    logged torques and speeds, and the torque a servo applies depends on
    how soon its new target reaches the plant (one plant step after the
    tick). On MORF's 1/240 s step the walking CoT is not converged: `python
    benchmarks/cot_plant_step.py` runs the same AFDC walk on steps down to
    1/1920 s, and both CoTs fall with the step, the electrical one the more
    (it grows with the torque squared). Compare our CoT rows with the
    published ones with that in mind; the orderings compare runs on the same
    plant.

    **Where and why ours differs.** Published (Paper II Fig. 10, five trials on the physical MORF): mean
    tracking error 0.008 (DIL) against 0.010 (AFDC), CoT 2.75 against 2.90,
    and the DIL walking at φ ≈ 0.25. The rows above set our numbers from
    this run beside them. Why our walking φ is higher, with the
    numbers behind it (`python benchmarks/na_error_curves.py --preset e5`:
    the error curve of walking MORF without adaptation, the servo's speed
    against the speed the gait asks for), is written up in `docs/studies.md`
    (section E5).
