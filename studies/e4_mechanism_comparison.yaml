# E4 (SPEC 4; Paper I Figs. 10-18): NA, DL, AFDC (phase shift 0.2 pi) and DIL on
# MORF walking, the light sled leg and the heavy sled leg, with the Paper I
# protocol, 10 trials each; and what the published ordering needs: both
# readings of Paper I's noise, an amplitude reading that survives it (DIL_rms),
# the DIL's bias swept, and MORF with Paper I's MX-106 servos.
#
#   morf-drake study studies/e4_mechanism_comparison.yaml --out results/e4 --workers 2
#
# (4 robots x 2 noise readings x (4 biases x 2 DIL readings + AFDC, DL, NA) x
# 10 trials of 600 s: 880 runs.) The bounded variant docs/studies.md (E4)
# reports, sized for a shared two-core machine: 1 trial of 45 s, the cut at
# 15-30 s, biases 0.005 and 0.05 (56 runs):
#   morf-drake study studies/e4_mechanism_comparison.yaml --out results/e4_45s --workers 2 \
#     --set seeds=1 --set base.duration=45 --set record.window=45 \
#     --set 'axes[9].values=[0.005, 0.05]' \
#     --set 'axes[6].values=[[{time: 15, reduction: 1.5}, {time: 30, reduction: 0}], [{time: 15, reduction: 1.5}, {time: 30, reduction: 0}], [{time: 15, reduction: 1.05}, {time: 30, reduction: 0}], [{time: 15, reduction: 1.5}, {time: 30, reduction: 0}]]'
#
# Short variant (CI, tests/studies/test_e4.py): the light sled, two trials, 4 s, cut at 1.5-3 s,
# the literal noise reading and the published bias only:
#   morf-drake study studies/e4_mechanism_comparison.yaml --out /tmp/e4 --workers 1 \
#     --set seeds=2 --set base.duration=4 \
#     --set 'axes[0].values=[sled_light]' --set 'axes[1].values=[1.0]' --set 'axes[2].values=[0.08]' \
#     --set 'axes[3].values=[12.0]' --set 'axes[4].values=[[BC]]' --set 'axes[5].values=[0.28]' \
#     --set 'axes[6].values=[[{time: 1.5, reduction: 1.5}, {time: 3, reduction: 0}]]' \
#     --set 'axes[7].values=[MX-106]' --set 'axes[8].values=[0.05]' --set 'axes[9].values=[0.05]' \
#     --set record.window=4
#
# The protocol as Paper I states it (Sect. III; thesis text), and where we had
# to choose:
# * the same DL/DIL parameters on every robot: the Paper I set (SPEC 2.4) and
#   the bias 0.05; amplitude error (Papers I/II post-processing), fed back from
#   one BC joint: BC1 on MORF (Paper I's middle leg), BC on the sled legs;
# * 600 s; motor power reduced at 200 s, restored at 400 s: the current
#   limit lowered by 1.5 A on the sled legs' MX-106. Paper I modelled MORF's
#   joints as MX-106 too: the robot "morf, MX-106" is that model (robot.servo,
#   12 V and the 1.5 A cut of the sled legs); "morf" carries the real
#   robot's XM430-W350 (nominal current 2.69 A at 14.8 V against the MX-106's
#   3.84 A at 12 V), so its cut is the same fraction of the nominal current:
#   1.5 * 2.69 / 3.84 = 1.05 A (1.5 A would leave an XM430 44 % of its torque
#   instead of 61 %);
# * "the initial frequency for each experiment is set on the basis of the
#   converged frequency from the AFDC mechanism": phi0 per robot is AFDC's
#   mean phi over 100-200 s of a run with these settings (noise on, full
#   power): MORF 0.285, light sled 0.280, heavy sled 0.234 (rounded below);
#   MORF with MX-106 starts at MORF's 0.29 (not measured separately);
# * joint-sensor noise: Gaussian, "a variance of 5.0e-2 radians", applied to
#   every joint angle the controller reads (the DIL's error and AFDC's
#   perturbation); the motion and the metrics below are computed from the
#   true joint angles. The sentence has two readings, both run (axis 8):
#   variance 0.05 rad^2 (sigma 0.224 rad, as written) and sigma 0.05 rad
#   (variance 0.0025 rad^2, if "radians" names the unit of the deviation);
# * "the signals are low-pass filtered prior to calculation of the
#   amplitudes" (Paper I): the single-pole filter a = 0.9 of the reference
#   code on both the command and the measured signal before the amplitudes
#   (controller.tracking_error.signal_filter); the bias 0.05 is kept as
#   published, so it is read against filtered amplitudes (about 3 times
#   smaller at phi 0.3; docs/studies.md, E4, says what this does);
# * the amplitudes: DIL and DL read them as Paper I's post-processing unit
#   does (extremum: the latest maximum and minimum); DIL_rms reads them from
#   the waveform over the last CPG period (sqrt 2 * RMS;
#   controller.tracking_error.amplitude_reading), which noise cannot fool
#   with spurious extrema;
# * the bias sweep (axis 9, DIL and DIL_rms only): 0.005, 0.01, 0.02 and the
#   published 0.05; the report gives, per robot and noise, the largest bias
#   at which the DIL's error is below AFDC's;
# * a run whose final phi is at the adapter's clamp (0.03 or 0.6) has stopped
#   the gait or run away (phi_stopped = 1): the orderings leave it out and
#   say how many;
# * AFDC: Nachstedt's MORF/AMOS set (the model's default) with the phase
#   shift 0.2 pi; its phi range 0.03-0.6 as the learners'.
# Metrics, over the whole run (record.window = 600 s): amplitude_error (the
# Papers I/II tracking error from the true BC angle), forward_model_error
# (mean |target(n - d) - angle(n)| of that BC joint, the sample-wise error),
# cost_of_transport (mechanical, SPEC 2.11), electrical_cost_of_transport
# (the servos' supply power from the datasheet model, morf_drake.robots.servo;
# Paper I does not say which it plotted), final_phi, phi_stopped, distance
# and mean_speed.
#
# The tables and phi figures in docs/studies.md (E4) come from the results with
#   python benchmarks/e4_full_figures.py results/e4 --images docs/images
# Supply: sled legs 12 V, MORF 14.8 V (each robot's nominal; Paper I states none), with Paper I's current cut.
description: "E4: NA, DL, AFDC (0.2 pi) and DIL on MORF (XM430 and Paper I's MX-106) and both sled legs; Paper I protocol (600 s, power cut 200-400 s, joint-sensor noise in both readings, paper1 set, bias swept 0.005-0.05, extremum and RMS amplitude readings); 10 trials"
base:
  scenario: sled_light_none
  duration: 600.0
  set:
    - perturbations.sensor_noise_variance=0.05
    - perturbations.current=[]   # each robot's schedule is set by the axis below
    - "controller.tracking_error={joints: [BC], form: amplitude, signal_filter: 0.9}"
