"""Adaptive-frequency Hopf oscillator (AFO) of Righetti et al. (mechanisms §2.5: a baseline).

    ẋ = γ(μ − r²) x − ω y + ε_F · F
    ẏ = γ(μ − r²) y + ω x
    ω̇ = −K_F · F · y / r,          r = √(x² + y²)

discretised at the controller rate.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.systems.frequency_adapter import DEFAULT_PHI_MAX
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import (
    check_array,
    check_choice,
    check_int,
    check_nonnegative,
    check_phi,
    check_positive,
    check_range,
)

_NAMES = (
    "gamma",
    "mu",
    "coupling",
    "learning_rate",
    "relative",
    "amplitude",
    "phi_min",
    "phi_max",
    "input_phase",
)
_INDEX = {n: i for i, n in enumerate(_NAMES)}


def hopf_afo_step(
    state: np.ndarray, f_in: float, q: np.ndarray, dt: float, substeps: int
) -> np.ndarray:
    """Advance (x, y, ω) by one controller period ``dt`` with F held constant.

    The input enters along the oscillator direction rotated by ψ
    (``input_phase``): ``ε_F F (cos ψ, sin ψ)`` and ``ω̇ = −K_F F (cos ψ·y −
    sin ψ·x)/r``, which is Righetti's AFO written in the frame whose x axis
    lags x by ψ (ψ = 0: the classic form; ψ = π: F replaced by −F).

    Semi-implicit (symplectic) Euler with ``substeps`` equal sub-steps:
    x first, then y with the new x, then ω with the new y. ω is clamped to
    [phi_min, phi_max] / dt after every sub-step. ``q`` is the parameter
    vector in ``_NAMES`` order.
    """
    x, y, w = state
    g, mu, eps = q[_INDEX["gamma"]], q[_INDEX["mu"]], q[_INDEX["coupling"]]
    cp, sp = math.cos(q[_INDEX["input_phase"]]), math.sin(q[_INDEX["input_phase"]])
    k = q[_INDEX["learning_rate"]]
    rel = q[_INDEX["relative"]] > 0.5
    w_lo, w_hi = q[_INDEX["phi_min"]] / dt, q[_INDEX["phi_max"]] / dt
    h = dt / substeps
    for _ in range(substeps):
        r2 = x * x + y * y
        e_f, k_f = (eps * w, k * w) if rel else (eps, k)
        x = x + h * (g * (mu - r2) * x - w * y + cp * e_f * f_in)
        r2 = x * x + y * y
        y = y + h * (g * (mu - r2) * y + w * x + sp * e_f * f_in)
        r = math.sqrt(x * x + y * y)
        if r > 1e-12:
            w = w - h * k_f * f_in * (cp * y - sp * x) / r
        w = min(max(w, w_lo), w_hi)
    return np.array([x, y, w])


@no_witness_lookup
class HopfAfo(LeafSystem):
    """Righetti's adaptive-frequency Hopf oscillator as a discrete Drake system.

    Two coupling modes (parameter ``relative``):

    * ``relative=True`` (default): ε_F = ε·ω and K_F = K·ω, i.e. the coupling
      and the learning gain are per radian of oscillator phase, so locking
      behaves the same at 0.3 Hz as at 2 Hz. Default ε = K = 0.3 locks a unit
      sinusoid of 0.3–2 Hz from 1.43 Hz within ≈ 70 s; mean ω within ≈ 1 %,
      ripple of ω ≈ 8 % peak-to-peak at 0.3 Hz, ≈ 1 % at 2 Hz.
    * ``relative=False``: the classic form, ε_F = ε and K_F = K in 1/s
      (Righetti et al. 2006 use K = ε). ε ≈ 3 is needed to lock 0.3 Hz from
      1.43 Hz in 120 s, at the price of a large ω ripple (≈ 40 % at 0.3 Hz).

    Discretisation: F is held over each controller period (zero-order hold)
    and the flow is integrated with ``substeps`` (default 10) semi-implicit
    Euler sub-steps (x, then y with the new x, then ω with the new y). ω is
    clamped to [phi_min, phi_max]/dt (defaults 0.005 and π/2 rad/step, the
    range declared for the adaptive oscillators: see
    :class:`~morf_drake.systems.afdc.AfdcOscillator`).

    ``input_phase`` ψ (rad): the lag behind cpg[0] of the command of the
    joint that F comes from (π for a joint driven by −cpg[0], e.g. MORF's
    tripod-delayed legs), so that F is compared with its own command; without
    it a joint in anti-phase pushes ω the wrong way.

    Outputs are scaled to match :class:`SO2Oscillator` and be a drop-in
    replacement for it: ``cpg = amplitude/√μ · (x, −y)``, so cpg[1] leads
    cpg[0] by π/2 like SO(2)'s o1 (the Hopf y itself lags x), with
    ``amplitude`` = 0.198 by default. ``phi = ω·dt`` in rad/step.

    .. code-block:: text

                          ┌─────────┐
        perturbation ────►│ HopfAfo ├────► cpg   (x, −y) · amplitude/√μ
                          │         ├────► phi   ω·dt (rad/step)
                          │         ├────► omega ω (rad/s)
                          └─────────┘

    Ports:
        perturbation (input, 1): F, any unit (ε is per unit of F).
        cpg (output, 2), phi (output, 1), omega (output, 1): read from state.

    State (discrete, updated every ``period`` s, offset 0): (x, y, ω).

    Parameters (Context): gamma γ (1/s, > 0), mu μ (> 0, r² of the limit
    cycle), coupling ε (≥ 0), learning_rate K (≥ 0), relative (0 or 1),
    amplitude (> 0), phi_min, phi_max (rad/step, in (0, π)), input_phase ψ
    (rad, in [−π, π]).
    """

    def __init__(
        self,
        phi0: float = 0.015 * math.pi,
        *,
        gamma: float = 10.0,
        mu: float = 1.0,
        coupling: float = 0.3,
        learning_rate: float | None = None,
        relative: bool = True,
        amplitude: float = 0.198,
        initial_state=(1.0, 0.0),
        phi_min: float = 0.005,
        phi_max: float = DEFAULT_PHI_MAX,
        input_phase: float = 0.0,
        substeps: int = 10,
        period: float = CONTROL_PERIOD,
    ):
        """``phi0``: initial ω·dt (rad/step); ``learning_rate`` defaults to
        ``coupling``; ``initial_state``: (x, y) of the Hopf oscillator."""
        super().__init__()
        self.period = check_positive("period", period)
        self.substeps = check_int("substeps", substeps, 1)
        phi_min = check_phi("phi_min", phi_min)
        phi_max = check_phi("phi_max", phi_max)
        if not phi_min < phi_max:
            raise ValueError(f"phi_min must be < phi_max, got {phi_min} >= {phi_max}")
        phi0 = check_range("phi0", check_phi("phi0", phi0), phi_min, phi_max)
        if learning_rate is None:
            learning_rate = coupling
        q = [
            check_positive("gamma", gamma),
            check_positive("mu", mu),
            check_nonnegative("coupling", coupling),
            check_nonnegative("learning_rate", learning_rate),
            1.0 if relative else 0.0,
            check_positive("amplitude", amplitude),
            phi_min,
            phi_max,
            check_range("input_phase", input_phase, -math.pi, math.pi),
        ]
        xy = check_array("initial_state", initial_state, (2,))
        self._param = self.DeclareNumericParameter(BasicVector(q))
        self._state = self.DeclareDiscreteState(BasicVector([xy[0], xy[1], phi0 / self.period]))
        self.perturbation_input_port = self.DeclareVectorInputPort("perturbation", 1)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self.Update)
        ticket = {self.xd_ticket(), self.all_parameters_ticket()}
        self.cpg_output_port = self.DeclareVectorOutputPort(
            "cpg", 2, self.CalcCpg, prerequisites_of_calc=ticket
        )
        self.phi_output_port = self.DeclareVectorOutputPort(
            "phi", 1, self.CalcPhi, prerequisites_of_calc={self.xd_ticket()}
        )
        self.omega_output_port = self.DeclareVectorOutputPort(
            "omega", 1, self.CalcOmega, prerequisites_of_calc={self.xd_ticket()}
        )

    # -- parameters ---------------------------------------------------------
    def get_parameter(self, context, name: str) -> float:
        check_choice("name", name, _NAMES)
        return float(context.get_numeric_parameter(self._param).GetAtIndex(_INDEX[name]))

    def _set(self, context, name: str, value: float) -> None:
        context.get_mutable_numeric_parameter(self._param).SetAtIndex(_INDEX[name], value)

    def set_gamma(self, context, gamma: float) -> None:
        self._set(context, "gamma", check_positive("gamma", gamma))

    def set_mu(self, context, mu: float) -> None:
        self._set(context, "mu", check_positive("mu", mu))

    def set_coupling(self, context, coupling: float) -> None:
        self._set(context, "coupling", check_nonnegative("coupling", coupling))

    def set_learning_rate(self, context, learning_rate: float) -> None:
        self._set(context, "learning_rate", check_nonnegative("learning_rate", learning_rate))

    def set_input_phase(self, context, input_phase: float) -> None:
        psi = check_range("input_phase", input_phase, -math.pi, math.pi)
        self._set(context, "input_phase", psi)

    def set_amplitude(self, context, amplitude: float) -> None:
        self._set(context, "amplitude", check_positive("amplitude", amplitude))

    # -- state --------------------------------------------------------------
    def set_phi(self, context, phi: float) -> None:
        """Set ω = φ/dt in the Context (φ in rad/step)."""
        lo, hi = self.get_parameter(context, "phi_min"), self.get_parameter(context, "phi_max")
        phi = check_range("phi", check_phi("phi", phi), lo, hi)
        context.get_mutable_discrete_state(self._state).SetAtIndex(2, phi / self.period)

    def set_state(self, context, xy) -> None:
        """Set the Hopf (x, y) in the Context."""
        xy = check_array("state", xy, (2,))
        st = context.get_mutable_discrete_state(self._state)
        st.SetAtIndex(0, xy[0])
        st.SetAtIndex(1, xy[1])

    # -- outputs ------------------------------------------------------------
    def CalcCpg(self, context, output):
        x, y, _ = context.get_discrete_state(self._state).get_value()
        scale = self.get_parameter(context, "amplitude") / math.sqrt(
            self.get_parameter(context, "mu")
        )
        output.SetFromVector([scale * x, -scale * y])

    def CalcPhi(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._state).GetAtIndex(2) * self.period)

    def CalcOmega(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._state).GetAtIndex(2))

    # -- dynamics -----------------------------------------------------------
    def Update(self, context, discrete_state):
        q = context.get_numeric_parameter(self._param).get_value()
        s = context.get_discrete_state(self._state).get_value()
        f_in = float(self.perturbation_input_port.Eval(context)[0])
        s_n = hopf_afo_step(s, f_in, q, self.period, self.substeps)
        discrete_state.get_mutable_vector(self._state).SetFromVector(s_n)
