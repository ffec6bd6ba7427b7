"""The scenario schema: the typed dataclasses of a scenario file, its constants and defaults.

Every default here is imported from the system that owns it (the controller
period, the error filter, the adapter's φ bounds, the AFDC phase shift, the
robots' list); a ``None`` means "the default of the robot" and is resolved by
:func:`morf_drake.scenario.checks.resolve_defaults`. The frequency-adaptation
mechanism is a tagged union (:data:`Adaptation`), the YAML tag being the class
name.
"""

import dataclasses
import inspect
import typing
from dataclasses import dataclass, field

from pydrake.multibody.plant import MultibodyPlantConfig

from morf_drake.systems.afdc import AfdcParameters
from morf_drake.systems.cpg_rbf import add_cpg_rbf
from morf_drake.systems.frequency_adapter import DEFAULT_PHI_MAX, DEFAULT_PHI_MIN
from morf_drake.systems.hopf import HopfAfo as HopfAfoSystem
from morf_drake.systems.premotor import DEFAULT_NUM_KERNELS, DEFAULT_SIGMA2
from morf_drake.systems.signal import AMPLITUDE_READINGS, ERROR_FILTER_COEFFICIENT
from morf_drake.systems.so2 import SO2Oscillator
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.typed_yaml import TypedYamlError

PATTERNS = ("cpg", "cpg_rbf")
ERROR_FORMS = ("forward_model", "amplitude")
#: ``controller.tracking_error.amplitude_reading`` (SPEC 2.3; the window readings are ours).
AMPLITUDE_READING_CHOICES = AMPLITUDE_READINGS
TERRAINS = ("flat",)

#: Longest run a scenario may ask for (s).
MAX_DURATION = 3600.0
#: Smallest plant step a scenario may ask for (s); the largest is the controller period.
MIN_TIME_STEP = 1e-5


class ScenarioError(TypedYamlError):
    """A scenario file or value a user can fix; the message says what and where.

    ``field`` is the dotted key at fault, when there is one. A ``ValueError``.
    """


class ScenarioWarning(UserWarning):
    """A legal scenario value that has no effect (e.g. an event after the end of the run)."""


def _default_of(function, name: str):
    """The default value of ``function``'s keyword ``name`` (a default lives once)."""
    return inspect.signature(function).parameters[name].default


# --------------------------------------------------------------------------- schema


@dataclass
class RobotConfig:
    """Which robot and how it is built (mechanisms §3).

    Every ``None`` means the robot's own default (stated in the resolved file).

    ``name``: one of ``morf``, ``sled_light``, ``sled_heavy``, ``gummiarm``.
    ``time_step``: plant step (s), in [1e-5, 1/60] (no larger than the
    controller period); default: the robot's measured one (MORF 1/240 s).
    ``total_mass``: kg (MORF: the whole robot, default 4.2; sled legs: the
    body); the GummiArm takes none.
    ``friction``: Coulomb coefficient of MORF's ground (0 is frictionless,
    up to 10) or of a sled leg's skid on the floor (in (0, 2)); the GummiArm
    takes none.
    ``supply_voltage``: nominal servo supply (V) within the servos' operating
    range (MORF's XM430-W350: 10–16 V, default 14.8).
    ``on_stand``: body held in the air (legs free).
    ``middle_legs_lifted``: MORF-D (mechanisms §3.1).
    ``plant``: Drake's ``MultibodyPlantConfig`` for the robot's plant
    (contact model, discrete contact approximation, output sampling,
    penetration allowance, …); ``None``: the robot's own
    (``morf_drake.robots.registry.own_plant_config``). Read from YAML (a
    file's ``robot.plant`` mapping or a dotted ``robot.plant.X=`` override),
    a field left out keeps the robot's own value, not Drake's default (so
    ``robot.plant`` without a ``time_step`` keeps the robot's step). Its
    ``time_step`` applies when ``robot.time_step`` is ``None``; a
    ``robot.time_step`` that is set takes precedence. The step must be in
    [1e-5, 1/60] s either way (the plant stays discrete). The resolved
    scenario states every field used.
    ``bc_amplitude``: MORF's walking-gait BC swing (rad) of ``pattern: cpg``
    and of the designed CPG-RBF gait, in (0, 0.384] (the reference's ±22° BC
    target limit); ``None``: ``morf_drake.robots.gaits.MORF_BC_AMPLITUDE``
    (0.30, our own choice). MORF only.
    ``servo_speed_scale``: the servos' top-speed derating, a factor in
    (0, 1] on the datasheet no-load speeds at every supply (stall torques
    unchanged); ``None``: the calibrated default
    (``morf_drake.robots.servo.MORF_SERVO_SPEED_SCALE``, fitted by
    ``studies/calibrate_morf_knee.yaml``); 1 is the datasheet (the robot
    before the calibration). MORF only.
    """

    name: str = "morf"
    time_step: float | None = None
    total_mass: float | None = None
    friction: float | None = None
    supply_voltage: float | None = None
    on_stand: bool = False
    middle_legs_lifted: bool = False
    terrain: str = "flat"
    plant: MultibodyPlantConfig | None = None
    bc_amplitude: float | None = None
    servo_speed_scale: float | None = None
    servo: str | None = None