axes:
  # The robots, with what differs between them (zipped: one value per robot;
  # the fourth is MORF with MX-106 servos, axis 7).
  - {key: robot.name, values: [sled_light, sled_heavy, morf, morf], zip: robot}
  # Each robot's own defaults (the base file is the light sled's).
  - {key: robot.total_mass, values: [1.0, 2.5, 4.2, 4.2], zip: robot}
  - {key: robot.friction, values: [0.08, 0.08, 1.0, 1.0], zip: robot}
  - {key: robot.supply_voltage, values: [12.0, 12.0, 14.8, 12.0], zip: robot}
  - {key: controller.tracking_error.joints, values: [[BC], [BC], [BC1], [BC1]], zip: robot}
  - {key: controller.phi0, values: [0.28, 0.23, 0.29, 0.29], zip: robot}
  - key: perturbations.current
    zip: robot
    values:
      - [{time: 200.0, reduction: 1.5}, {time: 400.0, reduction: 0.0}]
      - [{time: 200.0, reduction: 1.5}, {time: 400.0, reduction: 0.0}]
      - [{time: 200.0, reduction: 1.05}, {time: 400.0, reduction: 0.0}]
      - [{time: 200.0, reduction: 1.5}, {time: 400.0, reduction: 0.0}]
  - {key: robot.servo, values: [MX-106, MX-106, XM430-W350, MX-106], zip: robot}   # the sled legs' own, MORF's own, Paper I's
  # "A variance of 5.0e-2 radians": variance 0.05 rad^2, or sigma 0.05 rad.
  - {key: perturbations.sensor_noise_variance, values: [0.05, 0.0025]}
  # The DIL's bias (Paper I: 0.05), for the DIL conditions only.
  - {key: controller.adaptation.bias, values: [0.005, 0.01, 0.02, 0.05], conditions: [DIL, DIL_rms]}
seeds: 10
seed: 4
conditions:
  # The references first (AFDC, NA), then the DIL's two readings, then the DL:
  # a run stopped early still has what the DIL is compared with.
  - name: AFDC
    set: ["controller.adaptation=!Afdc {phase_shift: 0.6283185307179586, phi_min: 0.03, phi_max: 0.6}"]
  - name: NA
    set: ["controller.adaptation=!NoAdaptation {}"]
  - name: DIL_rms
    set: ["controller.adaptation=!DualIntegralLearner {parameter_set: paper1, bias: 0.05, start_delay_steps: 150, phi_max: 0.6}", controller.tracking_error.amplitude_reading=rms]
  - name: DIL
    set: ["controller.adaptation=!DualIntegralLearner {parameter_set: paper1, bias: 0.05, start_delay_steps: 150, phi_max: 0.6}"]
  - name: DL
    set: ["controller.adaptation=!DualLearner {parameter_set: paper1, bias: 0.05, start_delay_steps: 150, phi_max: 0.6}"]
