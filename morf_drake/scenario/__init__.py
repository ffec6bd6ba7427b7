"""Scenario files: typed dataclasses read and written with ``pydrake.common.yaml``.

A scenario describes one run: the robot and its options, the controller chain,
what happens to them (a perturbation schedule), how long, and what is logged.
``morf_drake.build`` turns a :class:`Scenario` into a Diagram.

Conventions of the schema:

* ``None`` (YAML ``null``, or the key left out) means "the default of the
  system that owns the value": the robot's plant step, mass, friction and
  supply, the robot's identified forward-model delay, the learner parameter
  set's bias. :func:`resolve_defaults` replaces every such ``None`` by the
  value actually used; :func:`dump_scenario` writes that resolved scenario.
* The frequency-adaptation mechanism is a tagged union, as Drake's
  ``hardware_sim`` does for its model drivers: ``adaptation:
  !DualIntegralLearner {parameter_set: paper2_morf, bias: 0.03}``; the
  settings of one mechanism live only in its own type.
* Defaults are imported from the systems that own them (the controller
  period, the error filter, the adapter's φ bounds, the AFDC phase shift).

Reading a file checks every key and type against the schema first, so that an
unknown key, a duplicate key or a wrong type is reported with its dotted path
and the file's name; then every value is range-checked against physical limits
(:func:`validate_scenario`): errors name the dotted field, the file and the
allowed range. All such problems raise :class:`ScenarioError` (a
``ValueError``) before anything is built or simulated. Values that are legal
but have no effect (an event after the end of the run) give a
:class:`ScenarioWarning`.

The package's modules: :mod:`~morf_drake.scenario.schema` (the dataclasses,
constants and defaults), :mod:`~morf_drake.scenario.checks` (range checks and
the resolved defaults) and :mod:`~morf_drake.scenario.files` (bundled names,
paths, reading, ``--set`` overrides, writing), on the typed-YAML layer
:mod:`morf_drake.typed_yaml`.
"""

from morf_drake.robots.registry import ROBOTS, RobotFacts, nominal_current, robot_facts
from morf_drake.scenario.checks import (
    resolve_defaults,
    scenario_environments,
    scenario_slowdowns,
    validate_scenario,
)
from morf_drake.scenario.files import (
    apply_overrides,
    check_scenario_keys,
    dump_scenario,
    load_scenario,
    parse_scenario_yaml,
    resolve_policy_path,
    resolve_scenario_path,
    scenario_description,
    scenario_from_yaml,
    split_dotted_key,
)
from morf_drake.scenario.schema import (
    ADAPTATIONS,
    AMPLITUDE_READING_CHOICES,
    ERROR_FORMS,
    MAX_DURATION,
    MIN_TIME_STEP,
    PATTERNS,
    SO2_ADAPTATIONS,
    TERRAINS,
    Adaptation,
    Afdc,
    BlockWindow,
    ControllerConfig,
    CurrentStep,
    DualIntegralLearner,
    DualLearner,
    EnvironmentConfig,
    HopfAfo,
    LearnerConfig,
    LoggingConfig,
    ModuleWindow,
    NoAdaptation,
    PerturbationConfig,
    PolicyConfig,
    PolicySwap,
    RobotConfig,
    Scenario,
    ScenarioError,
    ScenarioWarning,
    ServoSlowdownZone,
    SupplyStep,
    TrackingErrorConfig,
    adaptation_tags,
    mechanism_tag,
)
from morf_drake.typed_yaml import RUNTIME_FIELDS

__all__ = [
    "ADAPTATIONS",
    "AMPLITUDE_READING_CHOICES",
    "ERROR_FORMS",
    "MAX_DURATION",
    "MIN_TIME_STEP",
    "PATTERNS",
    "ROBOTS",
    "RUNTIME_FIELDS",
    "SO2_ADAPTATIONS",
    "TERRAINS",
    "Adaptation",
    "Afdc",
    "BlockWindow",
    "ControllerConfig",
    "CurrentStep",
    "DualIntegralLearner",
    "DualLearner",
    "EnvironmentConfig",
    "HopfAfo",
    "LearnerConfig",
    "LoggingConfig",
    "ModuleWindow",
    "NoAdaptation",
    "PerturbationConfig",
    "PolicyConfig",
    "PolicySwap",
    "RobotConfig",
    "RobotFacts",
    "Scenario",
    "ScenarioError",
    "ScenarioWarning",
    "ServoSlowdownZone",
    "SupplyStep",
    "TrackingErrorConfig",
    "adaptation_tags",
    "apply_overrides",
    "check_scenario_keys",
    "dump_scenario",
    "load_scenario",
    "mechanism_tag",
    "nominal_current",
    "parse_scenario_yaml",
    "resolve_defaults",
    "scenario_environments",
    "scenario_slowdowns",
    "resolve_policy_path",
    "resolve_scenario_path",
    "robot_facts",
    "scenario_description",
    "scenario_from_yaml",
    "split_dotted_key",
    "validate_scenario",
]
