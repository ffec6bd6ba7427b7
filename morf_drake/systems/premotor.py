"""RBF premotor layer of the CPG-RBF network (mechanisms §2.6; thesis Papers III–V, eqs. 3–4).

Each hidden neuron is a two-dimensional Gaussian centred on a point of the
SO(2) limit cycle, so it fires at a fixed phase of the stepping cycle:

    P_h(n) = exp(−[(o0(n) − μ_h,0)² + (o1(n) − μ_h,1)²] / σ²),   h = 1..H

The centres μ_h are *computed*: the SO(2) map is run onto its limit cycle at a
reference φ (default 0.02π, α = 1.01, as in the reference implementation), its
period T (a real number of steps) is measured from the upward zero crossings
of o1, and H points are taken evenly in time over one period,
μ_h = o(t0 + (h − 1)·T/H), t0 being an upward zero crossing of o1 (where o0 is
at its minimum). The orbit is quasi-periodic, so the samples of a long run,
folded by their time modulo T, cover the closed curve densely; the centres
are interpolated from them (error ≈ 1e-5).

Choice where the thesis is ambiguous: eq. 4 of the thesis writes the spacing
as T/(H − 1), which would put the first and last centre on the same point of
a closed cycle; the reference implementation sampled one period every 5 steps
(T ≈ 100.2 steps at φ = 0.02π), i.e. a spacing of T/H. This module uses T/H.
"""

from __future__ import annotations

import functools
import inspect
import math

import numpy as np
from pydrake.symbolic import Variable, exp
from pydrake.systems.framework import BasicVector, Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Multiplexer, SymbolicVectorSystem

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.systems.so2 import SO2_REFERENCE_INITIAL_STATE, so2_step
from morf_drake.systems.symbolic import (
    parameter_source,
    read_parameters,
    variables,
    write_parameters,
)
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_array, check_int, check_phi, check_positive

#: Defaults of the reference implementation (mechanisms §2.6).
DEFAULT_NUM_KERNELS: int = 20
DEFAULT_SIGMA2: float = 0.04
DEFAULT_CENTRE_PHI: float = 0.02 * math.pi
DEFAULT_CENTRE_ALPHA: float = 1.01


def bind_arguments(cls, self, args, kwargs) -> dict:
    """``cls.__init__``'s arguments bound to ``args``/``kwargs``, defaults applied.

    (The Python twins of the C++ layers take their C++ class's arguments.)
    """
    bound = inspect.signature(cls.__init__).bind(self, *args, **kwargs)
    bound.apply_defaults()
    return {k: v for k, v in bound.arguments.items() if k != "self"}


def _upward_zero_crossings(y: np.ndarray) -> np.ndarray:
    """Fractional step indices at which ``y`` crosses 0 upward (linear interpolation)."""
    idx = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))[0]
    return idx + (-y[idx]) / (y[idx + 1] - y[idx])


def so2_limit_cycle(
    phi: float = DEFAULT_CENTRE_PHI,
    alpha: float = DEFAULT_CENTRE_ALPHA,
    *,
    warmup_periods: int = 10,
    periods: int = 40,
) -> tuple[float, np.ndarray]:
    """Run the SO(2) map onto its limit cycle and measure it.

    Returns ``(T, orbit)``: the period ``T`` in controller steps (a real
    number, from the upward zero crossings of o1) and ``orbit``, an (N, 2)
    array of states on the limit cycle whose first sample follows an upward
    zero crossing of o1. Raises ``ValueError`` when the map does not oscillate
    (e.g. α ≤ 1, where the origin is stable).

    The map is iterated in Python (thousands of steps), and every Diagram
    with RBF kernels asks for the same few orbits, so the result is kept per
    argument set for the process; each call gets its own copy of the orbit.
    """
    phi = check_phi("phi", phi)
    alpha = check_positive("alpha", alpha)
    warmup_periods = check_int("warmup_periods", warmup_periods, low=1)
    periods = check_int("periods", periods, low=2)
    period, orbit = _so2_limit_cycle(float(phi), float(alpha), warmup_periods, periods)
    return period, orbit.copy()


