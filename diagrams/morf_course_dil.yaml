description: MORF on Paper V's course (wall, slow servo stretch, three steps) with the DIL on a CPG-RBF pattern
# E14's course (morf_drake.robots.course.StepCourse). The pattern is the
# designed gait with the steering (direction) and step-climbing (obstacle)
# modules wired to their sensors; give learned weights with
# controller.policy.file (e.g. a policy composed from the paper5_* tasks,
# see studies/e14_course.yaml). The servos' maximum velocity is 30 % lower
# over the slow stretch, by path position. Replay with the course in view:
#   morf-drake run morf_course_dil --out results/course --html results/course/replay.html
duration: 60.0
robot:
  name: morf
controller:
  pattern: cpg_rbf
  phi0: 0.031415926535897934
  hold_time: 1.0
  tracking_error: {joints: [BC0], form: forward_model, forward_model_delay: null}
  adaptation: !DualIntegralLearner {parameter_set: paper5}
environments: [{preset: course}]
module_sensing: true
perturbations:
  servo_slowdowns: [{start: 3.3422205101855957, end: 4.842220510185596, factor: 0.7}]
