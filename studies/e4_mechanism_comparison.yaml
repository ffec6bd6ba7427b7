# E4 (SPEC 4; Paper I Figs. 10-18): NA, DL, AFDC (phase shift 0.2 pi) and DIL on
# MORF walking, the light sled leg and the heavy sled leg, with the Paper I
# protocol, 10 trials each.
#
#   morf-drake study studies/e4_mechanism_comparison.yaml --out results/e4 --workers 2
#
# Short variant (CI, tests/studies/test_e4.py): the light sled, two trials, 4 s, cut at 1.5-3 s:
#   morf-drake study studies/e4_mechanism_comparison.yaml --out /tmp/e4 --workers 1 \
#     --set seeds=2 --set base.duration=4 \
#     --set 'axes[0].values=[sled_light]' --set 'axes[1].values=[1.0]' --set 'axes[2].values=[0.08]' \
#     --set 'axes[3].values=[12.0]' --set 'axes[4].values=[[BC]]' --set 'axes[5].values=[0.28]' \
#     --set 'axes[6].values=[[{time: 1.5, reduction: 1.5}, {time: 3, reduction: 0}]]' \
#     --set record.window=4
#
# The protocol as Paper I states it (Sect. III; thesis text), and where we had
# to choose:
# * the same DL/DIL parameters on every robot: the Paper I set (SPEC 2.4) and
#   the bias 0.05; amplitude error (Papers I/II post-processing), fed back from
#   one BC joint: BC1 on MORF (Paper I's middle leg), BC on the sled legs;
# * 600 s; motor power reduced at 200 s, restored at 400 s: the current
#   limit lowered by 1.5 A on the sled legs' MX-106. Paper I modelled MORF's
#   joints as MX-106 too; our MORF carries its real XM430-W350 (nominal
#   current 2.69 A at 14.8 V against the MX-106's 3.84 A at 12 V), so MORF's
#   cut is the same fraction of the nominal current: 1.5 * 2.69 / 3.84 = 1.05 A
#   (1.5 A would leave an XM430 44 % of its torque instead of 61 %);
# * "the initial frequency for each experiment is set on the basis of the
#   converged frequency from the AFDC mechanism": phi0 per robot is AFDC's
#   mean phi over 100-200 s of a run with these settings (noise on, full
#   power): MORF 0.285, light sled 0.280, heavy sled 0.234 (rounded below);
# * joint-sensor noise: Gaussian, "a variance of 5.0e-2 radians", applied to
#   every joint angle the controller reads (the DIL's error and AFDC's
#   perturbation), taken literally as 0.05 rad^2; the motion and the metrics
#   below are computed from the true joint angles;
# * "the signals are low-pass filtered prior to calculation of the
#   amplitudes" (Paper I): the single-pole filter a = 0.9 of the reference
#   code on both the command and the measured signal before the amplitudes
#   (controller.tracking_error.signal_filter); the bias 0.05 is kept as
#   published, so it is read against filtered amplitudes (about 3 times
#   smaller at phi 0.3; docs/studies.md, E4, says what this does);
# * AFDC: Nachstedt's MORF/AMOS set (the model's default) with the phase
#   shift 0.2 pi; its phi range 0.03-0.6 as the learners'.
# Metrics, over the whole run (record.window = 600 s): amplitude_error (the
# Papers I/II tracking error from the true BC angle), forward_model_error
# (mean |target(n - d) - angle(n)| of that BC joint, the sample-wise error),
# cost_of_transport (SPEC 2.11), final_phi, distance and mean_speed.
#
# The tables and phi figures in docs/studies.md (E4) come from the results with
#   python benchmarks/e4_full_figures.py results/e4 --images docs/images
# Supply: sled legs 12 V, MORF 14.8 V (each robot's nominal; Paper I states none), with Paper I's current cut.
description: "E4: NA, DL, AFDC (0.2 pi) and DIL on MORF and both sled legs; Paper I protocol (600 s, power cut 200-400 s, joint-sensor noise, paper1 set, bias 0.05); 10 trials"
base:
  scenario: sled_light_none
  duration: 600.0
  set:
    - perturbations.sensor_noise_variance=0.05
    - perturbations.current=[]   # each robot's schedule is set by the axis below
    - "controller.tracking_error={joints: [BC], form: amplitude, signal_filter: 0.9}"
axes:
  # The robots, with what differs between them (zipped: one value per robot).
  - {key: robot.name, values: [sled_light, sled_heavy, morf], zip: robot}
  # Each robot's own defaults (the base file is the light sled's).
  - {key: robot.total_mass, values: [1.0, 2.5, 4.2], zip: robot}
  - {key: robot.friction, values: [0.08, 0.08, 1.0], zip: robot}
  - {key: robot.supply_voltage, values: [12.0, 12.0, 14.8], zip: robot}
  - {key: controller.tracking_error.joints, values: [[BC], [BC], [BC1]], zip: robot}
  - {key: controller.phi0, values: [0.28, 0.23, 0.29], zip: robot}
  - key: perturbations.current
    zip: robot
    values:
      - [{time: 200.0, reduction: 1.5}, {time: 400.0, reduction: 0.0}]
      - [{time: 200.0, reduction: 1.5}, {time: 400.0, reduction: 0.0}]
      - [{time: 200.0, reduction: 1.05}, {time: 400.0, reduction: 0.0}]
