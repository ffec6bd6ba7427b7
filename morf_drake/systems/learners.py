"""Dual Learner (DL) and Dual Integral Learner (DIL), mechanisms §2.4.

DL (Smith, Ghazizadeh & Shadmehr 2006)::

    x_f(n) = A_f x_f(n−1) + B_f e(n)
    x_s(n) = A_s x_s(n−1) + B_s e(n)
    x(n)   = x_f(n) + x_s(n)

DIL (Thor; thesis Paper I eq. 2, Paper II eq. 2) adds an integral term::

    I(n)   = I(n−1) + e(n)
    x_f(n) = A_f x_f(n−1) + B_f e(n) + C_f I(n)
    x_s(n) = A_s x_s(n−1) + B_s e(n) + C_s I(n)

The published parameter sets are available by name through
:meth:`LearnerParameters.named` (see :data:`LEARNER_PARAMETER_SETS`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from pydrake.systems.framework import BasicVector, Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Adder, Gain

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import (
    check_array,
    check_choice,
    check_int,
    check_nonnegative,
    check_positive,
    check_range,
    warn,
)

#: Order of the learner coefficients in the Context parameter vector.
LEARNER_COEFFICIENTS: tuple[str, ...] = ("A_f", "A_s", "B_f", "B_s", "C_f", "C_s")


@dataclasses.dataclass(frozen=True)
class LearnerParameters:
    """Coefficients of a dual (integral) learner and the frequency-adaptation bias.

    Attributes:
        A_f, A_s: retention factors of the fast and slow learner, in [0, 1).
        B_f, B_s: learning rates (≥ 0).
        C_f, C_s: integral rates (≥ 0; ignored by the plain DL).
        bias: β, subtracted from the tracking error by the
            :class:`~morf_drake.systems.frequency_adapter.FrequencyAdapter`
            (not used by the stand-alone learners).

    Retention factors outside [0, 1) raise ``ValueError``. A set that breaks
    the fast/slow ordering (A_f < A_s, B_f > B_s, C_f > C_s; the C ordering is
    not checked when both are zero) is accepted with a ``UserWarning``.
    """

    A_f: float
    A_s: float
    B_f: float
    B_s: float
    C_f: float = 0.0
    C_s: float = 0.0
    bias: float = 0.0

    def __post_init__(self):
        for name in ("A_f", "A_s"):
            v = check_range(name, getattr(self, name), 0.0, 1.0, high_open=True)
            object.__setattr__(self, name, v)
        for name in ("B_f", "B_s", "C_f", "C_s"):
            v = check_nonnegative(name, getattr(self, name))
            if not math.isfinite(v):
                raise ValueError(f"{name} must be in [0, inf), got {v!r}")
            object.__setattr__(self, name, v)
        object.__setattr__(self, "bias", check_bias(self.bias))
        check_ordering(self.coefficients())

    # -- access -------------------------------------------------------------
    def coefficients(self) -> np.ndarray:
        """(A_f, A_s, B_f, B_s, C_f, C_s) as an array (the Context layout)."""
        return np.array([getattr(self, n) for n in LEARNER_COEFFICIENTS], dtype=float)

    def replace(self, **changes) -> LearnerParameters:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @staticmethod
    def named(name: str) -> LearnerParameters:
        """One of the published sets; raises ``ValueError`` listing the known names."""
        check_choice("learner parameter set", name, tuple(LEARNER_PARAMETER_SETS))
        return LEARNER_PARAMETER_SETS[name]

    @staticmethod
    def resolve(parameters: str | LearnerParameters) -> LearnerParameters:
        """Accept a set name or a :class:`LearnerParameters`."""
        if isinstance(parameters, LearnerParameters):
            return parameters
        if isinstance(parameters, str):
            return LearnerParameters.named(parameters)
        raise ValueError(
            "parameters must be a LearnerParameters or one of "
            f"{sorted(LEARNER_PARAMETER_SETS)}, got {parameters!r}"
        )


def check_bias(bias: float) -> float:
    """The frequency-adaptation bias β: any finite number."""
    b = check_range("bias", bias)
    if not math.isfinite(b):
        raise ValueError(f"bias must be a finite number, got {bias!r}")
    return b


def check_ordering(coefficients) -> None:
    """Warn (``UserWarning``) when (A_f, A_s, B_f, B_s, C_f, C_s) breaks the fast/slow ordering."""
    a_f, a_s, b_f, b_s, c_f, c_s = (float(c) for c in coefficients)
    broken = []
    if not a_f < a_s:
        broken.append(f"A_f < A_s (got {a_f:g}, {a_s:g})")
    if not b_f > b_s:
        broken.append(f"B_f > B_s (got {b_f:g}, {b_s:g})")
    if not (c_f > c_s or (c_f == 0.0 and c_s == 0.0)):
        broken.append(f"C_f > C_s (got {c_f:g}, {c_s:g})")
    if broken:
        warn(
            "learner parameters break the fast/slow ordering: "
            + ", ".join(broken)
            + "; the fast learner should learn and forget faster than the slow one"
        )


#: Published parameter sets (mechanisms §2.4 table; all "empirically chosen").
#: ``reference_code`` has no bias in mechanisms §2.4 (the code floored φ at 0.03
#: instead); it is given Paper V's β = 0.02, the paper that code implements.
#: ``smith2006`` is not in the mechanisms §2.4 table: the per-trial DL set of Smith,
#: Ghazizadeh & Shadmehr (2006) (no integral, no bias), whose slow learner
#: retains enough to show savings at 60 Hz; the thesis sets forget within a
#: few steps in a plain DL.
LEARNER_PARAMETER_SETS: dict[str, LearnerParameters] = {
    "paper1": LearnerParameters(0.2, 0.4, 0.2, 0.02, 8.0e-3, 8.0e-4, bias=5.0e-2),
    "paper2_morf": LearnerParameters(0.6, 0.9, 0.8, 0.4, 0.015, 0.005, bias=0.008),
    "paper2_gummiarm": LearnerParameters(0.3, 0.45, 0.4, 0.2, 0.0075, 0.0025, bias=0.008),
    "paper5": LearnerParameters(0.35, 0.7, 0.2, 0.02, 0.001, 0.0001, bias=0.02),
    "reference_code": LearnerParameters(0.42, 0.84, 0.21, 0.021, 0.0021, 0.00021, bias=0.02),
    "smith2006": LearnerParameters(0.92, 0.996, 0.03, 0.004),
}


def dual_learner_step(
    fast: np.ndarray,
    slow: np.ndarray,
    integral: np.ndarray,
    e: np.ndarray,
    coefficients: np.ndarray,
    *,
    use_integral: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One DL/DIL step (pure numpy); returns the new ``(fast, slow, integral)``.

    With ``use_integral=False`` (DL) the integral is returned unchanged and
    the C coefficients are ignored.
    """
    a_f, a_s, b_f, b_s, c_f, c_s = coefficients
    if use_integral:
        integral = integral + e
        fast = a_f * fast + b_f * e + c_f * integral
        slow = a_s * slow + b_s * e + c_s * integral
    else:
        fast = a_f * fast + b_f * e
        slow = a_s * slow + b_s * e
    return fast, slow, integral


