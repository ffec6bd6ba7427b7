# E12 (Paper IV Fig. 4): the base and the three primitive modules (obstacle
# reflex, body posture, directional) traverse an obstacle course; the
# obstacle module is switched off mid-run (a head distance-sensor fault) and
# on again. Report: studies/e12_obstacle_course.md.
#
# Full run, with the reference implementation's learned base and modules
# (read from the reference folder at run time, see the script):
#   python studies/e12_obstacle_course/reference_policy.py --out results/e12_policy.json
#   morf-drake study studies/e12_obstacle_course.yaml --out results/e12 --workers 2 \
#     --set 'base.set=[controller.policy.file=results/e12_policy.json]'
# (a relative policy path is taken from the current folder: give it absolute
# if the study runs elsewhere.)
#
# Short variant (CI, tests/studies/test_e12.py): the designed gait with the
# three modules at zero weights, 3 s, the fault from 1 s to 2 s:
#   morf-drake study studies/e12_obstacle_course.yaml --out /tmp/e12 --workers 1 \
#     --set base.duration=3 --set seeds=1 \
#     --set 'conditions=[{name: fault, set: ["perturbations.modules=[{module: obstacle, start: 1.0, end: 2.0, enabled: false}]"]}]'
#
# The course (morf_drake.robots.course.OBSTACLE_COURSE): a 0.04 m plate from
# x = 0.6 to 1.8 m (the obstacle reflex), then a 0.04 m strip under the right
# legs from x = 2.2 to 3.4 m (body posture), and a target 5 m ahead, 0.1 rad
# to the right, there from the start (directional locomotion). The thesis
# gives no dimensions; these are the E10 environments placed one after the
# other. The fault: the obstacle module off from 12 s to 24 s (Paper IV:
# "temporarily broken" for two of eight snapshots), while MORF is at the
# plate. Paper IV then steered MORF around the obstacle by a given path; here
# the course has no detour path (the directional module keeps the target), so
# the measure is whether the rest keeps working: MORF keeps walking, the
# posture and direction modules keep acting, and the obstacle module acts
# again after it is re-enabled.
description: "E12: base + obstacle reflex + body posture + directional modules on an obstacle course; the obstacle module switched off from 12 s to 24 s"
base:
  yaml: |
    description: E12 obstacle course
    duration: 40.0
    controller:
      pattern: cpg_rbf
      phi0: 0.0471238898038469
      hold_time: 1.0
      warmup_steps: 450
      policy: {file: ""}
    environments: [{preset: obstacle_course}]
    module_sensing: true
seeds: 1
conditions:
  - name: all_modules
    set: []
  - name: obstacle_fault
    set: ["perturbations.modules=[{module: obstacle, start: 12.0, end: 24.0, enabled: false}]"]
  # The fault while the front legs climb onto the plate (they reach it at about 5 s).
  - name: obstacle_fault_climb
    set: ["perturbations.modules=[{module: obstacle, start: 4.0, end: 12.0, enabled: false}]"]
record:
  timeseries: true
  columns: [body_x, body_y, body_z, body_roll, heading_error, head_detection, sensor_obstacle_0, sensor_tilt_3, sensor_direction_0]
  metrics: [distance, mean_speed, heading_error, mean_abs_roll, mean_abs_pitch, cost_of_transport, slippage]
report:
  title: "E12 — the primitive modules on an obstacle course, with an obstacle-sensor fault (Paper IV Fig. 4)"
  tables:
    - kind: summary
      by: condition
      metrics: [distance, mean_speed, heading_error, mean_abs_roll, cost_of_transport]
  published:
    - {quantity: "distance walked, all modules (m)", published: "the course completed (Paper IV Fig. 4a)", metric: distance, where: [condition=all_modules], stat: mean_sd}
    - {quantity: "distance walked, obstacle module off 12-24 s (m)", published: "the course completed on the other modules", metric: distance, where: [condition=obstacle_fault], stat: mean_sd}
    - {quantity: "distance walked, obstacle module off 4-12 s, at the climb (m)", published: "(Paper IV: MORF steered around the obstacle instead)", metric: distance, where: [condition=obstacle_fault_climb], stat: mean_sd}
  figures:
    - {kind: timeseries, y: body_x, file: body_x, title: "body x (m); fault 12-24 s (obstacle_fault), 4-12 s (obstacle_fault_climb)"}
    - {kind: timeseries, y: body_z, file: body_z, title: "body height (m): the climb onto the plate"}
    - {kind: timeseries, y: sensor_obstacle_0, file: obstacle_sensor, title: "obstacle module input S (front left leg)"}
    - {kind: timeseries, y: body_roll, file: roll, title: "body roll (rad)"}
