# E14 (Paper V Figs. 3-4): learned CPG-RBF motor patterns (base Wb0, steering
# Wb1 on the IMU heading error, step climbing Wb2 on the binary optic
# distance sensor) on Paper V's course, with the DIL adapting the CPG
# frequency online, against fixed 0.30 Hz and fixed 1.6 Hz; 10 trials each.
#
# Full run (the policy: base + direction + obstacle modules learned by the
# bundled tasks paper5_base, paper5_steering, paper5_step, the learning study
# studies/e14_patterns.yaml:
#   morf-drake learn studies/e14_patterns.yaml --out results/e14_patterns --workers 2 --seeds 1
# compose them with
#   python studies/e12_obstacle_course/reference_policy.py --out results/e14_policy.json \
#     --base results/e14_patterns/base/seed_1/policy_final.json \
#     --module direction=results/e14_patterns/steering/seed_1/policy_final.json \
#     --module obstacle=results/e14_patterns/step/seed_1/policy_final.json
# then; a relative controller.policy.file is taken from this file's folder,
# hence $PWD)
#   morf-drake study studies/e14_course.yaml --out results/e14 --workers 2 \
#     --set "base.set=[controller.policy.file=$PWD/results/e14_policy.json]"
#   python studies/e14_course_figures.py results/e14
# Without a policy the base is the designed gait and the modules have zero
# weights (the skeleton: the course, the slow stretch, the three conditions
# and every measure run, but nothing is learned).
#
# Short variant (CI, tests/studies/test_e14.py): one trial per condition, 2 s:
#   morf-drake study studies/e14_course.yaml --out /tmp/e14 --workers 1 \
#     --set base.duration=2 --set seeds=1
#
# Protocol and where we chose (the thesis gives no course dimensions):
# * the course: morf_drake.robots.course.StepCourse (1.5 m straight, a wall
#   steered around by four waypoints, the 1.5 m slow stretch right after the
#   detour, three 0.04 m steps of 0.5 m treads); the steering module's target
#   is the path point 0.4 m ahead of the body (its heading error is the
#   "heading error" measure);
# * the slow stretch: perturbations.servo_slowdowns over the course's slow
#   zone by path position (3.342-4.842 m), the servos' no-load velocity times
#   0.7 with the stall torque kept (morf_drake.robots.course);
# * the DIL: Paper V's set (SPEC 2.4, bias 0.02), the forward-model error of
#   BC0 with the identified delay (forward_model_delay null -> 2 steps,
#   studies/e14_delay), from phi0 = 0.01 pi (the learning frequency);
# * the trials differ by joint-sensor noise of one encoder count
#   (2.4e-6 rad^2, seeded by the trial), as E5's do;
# * CoT as Paper V: P/(m g v), P = mean sum |torque x joint velocity|,
#   m = 4.2 kg, g = 9.82, v the speed along the path until the finish
#   (course_cost_of_transport); the raw tracking error is mean |c(n-d) - q(n)|
#   of BC0 (no bias, no filter: mean_tracking_error);
# * stuck: while climbing step k (body x within 0.3 m of its edge), a span of
#   >= 2 s with < 0.02 m of progress along the path (metrics.stuck_mask).
description: "E14: Paper V's course with learned patterns; DIL against fixed 0.30 Hz and 1.6 Hz, slow servos over 1.5 m, three steps; 10 trials"
base:
  yaml: |
    description: E14 Paper V course
    duration: 150.0
    controller:
      pattern: cpg_rbf
      phi0: 0.031415926535897934
      hold_time: 1.0
      policy: {file: ""}
      tracking_error: {joints: [BC0], form: forward_model, forward_model_delay: null}
    environments: [{preset: course}]
    module_sensing: true
    perturbations:
      sensor_noise_variance: 2.4e-6
      servo_slowdowns: [{start: 3.3422205101855957, end: 4.842220510185596, factor: 0.7}]
seeds: 10
conditions:
  - name: DIL
    set: ["controller.adaptation=!DualIntegralLearner {parameter_set: paper5}"]
  - name: fixed_0.30Hz
    set: [controller.phi0=0.031415926535897934]
  - name: fixed_1.6Hz
    set: [controller.phi0=0.16755160819145562]
record:
  timeseries: true
  columns: [phi, frequency_hz, tracking_error, tracking_error_filtered, path_position, course_zone, course_step, servo_extra_damping, heading_error, body_x, body_y, body_z]
report:
  title: "E14 — learned patterns with online frequency adaptation on Paper V's course (Paper V Figs. 3-4)"
  tables:
    - kind: summary
      by: condition
      metrics: [course_cost_of_transport, mean_tracking_error, mean_abs_heading_error, mean_abs_roll, mean_abs_pitch, course_slippage, time_to_finish, stuck_fraction, final_frequency]
  published:
    - {quantity: "ordering of the CoT", published: "0.30 Hz > 1.6 Hz > DIL (Paper V Fig. 4A)", metric: course_cost_of_transport, stat: order, order: [fixed_0.30Hz, fixed_1.6Hz, DIL]}
    - {quantity: "ordering of the raw tracking error", published: "1.6 Hz > DIL > 0.30 Hz (Fig. 4B)", metric: mean_tracking_error, stat: order, order: [fixed_1.6Hz, DIL, fixed_0.30Hz]}
    - {quantity: "ordering of the heading error", published: "1.6 Hz > 0.30 Hz > DIL (Fig. 4C)", metric: mean_abs_heading_error, stat: order, order: [fixed_1.6Hz, fixed_0.30Hz, DIL]}
    - {quantity: "ordering of the roll", published: "1.6 Hz > DIL > 0.30 Hz (Fig. 4D)", metric: mean_abs_roll, stat: order, order: [fixed_1.6Hz, DIL, fixed_0.30Hz]}
    - {quantity: "ordering of the tilt", published: "1.6 Hz > DIL > 0.30 Hz (Fig. 4E)", metric: mean_abs_pitch, stat: order, order: [fixed_1.6Hz, DIL, fixed_0.30Hz]}
    - {quantity: "steps stuck on, fixed 1.6 Hz", published: "66.67 % (Paper V Sect. 3.3)", value: 0.6667, metric: stuck_fraction, where: [condition=fixed_1.6Hz], stat: mean_sd}
    - {quantity: "steps stuck on, DIL", published: "never (0 %)", value: 0.0, metric: stuck_fraction, where: [condition=DIL], stat: mean_sd}
    - {quantity: "final frequency, DIL (Hz)", published: "1.13 Hz on straight walking (Fig. 3D)", value: 1.13, metric: final_frequency, where: [condition=DIL], stat: mean_sd}
  figures:
    - {kind: timeseries, y: frequency_hz, file: frequency, title: "CPG frequency (Hz); slow stretch by path position"}
    - {kind: timeseries, y: tracking_error_filtered, file: tracking_error, title: "tracking error (filtered)"}
    - {kind: timeseries, y: path_position, file: progress, title: "path position (m)"}
    - {kind: bars, y: course_cost_of_transport, file: cot, title: "CoT (P / m g v, Paper V)"}
    - {kind: bars, y: mean_tracking_error, file: raw_tracking_error, title: "raw tracking error (rad)"}
    - {kind: bars, y: stuck_fraction, file: stuck, title: "fraction of the three steps stuck on"}