@dataclass
class PolicyConfig:
    """CPG-RBF weights (mechanisms §2.6–2.7).

    ``file``: a policy file, either the project's format or the reference
    CPG-RBFN-framework JSON (``ParameterSet``); a relative path is resolved
    against the scenario file's folder. Empty: the built-in default gait.
    ``skip_if_missing``: when the file is absent the run is skipped with a
    clear message instead of failing (for files outside the project).
    """

    file: str = ""
    encoding: str = _default_of(add_cpg_rbf, "encoding")
    kernels: int = DEFAULT_NUM_KERNELS
    sigma2: float = DEFAULT_SIGMA2
    skip_if_missing: bool = False


@dataclass
class TrackingErrorConfig:
    """The tracking error ε of the fed-back joints (mechanisms §2.2–2.3).

    Computed and logged for every mechanism; DL and DIL adapt φ on it, AFDC
    and the Hopf AFO take the joints' angles as their perturbation input.

    ``joints``: joint names whose measured angles are fed back.
    ``form``: ``forward_model`` (Paper V: delayed forward model, LPF of the
    mean absolute error) or ``amplitude`` (Papers I/II post-processing).
    ``forward_model_delay``: d in controller steps (mechanisms §2.2); ``None``: the
    robot's identified delay (``morf_drake.robots.registry``; MORF: 2 steps).
    ``forward_model_gain``: expected/commanded amplitude ratio.
    ``filter``: coefficient of the error's low-pass filter, in [0, 1).
    ``signal_filter``: coefficient a of a single-pole low-pass filter applied
    to both the expected and the measured signal before the error is formed
    (mechanisms §2.3: the reference code used a = 0.90 on the signals), in [0, 1);
    ``None``: no signal filter (the signals go straight into the error). The
    same filter on both sides keeps a noise-free error's sign; it attenuates
    both amplitudes alike (by ≈ 0.33 at φ = 0.30 for a = 0.9), so a bias is
    read against the filtered amplitudes.
    ``amplitude_reading`` (form ``amplitude``): how each amplitude is read:
    ``extremum`` (the papers' post-processing unit: half the difference of the
    latest maximum and minimum), ``range`` (half the range of the signal over
    the last CPG period) or ``rms`` (√2 · RMS about its mean over that period);
    the window readings use every sample, so noise does not make extrema
    (``morf_drake.systems.signal.WindowAmplitudeTrackingError``).
    """

    joints: list[str] = field(default_factory=lambda: ["BC0"])
    form: str = "forward_model"
    forward_model_delay: int | None = None
    forward_model_gain: float = 1.0
    filter: float = ERROR_FILTER_COEFFICIENT
    signal_filter: float | None = None
    amplitude_reading: str = "extremum"


@dataclass
class NoAdaptation:
    """NA: the SO(2) CPG runs at the fixed ``controller.phi0``."""


