# Unit, allowed range and meaning of every scenario field, by dotted key (the
# schema in morf_drake/scenario/schema.py gives types and defaults). `range` is the
# interval validate_scenario enforces for every robot (tests/docs probes it);
# `allowed` says in words what depends on the robot or on other fields;
# `choices` names the tuple listing the options (docs_gen: the schema or its system).
# Variants of controller.adaptation are keyed controller.adaptation!Tag.field;
# !DualIntegralLearner has the fields of !DualLearner.

description:
  unit: ""
  doc: one line shown by `morf-drake list` and in figures
duration:
  unit: s
  doc: simulated time
  range: (0, 3600]
seed:
  unit: ""
  doc: seeds every stochastic part (sensor noise)
  range: '[0, 2147483647]'
robot.name:
  unit: ""
  doc: which robot
  choices: ROBOTS
robot.time_step:
  unit: s
  doc: 'plant step; null: the robot''s measured one (MORF 1/240, sled legs 0.004, GummiArm 0.002)'
  range: '[1e-5, 1/60]'
robot.total_mass:
  unit: kg
  doc: 'MORF: the whole robot (null: 4.2); sled legs: the body (null: 1.0 / 2.5)'
  allowed: MORF [2, 20], sled legs [0.1, 20]; not for the GummiArm
robot.friction:
  unit: ""
  doc: Coulomb μ of MORF's ground, or of a sled leg's skid on the floor
  allowed: 'MORF [0, 10] (0: frictionless), sled legs (0, 2); not for the GummiArm'
robot.supply_voltage:
  unit: V
  doc: 'nominal servo supply; null: MORF 14.8, sled legs 12, GummiArm 12'
  allowed: 'the servos'' supply range: MORF 10–16, sled legs 10–14.8, GummiArm 10–12'
robot.on_stand:
  unit: ""
  doc: body held in the air, legs free
robot.middle_legs_lifted:
  unit: ""
  doc: 'MORF-D: the middle legs lifted'
robot.terrain:
  unit: ""
  doc: the ground
  choices: TERRAINS
robot.servo:
  unit: ""
  doc: "servo type of every joint of MORF or a sled leg (null: the robot's own, MORF XM430-W350, sled legs MX-106)"
  choices: SERVO_CHOICES
robot.plant:
  unit: ""
  doc: "Drake's MultibodyPlantConfig of the robot's plant (null: the robot's own); a field left out, in the file or by a dotted robot.plant.X override, keeps the robot's own value (MORF: its step, point contact, its contact approximation and output sampling), not Drake's default; robot.time_step, when set, takes precedence over its time_step, which must be in [1e-5, 1/60] s; the resolved scenario.yaml writes every field used"
robot.bc_amplitude:
  unit: rad
  doc: "MORF's walking-gait BC swing (pattern cpg and the designed CPG-RBF gait); null: 0.30 (our own choice)"
  range: (0, 0.384]
  allowed: MORF only
robot.servo_speed_scale:
  unit: ""
  doc: "the servos' top-speed derating: factor on the datasheet no-load speeds at every supply, stall torques unchanged; null: the calibrated default (studies/calibrate_morf_knee.yaml); 1: the datasheet (before the calibration)"
  range: (0, 1]
  allowed: MORF only
controller.pattern:
  unit: ""
  doc: 'cpg: the robot''s CPG gait (morf_drake.robots.gaits); cpg_rbf: RBF premotor + motor layer'
  choices: PATTERNS
controller.phi0:
  unit: rad/step
  doc: initial φ (f ≈ φ·60/2π Hz)
  range: (0, π)
  allowed: and within the adaptation's phi_min..phi_max
controller.alpha:
  unit: ""
  doc: 'SO(2) α: the oscillation dies out for α ≤ 1'
  range: (1, 2]
controller.warmup_steps:
  unit: steps
  doc: CPG steps run before t = 0 (SO(2) mechanisms only)
  range: '[0, 100000]'
controller.hold_time:
  unit: s
  doc: the body is held fixed for this long at the start
  range: '[0, 3600]'
controller.policy.file:
  unit: ""
  doc: 'project policy or reference JSON; relative to the scenario file, or reference:REL inside the reference folder; empty: the designed gait'
controller.policy.encoding:
  unit: ""
  doc: weight sharing across legs
  choices: ENCODINGS
controller.policy.kernels:
  unit: ""
  doc: RBF kernels H
  range: '[2, 200]'
controller.policy.sigma2:
  unit: ""
  doc: RBF width σ²
  range: (0, 1]
controller.policy.skip_if_missing:
  unit: ""
  doc: an absent policy file skips the run (exit status 3) instead of failing
controller.tracking_error.joints:
  unit: ""
  doc: 'fed-back joints (sled legs: [BC])'
  allowed: at least one of the robot's joints
controller.tracking_error.form:
  unit: ""
  doc: forward_model (Paper V) or amplitude (Papers I/II)
  choices: ERROR_FORMS
controller.tracking_error.forward_model_delay:
  unit: steps
  doc: 'forward-model delay d; null: the robot''s identified (2)'
  range: '[0, 60]'
controller.tracking_error.forward_model_gain:
  unit: ""
  doc: expected / commanded amplitude
  range: (0, 2]
controller.tracking_error.filter:
  unit: ""
  doc: low-pass coefficient on the error
  range: '[0, 1)'
controller.tracking_error.signal_filter:
  unit: ""
  doc: 'low-pass coefficient on both signals before the error; null: none'
  range: '[0, 1)'
