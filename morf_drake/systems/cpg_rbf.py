"""The CPG-RBF network in one call: CPG output → RbfLayer → MotorLayer (mechanisms §2.6–2.7).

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
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    MatrixGain,
    Multiplexer,
    PassThrough,
    Saturation,
    SymbolicVectorSystem,
)

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.systems.motor import (
    MotorLayer,
    MotorLayout,
    PerceptronMotor,
    PythonMotorLayer,
)
from morf_drake.systems.premotor import (
    DEFAULT_CENTRE_ALPHA,
    DEFAULT_CENTRE_PHI,
    DEFAULT_NUM_KERNELS,
    DEFAULT_SIGMA2,
    PythonRbfLayer,
    RbfLayer,
    RbfParameterSource,
    RbfSpec,
    kernel_expressions,
)
from morf_drake.systems.symbolic import parameter_source, register, variables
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


@no_witness_lookup
class _ModuleMix(LeafSystem):
    """The motor output with the modules: y_0 + Σ_k S_k · y_k per leg (numpy).

    Ports: ``registered`` (input: the network's register, the sets' motor
    outputs y_0 … y_K from index ``offset``), ``<module>`` (input, L) and
    ``enable_<module>`` (input, 1) per module, as
    :class:`~morf_drake.systems.motor.MotorLayer`'s (unconnected: S_k = 0;
    enable < 0.5: S_k = 0); ``motor`` (output, 3L, the right-side BC rows
    negated). The output depends on the inputs only: it follows the register
    (once per tick) and the module inputs, as the layers do; a module that is
    off or reads 0 leaves the base output bit for bit.
    """

    def __init__(self, modules: Sequence[str], num_legs: int, offset: int):
        super().__init__()
        self._n, self._offset, self._rows = num_legs, offset, 3 * num_legs
        k = len(modules)
        self._registered = self.DeclareVectorInputPort("registered", offset + self._rows * (1 + k))
        self._sensors = [self.DeclareVectorInputPort(m, num_legs) for m in modules]
        self._enables = [self.DeclareVectorInputPort(f"enable_{m}", 1) for m in modules]
        self.DeclareVectorOutputPort(
            "motor", self._rows, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def _calc(self, context, output) -> None:
        y = self._registered.Eval(context)
        rows, start = self._rows, self._offset
        motor = np.array(y[start : start + rows])
        for k, (sensor, enable) in enumerate(zip(self._sensors, self._enables, strict=True)):
            if not sensor.HasValue(context):
                continue
            if enable.HasValue(context) and enable.Eval(context)[0] < 0.5:
                continue
            s = np.asarray(sensor.Eval(context))
            if s.any():
                lo = start + (k + 1) * rows
                motor += np.repeat(s, 3) * y[lo : lo + rows]
        output.SetFromVector(motor)


class CpgRbfNetwork(RbfParameterSource, RbfSpec, PerceptronMotor, MotorLayout, Diagram):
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
            :class:`~morf_drake.systems.motor.MotorLayer`'s. Not sampled by
            the tick: the register holds every weight set's own motor output
            and a small Python system mixes them with the module inputs
            after it (once per change of either), so the network reads its
            sensors when the layers do. (Sampled at the tick they would lag
            the layers by one tick: the sensor pre-processing is itself a
            60 Hz register updated at the same tick, whose new value the
            layers read after the tick.)
        kernels, kernels_delayed (output, H): as
            :class:`~morf_drake.systems.premotor.RbfLayer`'s.
        raw_motor, joint_targets (output, 3L, rad): as
            :class:`~morf_drake.systems.motor.MotorLayer`'s.

    State: discrete registers (``AffineSystem``), updated every ``period``
        seconds (the CPG's period, offset 0), each read by one output: P(o)
        (H), P(−o) (H) and, without modules, the raw motor output (3L) and
        the joint targets (3L); with K modules the (1 + K) sets' own motor
        outputs ((1 + K)·3L, right-side BC rows negated). Default: the
        network at ``initial_cpg`` with the construction parameters.

    Parameters (Context): σ², the centres (as RbfLayer) and the weights (as
        MotorLayer), with the same getters and setters. A setter recomputes
        the register (by the network's own systems, from the ``cpg`` input
        in the Context), so targets follow new weights at once, as the
        layers' do. After setting the CPG's state in a Context (a warm-up),
        call :meth:`refresh` (``simulation.simulate`` does, before ``Initialize``).

    Built of Drake's C++ systems (no Python while it runs, except the module
    mix when modules exist): a ``SymbolicVectorSystem`` for both kernel
    sets, the perceptron motor core of MotorLayer (construction weights and
    perceptron both evaluated, joined by the ``use_default_weights`` flag:
    Drake's perceptron has no settable default weights), a ``Saturation``
    and small registers (``AffineSystem``, whose input gains select or flip
    entries; its products are dense, so one large register would cost more).

    mechanisms §2.6–2.7.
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
        k = len(self.modules)
        motor = self._add_motor_core(builder, kernels.get_output_port(), base, module_w, mix=False)
        # The registers, updated at the CPG's tick (small ones: an AffineSystem's
        # products are dense), each an output: P(o), P(−o) and, without modules,
        # the raw motor output and the targets; with modules every set's own
        # motor output, mixed with the module inputs after the register.
        pick = np.eye(2 * h)
        self._registers = []  # (register, input port feeding it, B)

        def add_register(name, port, gain):
            reg = builder.AddNamedSystem(name, register(period, np.zeros(gain.shape[0]), gain))
            builder.Connect(port, reg.get_input_port())
            self._registers.append((reg, gain))
            return reg.get_output_port()

        builder.ExportOutput(
            add_register("kernels_now", kernels.get_output_port(), pick[:h]), "kernels"
        )
        builder.ExportOutput(
            add_register("kernels_delayed_now", kernels.get_output_port(), pick[h:]),
            "kernels_delayed",
        )
        limits = builder.AddNamedSystem("joint_limits", Saturation(self._lower, self._upper))
        if k:
            sets = add_register("motor_sets_now", motor, np.eye(rows * (1 + k)))
            mixed = builder.AddNamedSystem("module_mix", _ModuleMix(self.modules, n, 0))
            builder.Connect(sets, mixed.GetInputPort("registered"))
            for name in self.modules:
                builder.ExportInput(mixed.GetInputPort(name), name)
                builder.ExportInput(mixed.GetInputPort(f"enable_{name}"), f"enable_{name}")
            raw = builder.AddNamedSystem("raw_motor_out", MatrixGain(np.diag(self._flip)))
            builder.Connect(mixed.get_output_port(), limits.get_input_port())
            builder.Connect(mixed.get_output_port(), raw.get_input_port())
            builder.ExportOutput(raw.get_output_port(), "raw_motor")
            builder.ExportOutput(limits.get_output_port(), "joint_targets")
        else:
            builder.Connect(motor, limits.get_input_port())
            unflip = np.diag(self._flip)
            builder.ExportOutput(add_register("raw_motor_now", motor, unflip), "raw_motor")
            builder.ExportOutput(
                add_register("joint_targets_now", limits.get_output_port(), np.eye(rows)),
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
        self._initial_cpg = o0
        for (reg, _), x in zip(
            self._registers, self._network_at(self.CreateDefaultContext(), o0), strict=True
        ):
            reg.configure_default_state(x)

    def _network_at(self, context, o) -> list[np.ndarray]:
        """The registers' next values for CPG state ``o``, by the network's own C++ systems.

        Evaluated in a scratch copy of ``context`` (this system's); the
        registers' gains select and flip entries (exact), so the values are
        bit for bit the ones a tick computes.
        """
        scratch = self.CreateDefaultContext()
        scratch.SetTimeStateAndParametersFrom(context)
        self.cpg_next_input_port.FixValue(scratch, np.asarray(o, dtype=float))
        out = []
        for reg, gain in self._registers:
            u = reg.get_input_port().Eval(self.GetSubsystemContext(reg, scratch))
            out.append(gain @ u)
        return out

    def refresh(self, context) -> None:
        """Recompute the registers for the Context's CPG state and parameters.

        ``context``: this system's. Without a value at ``cpg`` (the network on
        its own) the CPG state is ``initial_cpg``.
        """
        o = self.cpg_input_port.Eval(context) if self.cpg_input_port.HasValue(context) else None
        values = self._network_at(context, self._initial_cpg if o is None else o)
        for (reg, _), x in zip(self._registers, values, strict=True):
            ctx = self.GetMutableSubsystemContext(reg, context)
            ctx.get_mutable_discrete_state_vector().SetFromVector(x)

    def _kernels_changed(self, context) -> None:
        self.refresh(context)

    def _weights_changed(self, context) -> None:
        self.refresh(context)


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