@no_witness_lookup
class _DualLearnerBase(LeafSystem):
    _use_integral = False

    def __init__(
        self,
        parameters: str | LearnerParameters = "paper1",
        *,
        size: int = 1,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__()
        params = LearnerParameters.resolve(parameters)
        size = check_int("size", size, low=1)
        period = check_positive("period", period)
        self.size = size
        self.period = period
        self._coeff_param = self.DeclareNumericParameter(BasicVector(params.coefficients()))
        self._fast = self.DeclareDiscreteState(size)
        self._slow = self.DeclareDiscreteState(size)
        self._integral = self.DeclareDiscreteState(size) if self._use_integral else None
        self.error_input_port = self.DeclareVectorInputPort("error", size)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self.Update)
        self.x_output_port = self.DeclareVectorOutputPort(
            "x", size, self.CalcX, prerequisites_of_calc={self.xd_ticket()}
        )
        self.fast_output_port = self.DeclareStateOutputPort("fast", self._fast)
        self.slow_output_port = self.DeclareStateOutputPort("slow", self._slow)
        self.integral_output_port = (
            self.DeclareStateOutputPort("integral", self._integral) if self._use_integral else None
        )

    # -- parameters ---------------------------------------------------------
    def get_coefficients(self, context) -> np.ndarray:
        """(A_f, A_s, B_f, B_s, C_f, C_s) from the Context."""
        return context.get_numeric_parameter(self._coeff_param).CopyToVector()

    def get_parameter(self, context, name: str) -> float:
        check_choice("coefficient", name, LEARNER_COEFFICIENTS)
        return float(self.get_coefficients(context)[LEARNER_COEFFICIENTS.index(name)])

    def set_parameter(self, context, name: str, value: float) -> None:
        """Set one coefficient (``"A_f"``, ..., ``"C_s"``) in the Context."""
        check_choice("coefficient", name, LEARNER_COEFFICIENTS)
        coeffs = self.get_coefficients(context)
        coeffs[LEARNER_COEFFICIENTS.index(name)] = value
        self._set_coefficients(context, coeffs)

    def set_parameters(self, context, parameters: str | LearnerParameters) -> None:
        """Set all coefficients from a set name or :class:`LearnerParameters`."""
        self._set_coefficients(context, LearnerParameters.resolve(parameters).coefficients())

    def _set_coefficients(self, context, coeffs) -> None:
        # Validation (and the ordering warning) through the dataclass.
        checked = LearnerParameters(*coeffs).coefficients()
        context.get_mutable_numeric_parameter(self._coeff_param).SetFromVector(checked)

    # -- state ----------------------------------------------------------------
    def set_learner_state(self, context, fast=0.0, slow=0.0, integral=0.0) -> None:
        """Set x_f, x_s (and I for the DIL); scalars are broadcast over ``size``."""
        n = self.size
        context.get_mutable_discrete_state(self._fast).SetFromVector(
            check_array("fast", np.broadcast_to(fast, (n,)), (n,))
        )
        context.get_mutable_discrete_state(self._slow).SetFromVector(
            check_array("slow", np.broadcast_to(slow, (n,)), (n,))
        )
        if self._integral is not None:
            context.get_mutable_discrete_state(self._integral).SetFromVector(
                check_array("integral", np.broadcast_to(integral, (n,)), (n,))
            )

    # -- dynamics -------------------------------------------------------------
    def CalcX(self, context, output):
        fast = context.get_discrete_state(self._fast).get_value()
        slow = context.get_discrete_state(self._slow).get_value()
        output.SetFromVector(fast + slow)

    def Update(self, context, discrete_state):
        e = self.error_input_port.Eval(context)
        fast = context.get_discrete_state(self._fast).get_value()
        slow = context.get_discrete_state(self._slow).get_value()
        if self._integral is not None:
            integral = context.get_discrete_state(self._integral).get_value()
        else:
            integral = np.zeros(self.size)
        fast, slow, integral = dual_learner_step(
            fast,
            slow,
            integral,
            e,
            self.get_coefficients(context),
            use_integral=self._use_integral,
        )
        discrete_state.get_mutable_vector(self._fast).SetFromVector(fast)
        discrete_state.get_mutable_vector(self._slow).SetFromVector(slow)
        if self._integral is not None:
            discrete_state.get_mutable_vector(self._integral).SetFromVector(integral)


