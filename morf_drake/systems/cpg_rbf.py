"""The CPG-RBF network in one call: CPG output → RbfLayer → MotorLayer (SPEC 2.6–2.7).

Three implementations with the same ports, parameters and setters:

* ``"fused"`` (:class:`CpgRbfNetwork`): Drake's C++ systems evaluated once
  per CPG tick, on the CPG's next state, into a register updated by the same
  event (no delay; nothing runs at the plant steps between ticks). Needs a
  CPG with a ``cpg_next`` output (:class:`~morf_drake.systems.so2.SO2Oscillator`).
* ``"cxx"`` (:class:`~morf_drake.systems.premotor.RbfLayer`,
  :class:`~morf_drake.systems.motor.MotorLayer`): Drake's C++ systems fed
  from the CPG's state; their outputs depend on time, so they are
  re-evaluated at every plant step and log sample.
* ``"python"`` (:class:`~morf_drake.systems.premotor.PythonRbfLayer`,
  :class:`~morf_drake.systems.motor.PythonMotorLayer`): numpy LeafSystems,
  three Python callbacks per controller step.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from pydrake.symbolic import Variable
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    MatrixGain,
    Multiplexer,
    PassThrough,
    Saturation,
    SymbolicVectorSystem,
)

from morf_drake.systems.motor import (
    MotorLayer,
    PythonMotorLayer,
    _MotorLayout,
    _PerceptronMotor,
)
from morf_drake.systems.premotor import (
    DEFAULT_CENTRE_ALPHA,
    DEFAULT_CENTRE_PHI,
    DEFAULT_NUM_KERNELS,
    DEFAULT_SIGMA2,
    PythonRbfLayer,
    RbfLayer,
    _RbfParameterSource,
    _RbfSpec,
    kernel_expressions,
    rbf_activations,
)
from morf_drake.systems.symbolic import parameter_source, register, select, variables
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_array, check_choice, check_positive

#: ``add_cpg_rbf``'s implementations: the fused network, the C++ layers, the
#: numpy LeafSystems, or the best available.
IMPLEMENTATIONS: tuple[str, ...] = ("auto", "fused", "cxx", "python")


def layers_for_plant_step(
    plant_step: float | None, period: float = CONTROL_PERIOD, *, fused: bool = True
) -> str:
    """The cheapest CPG-RBF implementation: ``"fused"``, ``"cxx"`` or ``"python"``.

    ``fused``: whether the CPG offers its next state (a ``cpg_next`` output).
    The fused network runs once per controller step at any plant step (s),
    so it is chosen whenever available. Otherwise: the C++ layers are
    re-evaluated whenever time changes (every Drake primitive that takes
    Context parameters — ``SymbolicVectorSystem``, ``MultilayerPerceptron``,
    ``Multiplexer`` — declares its output dependent on time), so at every
    plant step, about 21 µs each; the Python layers run once per controller
    step, about 50 µs: the C++ layers when every plant step is a controller
    step (``plant_step`` ≥ ``period``), the Python layers otherwise and when
    the step is not known (``None``).
    """
    if fused:
        return "fused"
    if plant_step is not None and plant_step >= period * (1.0 - 1e-9):
        return "cxx"
    return "python"


def cpg_next_port(builder, cpg_output_port):
    """The next-state output (``cpg_next``) of the system owning ``cpg_output_port``, or None."""
    system = cpg_output_port.get_system()
    if system.HasOutputPort("cpg_next"):
        return system.GetOutputPort("cpg_next")
    return None


class CpgRbfNetwork(_RbfParameterSource, _RbfSpec, _PerceptronMotor, _MotorLayout, Diagram):
    """The CPG-RBF network fused into the CPG's tick: RBF layer and motor layer, registered.

    At the CPG's periodic update the network is evaluated on the CPG's *next*
    state (its update law's output, ``cpg_next``) and its outputs are stored
    in a register updated by the same event, so that after every tick the
    register holds f(o(n)) for the o(n) the CPG then holds: the same targets
    as :class:`~morf_drake.systems.premotor.RbfLayer` and
    :class:`~morf_drake.systems.motor.MotorLayer` fed from the CPG's state,
    with no delay. Every output is read from the register (state only), so
    nothing of the network runs at the plant steps between ticks, nor per
    log sample: it is evaluated once per tick.

    .. code-block:: text

                           ┌───────────────┐
        cpg_next ─────────►│               ├────► kernels          P(o(n))   (H)
        cpg ──────────────►│ CpgRbfNetwork ├────► kernels_delayed  P(−o(n))  (H)
        <module> ─────────►│               ├────► raw_motor        (3L)
        enable_<module> ──►│               ├────► joint_targets    (3L)
                           └───────────────┘

    Ports:
        cpg_next (input, 2): the CPG's next state o(n + 1), its update law's
            output (:class:`~morf_drake.systems.so2.SO2Oscillator`'s
            ``cpg_next``); read only by this system's periodic update.
        cpg (input, 2): the CPG's state o(n); read only by the setters and
            :meth:`refresh` (in Python), which recompute the register for the
            state the Context holds.
        <module> (input, L), enable_<module> (input, 1): as
            :class:`~morf_drake.systems.motor.MotorLayer`'s; sampled at the
            tick (the current layers see the same value at a tick; between
            ticks they follow the sensor, this network holds the tick's value).
        kernels, kernels_delayed (output, H): as
            :class:`~morf_drake.systems.premotor.RbfLayer`'s.
        raw_motor, joint_targets (output, 3L, rad): as
            :class:`~morf_drake.systems.motor.MotorLayer`'s.

    State: discrete (2H + 6L), updated every ``period`` seconds (the CPG's
        period, offset 0): P(o), P(−o), the motor output with the right-side
        BC rows negated (before the limits), the joint targets. Default: the
        network at ``initial_cpg`` with the construction parameters and the
        module gains 0.

    Parameters (Context): σ², the centres (as RbfLayer) and the weights (as
        MotorLayer), with the same getters and setters. A setter recomputes
        the register (in numpy, from the ``cpg`` input and the module gains
        in the Context), so targets follow new weights at once, as the
        layers' do. After setting the CPG's state in a Context (a warm-up),
        call :meth:`refresh` (``run.simulate`` does, before ``Initialize``).

    Built of Drake's C++ systems (no Python while it runs, except the module
    gains when modules exist): a ``SymbolicVectorSystem`` for both kernel
    sets, the perceptron motor core of MotorLayer, a ``Saturation``, a
    ``Multiplexer`` into a register (``AffineSystem``) and ``MatrixGain``
    selectors for the outputs.

    SPEC 2.6–2.7.
    """

    def __init__(
        self,
        num_kernels: int = DEFAULT_NUM_KERNELS,
        sigma2: float = DEFAULT_SIGMA2,
        encoding: str = "indirect",
        modules: Sequence[str] = (),
        *,
        num_legs: int = 6,
        delayed_legs: Sequence[int] | None = None,
        base_weights=None,
        module_weights: Mapping[str, object] | None = None,
        joint_limits=None,
        flip_right_bc: bool = True,
        centre_phi: float = DEFAULT_CENTRE_PHI,
        centre_alpha: float = DEFAULT_CENTRE_ALPHA,
        centres=None,
        period: float = CONTROL_PERIOD,
        initial_cpg=(0.0, 0.0),
    ):
        Diagram.__init__(self)
        sigma2 = self._init_spec(num_kernels, sigma2, centre_phi, centre_alpha, centres)
        self._init_layout(
            num_kernels, encoding, modules, num_legs, delayed_legs, joint_limits, flip_right_bc
        )
        period = check_positive("period", period)
        o0 = check_array("initial_cpg", initial_cpg, (2,))
        base, module_w = self._initial_weights(base_weights, module_weights)
        h, n = self.num_kernels, self.num_legs
        rows = 3 * n
        self._index_map(full=True)
        builder = DiagramBuilder()
        # Kernels of the next state: P(o), P(−o) in one law.
        o = variables("o", 2)
        s2 = Variable("sigma2")
        c = variables("c", 2 * h)
        self._params = parameter_source(builder, [sigma2, *self._centres.ravel()], "parameters")
        mux = builder.AddNamedSystem("inputs", Multiplexer([2, 1 + 2 * h]))
        builder.Connect(self._params.get_output_port(), mux.get_input_port(1))
        builder.ExportInput(mux.get_input_port(0), "cpg_next")
        kernels = builder.AddNamedSystem(
            "kernels",
            SymbolicVectorSystem(
                input=[*o, s2, *c],
                output=kernel_expressions(o, s2, c, 1.0) + kernel_expressions(o, s2, c, -1.0),
            ),
        )
        builder.Connect(mux.get_output_port(), kernels.get_input_port())
        motor = self._add_motor_core(builder, kernels.get_output_port(), base, module_w)
        limits = builder.AddNamedSystem("joint_limits", Saturation(self._lower, self._upper))
        builder.Connect(motor, limits.get_input_port())
        # The register, updated at the CPG's tick.
        joined = builder.AddNamedSystem("registered", Multiplexer([2 * h, rows, rows]))
        builder.Connect(kernels.get_output_port(), joined.get_input_port(0))
        builder.Connect(motor, joined.get_input_port(1))
        builder.Connect(limits.get_output_port(), joined.get_input_port(2))
        self._register = builder.AddNamedSystem(
            "network",
            register(
                period,
                self._evaluate(self._kernels(o0, sigma2, self._centres), self._default_w, None),
            ),
        )
        builder.Connect(joined.get_output_port(), self._register.get_input_port())
        state = self._register.get_output_port()
        builder.ExportOutput(select(builder, state, range(h), "kernels_out"), "kernels")
        builder.ExportOutput(
            select(builder, state, range(h, 2 * h), "kernels_delayed_out"), "kernels_delayed"
        )
        sel = np.zeros((rows, state.size()))
        sel[np.arange(rows), 2 * h + np.arange(rows)] = self._flip
        raw = builder.AddNamedSystem("raw_motor_out", MatrixGain(sel))
        builder.Connect(state, raw.get_input_port())
        builder.ExportOutput(raw.get_output_port(), "raw_motor")
        builder.ExportOutput(
            select(builder, state, range(2 * h + rows, 2 * h + 2 * rows), "joint_targets_out"),
            "joint_targets",
        )
        # The CPG's state, read by the setters only.
        current = builder.AddNamedSystem("cpg_state", PassThrough(2))
        builder.ExportInput(current.get_input_port(), "cpg")
        builder.BuildInto(self)
        self.period = period
        self.cpg_next_input_port = self.GetInputPort("cpg_next")
        self.cpg_input_port = self.GetInputPort("cpg")
        self.kernels_output_port = self.GetOutputPort("kernels")
        self.kernels_delayed_output_port = self.GetOutputPort("kernels_delayed")
        self.raw_motor_output_port = self.GetOutputPort("raw_motor")
        self.joint_targets_output_port = self.GetOutputPort("joint_targets")
        self._sensor_ports = {m: self.GetInputPort(m) for m in self.modules}
        self._enable_ports = {m: self.GetInputPort(f"enable_{m}") for m in self.modules}

    def _kernels(self, o, sigma2, centres) -> np.ndarray:
        o = np.asarray(o, dtype=float)
        return np.concatenate(
            [rbf_activations(o, centres, sigma2), rbf_activations(-o, centres, sigma2)]
        )

    def _evaluate(self, x, matrix, gains) -> np.ndarray:
        """The register's content for kernels ``x`` (2H; numpy; ``gains`` None: all 0)."""
        y = matrix @ x
        rows, n = 3 * self.num_legs, self.num_legs
        motor = y[:rows].copy()
        if gains is not None:
            for k in range(len(self.modules)):
                g = np.repeat(gains[k * n : (k + 1) * n], 3)
                motor += g * y[(k + 1) * rows : (k + 2) * rows]
        return np.concatenate([x, motor, np.clip(motor, self._lower, self._upper)])

    def refresh(self, context) -> None:
        """Recompute the register for the Context's CPG state, parameters and module inputs.

        ``context``: this system's. Without a value at ``cpg`` the registered
        kernels are kept (only the motor side is recomputed).
        """
        reg = self.GetMutableSubsystemContext(self._register, context)
        state = reg.get_mutable_discrete_state_vector()
        if self.cpg_input_port.HasValue(context):
            o = self.cpg_input_port.Eval(context)
            x = self._kernels(o, self.get_sigma2(context), self.get_centres(context))
        else:
            x = state.CopyToVector()[: 2 * self.num_kernels]
        gains = None
        if self._gains is not None:
            gains = np.asarray(
                self._gains.get_output_port().Eval(self.GetSubsystemContext(self._gains, context))
            )
        state.SetFromVector(self._evaluate(x, self._matrix(context), gains))

    def _kernels_changed(self, context) -> None:
        self.refresh(context)

    def _weights_changed(self, context) -> None:
        self.refresh(context)

    def get_registered(self, context) -> np.ndarray:
        """The register's content (P(o), P(−o), flipped motor output, targets)."""
        reg = self.GetSubsystemContext(self._register, context)
        return reg.get_discrete_state_vector().CopyToVector()


def add_cpg_rbf(
    builder,
    cpg_output_port,
    base_weights,
    *,
    encoding: str = "indirect",
    modules: Sequence[str] = (),
    module_weights: Mapping[str, object] | None = None,
    num_kernels: int = DEFAULT_NUM_KERNELS,
    sigma2: float = DEFAULT_SIGMA2,
    name: str = "",
    implementation: str = "auto",
    plant_step: float | None = None,
):
    """Add the CPG-RBF network fed by ``cpg_output_port`` (the CPG's (o0, o1)).

    Returns ``(rbf, motor)``: the RBF layer (``kernels``, ``kernels_delayed``;
    σ² and centres) and the motor layer (``joint_targets``, ``raw_motor``,
    the module inputs ``<module>`` / ``enable_<module>``; the weights). With
    the fused network both are the one :class:`CpgRbfNetwork`, which has the
    ports, parameters and setters of both.

    ``implementation`` (see the module docstring): ``"fused"``, ``"cxx"``,
    ``"python"`` or ``"auto"``, the cheapest available for ``plant_step``
    (s; :func:`layers_for_plant_step`): the fused network when the CPG has a
    ``cpg_next`` output. All agree within 1e-12 (the fused network holds the
    module inputs from tick to tick, where the layers follow them).
    """
    implementation = check_choice("implementation", implementation, IMPLEMENTATIONS)
    next_port = cpg_next_port(builder, cpg_output_port)
    if implementation == "auto":
        implementation = layers_for_plant_step(plant_step, fused=next_port is not None)
    if implementation == "fused":
        if next_port is None:
            raise ValueError(
                "implementation 'fused' needs a CPG with a 'cpg_next' output "
                "(e.g. SO2Oscillator); use 'cxx' or 'python'"
            )
        cpg = cpg_output_port.get_system()
        try:
            initial = np.asarray(cpg_output_port.Eval(cpg.CreateDefaultContext()))
        except RuntimeError:
            initial = np.zeros(2)
        net = builder.AddSystem(
            CpgRbfNetwork(
                num_kernels,
                sigma2,
                encoding,
                modules,
                base_weights=base_weights,
                module_weights=module_weights,
                period=getattr(cpg, "period", CONTROL_PERIOD),
                initial_cpg=initial,
            )
        )
        if name:
            net.set_name(f"{name}_cpg_rbf")
        builder.Connect(next_port, net.cpg_next_input_port)
        builder.Connect(cpg_output_port, net.cpg_input_port)
        return net, net
    rbf_cls, motor_cls = (
        (RbfLayer, MotorLayer) if implementation == "cxx" else (PythonRbfLayer, PythonMotorLayer)
    )
    rbf = builder.AddSystem(rbf_cls(num_kernels, sigma2))
    motor = builder.AddSystem(
        motor_cls(
            num_kernels,
            encoding,
            modules,
            base_weights=base_weights,
            module_weights=module_weights,
        )
    )
    if name:
        rbf.set_name(f"{name}_rbf")
        motor.set_name(f"{name}_motor")
    builder.Connect(cpg_output_port, rbf.cpg_input_port)
    builder.Connect(rbf.kernels_output_port, motor.kernels_input_port)
    builder.Connect(rbf.kernels_delayed_output_port, motor.kernels_delayed_input_port)
    return rbf, motor


def refresh_networks(systems, root_context) -> None:
    """:meth:`CpgRbfNetwork.refresh` for every fused network among ``systems`` (root Context)."""
    seen = set()
    for system in systems:
        if isinstance(system, CpgRbfNetwork) and id(system) not in seen:
            seen.add(id(system))
            system.refresh(system.GetMyMutableContextFromRoot(root_context))