controller.tracking_error.amplitude_reading:
  unit: ""
  doc: "amplitude form: extremum (the papers' PP unit), range (half the range over the last CPG period) or rms (√2·RMS over it)"
  choices: AMPLITUDE_READING_CHOICES
controller.adaptation:
  unit: ""
  doc: the frequency-adaptation mechanism, a tagged union (YAML tag = mechanism)
  choices: ADAPTATIONS
perturbations.supply[].time:
  unit: s
  doc: from this time on (steps in time order)
  range: '[0, ∞)'
perturbations.supply[].voltage:
  unit: V
  doc: the supply
  allowed: 'the servos'' supply range: MORF 10–16, sled legs 10–14.8, GummiArm 10–12'
perturbations.current[].time:
  unit: s
  doc: from this time on (steps in time order)
  range: '[0, ∞)'
perturbations.current[].reduction:
  unit: A
  doc: servo current limit lowered this much below nominal (0 restores it)
  range: '[0, ∞)'
  allowed: below the servos' stall current at the supply
perturbations.blocks[].body:
  unit: ""
  doc: the body held
  allowed: MORF foot0…foot5, body; sled legs foot, body; any link of the robot
perturbations.blocks[].start:
  unit: s
  doc: hold from
  range: '[0, ∞)'
perturbations.blocks[].end:
  unit: s
  doc: hold until
  allowed: after start
perturbations.blocks[].stiffness:
  unit: N/m
  doc: spring of the hold
  range: (0, 1e6]
perturbations.modules[].module:
  unit: ""
  doc: a motor-layer module (pattern cpg_rbf)
  allowed: a module name
perturbations.modules[].start:
  unit: s
  doc: window from
  range: '[0, ∞)'
perturbations.modules[].end:
  unit: s
  doc: window until
  allowed: after start
perturbations.modules[].enabled:
  unit: ""
  doc: the module's state inside the window
perturbations.policy_swaps[].time:
  unit: s
  doc: the swap time (CPG-RBF weights replaced from here on)
  range: '[0, ∞)'
perturbations.policy_swaps[].file:
  unit: ""
  doc: the policy file run from the swap on (pattern cpg_rbf; same encoding and kernels)
  allowed: a policy file
perturbations.sensor_noise_variance:
  unit: rad²
  doc: Gaussian noise on the joint angles the controller sees
  range: '[0, 0.1]'
perturbations.servo_slowdowns[].start:
  unit: m
  doc: 'path position from which the servos are slowed (the course''s path, else the body''s x)'
  range: '(-∞, ∞)'
perturbations.servo_slowdowns[].end:
  unit: m
  doc: path position where the slowdown ends
  allowed: after start
perturbations.servo_slowdowns[].factor:
  unit: ""
  doc: 'the servos'' maximum (no-load) velocity times this (Paper V: 0.7, i.e. −30 %)'
  range: (0, 1]
logging.period:
  unit: s
  doc: sample period of the logs
  range: '[the plant step, 1]'
logging.joints:
  unit: ""
  doc: log joint targets, positions and velocities
logging.torques:
  unit: ""
  doc: log joint torques
logging.body:
  unit: ""
  doc: log the body's pose and velocity and MORF's feet
environments[].preset:
  unit: ""
  doc: an environment preset; MORF walking only
  allowed: 'a name of morf_drake.robots.scenes.ENVIRONMENTS (course, flat, plate, plate_high, platform, target_right)'
environments[].overrides:
  unit: ""
  doc: '{field: value} of the preset''s environment (e.g. {height: 0.06})'
module_sensing:
  unit: ""
  doc: "wire each motor-layer module's sensor into its input (MORF walking, pattern cpg_rbf)"
controller.adaptation!DualLearner.parameter_set:
  unit: ""
  doc: a published learner set
  choices: LEARNER_PARAMETER_SETS
controller.adaptation!DualLearner.bias:
  unit: rad
  doc: 'β; null: the parameter set''s own'
  range: '[-1, 1]'
controller.adaptation!DualLearner.phi_min:
  unit: rad/step
  doc: lower φ clamp
  range: (0, π)
  allowed: below phi_max; phi0 within them
controller.adaptation!DualLearner.phi_max:
  unit: rad/step
  doc: upper φ clamp
  range: (0, π)
controller.adaptation!DualLearner.start_delay_steps:
  unit: steps
  doc: controller steps before the learner starts
  range: '[0, 10000000]'
controller.adaptation!Afdc.phase_shift:
  unit: rad
  doc: desired phase shift Δφ of the fed-back joint
  range: '[-π, π]'
controller.adaptation!Afdc.phi_min:
  unit: rad/step
  doc: lower φ clamp
  range: (0, π)
  allowed: below phi_max; phi0 within them
controller.adaptation!Afdc.phi_max:
  unit: rad/step
  doc: upper φ clamp
  range: (0, π)
controller.adaptation!Afdc.learning_rate:
  unit: ""
  doc: "μ of AFDC's frequency rule (η in the papers); the model's default 2, Paper II used 8"
  range: '[0, 100]'
controller.adaptation!HopfAfo.phi_min:
  unit: rad/step
  doc: lower φ clamp
  range: (0, π)
  allowed: below phi_max; phi0 within them
controller.adaptation!HopfAfo.phi_max:
  unit: rad/step
  doc: upper φ clamp
  range: (0, π)