class DualLearner(_DualLearnerBase):
    """Dual Learner (mechanisms §2.4; Smith et al. 2006): error e → learned output x.

    .. code-block:: text

                  ┌─────────────┐
        error ───►│ DualLearner ├──► x     (x_f + x_s)
                  │             ├──► fast  (x_f)
                  │             ├──► slow  (x_s)
                  └─────────────┘

    Ports:
        error (input, ``size``): e(n), any unit.
        x, fast, slow (outputs, ``size``): x(n), x_f(n), x_s(n), in the unit of
            e; read from state only, so x(n) is visible after the update at
            step n and a loop ``e(n) = f(n) − x(n−1)`` has no algebraic loop.

    State:
        discrete: x_f (``size``), x_s (``size``), updated every ``period``
        seconds (default 1/60 s) by a periodic event at offset 0; zero initially.

    Parameters (Context):
        one vector (A_f, A_s, B_f, B_s, C_f, C_s); the C's are stored but unused.
        Set with :meth:`set_parameter` / :meth:`set_parameters`.

    Each of the ``size`` channels is an independent learner sharing the
    coefficients. ``parameters`` is a :class:`LearnerParameters` or a set name
    (default ``"paper1"``).
    """

    _use_integral = False


class DualIntegralLearner(_DualLearnerBase):
    """Dual Integral Learner (mechanisms §2.4; Thor, Papers I/II): error e → learned output x.

    .. code-block:: text

                  ┌─────────────────────┐
        error ───►│ DualIntegralLearner ├──► x, fast, slow, integral
                  └─────────────────────┘

    Ports:
        error (input, ``size``): e(n).
        x, fast, slow, integral (outputs, ``size``): x(n), x_f(n), x_s(n), I(n),
            read from state only (see :class:`DualLearner`).

    State:
        discrete: x_f, x_s, I (``size`` each), updated every ``period`` seconds
        (default 1/60 s) by a periodic event at offset 0; zero initially.

    Parameters (Context):
        one vector (A_f, A_s, B_f, B_s, C_f, C_s).

    The integral term drives the steady-state error to zero, which the DL
    keeps (its static gain is B_f/(1−A_f) + B_s/(1−A_s)).
    """

    _use_integral = True


