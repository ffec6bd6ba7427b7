"""AFDC: adaptive frequency through fast dynamical coupling (mechanisms §2.5; Nachstedt et al.).

The SO(2) oscillator of mechanisms §2.1 plus a third neuron H2 that couples an external
perturbation P (e.g. a BC joint angle, rad) into the oscillator through plastic
synapses, and a rule that moves the frequency parameter φ until P settles at a
desired phase behind the CPG output o0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np
from pydrake.symbolic import Variable, cos, sin, tanh
from pydrake.symbolic import max as sym_max
from pydrake.symbolic import min as sym_min
from pydrake.systems.framework import Diagram, DiagramBuilder

from morf_drake.systems.frequency_adapter import DEFAULT_PHI_MAX
from morf_drake.systems.so2 import SO2_REFERENCE_INITIAL_STATE
from morf_drake.systems.symbolic import (
    DiscreteLaw,
    parameter_source,
    read_parameters,
    select,
    variables,
    write_parameters,
)
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import (
    check_array,
    check_choice,
    check_nonnegative,
    check_phi,
    check_positive,
    check_range,
)


def command_phase(gain_o0: float, gain_o1: float) -> float:
    """Lag (rad, in (−π, π]) behind o0 of a command ``gain_o0·o0 + gain_o1·o1``.

    With the SO(2) convention (o1 leads o0 by π/2): ``(1, 0)`` → 0, ``(−1, 0)``
    → π, ``(0, 1)`` → −π/2 (o1 leads). The gait map of a joint gives the gains.
    """
    if gain_o0 == 0.0 and gain_o1 == 0.0:
        raise ValueError("command_phase: the command does not depend on the CPG (gains 0, 0)")
    lag = -math.atan2(gain_o1, gain_o0)
    return math.pi if lag <= -math.pi + 1e-12 else lag


@dataclass(frozen=True)
class AfdcParameters:
    """Numbers of the AFDC rules (see :class:`AfdcOscillator` for the equations).

    Each plastic synapse w ∈ {β, γ, ε} follows
    ``w ← w + hebb_w · pre · o2 − decay_w · (w − w0)``; ``hebb_w < 0`` is
    anti-Hebbian. In the papers' notation (κ, τ): ``hebb = −κ/τ``, ``decay = 1/τ``.
    """

    alpha: float = 1.01  #: SO(2) gain (dimensionless, > 0)
    learning_rate: float = 2.0  #: μ (η in the papers) of the φ rule (≥ 0)
    hebb_beta: float = -5.0  #: β = w(H2←H0) correlation rate (signed)
    decay_beta: float = 0.001  #: β relaxation rate per step, in [0, 1]
    beta0: float = 0.0  #: β resting value
    hebb_gamma: float = 0.0  #: γ = w(H0←H2) correlation rate (signed); 0 keeps γ fixed
    decay_gamma: float = 0.0  #: γ relaxation rate per step, in [0, 1]
    gamma0: float = 0.1  #: γ resting value
    hebb_epsilon: float = 0.0  #: ε = w(H2←P) correlation rate (signed)
    decay_epsilon: float = 0.0  #: ε relaxation rate per step, in [0, 1]
    epsilon0: float = 0.5  #: ε resting value
    homeostasis_rate: float = 0.002  #: rate of the ε amplitude homeostasis (≥ 0; 0 = off)
    drive_amplitude: float = 0.5  #: target amplitude ρ of the H2 drive ε·P (> 0)
    epsilon_max: float = 50.0  #: ceiling of ε (> 0); ε is also kept ≥ 0
    phi_min: float = 0.005  #: φ floor, rad/step (≈ 0.048 Hz at 60 Hz)
    phi_max: float = DEFAULT_PHI_MAX  #: φ ceiling, rad/step (π/2: 15 Hz, a quarter of 60 Hz)
    phase_shift: float = 0.0  #: Δφ, rad: desired lag of P behind its own command, in [−π, π]
    input_phase: float = 0.0  #: ψ, rad: lag of P's command behind o0 (gait map), in [−π, π]
    beta_init: float = 0.0  #: initial β
    gamma_init: float = 0.1  #: initial γ
    epsilon_init: float = 0.5  #: initial ε


#: Named parameter sets. ``"homeostatic"`` (the default) locks over 0.3–2 Hz for
#: any perturbation amplitude from 0.05 to 2; ``"thesis"`` is Paper I eqs. 4–5
#: with κ = 1, τ = 100, η = 0.1, H2→H0 = 0.1, ε0 = 0.5 (entrains, but φ is biased
#: by −17 % at 0.3 Hz, +6 % at 2 Hz); ``"lab"`` is the lab code's MORF set, as in
#: mechanisms §2.5 (ε runs away with a real input: kept for comparison only).
AFDC_FORMS: dict[str, AfdcParameters] = {
    "homeostatic": AfdcParameters(),
    "thesis": AfdcParameters(
        learning_rate=0.1,
        hebb_beta=-0.01,
        decay_beta=0.01,
        hebb_epsilon=-0.01,
        decay_epsilon=0.01,
        epsilon0=0.5,
        homeostasis_rate=0.0,
        epsilon_init=0.5,
    ),
    "lab": AfdcParameters(
        learning_rate=1.0,
        hebb_beta=-1.0,
        decay_beta=0.01,
        hebb_gamma=-1.0,
        decay_gamma=0.01,
        gamma0=1.0,
        hebb_epsilon=1.0,
        decay_epsilon=0.01,
        epsilon0=0.01,
        homeostasis_rate=0.0,
        gamma_init=1.0,
        epsilon_init=0.1,
    ),
}

PARAMETER_NAMES = tuple(f.name for f in fields(AfdcParameters))
_INDEX = {n: i for i, n in enumerate(PARAMETER_NAMES)}
#: Fields that only give the initial coupling state; the rules never read them.
_INITIAL_STATE_NAMES = ("beta_init", "gamma_init", "epsilon_init")
_UNIT = (0.0, 1.0)


def _validate(name: str, value: float) -> float:
    if name == "alpha":
        return check_positive(name, value)
    if name in ("learning_rate", "homeostasis_rate"):
        return check_nonnegative(name, value)
    if name.startswith("decay_"):
        return check_range(name, value, *_UNIT)
    if name in ("drive_amplitude", "epsilon_max"):
        return check_positive(name, value)
    if name in ("phi_min", "phi_max"):
        return check_phi(name, value)
    if name in ("phase_shift", "input_phase"):
        return check_range(name, value, -math.pi, math.pi)
    if name == "epsilon_init":
        return check_nonnegative(name, value)
    # any finite number (the open bounds reject ±inf)
    return check_range(name, value, -math.inf, math.inf, low_open=True, high_open=True)


def validate_afdc_parameters(p: AfdcParameters) -> AfdcParameters:
    """Check every field; raise ``ValueError`` naming the first bad one."""
    for n in PARAMETER_NAMES:
        _validate(n, getattr(p, n))
    if not p.phi_min < p.phi_max:
        raise ValueError(f"phi_min must be < phi_max, got {p.phi_min} >= {p.phi_max}")
    return p


def afdc_step(
    o: np.ndarray, phi: float, w: np.ndarray, p_in: float, q: np.ndarray
) -> tuple[np.ndarray, float, np.ndarray]:
    """One controller step of the AFDC network (pure numpy).

    The oscillator frame is rotated by Δφ + ψ (``phase_shift + input_phase``).

    ``o`` = (o0, o1, o2), ``w`` = (β, γ, ε), ``p_in`` = P(n), ``q`` the parameter
    vector in :class:`AfdcParameters` field order. Returns (o, φ, w) at n + 1.
    """
    I = _INDEX  # noqa: N806
    o0, o1, o2 = o
    beta, gamma, eps = w
    alpha = q[I["alpha"]]
    lag = q[I["phase_shift"]] + q[I["input_phase"]]
    cd, sd = math.cos(lag), math.sin(lag)
    c, s = math.cos(phi), math.sin(phi)
    # Oscillator frame rotated back by Δφ: u0 lags o0 by Δφ, u1 is its quadrature.
    u0 = cd * o0 - sd * o1
    u1 = sd * o0 + cd * o1
    w01 = alpha * s
    a0 = alpha * c * o0 + w01 * o1 + gamma * cd * o2
    a1 = -w01 * o0 + alpha * c * o1 - gamma * sd * o2
    o2n = math.tanh(beta * u0 + eps * p_in)
    phi_n = phi + q[I["learning_rate"]] * gamma * o2n * w01 * u1
    phi_n = min(max(phi_n, q[I["phi_min"]]), q[I["phi_max"]])
    beta_n = beta + q[I["hebb_beta"]] * u0 * o2n - q[I["decay_beta"]] * (beta - q[I["beta0"]])
    gamma_n = (
        gamma + q[I["hebb_gamma"]] * u0 * o2n - q[I["decay_gamma"]] * (gamma - q[I["gamma0"]])
    )
    drive = eps * p_in / q[I["drive_amplitude"]]
    eps_n = (
        eps
        + q[I["hebb_epsilon"]] * p_in * o2n
        - q[I["decay_epsilon"]] * (eps - q[I["epsilon0"]])
        + q[I["homeostasis_rate"]] * eps * (1.0 - 2.0 * drive * drive)
    )
    eps_n = min(max(eps_n, 0.0), q[I["epsilon_max"]])
    o_n = np.array([math.tanh(a0), math.tanh(a1), o2n])
    return o_n, phi_n, np.array([beta_n, gamma_n, eps_n])


class AfdcOscillator(Diagram):
    """SO(2) CPG with AFDC frequency adaptation to an external perturbation P.

    Network, one step per controller period (n → n + 1), with
    ``W = α [[cos φ, sin φ], [−sin φ, cos φ]]``, the total lag ``λ = Δφ + ψ``
    and the rotated oscillator frame ``u0 = cos λ·o0 − sin λ·o1`` (a copy of
    o0 delayed by λ) and ``u1 = sin λ·o0 + cos λ·o1`` (its quadrature,
    leading u0 by π/2)::

        a0 = w00 o0 + w01 o1 + γ cos λ · o2
        a1 = w10 o0 + w11 o1 − γ sin λ · o2
        o0, o1 ← tanh(a0), tanh(a1)
        o2(n+1) = tanh(β u0(n) + ε P(n))
        φ ← clamp(φ + μ · γ · o2(n+1) · w01 · u1(n),  phi_min, phi_max)
        β ← β + hebb_β · u0 · o2(n+1) − decay_β (β − β0)
        γ ← γ + hebb_γ · u0 · o2(n+1) − decay_γ (γ − γ0)
        ε ← ε + hebb_ε · P · o2(n+1) − decay_ε (ε − ε0) + h · ε (1 − 2 (ε P / ρ)²)
        ε ← clamp(ε, 0, epsilon_max)

    With Δφ = ψ = 0 this is mechanisms §2.5 (thesis structure, plus γ plastic as in
    the lab code). Choices where the papers are silent, and why:

    * **ψ, the phase of the fed-back joint's own command** (``input_phase``):
      Δφ is a property of the body (how far a joint lags the command it is
      given), but the rule compares P with o0. A joint the gait drives with
      −o0 (MORF's tripod-delayed legs 1, 3, 5, or a right-side BC joint whose
      command is sign-flipped) follows a command half a period away from o0;
      read against o0 its lag looks like Δφ + π, the φ rule's fixed point
      changes sign and φ runs away (MORF fed by BC1: φ 0.45 → 2.2 rad/step in
      45 s, walking stops). With ψ = the command's lag behind o0 (π there; the
      builder takes it from the gait map, :func:`command_phase`), P is
      compared with its own command, and any joint locks like BC0.
    * **φ range** [phi_min, phi_max], default [0.005, π/2] rad/step
      (0.048–15 Hz): the rule cannot leave it. π/2 is four samples per
      period, the fastest at which the SO(2) pair (o0, o1) is still a sampled
      quadrature oscillation and f ≈ φ·60/2π holds; above it the 60 Hz
      controller aliases (π is the Nyquist limit). Scenarios narrow it to
      ``controller.adaptation.phi_min/phi_max`` (0.03–0.6), the range shared
      by every mechanism.

    * **Δφ** is imposed by letting H2 see the rotated frame (u0, u1) instead of
      (o0, o1), and by projecting H2 back along u0 (H2→H0 = γ cos Δφ,
      H2→H1 = −γ sin Δφ). The φ rule then vanishes on average when P is in
      phase with u0, i.e. when **P lags the command o0 by Δφ**. This is what
      is verifiable: with a plant in the loop (o0 → plant → P) the CPG settles
      at the frequency where the plant lags by Δφ; with an external sinusoid
      the CPG locks to it with o0 leading P by Δφ.
    * **Timing**: the plasticity pairs H2's new output o2(n+1) with the
      pre-synaptic values it was computed from (u0(n), u1(n), P(n)), so the
      one-step neuron delay does not bias the phase.
    * **Default form ``"homeostatic"``**: a strong anti-Hebbian β
      (hebb_β = −5, decay 0.001) learns to cancel the part of εP that is
      in phase with u0, so at lock o2 ≈ 0 (only the phase error reaches H0):
      the CPG keeps its own amplitude (≈ 0.21) and φ its own frequency
      (φ·60/2π within ≈ 1 % of the input's, the residual being SO(2)'s own
      nonlinearity at small φ). A homeostatic term scales ε so that the
      drive εP has amplitude ρ = 0.5 whatever the amplitude of P (tested
      0.05–2), replacing the thesis' anti-Hebbian ε whose fixed point
      ε0/(1 + κB²/2) depends on P's amplitude B. γ is fixed at 0.1, μ = 2.
      P should be zero-mean (its offset, e.g. a BC joint's posture angle,
      also enters H2): high-pass it upstream if needed.
    * With no input (P ≡ 0) the homeostasis lets ε grow, up to ``epsilon_max``.

    .. code-block:: text

                          ┌────────────────┐
        perturbation ────►│ AfdcOscillator ├────► cpg      (o0, o1)
                          │                ├────► phi      (φ)
                          │                ├────► coupling (β, γ, ε)
                          └────────────────┘

    Ports:
        perturbation (input, 1): P, any unit (e.g. rad of a BC joint angle).
        cpg (output, 2): (o0, o1), dimensionless; o1 leads o0 by π/2 as in
            :class:`SO2Oscillator`. Read from state.
        phi (output, 1): φ, rad/step (f ≈ φ·60/2π Hz). Read from state.
        coupling (output, 3): (β, γ, ε) = (w(H2←H0), w(H0←H2), w(H2←P)).

    State (discrete, of the ``afdc`` register, updated every ``period`` s,
    default 1/60 s, offset 0): (o0, o1, o2, φ, β, γ, ε).

    Built of Drake's C++ systems, nothing in Python while it runs: a
    :class:`~morf_drake.systems.symbolic.DiscreteLaw` (``afdc``, the law of
    :func:`afdc_step`; a test checks them equal within 1e-12 on a
    trajectory), the parameters a ``ConstantVectorSource``, the outputs
    ``MatrixGain`` selections of the state.

    Parameters (Context, one numeric parameter vector in
    :class:`AfdcParameters` field order; use :meth:`set_parameter` /
    :meth:`get_parameter` or the named setters): alpha, learning_rate μ,
    hebb_*/decay_*/*0 for β, γ, ε, homeostasis_rate h, drive_amplitude ρ,
    epsilon_max, phi_min, phi_max, phase_shift Δφ (rad), input_phase ψ (rad).
    The ``*_init`` fields
    (stored in the vector too) are only the default initial coupling state:
    change the state with :meth:`set_coupling`.
    """

    def __init__(
        self,
        phi0: float = 0.015 * math.pi,
        *,
        form: str = "homeostatic",
        phase_shift: float | None = None,
        input_phase: float | None = None,
        initial_state=SO2_REFERENCE_INITIAL_STATE,
        period: float = CONTROL_PERIOD,
        **overrides: float,
    ):
        """``phi0``: initial φ (rad/step); ``form``: a key of :data:`AFDC_FORMS`;
        ``phase_shift``: Δφ in rad (overrides the form's); ``input_phase``: ψ
        in rad, the lag of the fed-back signal's command behind o0
        (:func:`command_phase`); ``initial_state``:
        (o0, o1); further keyword arguments override single
        :class:`AfdcParameters` fields (e.g. ``learning_rate=8``)."""
        super().__init__()
        check_choice("form", form, list(AFDC_FORMS))
        unknown = set(overrides) - set(PARAMETER_NAMES)
        if unknown:
            raise ValueError(
                f"unknown AFDC parameter(s) {sorted(unknown)}; allowed: {PARAMETER_NAMES}"
            )
        params = replace(AFDC_FORMS[form], **overrides)
        if phase_shift is not None:
            params = replace(params, phase_shift=phase_shift)
        if input_phase is not None:
            params = replace(params, input_phase=input_phase)
        self.parameters = validate_afdc_parameters(params)
        phi0 = check_phi("phi0", phi0)
        phi0 = check_range("phi0", phi0, params.phi_min, params.phi_max)
        x0 = check_array("initial_state", initial_state, (2,))
        self.period = check_positive("period", period)
        self.form = form

        q_values = np.array([getattr(params, n) for n in PARAMETER_NAMES])
        initial = [x0[0], x0[1], 0.0, phi0, params.beta_init, params.gamma_init]
        initial.append(params.epsilon_init)
        x = variables("x", 7)
        p_in = Variable("P")
        q = [Variable(n) for n in PARAMETER_NAMES]
        builder = DiagramBuilder()
        self._params = parameter_source(builder, q_values, "parameters")
        self._law = DiscreteLaw(
            builder, "afdc", x, initial, [[p_in], q], self._dynamics(x, p_in, q), self.period
        )
        builder.Connect(self._params.get_output_port(), self._law.input_port(1))
        state = self._law.register.get_output_port()
        builder.ExportInput(self._law.input_port(0), "perturbation")
        builder.ExportOutput(select(builder, state, [0, 1], "cpg"), "cpg")
        builder.ExportOutput(select(builder, state, [3], "phi"), "phi")
        builder.ExportOutput(select(builder, state, [4, 5, 6], "coupling"), "coupling")
        builder.BuildInto(self)
        self.perturbation_input_port = self.GetInputPort("perturbation")
        self.cpg_output_port = self.GetOutputPort("cpg")
        self.phi_output_port = self.GetOutputPort("phi")
        self.coupling_output_port = self.GetOutputPort("coupling")

    @staticmethod
    def _dynamics(x, p_in, q) -> list:
        """:func:`afdc_step` as expressions of the state (o0, o1, o2, φ, β, γ, ε), P, q."""
        o0, o1, o2, phi, beta, gamma, eps = x
        k = dict(zip(PARAMETER_NAMES, q, strict=True))
        alpha, lag = k["alpha"], k["phase_shift"] + k["input_phase"]
        cd, sd = cos(lag), sin(lag)
        c, s = cos(phi), sin(phi)
        u0 = cd * o0 - sd * o1
        u1 = sd * o0 + cd * o1
        w01 = alpha * s
        a0 = alpha * c * o0 + w01 * o1 + gamma * cd * o2
        a1 = -w01 * o0 + alpha * c * o1 - gamma * sd * o2
        o2n = tanh(beta * u0 + eps * p_in)
        phi_n = phi + k["learning_rate"] * gamma * o2n * w01 * u1
        phi_n = sym_min(sym_max(phi_n, k["phi_min"]), k["phi_max"])
        beta_n = beta + k["hebb_beta"] * u0 * o2n - k["decay_beta"] * (beta - k["beta0"])
        gamma_n = gamma + k["hebb_gamma"] * u0 * o2n - k["decay_gamma"] * (gamma - k["gamma0"])
        drive = eps * p_in / k["drive_amplitude"]
        eps_n = (
            eps
            + k["hebb_epsilon"] * p_in * o2n
            - k["decay_epsilon"] * (eps - k["epsilon0"])
            + k["homeostasis_rate"] * eps * (1.0 - 2.0 * drive * drive)
        )
        eps_n = sym_min(sym_max(eps_n, 0.0), k["epsilon_max"])
        return [tanh(a0), tanh(a1), o2n, phi_n, beta_n, gamma_n, eps_n]

    def _values(self, context) -> np.ndarray:
        return self._law.get_state(self, context)

    def _set_values(self, context, values) -> None:
        self._law.set_state(self, context, values)

    # -- parameters ---------------------------------------------------------
    def get_parameter(self, context, name: str) -> float:
        check_choice("name", name, PARAMETER_NAMES)
        return float(read_parameters(self, self._params, context)[_INDEX[name]])

    def set_parameter(self, context, name: str, value: float) -> None:
        """Set one :class:`AfdcParameters` field in the Context (validated).

        The ``*_init`` fields are initial state, not rule parameters: setting
        them here would change nothing, so it raises; use :meth:`set_coupling`.
        """
        check_choice("name", name, PARAMETER_NAMES)
        if name in _INITIAL_STATE_NAMES:
            raise ValueError(
                f"{name} is the initial coupling state, not a Context parameter; "
                "set (beta, gamma, epsilon) with set_coupling"
            )
        v = _validate(name, value)
        vec = read_parameters(self, self._params, context)
        if name == "phi_min" and not v < vec[_INDEX["phi_max"]]:
            raise ValueError(f"phi_min must be < phi_max ({vec[_INDEX['phi_max']]:.6g}), got {v}")
        if name == "phi_max" and not v > vec[_INDEX["phi_min"]]:
            raise ValueError(f"phi_max must be > phi_min ({vec[_INDEX['phi_min']]:.6g}), got {v}")
        vec[_INDEX[name]] = v
        write_parameters(self, self._params, context, vec)

    def set_learning_rate(self, context, mu: float) -> None:
        self.set_parameter(context, "learning_rate", mu)

    def set_phase_shift(self, context, phase_shift: float) -> None:
        self.set_parameter(context, "phase_shift", phase_shift)

    def set_input_phase(self, context, input_phase: float) -> None:
        self.set_parameter(context, "input_phase", input_phase)

    def set_alpha(self, context, alpha: float) -> None:
        self.set_parameter(context, "alpha", alpha)

    # -- state --------------------------------------------------------------
    def set_phi(self, context, phi: float) -> None:
        """Set the current φ (state) in the Context."""
        lo = self.get_parameter(context, "phi_min")
        hi = self.get_parameter(context, "phi_max")
        x = self._values(context)
        x[3] = check_range("phi", check_phi("phi", phi), lo, hi)
        self._set_values(context, x)

    def get_phi(self, context) -> float:
        return float(self._values(context)[3])

    def set_state(self, context, o) -> None:
        """Set (o0, o1) in the Context."""
        x = self._values(context)
        x[:2] = check_array("state", o, (2,))
        self._set_values(context, x)

    def set_coupling(self, context, coupling) -> None:
        """Set (β, γ, ε) in the Context."""
        w = check_array("coupling", coupling, (3,))
        check_nonnegative("epsilon", w[2])
        x = self._values(context)
        x[4:] = w
        self._set_values(context, x)
