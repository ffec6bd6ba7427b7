"""Neural mechanisms as Drake systems, one per module (mechanisms §2).

Every system here is discrete at the controller rate (1/60 s), keeps its state
in the Context and exposes its tunable numbers as Context parameters. No
module in this package imports a robot.

    from morf_drake.systems import SO2Oscillator, DualIntegralLearner
"""

from morf_drake.systems.afdc import AFDC_FORMS, AfdcOscillator, AfdcParameters
from morf_drake.systems.cpg_rbf import add_cpg_rbf
from morf_drake.systems.forward_model import ForwardModel
from morf_drake.systems.frequency_adapter import FrequencyAdapter, TrackingErrorAdapter
from morf_drake.systems.hopf import HopfAfo
from morf_drake.systems.learners import (
    LEARNER_PARAMETER_SETS,
    DualIntegralLearner,
    DualLearner,
    LearnerParameters,
    SetpointDemo,
)
from morf_drake.systems.motor import ENCODINGS, MotorLayer
from morf_drake.systems.premotor import HalfPeriodDelay, RbfLayer, compute_rbf_centres
from morf_drake.systems.sensing import (
    ActivationSensing,
    BodyPostureSensing,
    DirectionalSensing,
    ObstacleSensing,
)
from morf_drake.systems.signal import (
    AmplitudeExtractor,
    AmplitudeTrackingError,
    LowPassFilter,
    TrackingError,
)
from morf_drake.systems.so2 import SO2Oscillator
from morf_drake.systems.toy_plants import RateLimitedJoint

__all__ = [
    "AFDC_FORMS",
    "ENCODINGS",
    "LEARNER_PARAMETER_SETS",
    "ActivationSensing",
    "AfdcOscillator",
    "AfdcParameters",
    "AmplitudeExtractor",
    "AmplitudeTrackingError",
    "BodyPostureSensing",
    "DirectionalSensing",
    "DualIntegralLearner",
    "DualLearner",
    "ForwardModel",
    "FrequencyAdapter",
    "HalfPeriodDelay",
    "HopfAfo",
    "LearnerParameters",
    "LowPassFilter",
    "MotorLayer",
    "ObstacleSensing",
    "RateLimitedJoint",
    "RbfLayer",
    "SetpointDemo",
    "SO2Oscillator",
    "TrackingError",
    "TrackingErrorAdapter",
    "add_cpg_rbf",
    "compute_rbf_centres",
]