seeds: 10
seed: 4
conditions:
  # DIL first: a study stopped early has the mechanism the paper is about.
  - name: DIL
    set: ["controller.adaptation=!DualIntegralLearner {parameter_set: paper1, bias: 0.05, start_delay_steps: 150, phi_max: 0.6}"]
  - name: AFDC
    set: ["controller.adaptation=!Afdc {phase_shift: 0.6283185307179586, phi_min: 0.03, phi_max: 0.6}"]
  - name: DL
    set: ["controller.adaptation=!DualLearner {parameter_set: paper1, bias: 0.05, start_delay_steps: 150, phi_max: 0.6}"]
  - name: NA
    set: ["controller.adaptation=!NoAdaptation {}"]
record:
  window: 600.0
  timeseries: true
  columns: [phi, current_limit, tracking_error_filtered]
report:
  title: "E4 — NA, DL, AFDC and DIL on three robots under a power cut (Paper I protocol)"
  tables:
    - kind: summary
      by: condition
      group_by: [robot.name]
      metrics: [amplitude_error, forward_model_error, cost_of_transport, final_phi, phi_mean, distance, mean_speed]
    - kind: comparison
      metric: amplitude_error
      group_by: [robot.name]
    - kind: comparison
      metric: cost_of_transport
      group_by: [robot.name]
    - kind: comparison
      metric: final_phi
      group_by: [robot.name]
  # Published vs ours: Paper I's ordering per robot against ours, computed from results.csv.
  published:
    - {quantity: "ordering of the amplitude error", published: "NA > DL > AFDC > DIL (Paper I Figs. 10–18)", metric: amplitude_error, stat: order, order: [NA, DL, AFDC, DIL], group_by: [robot.name]}
    - {quantity: "ordering of the sample-wise BC error", published: "NA > DL > AFDC > DIL", metric: forward_model_error, stat: order, order: [NA, DL, AFDC, DIL], group_by: [robot.name]}
    - {quantity: "ordering of the CoT", published: "NA > DL > AFDC > DIL (Paper I Figs. 10–18)", metric: cost_of_transport, stat: order, order: [NA, DL, AFDC, DIL], group_by: [robot.name]}
    # An ordering won by a mechanism that stopped the gait is no win: φ and speed beside it.
    - {quantity: "final φ (rad/step)", published: "not printed (Figs. 10/13/16 plot φ; the DL/DIL start at AFDC's φ and may raise it)", metric: final_phi, stat: mean_sd, group_by: [robot.name, condition]}
    - {quantity: "mean speed", published: "not reported", metric: mean_speed, stat: mean_sd, group_by: [robot.name, condition]}
  figures:
    - {kind: timeseries, y: phi, where: [robot.name=sled_light], file: phi_light_sled, title: "light sled leg: phi (mean ± SD), power cut shaded"}
    - {kind: timeseries, y: phi, where: [robot.name=sled_heavy], file: phi_heavy_sled, title: "heavy sled leg: phi (mean ± SD), power cut shaded"}
    - {kind: timeseries, y: phi, where: [robot.name=morf], file: phi_morf, title: "MORF: phi (mean ± SD), power cut shaded"}
    - {kind: bars, y: forward_model_error, where: [robot.name=sled_light], file: error_light_sled, title: "light sled leg: BC tracking error"}
    - {kind: bars, y: cost_of_transport, where: [robot.name=sled_light], file: cot_light_sled, title: "light sled leg: CoT"}
  notes: |
    **Where and why ours differs.** Published (Paper I, Figs. 10–18; SPEC
    §4): tracking error and CoT ordered **NA > DL > AFDC > DIL** on all three
    robots, with low variance, the same DIL parameters for all robots. The
    ordering rows above give ours per robot, computed from this run's
    results, with the final φ and the speed of every mechanism beside them:
    a DIL that ends at its φ floor (0.03) has a small error and CoT because
    the robot barely moves, which is not Paper I's result. With the noise
    (variance 0.05 rad²) and the filter a = 0.9, the extracted sensor
    amplitude is set by the noise, so the error the DIL reads falls with φ
    and its set point is unstable: `python benchmarks/e4_noise_amplitude.py
    --error-curve` prints that curve. The write-up, with the noise-free
    measurements (bias sweep, AFDC's lock, noise levels:
    `benchmarks/na_error_curves.py --preset e4`,
    `benchmarks/e4_noise_levels.yaml`), is in `docs/studies.md` (section E4).