@dataclass
class LearnerConfig:
    """Settings shared by the dual learner and the dual integral learner (mechanisms §2.4).

    ``parameter_set``: a named learner set (see
    ``morf_drake.systems.learners.LEARNER_PARAMETER_SETS``).
    ``bias``: β (rad) subtracted from the tracking error; ``None``: the
    parameter set's own. Negative values are honoured.
    ``phi_min``, ``phi_max``: φ clamp (rad per controller step), in (0, π).
    ``start_delay_steps``: controller steps before the learner starts.
    """

    parameter_set: str = "paper5"
    bias: float | None = None
    phi_min: float = DEFAULT_PHI_MIN
    phi_max: float = DEFAULT_PHI_MAX
    start_delay_steps: int = 0


@dataclass
class DualLearner(LearnerConfig):
    """DL frequency adaptation of the SO(2) CPG (no integral term)."""


@dataclass
class DualIntegralLearner(LearnerConfig):
    """DIL frequency adaptation of the SO(2) CPG (settles where ε = β)."""


@dataclass
class Afdc:
    """Adaptive frequency oscillator with dynamic coupling (mechanisms §2.5) as the CPG.

    ``phase_shift``: desired phase shift Δφ (rad) in [−π, π].
    ``phi_min``, ``phi_max``: φ clamp (rad per controller step), in (0, π).
    ``learning_rate``: μ of the frequency rule (η in the papers), in
    [0, 100]; default the model's 2 (Paper II ran AFDC with 8).
    """

    phase_shift: float = AfdcParameters.phase_shift
    phi_min: float = AfdcParameters.phi_min
    phi_max: float = AfdcParameters.phi_max
    learning_rate: float = AfdcParameters.learning_rate


@dataclass
class HopfAfo:
    """Adaptive Hopf oscillator as the CPG (a comparison mechanism).

    ``phi_min``, ``phi_max``: clamp of ω·dt (rad per controller step), in (0, π).
    """

    phi_min: float = _default_of(HopfAfoSystem, "phi_min")
    phi_max: float = _default_of(HopfAfoSystem, "phi_max")


#: The frequency-adaptation mechanism; the YAML tag is the class name.
Adaptation = NoAdaptation | DualLearner | DualIntegralLearner | Afdc | HopfAfo
ADAPTATIONS: tuple[type, ...] = typing.get_args(Adaptation)
#: Mechanisms that drive the SO(2) oscillator (the others bring their own CPG).
SO2_ADAPTATIONS = (NoAdaptation, DualLearner, DualIntegralLearner)


@dataclass
class ControllerConfig:
    """The controller chain: CPG → pattern → joint targets, with adaptation.

    ``pattern``: ``cpg`` (joint targets a fixed linear map of the CPG outputs,
    the robot's default gait) or ``cpg_rbf`` (RBF premotor + motor layer with
    ``policy``). ``phi0``: initial φ (rad per controller step); ``alpha``:
    SO(2) α, in (1, 2] (the oscillation dies out for α ≤ 1).
    ``warmup_steps``: CPG steps run before t = 0 (the reference warmed up
    301–600 steps; SO(2) mechanisms only); ``hold_time``: s during which a
    walking robot's body is held fixed (reference 1.0 s).
    """

    pattern: str = "cpg"
    phi0: float = _default_of(SO2Oscillator, "phi")
    alpha: float = _default_of(SO2Oscillator, "alpha")
    warmup_steps: int = 0
    hold_time: float = 0.0
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    tracking_error: TrackingErrorConfig = field(default_factory=TrackingErrorConfig)
    adaptation: Adaptation = field(default_factory=NoAdaptation)


@dataclass
class SupplyStep:
    """From ``time`` (s) on, the supply is ``voltage`` (V, within the servos' range)."""

    time: float = 0.0
    voltage: float = 15.5


@dataclass
class CurrentStep:
    """From ``time`` (s) on, the servo current is limited to ``reduction`` (A) below nominal.

    Nominal is the current the servos draw at stall at the nominal supply (or
    the firmware limit, if lower); the reduction must stay below it.
    ``reduction: 0`` restores it.
    """

    time: float = 0.0
    reduction: float = 0.0


@dataclass
class BlockWindow:
    """Hold ``body`` in place from ``start`` to ``end`` (s) with a spring of ``stiffness`` N/m."""

    body: str = ""
    start: float = 0.0
    end: float = 0.0
    stiffness: float = 2000.0


