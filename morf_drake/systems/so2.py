"""SO(2) oscillator, the central pattern generator (mechanisms §2.1; Pasemann et al. 2003)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.symbolic import Variable, cos, sin, tanh
from pydrake.systems.framework import Diagram, DiagramBuilder

from morf_drake.systems.symbolic import (
    DiscreteLaw,
    parameter_source,
    read_parameters,
    write_parameters,
)
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_array, check_phi, check_positive

#: Reference initial state o(0) (mechanisms §2.1).
SO2_REFERENCE_INITIAL_STATE: tuple[float, float] = (0.2012, 0.0)


def so2_step(o: np.ndarray, phi: float, alpha: float) -> np.ndarray:
    """One step ``o(n+1) = tanh(W(φ) o(n))`` of the SO(2) network."""
    c, s = math.cos(phi), math.sin(phi)
    return np.tanh(alpha * np.array([c * o[0] + s * o[1], -s * o[0] + c * o[1]]))


class SO2Oscillator(Diagram):
    """Two fully connected tanh neurons with an SO(2) weight matrix.

    ``o_i(n+1) = tanh(Σ_j w_ij o_j(n))``, ``W = α [[cos φ, sin φ], [−sin φ, cos φ]]``.
    At α = 1.01 the outputs settle on a near-harmonic limit cycle of amplitude
    ≈ 0.198 at ``f ≈ φ/(2π) · 60 Hz`` (measured within 1 % for φ from 0.01π to
    0.35), the two outputs a quarter period apart.

    Phase sign: with this W (thesis eq. 4, the lab code) the state rotates by
    −φ per step, so o0 = A cos θ, o1 = −A sin θ: **o1 leads o0 by π/2** (o0
    lags o1). mechanisms §2.1's "o1 lagging o0" has the sign the other way round;
    the equation is kept: mapping o0 → BC and o1 → CF it gives the thesis'
    intralimb order (CF moves first, then BC).

    .. code-block:: text

                   ┌───────────────┐
        phi* ─────►│ SO2Oscillator ├────► cpg       (o0, o1)
                   │               ├────► cpg_next  (o0, o1)(n + 1)
                   └───────────────┘

    Built of Drake's C++ systems (nothing in Python while it runs): a
    :class:`~morf_drake.systems.symbolic.DiscreteLaw` (``so2``) whose update
    is the map above (the law of :func:`so2_step`; a test checks them equal
    within 1e-12 on a trajectory), the parameters a ``ConstantVectorSource``.

    Ports:
        phi (input, optional, 1): φ in rad/step, present when ``phi_input=True``;
            it then replaces the ``phi`` parameter. Used as given (the
            frequency adapters clamp it to (0, π)).
        cpg (output, 2): (o0, o1), dimensionless, read from state.
        cpg_next (output, 2): the update law's output, o(n + 1) = tanh(W o(n)),
            the state the next tick will hold (depends on time: read it only
            from an update at the same tick, as the fused CPG-RBF network
            does, :class:`~morf_drake.systems.cpg_rbf.CpgRbfNetwork`).

    State:
        discrete (2): (o0, o1), updated every ``period`` seconds (default 1/60 s).

    Parameters (Context; set them with the setters below, which take this
    system's Context):
        phi (rad/step, in (0, π)), alpha (> 0, dimensionless).
    """

    def __init__(
        self,
        phi: float = 0.015 * math.pi,
        alpha: float = 1.01,
        initial_state=SO2_REFERENCE_INITIAL_STATE,
        *,
        phi_input: bool = False,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__()
        phi = check_phi("phi", phi)
        alpha = check_positive("alpha", alpha)
        period = check_positive("period", period)
        x0 = check_array("initial_state", initial_state, (2,))
        o = [Variable("o0"), Variable("o1")]
        phi_in, phi_p, alpha_p = Variable("phi_in"), Variable("phi"), Variable("alpha")
        p = phi_in if phi_input else phi_p
        c, s = cos(p), sin(p)
        builder = DiagramBuilder()
        self._params = parameter_source(builder, [phi, alpha], "parameters")
        self._law = DiscreteLaw(
            builder,
            "so2",
            o,
            x0,
            [[phi_in], [phi_p, alpha_p]] if phi_input else [[phi_p, alpha_p]],
            [tanh(alpha_p * (c * o[0] + s * o[1])), tanh(alpha_p * (-s * o[0] + c * o[1]))],
            period,
        )
        if phi_input:
            builder.ExportInput(self._law.input_port(0), "phi")
        builder.Connect(self._params.get_output_port(), self._law.input_port(int(phi_input)))
        builder.ExportOutput(self._law.register.get_output_port(), "cpg")
        builder.ExportOutput(self._law.law.get_output_port(), "cpg_next")
        builder.BuildInto(self)
        self.phi_input_port = self.GetInputPort("phi") if phi_input else None
        self.cpg_output_port = self.GetOutputPort("cpg")
        self.cpg_next_output_port = self.GetOutputPort("cpg_next")
        self.period = period

    # -- parameters ---------------------------------------------------------
    def get_phi(self, context) -> float:
        """φ from the Context parameter (ignores the input port)."""
        return float(read_parameters(self, self._params, context)[0])

    def set_phi(self, context, phi: float) -> None:
        write_parameters(
            self, self._params, context, [check_phi("phi", phi), self.get_alpha(context)]
        )

    def get_alpha(self, context) -> float:
        return float(read_parameters(self, self._params, context)[1])

    def set_alpha(self, context, alpha: float) -> None:
        write_parameters(
            self, self._params, context, [self.get_phi(context), check_positive("alpha", alpha)]
        )

    def get_state(self, context) -> np.ndarray:
        """(o0, o1) in the Context."""
        return self._law.get_state(self, context)

    def set_state(self, context, o) -> None:
        """Set (o0, o1) in the Context."""
        self._law.set_state(self, context, check_array("state", o, (2,)))

    def current_phi(self, context) -> float:
        """φ in use: the input port's value when present, else the parameter."""
        if self.phi_input_port is not None:
            return float(self.phi_input_port.Eval(context)[0])
        return self.get_phi(context)