class SetpointDemo(Diagram):
    """The stand-alone learner demo of Papers I/II (Figs. 2/3): learner against a setpoint.

    .. code-block:: text

                       ┌───────┐ e  ┌─────────┐
        setpoint f ───►│ f − x ├───►│ learner ├──┬──► x, fast, slow (, integral)
                   ┌──►└───────┘    └─────────┘  │
                   └──────────── −1 ◄────────────┘
                                  └──► error

    e(n) = f(n) − x(n−1): the learner's output is read from its state, so the
    error at step n uses the output of the previous step (the papers write
    ``e(n) = f(n) − x(n)``; taken literally that is an algebraic loop).

    Ports:
        setpoint (input, 1 × ``size``): f(n).
        error (output): f − x with the learner's current state; sampled just
            before the update of step n it equals the e(n) the learner uses.
        x, fast, slow, and integral for the DIL (outputs): the learner's.

    Attributes:
        learner: the :class:`DualLearner` or :class:`DualIntegralLearner` inside
            (use it to set parameters in the Diagram's Context).
    """

    def __init__(
        self,
        kind: str = "dil",
        parameters: str | LearnerParameters = "paper1",
        *,
        size: int = 1,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__()
        kind = check_choice("kind", kind, ("dl", "dil"))
        builder = DiagramBuilder()
        cls = DualIntegralLearner if kind == "dil" else DualLearner
        self.learner = builder.AddNamedSystem("learner", cls(parameters, size=size, period=period))
        adder = builder.AddNamedSystem("error", Adder(2, size))
        negate = builder.AddNamedSystem("negate", Gain(-1.0, size))
        builder.Connect(self.learner.x_output_port, negate.get_input_port())
        builder.Connect(negate.get_output_port(), adder.get_input_port(1))
        builder.Connect(adder.get_output_port(), self.learner.error_input_port)
        builder.ExportInput(adder.get_input_port(0), "setpoint")
        builder.ExportOutput(adder.get_output_port(), "error")
        builder.ExportOutput(self.learner.x_output_port, "x")
        builder.ExportOutput(self.learner.fast_output_port, "fast")
        builder.ExportOutput(self.learner.slow_output_port, "slow")
        if self.learner.integral_output_port is not None:
            builder.ExportOutput(self.learner.integral_output_port, "integral")
        builder.BuildInto(self)
        self.kind = kind
        self.setpoint_input_port = self.GetInputPort("setpoint")
        self.error_output_port = self.GetOutputPort("error")
        self.x_output_port = self.GetOutputPort("x")