@dataclass
class ModuleWindow:
    """Switch motor-layer ``module`` off (``enabled: false``) or on from ``start`` to ``end``.

    A module with an ``enabled: true`` window is off outside its windows; a
    module with only ``enabled: false`` windows is on outside them.
    """

    module: str = ""
    start: float = 0.0
    end: float = 0.0
    enabled: bool = False


@dataclass
class PolicySwap:
    """From ``time`` (s) on, the CPG-RBF motor layer runs the weights of policy ``file``.

    ``file``: a policy file like ``controller.policy.file`` (the project's
    format or the reference JSON; a relative path from the scenario's
    folder); its encoding and kernel count must be the run's. The swap sets
    the motor layer's weight parameters in the Context between simulation
    segments; the CPG and every state carry on.
    """

    time: float = 0.0
    file: str = ""


@dataclass
class ServoSlowdownZone:
    """The servos' maximum velocity times ``factor`` while the body's path position is in
    [``start``, ``end``) (m).

    The path is the course's waypoints when an environment has one
    (``morf_drake.robots.course``), else the straight line along +x from the
    start (the position is then the body's x). ``factor`` in (0, 1]
    (Paper V: 0.7, the maximum velocity lowered by 30 %); MORF walking only.
    """

    start: float = 0.0
    end: float = 0.0
    factor: float = 0.7


@dataclass
class PerturbationConfig:
    """What happens to the robot during the run (events listed in time order)."""

    supply: list[SupplyStep] = field(default_factory=list)
    current: list[CurrentStep] = field(default_factory=list)
    blocks: list[BlockWindow] = field(default_factory=list)
    modules: list[ModuleWindow] = field(default_factory=list)
    policy_swaps: list[PolicySwap] = field(default_factory=list)
    sensor_noise_variance: float = 0.0
    servo_slowdowns: list[ServoSlowdownZone] = field(default_factory=list)


@dataclass
class EnvironmentConfig:
    """One environment of the run (``morf_drake.robots.scenes.ENVIRONMENTS``).

    ``preset``: its name (e.g. ``course``, ``plate``, ``platform``,
    ``target_right``); ``overrides``: {field: value} of the preset's
    (single) environment, e.g. ``{height: 0.06}`` or ``{slow_length: 1.0}``.
    """

    preset: str = ""
    overrides: dict[str, float] = field(default_factory=dict)


@dataclass
class LoggingConfig:
    """What is recorded, every ``period`` seconds (default: the controller period)."""

    period: float = CONTROL_PERIOD
    joints: bool = True
    torques: bool = True
    body: bool = True


@dataclass
class Scenario:
    """One run: robot, controller, perturbations, duration, seed, logging."""

    description: str = ""
    duration: float = 10.0
    seed: int = 0
    robot: RobotConfig = field(default_factory=RobotConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    perturbations: PerturbationConfig = field(default_factory=PerturbationConfig)
    logging: LoggingConfig = field(default_factory=LoggingConfig)
    #: Environments added to the robot's plant (MORF walking), when the
    #: builder is not given ``scenes`` itself.
    environments: list[EnvironmentConfig] = field(default_factory=list)
    #: Wire each motor-layer module's sensor and pre-processing into its input
    #: (``morf_drake.build_modules``; MORF walking, ``pattern: cpg_rbf``, any
    #: frequency adaptation), as a module roll-out does.
    module_sensing: bool = False
    #: The folder relative policy paths are resolved against (not serialised).
    base_dir: str = ""
    #: Where the scenario was read from, for messages (not serialised, not compared).
    source: str = field(default="", compare=False)


def mechanism_tag(adaptation) -> str:
    """The YAML tag of an adaptation config, e.g. ``!DualIntegralLearner``."""
    return f"!{type(adaptation).__name__}"


def adaptation_tags() -> str:
    """The adaptation mechanisms' tags, as a list in words (``!NoAdaptation, ...``)."""
    return ", ".join(f"!{t.__name__}" for t in ADAPTATIONS)


def learner_fields() -> tuple[str, ...]:
    """The settings the dual and the dual integral learner share (:class:`LearnerConfig`)."""
    return tuple(f.name for f in dataclasses.fields(LearnerConfig))