record:
  window: 600.0
  timeseries: true
  columns: [phi, current_limit, tracking_error_filtered]
report:
  # The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
  scoreboard:
    id: E4
    title: "NA, DL, AFDC, DIL on three robots under a power cut"
    verdict: not reproduced
    reason: "with the papers' extremum reading every DIL run ends at a φ clamp (the gait stopped or ran away), at both noise readings and both biases; only the RMS reading with a bias far below 0.05 gives a DIL under AFDC, on some robots (MORF with XM430 or MX-106 servos, the light sled at σ 0.05; not the heavy sled); with the RMS reading at β 0.05 the DIL runs away (bounded run, 56 runs of 45 s, 1 trial: docs/e4_bounded_run/report.md)"
    published: "tracking error and CoT ordered NA > DL > AFDC > DIL on every robot (Paper I Figs. 10–18)"
    results: e4_45s
    rows: ["ordering of the amplitude error", "ordering of the electrical CoT", "largest β with the DIL's amplitude error below AFDC's", "DIL runs ended at a φ clamp"]
    command: "morf-drake study studies/e4_mechanism_comparison.yaml --out results/e4_45s --workers 2 --set seeds=1 --set base.duration=45 ... (the bounded variant in the file's header)"
  title: "E4 — NA, DL, AFDC and DIL on four robots under a power cut (Paper I protocol), both noise readings, bias swept"
  tables:
    - kind: summary
      by: condition
      group_by: [robot.name, robot.servo, perturbations.sensor_noise_variance, controller.adaptation.bias]
      metrics: [amplitude_error, forward_model_error, cost_of_transport, electrical_cost_of_transport, final_phi, phi_stopped, mean_speed]
  # Published vs ours: Paper I's ordering per robot and noise against ours, computed from
  # results.csv at the published bias 0.05 (the non-DIL conditions have no bias); runs that
  # ended at a phi clamp are left out and counted.
  published:
    - {quantity: "ordering of the amplitude error", published: "NA > DL > AFDC > DIL (Paper I Figs. 10–18)", metric: amplitude_error, stat: order, order: [NA, DL, AFDC, DIL], where: ["condition=NA,DL,AFDC,DIL"], exclude: [phi_stopped=1, controller.adaptation.bias=0.005, controller.adaptation.bias=0.01, controller.adaptation.bias=0.02], group_by: [robot.name, robot.servo, perturbations.sensor_noise_variance]}
    - {quantity: "ordering of the amplitude error, RMS reading", published: "NA > DL > AFDC > DIL (Paper I Figs. 10–18)", metric: amplitude_error, stat: order, order: [NA, DL, AFDC, DIL_rms], where: ["condition=NA,DL,AFDC,DIL_rms"], exclude: [phi_stopped=1, controller.adaptation.bias=0.005, controller.adaptation.bias=0.01, controller.adaptation.bias=0.02], group_by: [robot.name, robot.servo, perturbations.sensor_noise_variance]}
    - {quantity: "ordering of the sample-wise BC error", published: "NA > DL > AFDC > DIL", metric: forward_model_error, stat: order, order: [NA, DL, AFDC, DIL], where: ["condition=NA,DL,AFDC,DIL"], exclude: [phi_stopped=1, controller.adaptation.bias=0.005, controller.adaptation.bias=0.01, controller.adaptation.bias=0.02], group_by: [robot.name, robot.servo, perturbations.sensor_noise_variance]}
    - {quantity: "ordering of the mechanical CoT", published: "NA > DL > AFDC > DIL (Paper I Figs. 10–18)", metric: cost_of_transport, stat: order, order: [NA, DL, AFDC, DIL], where: ["condition=NA,DL,AFDC,DIL"], exclude: [phi_stopped=1, controller.adaptation.bias=0.005, controller.adaptation.bias=0.01, controller.adaptation.bias=0.02], group_by: [robot.name, robot.servo, perturbations.sensor_noise_variance]}
    - {quantity: "ordering of the electrical CoT", published: "NA > DL > AFDC > DIL (Paper I Figs. 10–18)", metric: electrical_cost_of_transport, stat: order, order: [NA, DL, AFDC, DIL], where: ["condition=NA,DL,AFDC,DIL"], exclude: [phi_stopped=1, controller.adaptation.bias=0.005, controller.adaptation.bias=0.01, controller.adaptation.bias=0.02], group_by: [robot.name, robot.servo, perturbations.sensor_noise_variance]}
    # The bias sweep: below which bias the DIL's amplitude error is under AFDC's.
    - {quantity: "largest β with the DIL's amplitude error below AFDC's", published: "0.05 (Paper I: the DIL's error is below AFDC's at its bias 0.05)", metric: amplitude_error, stat: threshold, x: controller.adaptation.bias, reference: AFDC, where: ["condition=DIL,AFDC"], exclude: [phi_stopped=1], group_by: [robot.name, robot.servo, perturbations.sensor_noise_variance]}
    - {quantity: "largest β with the DIL's amplitude error below AFDC's, RMS reading", published: "0.05 (as above)", metric: amplitude_error, stat: threshold, x: controller.adaptation.bias, reference: AFDC, where: ["condition=DIL_rms,AFDC"], exclude: [phi_stopped=1], group_by: [robot.name, robot.servo, perturbations.sensor_noise_variance]}
    # An ordering won by a mechanism that stopped the gait is no win: φ and speed beside it.
    - {quantity: "final φ (rad/step)", published: "not printed (Figs. 10/13/16 plot φ; the DL/DIL start at AFDC's φ and may raise it)", metric: final_phi, stat: mean_sd, group_by: [robot.name, robot.servo, perturbations.sensor_noise_variance, condition, controller.adaptation.bias]}
    - {quantity: "mean speed", published: "not reported", metric: mean_speed, stat: mean_sd, group_by: [robot.name, robot.servo, perturbations.sensor_noise_variance, condition, controller.adaptation.bias]}
    # A DIL that stops the gait is no win: how many did, per bias.
    - {quantity: "DIL runs ended at a φ clamp (fraction)", published: "none (Paper I: the DIL adapts through the cut and recovers)", metric: phi_stopped, stat: mean, where: ["condition=DIL,DIL_rms"], group_by: [condition, robot.name, robot.servo, perturbations.sensor_noise_variance, controller.adaptation.bias]}
  figures:
    - {kind: timeseries, y: phi, where: [robot.name=sled_light, perturbations.sensor_noise_variance=0.05], file: phi_light_sled, title: "light sled leg, variance 0.05 rad²: phi (mean ± SD), power cut shaded"}
    - {kind: timeseries, y: phi, where: [robot.name=sled_heavy, perturbations.sensor_noise_variance=0.05], file: phi_heavy_sled, title: "heavy sled leg, variance 0.05 rad²: phi (mean ± SD), power cut shaded"}
    - {kind: timeseries, y: phi, where: [robot.name=morf, perturbations.sensor_noise_variance=0.05], file: phi_morf, title: "MORF (both servo types), variance 0.05 rad²: phi (mean ± SD), power cut shaded"}
    - {kind: timeseries, y: phi, where: [perturbations.sensor_noise_variance=0.0025], file: phi_sigma_0_05, title: "every robot, σ = 0.05 rad: phi (mean ± SD), power cut shaded"}
    - {kind: bars, y: electrical_cost_of_transport, where: [robot.name=sled_light], file: cot_light_sled, title: "light sled leg: electrical CoT"}
  notes: |
    **What this study shows, and whose it is.** Published (Paper I, Figs.
    10–18; SPEC §4): tracking error and CoT ordered **NA > DL > AFDC > DIL**
    on all three robots, with low variance, the same DIL parameters for all
    robots. The rows above give ours per robot and noise reading, computed
    from this run's results, with the runs that ended at a φ clamp left out
    and counted.

    * *The model*: a DIL settles where its error equals its bias β, so with
      β = 0.05 its steady amplitude error is β by construction; AFDC's error
      at lock is a property of the robot and the filter (the summary table
      gives it). The DIL can only order below AFDC when β is below AFDC's
      lock error: the threshold rows give the largest swept β at which it
      is, per robot and noise.
    * *The protocol*: Paper I's noise sentence has two readings; with
      variance 0.05 rad² (σ 0.224 rad) the filtered sensor amplitude is set
      by the noise and the extremum reading sees spurious half cycles, with
      σ = 0.05 rad much less so. The RMS reading (DIL_rms) reads the
      amplitude from every sample of the last period instead of two extrema.
    * *The thesis*: Paper I reports the DIL below AFDC at β = 0.05 and a DIL
      that follows the power cut and recovers; a DIL that settles at
      ε = β cannot have an error below an AFDC whose error is below β. Which
      of the two statements the physics keeps is what the threshold rows
      and the stopped counts show.

    The write-up with the earlier measurements is in `docs/studies.md`
    (section E4).
