"""Frequency adaptation with a dual (integral) learner (mechanisms §2.4, "Frequency adaptation").

    e(n) = ε(n) − β
    x(n) = DL/DIL(e)(n)
    φ(n) = φ0 − x(n),   clamped to [φ_min, φ_max] ⊂ (0, π)

A tracking error above the bias lowers the CPG frequency, one below the bias
raises it; with the DIL the loop settles where ε = β.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.symbolic import (
    Expression,
    Variable,
    if_then_else,
    logical_and,
    logical_or,
)
from pydrake.symbolic import max as sym_max
from pydrake.symbolic import min as sym_min
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, Multiplexer, SymbolicVectorSystem

from morf_drake.systems.learners import (
    LEARNER_COEFFICIENTS,
    LearnerParameters,
    check_bias,
)
from morf_drake.systems.signal import (
    ERROR_FILTER_COEFFICIENT,
    check_channels,
    check_filter_coefficient,
    lpf_step,
    mean_abs_difference,
)
from morf_drake.systems.symbolic import (
    DiscreteLaw,
    parameter_source,
    read_parameters,
    variables,
    write_parameters,
)
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import (
    check_choice,
    check_int,
    check_phi,
    check_positive,
    check_range,
)

#: Default φ bounds: the reference code's floor φ ≥ 0.03 (0.29 Hz) and π/2 (15 Hz).
DEFAULT_PHI_MIN = 0.03
DEFAULT_PHI_MAX = 0.5 * math.pi

#: Parameter vector (A_f, A_s, B_f, B_s, C_f, C_s, β, φ0, φ_min, φ_max, start delay).
_N_PARAMS = 11


def _check_phi_bounds(phi0: float, phi_min: float, phi_max: float) -> tuple[float, float, float]:
    phi_min = check_phi("phi_min", phi_min)
    phi_max = check_phi("phi_max", phi_max)
    if not phi_min < phi_max:
        raise ValueError(f"phi_min must be < phi_max, got phi_min={phi_min}, phi_max={phi_max}")
    phi0 = check_phi("phi0", phi0)
    check_range("phi0", phi0, phi_min, phi_max)
    return phi0, phi_min, phi_max


def _opaque(expression):
    """``expression`` as one node: Drake's sums do not merge its terms into theirs.

    A sum containing it adds its value as it would add a variable's, so a law
    built with an expression in place of a variable rounds as the one with the
    variable did (``max(x, −∞) = x``).
    """
    return sym_max(expression, -math.inf)


class FrequencyAdapter(Diagram):
    """Turns a tracking error ε into the SO(2) frequency parameter φ (mechanisms §2.4).

    .. code-block:: text

                             ┌──────────────────┐
        tracking_error ─────►│ FrequencyAdapter ├────► phi
                             │  (DL or DIL)     ├────► learner_state (x_f, x_s, I)
                             └──────────────────┘

    At each controller step n: ``e(n) = ε(n) − β``; one DL/DIL step (see
    :mod:`morf_drake.systems.learners`) gives x(n); ``φ(n) = φ0 − x(n)``
    clamped to [φ_min, φ_max].

    Anti-windup: when the unclamped φ leaves [φ_min, φ_max] and the error
    pushes it further out (e > 0 below φ_min, e < 0 above φ_max), the integral
    I is not updated in that step (the step is "undone", as the reference
    code did at its floor φ ≥ 0.03); an error pushing back is integrated, so
    the adapter never sticks at a bound. The DL has no integral; its φ is just
    clamped.

    Delayed start: for the first ``start_delay_steps`` updates the learner is
    held (state unchanged, zero from the start), so φ = φ0. φ0 is the
    parameter given, not a value latched at the end of the delay (the
    adapter's own output is φ0 during the delay, so latching would give the
    same number).

    Ports:
        tracking_error (input, 1): ε(n) ≥ 0 (rad), e.g. from
            :class:`~morf_drake.systems.signal.TrackingError`.
        phi (output, 1): φ(n) = clamp(φ0 − x_f − x_s, φ_min, φ_max) in rad per
            controller step, computed from state and parameters only, so a
            ring CPG → plant → error → adapter → CPG has no algebraic loop
            (the CPG uses φ(n−1) at step n).
        learner_state (output, 3): (x_f, x_s, I); I stays 0 for the DL.

    State (discrete, of the ``learner`` law, updated every ``period`` s,
    default 1/60 s, offset 0): x_f, x_s, I — zero initially; the updates
    counted, for the delayed start.

    Built of Drake's C++ systems, nothing in Python while it runs: the
    update is a fused :class:`~morf_drake.systems.symbolic.DiscreteLaw`
    (``learner``, a ``SymbolicVectorSystem`` holding the state; its outputs
    are read at the controller rate only), φ a stateless
    ``SymbolicVectorSystem`` (``phi``) reading the learner's state and the
    parameters
    (so no path from ``tracking_error`` to ``phi``), the parameters a
    ``ConstantVectorSource`` (``parameters``). A test checks it against
    :func:`~morf_drake.systems.learners.dual_learner_step` within 1e-12.

    Parameters (Context; validated setters):
        coefficients (A_f, A_s, B_f, B_s, C_f, C_s) — ``set_learner_parameter``;
        bias β — ``set_bias``; (φ0, φ_min, φ_max) — ``set_phi0``,
        ``set_phi_bounds``; start_delay_steps — ``set_start_delay_steps``.

    Args:
        parameters: a :class:`LearnerParameters` or a set name (default
            ``"paper5"``); its ``bias`` is β unless ``bias`` is given.
        kind: ``"dil"`` (default) or ``"dl"``.
        phi0: initial φ in [φ_min, φ_max] (default 0.015π ≈ 0.047, 0.45 Hz).
    """

    def __init__(
        self,
        parameters: str | LearnerParameters = "paper5",
        *,
        kind: str = "dil",
        phi0: float = 0.015 * math.pi,
        phi_min: float = DEFAULT_PHI_MIN,
        phi_max: float = DEFAULT_PHI_MAX,
        bias: float | None = None,
        start_delay_steps: int = 0,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__()
        values = self._configure(
            parameters, kind, phi0, phi_min, phi_max, bias, start_delay_steps, period
        )
        builder = DiagramBuilder()
        self._params = parameter_source(builder, values, "parameters")
        state = [Variable(n) for n in ("x_f", "x_s", "I", "steps")]
        eps = Variable("tracking_error")
        p = [Variable(n) for n in (*LEARNER_COEFFICIENTS, "bias", "phi0", "phi_min", "phi_max")]
        p.append(Variable("start_delay_steps"))
        # Fused: the law holds (x_f, x_s, I, steps) itself and outputs
        # (x_f, x_s, I), expressions of its state only (zero initially).
        self._learner = DiscreteLaw(
            builder,
            "learner",
            state,
            np.zeros(4),
            [[eps], p],
            self._dynamics(state, eps, p, self._use_integral),
            self.period,
            outputs=state[:3],
        )
        builder.Connect(self._params.get_output_port(), self._learner.input_port(1))
        learner_out = self._learner.output_port
        # φ from the learner's state and the parameters only (no path from the error).
        phi_in = builder.AddNamedSystem("phi_inputs", Multiplexer([3, _N_PARAMS]))
        x = variables("x", 3)
        _, _, _, _, _, _, _, phi0_v, lo_v, hi_v, _ = q = variables("p", _N_PARAMS)
        phi_law = builder.AddNamedSystem(
            "phi",
            SymbolicVectorSystem(
                input=[*x, *q], output=[sym_min(sym_max(phi0_v - (x[0] + x[1]), lo_v), hi_v)]
            ),
        )
        builder.Connect(learner_out, phi_in.get_input_port(0))
        builder.Connect(self._params.get_output_port(), phi_in.get_input_port(1))
        builder.Connect(phi_in.get_output_port(), phi_law.get_input_port())
        builder.ExportInput(self._learner.input_port(0), "tracking_error")
        builder.ExportOutput(phi_law.get_output_port(), "phi")
        builder.ExportOutput(learner_out, "learner_state")
        builder.BuildInto(self)
        self.tracking_error_input_port = self.GetInputPort("tracking_error")
        self.phi_output_port = self.GetOutputPort("phi")
        self.learner_state_output_port = self.GetOutputPort("learner_state")

    def _configure(
        self, parameters, kind, phi0, phi_min, phi_max, bias, start_delay_steps, period
    ) -> list[float]:
        """Check the constructor's arguments, keep ``kind``/``period``; the parameter vector."""
        params = LearnerParameters.resolve(parameters)
        self.kind = check_choice("kind", kind, ("dl", "dil"))
        self._use_integral = self.kind == "dil"
        phi0, phi_min, phi_max = _check_phi_bounds(phi0, phi_min, phi_max)
        bias = params.bias if bias is None else check_bias(bias)
        start_delay_steps = check_int("start_delay_steps", start_delay_steps, low=0)
        self.period = check_positive("period", period)
        return [*params.coefficients(), bias, phi0, phi_min, phi_max, float(start_delay_steps)]

    @staticmethod
    def _dynamics(state, eps, p, use_integral: bool) -> list:
        """One DL/DIL step with anti-windup and the delayed start, as expressions."""
        xf, xs, integral, steps = state
        a_f, a_s, b_f, b_s, c_f, c_s, beta, phi0, lo, hi, delay = p
        e = eps - beta
        if use_integral:
            if isinstance(eps, Variable):
                i1 = integral + e  # flattened: (I + ε) − β
            else:
                # ε is an expression (TrackingErrorAdapter): the same (I + ε) − β,
                # added in that order, as with ε a variable.
                i1 = _opaque(integral + eps) - beta
            fast = a_f * xf + b_f * e + c_f * i1
            slow = a_s * xs + b_s * e + c_s * i1
            phi = phi0 - (fast + slow)
            windup = logical_or(logical_and(phi < lo, e > 0.0), logical_and(phi > hi, e < 0.0))
            # Anti-windup: this step's error is not integrated (I stays I(n−1)).
            fast = if_then_else(windup, a_f * xf + b_f * e + c_f * integral, fast)
            slow = if_then_else(windup, a_s * xs + b_s * e + c_s * integral, slow)
            i1 = if_then_else(windup, integral, i1)
        else:
            fast = a_f * xf + b_f * e
            slow = a_s * xs + b_s * e
            i1 = Expression(integral)
        held = steps < delay
        return [
            if_then_else(held, xf, fast),
            if_then_else(held, xs, slow),
            if_then_else(held, integral, i1),
            steps + 1.0,
        ]

    # -- parameters ---------------------------------------------------------
    def _get(self, context) -> np.ndarray:
        return read_parameters(self, self._params, context)

    def _set(self, context, index: slice | int, values) -> None:
        v = self._get(context)
        v[index] = values
        write_parameters(self, self._params, context, v)

    def get_coefficients(self, context) -> np.ndarray:
        return self._get(context)[:6].copy()

    def set_learner_parameters(self, context, parameters: str | LearnerParameters) -> None:
        """Set (A_f, ..., C_s) from a set name or object (the bias is not changed)."""
        self._set(context, slice(0, 6), LearnerParameters.resolve(parameters).coefficients())

    def set_learner_parameter(self, context, name: str, value: float) -> None:
        """Set one coefficient ``"A_f"``, ..., ``"C_s"`` (validated, ordering warned)."""
        check_choice("coefficient", name, LEARNER_COEFFICIENTS)
        coeffs = self.get_coefficients(context)
        coeffs[LEARNER_COEFFICIENTS.index(name)] = value
        self.set_learner_parameters(context, LearnerParameters(*coeffs))

    def get_bias(self, context) -> float:
        return float(self._get(context)[6])

    def set_bias(self, context, bias: float) -> None:
        self._set(context, 6, check_bias(bias))

    def get_phi0(self, context) -> float:
        return float(self._get(context)[7])

    def get_phi_bounds(self, context) -> tuple[float, float]:
        v = self._get(context)
        return float(v[8]), float(v[9])

    def set_phi0(self, context, phi0: float) -> None:
        """Set φ0 (φ follows at once: φ = φ0 − x, and φ0 while the learner is zero)."""
        lo, hi = self.get_phi_bounds(context)
        phi0, lo, hi = _check_phi_bounds(phi0, lo, hi)
        self._set(context, slice(7, 10), [phi0, lo, hi])

    def set_phi_bounds(self, context, phi_min: float, phi_max: float) -> None:
        phi0, lo, hi = _check_phi_bounds(self.get_phi0(context), phi_min, phi_max)
        self._set(context, slice(7, 10), [phi0, lo, hi])

    def get_start_delay_steps(self, context) -> int:
        return int(self._get(context)[10])

    def set_start_delay_steps(self, context, steps: int) -> None:
        self._set(context, 10, float(check_int("start_delay_steps", steps, low=0)))

    # -- state ----------------------------------------------------------------
    def get_phi(self, context) -> float:
        """φ from the Context (the value on the ``phi`` port)."""
        return float(self.phi_output_port.Eval(context)[0])

    def reset(self, context) -> None:
        """Learner state and step count to zero (so φ = φ0)."""
        self._learner.set_state(self, context, np.zeros(4))


