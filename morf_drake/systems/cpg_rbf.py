"""The CPG-RBF network in one call: CPG output → RbfLayer → MotorLayer (SPEC 2.6–2.7)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from morf_drake.systems.motor import MotorLayer, PythonMotorLayer
from morf_drake.systems.premotor import (
    DEFAULT_NUM_KERNELS,
    DEFAULT_SIGMA2,
    PythonRbfLayer,
    RbfLayer,
)
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_choice

#: ``add_cpg_rbf``'s implementations: Drake's C++ systems, the numpy LeafSystems,
#: or the cheaper of the two for the plant step.
IMPLEMENTATIONS: tuple[str, ...] = ("auto", "cxx", "python")


def layers_for_plant_step(plant_step: float | None, period: float = CONTROL_PERIOD) -> str:
    """``"cxx"`` or ``"python"``: the cheaper CPG-RBF layers for a plant step (s).

    The C++ layers are re-evaluated whenever time changes (every Drake
    primitive that takes Context parameters — ``SymbolicVectorSystem``,
    ``MultilayerPerceptron``, ``Multiplexer`` — declares its output dependent
    on time), so at every plant step; the Python layers declare their
    outputs dependent on the CPG state and their parameters only, so they
    run once per controller step. The C++ evaluation costs about 21 µs
    against about 50 µs for the Python one: the C++ layers are cheaper when
    every plant step is a controller step (``plant_step`` ≥ ``period``), the
    Python layers when the plant steps faster. ``None`` (unknown) gives
    ``"python"``, the layers that never cost more than one evaluation per
    controller step.
    """
    if plant_step is not None and plant_step >= period * (1.0 - 1e-9):
        return "cxx"
    return "python"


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
) -> tuple[RbfLayer | PythonRbfLayer, MotorLayer | PythonMotorLayer]:
    """Add an RbfLayer and a MotorLayer fed by ``cpg_output_port`` (the CPG's (o0, o1)).

    The motor layer's ``kernels_delayed`` input takes the RBF layer's
    half-period output (the tripod/trot legs). Returns ``(rbf, motor)``; the
    joint targets are ``motor.GetOutputPort("joint_targets")`` and the module
    inputs ``motor.GetInputPort(<module>)`` / ``enable_<module>``.

    ``implementation``: ``"cxx"`` (:class:`RbfLayer`, :class:`MotorLayer`:
    Drake's C++ systems), ``"python"`` (:class:`PythonRbfLayer`,
    :class:`PythonMotorLayer`: numpy LeafSystems) or ``"auto"``, the cheaper
    for ``plant_step`` (s; :func:`layers_for_plant_step`). Both have the same
    ports, parameters and setters and agree within 1e-12.
    """
    implementation = check_choice("implementation", implementation, IMPLEMENTATIONS)
    if implementation == "auto":
        implementation = layers_for_plant_step(plant_step)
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