@functools.lru_cache(maxsize=256)
def _so2_limit_cycle(
    phi: float, alpha: float, warmup_periods: int, periods: int
) -> tuple[float, np.ndarray]:
    """:func:`so2_limit_cycle` of checked arguments (cached; the orbit is read-only)."""
    approx_period = 2.0 * math.pi / phi
    n_total = int(math.ceil((warmup_periods + periods + 2) * approx_period * 1.5)) + 10
    xs = np.empty((n_total, 2))
    o = np.asarray(SO2_REFERENCE_INITIAL_STATE, dtype=float)
    for n in range(n_total):
        xs[n] = o
        o = so2_step(o, phi, alpha)
    crossings = _upward_zero_crossings(xs[:, 1])
    amplitude = float(np.max(np.abs(xs[-int(approx_period) :, 0])))
    if len(crossings) < warmup_periods + periods + 1 or amplitude < 1e-3:
        raise ValueError(
            f"SO(2) map with phi={phi:.6g}, alpha={alpha:.6g} does not oscillate "
            "(alpha must be > 1 for a limit cycle)"
        )
    used = crossings[warmup_periods : warmup_periods + periods + 1]
    period = float((used[-1] - used[0]) / periods)
    start = int(math.floor(used[0])) + 1
    stop = int(math.floor(used[-1])) + 1
    orbit = xs[start:stop].copy()
    orbit.flags.writeable = False
    return period, orbit


def compute_rbf_centres(
    num_kernels: int = DEFAULT_NUM_KERNELS,
    phi: float = DEFAULT_CENTRE_PHI,
    alpha: float = DEFAULT_CENTRE_ALPHA,
) -> np.ndarray:
    """Kernel centres μ_h (array (H, 2)) sampled evenly in time along one SO(2) period.

    ``μ_h = o(t0 + (h − 1)·T/H)`` with t0 an upward zero crossing of o1, the
    period T and the orbit from :func:`so2_limit_cycle` at (``phi``, ``alpha``).
    Kept per argument set for the process (each call gets its own copy).
    """
    num_kernels = check_int("num_kernels", num_kernels, low=2)
    phi = check_phi("phi", phi)
    alpha = check_positive("alpha", alpha)
    return _rbf_centres(num_kernels, float(phi), float(alpha)).copy()


@functools.lru_cache(maxsize=256)
def _rbf_centres(num_kernels: int, phi: float, alpha: float) -> np.ndarray:
    """:func:`compute_rbf_centres` of checked arguments (cached, read-only)."""
    period, orbit = so2_limit_cycle(phi, alpha)
    # Phase of every sample: its time since a zero crossing, folded by T.
    crossings = _upward_zero_crossings(orbit[:, 1])
    if len(crossings) == 0:
        raise ValueError("limit cycle too short to locate a zero crossing")
    t0 = crossings[0]
    phase = np.mod((np.arange(len(orbit)) - t0) / period, 1.0)
    order = np.argsort(phase)
    phase = phase[order]
    pts = orbit[order]
    # Periodic extension for interpolation across phase 0 ≡ 1.
    phase_ext = np.concatenate([phase[-1:] - 1.0, phase, phase[:1] + 1.0])
    pts_ext = np.concatenate([pts[-1:], pts, pts[:1]])
    targets = np.arange(num_kernels) / num_kernels
    centres = np.column_stack([np.interp(targets, phase_ext, pts_ext[:, k]) for k in range(2)])
    centres.flags.writeable = False
    return centres


def rbf_activations(o, centres: np.ndarray, sigma2: float) -> np.ndarray:
    """P_h = exp(−‖o − μ_h‖² / σ²) for one CPG state ``o`` (2,) and centres (H, 2)."""
    d = np.asarray(centres) - np.asarray(o, dtype=float)[None, :]
    return np.exp(-(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) / sigma2)