class TrackingErrorAdapter(FrequencyAdapter):
    """Paper V's tracking error and the frequency adapter as one law (mechanisms §2.3–2.4).

    .. code-block:: text

                      ┌──────────────────────┐
        expected ────►│                      ├────► phi
                      │ TrackingErrorAdapter ├────► learner_state (x_f, x_s, I)
        actual ──────►│                      ├────► raw_error
                      │                      ├────► latest_error
                      └──────────────────────┘

    The same numbers as a :class:`~morf_drake.systems.signal.TrackingError`
    whose ``error`` port drives a :class:`FrequencyAdapter`, computed in one
    update: at each controller step n,
    ``raw(n) = mean_{j∈J} |f_j(n) − s_j(n)|``,
    ``ε(n) = a · ε(n−1) + (1 − a) · raw(n)``, one DL/DIL step on
    ``e(n) = ε(n) − β`` (anti-windup, delayed start), and
    ``φ(n) = clamp(φ0 − x_f(n) − x_s(n), φ_min, φ_max)``. Built of five of
    Drake's C++ systems (the two mechanisms apart take twelve; every leaf
    system costs the framework work at every plant step): a parameter
    ``ConstantVectorSource``, a :class:`~morf_drake.systems.symbolic.DiscreteLaw`
    (input ``Multiplexer``, stateless ``SymbolicVectorSystem``, ``AffineSystem``
    register) and a ``Demultiplexer`` for the ports.

    Ports:
        expected (input, ``size``): f(n), the forward model's output (rad).
        actual (input, ``size``): s(n), the measured joint angles (rad).
        phi (output, 1): φ(n) (rad per controller step), from state (no
            feedthrough: a CPG → plant → error → adapter loop is well posed).
        learner_state (output, 3): (x_f, x_s, I), from state.
        raw_error (output, 1): raw(n) consumed at the latest update (rad), from state.
        latest_error (output, 1): ε(n) after the latest update (rad), from state:
            the error the learner stepped on.

    There is no ``error`` port (the feedthrough ε of ``TrackingError``): the
    adapter consumes it inside the update.

    State (discrete, of the register, updated every ``period`` s, default
    1/60 s, offset 0): x_f, x_s, I, the update count, ε, raw (all zero
    initially) and φ (φ0 initially; the φ setters keep it consistent).

    Parameters (Context; validated setters): those of :class:`FrequencyAdapter`
    and the error filter's ``a`` in [0, 1) (``get_a``/``set_a``, default
    0.996).

    Args: those of :class:`FrequencyAdapter`, and ``size``, ``a``,
    ``channels`` (the indices J averaged; default all) of ``TrackingError``.
    """

    def __init__(
        self,
        parameters: str | LearnerParameters = "paper5",
        *,
        kind: str = "dil",
        phi0: float = 0.015 * math.pi,
        phi_min: float = DEFAULT_PHI_MIN,
        phi_max: float = DEFAULT_PHI_MAX,
        bias: float | None = None,
        start_delay_steps: int = 0,
        size: int = 1,
        a: float | None = None,
        channels=None,
        period: float = CONTROL_PERIOD,
    ):
        Diagram.__init__(self)
        values = self._configure(
            parameters, kind, phi0, phi_min, phi_max, bias, start_delay_steps, period
        )
        self.size = check_int("size", size, low=1)
        a = check_filter_coefficient("a", ERROR_FILTER_COEFFICIENT if a is None else a)
        self.channels = check_channels(channels, self.size)

        builder = DiagramBuilder()
        self._params = parameter_source(builder, [*values, a], "parameters")
        learner = [Variable(n) for n in ("x_f", "x_s", "I", "steps")]
        eps, raw, phi = Variable("eps"), Variable("raw"), Variable("phi")
        f, s = variables("f", self.size), variables("s", self.size)
        p = [Variable(n) for n in (*LEARNER_COEFFICIENTS, "bias", "phi0", "phi_min", "phi_max")]
        p += [Variable("start_delay_steps"), Variable("a")]
        # The tracking error as TrackingError computes it, then the learner on ε(n).
        raw_new = mean_abs_difference(f, s, self.channels)
        eps_new = _opaque(lpf_step(eps, raw_new, p[11]))
        xf, xs, integral, steps = self._dynamics(learner, eps_new, p[:11], self._use_integral)
        # φ as FrequencyAdapter's φ law adds it: (−x_f − x_s) + φ0.
        phi_new = sym_min(sym_max(_opaque(-xf - xs) + p[7], p[8]), p[9])
        self._law = DiscreteLaw(
            builder,
            "law",
            [*learner, eps, raw, phi],
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, phi0],
            [f, s, p],
            [xf, xs, integral, steps, eps_new, raw_new, phi_new],
            self.period,
        )
        builder.Connect(self._params.get_output_port(), self._law.input_port(2))
        split = builder.AddNamedSystem("outputs", Demultiplexer([3, 1, 1, 1, 1]))
        builder.Connect(self._law.output_port, split.get_input_port())
        builder.ExportInput(self._law.input_port(0), "expected")
        builder.ExportInput(self._law.input_port(1), "actual")
        builder.ExportOutput(split.get_output_port(4), "phi")
        builder.ExportOutput(split.get_output_port(0), "learner_state")
        builder.ExportOutput(split.get_output_port(3), "raw_error")
        builder.ExportOutput(split.get_output_port(2), "latest_error")
        builder.BuildInto(self)
        self.expected_input_port = self.GetInputPort("expected")
        self.actual_input_port = self.GetInputPort("actual")
        self.phi_output_port = self.GetOutputPort("phi")
        self.learner_state_output_port = self.GetOutputPort("learner_state")
        self.raw_error_output_port = self.GetOutputPort("raw_error")
        self.latest_error_output_port = self.GetOutputPort("latest_error")

    def get_a(self, context) -> float:
        """The error filter's coefficient a."""
        return float(self._get(context)[_N_PARAMS])

    def set_a(self, context, a: float) -> None:
        self._set(context, _N_PARAMS, check_filter_coefficient("a", a))

    def _sync_phi(self, context) -> None:
        """Set φ in the state from the learner state and the φ parameters, as the law does."""
        x = self._law.get_state(self, context)
        phi0, lo, hi = self.get_phi0(context), *self.get_phi_bounds(context)
        x[6] = min(max(phi0 - (x[0] + x[1]), lo), hi)
        self._law.set_state(self, context, x)

    def set_phi0(self, context, phi0: float) -> None:
        """Set φ0 (φ follows at once: φ = φ0 − x, and φ0 while the learner is zero)."""
        super().set_phi0(context, phi0)
        self._sync_phi(context)

    def set_phi_bounds(self, context, phi_min: float, phi_max: float) -> None:
        super().set_phi_bounds(context, phi_min, phi_max)
        self._sync_phi(context)

    def reset(self, context) -> None:
        """Learner state and step count to zero (so φ = φ0); the error filter is kept."""
        x = self._law.get_state(self, context)
        x[:4] = 0.0
        self._law.set_state(self, context, x)
        self._sync_phi(context)

    def get_error_state(self, context) -> tuple[float, float]:
        """(ε, raw) of the latest update."""
        x = self._law.get_state(self, context)
        return float(x[4]), float(x[5])