def kernel_expressions(o, sigma2, centres, sign: float = 1.0) -> list:
    """P_h(sign·o) as expressions of ``o`` (2), ``sigma2`` and ``centres`` (2H, row-major).

    The law of :func:`rbf_activations` (``sign`` −1: the kernels half a period away).
    """
    out = []
    for i in range(len(centres) // 2):
        d0 = centres[2 * i] - sign * o[0]
        d1 = centres[2 * i + 1] - sign * o[1]
        out.append(exp(-(d0 * d0 + d1 * d1) / sigma2))
    return out


class RbfSpec:
    """Construction checks shared by :class:`RbfLayer` and :class:`PythonRbfLayer`."""

    def _init_spec(self, num_kernels, sigma2, centre_phi, centre_alpha, centres) -> float:
        self.num_kernels = check_int("num_kernels", num_kernels, low=2)
        sigma2 = check_positive("sigma2", sigma2)
        if centres is None:
            centres = compute_rbf_centres(self.num_kernels, centre_phi, centre_alpha)
        else:
            centres = check_array("centres", centres, (self.num_kernels, 2))
        self._centres = np.array(centres, dtype=float)
        return sigma2

    @property
    def centres(self) -> np.ndarray:
        """Default centres μ (H, 2) this layer was built with (a copy)."""
        return self._centres.copy()


class RbfParameterSource:
    """σ² and the centres as one ``ConstantVectorSource`` ``_params`` (σ², then μ row-major).

    Shared by :class:`RbfLayer` and the fused network; every setter calls
    :meth:`_kernels_changed` (a hook).
    """

    def _kernels_changed(self, context) -> None:
        """Called after every setter (``context``: this system's)."""

    def get_sigma2(self, context) -> float:
        return float(read_parameters(self, self._params, context)[0])

    def set_sigma2(self, context, sigma2: float) -> None:
        p = read_parameters(self, self._params, context)
        p[0] = check_positive("sigma2", sigma2)
        write_parameters(self, self._params, context, p)
        self._kernels_changed(context)

    def get_centres(self, context) -> np.ndarray:
        return read_parameters(self, self._params, context)[1:].reshape(self.num_kernels, 2)

    def set_centres(self, context, centres) -> None:
        c = check_array("centres", centres, (self.num_kernels, 2))
        p = read_parameters(self, self._params, context)
        p[1:] = c.ravel()
        write_parameters(self, self._params, context, p)
        self._kernels_changed(context)


class RbfLayer(RbfParameterSource, RbfSpec, Diagram):
    """Radial-basis premotor layer: CPG state → H phase-tuned kernel activations.

    .. code-block:: text

                  ┌──────────┐
        cpg ─────►│ RbfLayer ├────► kernels          P(o(n))   (H)
                  │          ├────► kernels_delayed  P(−o(n))  (H)
                  └──────────┘

    Ports:
        cpg (input, 2): SO(2) state (o0, o1), dimensionless.
        kernels (output, H): P_h(o(n)) in (0, 1].
        kernels_delayed (output, H): P_h(−o(n)), the kernel activations half a
            CPG period later/earlier. The SO(2) map is odd (tanh(W·(−o)) =
            −tanh(W·o)), so its limit cycle is point-symmetric and −o(n) is
            the state half a period away, exactly and for any φ, including a φ
            that adapts online. The MotorLayer feeds these to the legs of the
            second tripod (trot) group. To use a real delay line instead, feed a
            second RbfLayer from :class:`~morf_drake.systems.premotor.HalfPeriodDelay`.

    State: none (direct feedthrough; the CPG output it reads is state).

    Parameters (Context):
        sigma2: σ², the whole divisor of the exponent (> 0), default 0.04.
        centres: μ (H × 2, stored row-major), default computed by
            :func:`compute_rbf_centres` at ``centre_phi`` (0.02π), α = 1.01.

    Built of Drake's C++ systems (no Python while it runs): the parameters a
    ``ConstantVectorSource`` (σ², then the centres row-major), a
    ``Multiplexer`` joining them to the CPG state and two stateless
    ``SymbolicVectorSystem``s, ``kernels`` (P(o)) and ``kernels_delayed``
    (P(−o)). Their outputs depend on time (Drake's default prerequisites), so
    a reader evaluated at every plant step re-evaluates them; a test compares
    both outputs with :class:`PythonRbfLayer` within 1e-12.

    mechanisms §2.6.
    """

    def __init__(
        self,
        num_kernels: int = DEFAULT_NUM_KERNELS,
        sigma2: float = DEFAULT_SIGMA2,
        *,
        centre_phi: float = DEFAULT_CENTRE_PHI,
        centre_alpha: float = DEFAULT_CENTRE_ALPHA,
        centres=None,
    ):
        Diagram.__init__(self)
        sigma2 = self._init_spec(num_kernels, sigma2, centre_phi, centre_alpha, centres)
        h = self.num_kernels
        o = variables("o", 2)
        s2 = Variable("sigma2")
        c = variables("c", 2 * h)
        builder = DiagramBuilder()
        self._params = parameter_source(builder, [sigma2, *self._centres.ravel()], "parameters")
        mux = builder.AddNamedSystem("inputs", Multiplexer([2, 1 + 2 * h]))
        builder.Connect(self._params.get_output_port(), mux.get_input_port(1))
        builder.ExportInput(mux.get_input_port(0), "cpg")
        for name, sign in (("kernels", 1.0), ("kernels_delayed", -1.0)):
            law = builder.AddNamedSystem(
                name,
                SymbolicVectorSystem(
                    input=[*o, s2, *c], output=kernel_expressions(o, s2, c, sign)
                ),
            )
            builder.Connect(mux.get_output_port(), law.get_input_port())
            builder.ExportOutput(law.get_output_port(), name)
        builder.BuildInto(self)
        self.cpg_input_port = self.GetInputPort("cpg")
        self.kernels_output_port = self.GetOutputPort("kernels")
        self.kernels_delayed_output_port = self.GetOutputPort("kernels_delayed")


@no_witness_lookup
class PythonRbfLayer(RbfSpec, LeafSystem):
    """The RBF layer as one Python ``LeafSystem`` (numpy, two outputs per controller step).

    Same construction arguments, ports, parameters and setters as
    :class:`RbfLayer`, whose C++ Diagram the scenarios use; kept as the
    reference the C++ version is tested against.

    Ports, parameters: as :class:`RbfLayer`.
    """

    def __init__(self, *args, **kwargs):
        """The arguments of :class:`RbfLayer`."""
        a = bind_arguments(RbfLayer, self, args, kwargs)
        LeafSystem.__init__(self)
        sigma2 = self._init_spec(
            a["num_kernels"], a["sigma2"], a["centre_phi"], a["centre_alpha"], a["centres"]
        )
        self._sigma2_param = self.DeclareNumericParameter(BasicVector([sigma2]))
        self._centres_param = self.DeclareNumericParameter(BasicVector(self._centres.ravel()))
        self.cpg_input_port = self.DeclareVectorInputPort("cpg", 2)
        prereq = {self.all_parameters_ticket(), self.cpg_input_port.ticket()}
        self.kernels_output_port = self.DeclareVectorOutputPort(
            "kernels", self.num_kernels, self.CalcKernels, prerequisites_of_calc=prereq
        )
        self.kernels_delayed_output_port = self.DeclareVectorOutputPort(
            "kernels_delayed",
            self.num_kernels,
            self.CalcKernelsDelayed,
            prerequisites_of_calc=prereq,
        )

    # -- parameters ---------------------------------------------------------
    def get_sigma2(self, context) -> float:
        return float(context.get_numeric_parameter(self._sigma2_param).GetAtIndex(0))

    def set_sigma2(self, context, sigma2: float) -> None:
        context.get_mutable_numeric_parameter(self._sigma2_param).SetAtIndex(
            0, check_positive("sigma2", sigma2)
        )

    def get_centres(self, context) -> np.ndarray:
        v = context.get_numeric_parameter(self._centres_param).get_value()
        return np.array(v).reshape(self.num_kernels, 2)

    def set_centres(self, context, centres) -> None:
        c = check_array("centres", centres, (self.num_kernels, 2))
        context.get_mutable_numeric_parameter(self._centres_param).SetFromVector(c.ravel())

    # -- outputs ------------------------------------------------------------
    def _activations(self, context, sign: float) -> np.ndarray:
        # rbf_activations on the parameters' own arrays (no copies, one pass).
        o = self.cpg_input_port.Eval(context)
        c = context.get_numeric_parameter(self._centres_param).get_value()
        sigma2 = context.get_numeric_parameter(self._sigma2_param).get_value()[0]
        # In place: exp(−(d0² + d1²)/σ²) with two temporaries (bit-identical).
        d0 = c[0::2] - sign * o[0]
        d1 = c[1::2] - sign * o[1]
        d0 *= d0
        d1 *= d1
        d0 += d1
        np.divide(d0, -sigma2, out=d0)
        return np.exp(d0, out=d0)

    def CalcKernels(self, context, output):
        output.SetFromVector(self._activations(context, 1.0))

    def CalcKernelsDelayed(self, context, output):
        output.SetFromVector(self._activations(context, -1.0))


@no_witness_lookup
class HalfPeriodDelay(LeafSystem):
    """Delay line for the CPG state by half its period, estimated online from o0's maxima.

    The alternative to RbfLayer's ``kernels_delayed`` (which uses the exact
    point symmetry of the SO(2) cycle): the reference implementation delayed
    the CPG signals in a buffer by half the period it measured between
    extrema (≈ 65–67 steps at φ = 0.015π). Feed ``cpg_delayed`` to a second
    RbfLayer and its ``kernels`` to the MotorLayer's ``kernels_delayed``.

    .. code-block:: text

                  ┌─────────────────┐
        cpg ─────►│ HalfPeriodDelay ├────► cpg_delayed  (2)
                  └─────────────────┘

    Ports:
        cpg (input, 2): (o0, o1).
        cpg_delayed (output, 2): o(n − d), d = round(T̂/2) steps, where T̂ is
            the number of steps between the last two maxima of o0 (maxima
            with o0 > 0), so the delay follows a φ that changes. Until two
            maxima have been seen d = ``initial_delay``; samples older than
            the start read as (0, 0).

    State (discrete, updated every 1/60 s): ring buffer of the last
        ``max_delay`` inputs (2·max_delay), then write index, step counter,
        o0(n−1), o0(n−2), step of the last maximum, and the delay d.

    The delay is measured relative to the CPG *output*: the CPG and this
    system update at the same tick, so the value written at tick n is o(n)
    while the CPG output then shows o(n + 1); the read index accounts for it.
    """

    def __init__(self, *, initial_delay: int = 66, max_delay: int = 300, period=None):
        super().__init__()
        self.max_delay = check_int("max_delay", max_delay, low=2)
        self.initial_delay = check_int("initial_delay", initial_delay, 1, self.max_delay)
        self.period = check_positive("period", CONTROL_PERIOD if period is None else period)
        n = self.max_delay
        x0 = np.zeros(2 * n + 6)
        x0[2 * n + 4] = -1.0  # no maximum seen yet
        x0[2 * n + 5] = self.initial_delay
        self._state = self.DeclareDiscreteState(BasicVector(x0))
        self.cpg_input_port = self.DeclareVectorInputPort("cpg", 2)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self.Update)
        self.cpg_delayed_output_port = self.DeclareVectorOutputPort(
            "cpg_delayed", 2, self.CalcDelayed, prerequisites_of_calc={self.xd_ticket()}
        )

    def get_delay(self, context) -> int:
        """Current delay d in controller steps."""
        return int(context.get_discrete_state(self._state).GetAtIndex(2 * self.max_delay + 5))

    def Update(self, context, discrete_state):
        n = self.max_delay
        x = np.array(context.get_discrete_state(self._state).get_value())
        o = self.cpg_input_port.Eval(context)
        write, step, prev1, prev2, last_max, delay = x[2 * n :]
        w = int(write)
        x[2 * w : 2 * w + 2] = o
        # A maximum of o0 at the previous step (step − 1)?
        if step >= 2 and prev1 > 0.0 and prev1 > prev2 and prev1 >= o[0]:
            if last_max >= 0.0:
                delay = min(max(1, round((step - 1 - last_max) / 2)), n)
            last_max = step - 1
        x[2 * n :] = [(w + 1) % n, step + 1, o[0], prev1, last_max, delay]
        discrete_state.get_mutable_vector(self._state).SetFromVector(x)

    def CalcDelayed(self, context, output):
        n = self.max_delay
        x = context.get_discrete_state(self._state).get_value()
        last_written = int(x[2 * n]) - 1
        back = int(x[2 * n + 5]) - 1  # the CPG output is one step ahead of the last write
        if back >= int(x[2 * n + 1]):
            output.SetFromVector([0.0, 0.0])
            return
        i = (last_written - back) % n
        output.SetFromVector(x[2 * i : 2 * i + 2])
