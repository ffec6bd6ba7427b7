"""Motor neurons of the CPG-RBF network with sub-behaviour modules (mechanisms §2.7; Paper IV).

    M_j(n) = Σ_h P_h(n) · ( Wb0[j, h] + Σ_k S_k(n) · Wbk[j, h] )

Wb0 is the open-loop base pattern; module k adds a copy of its own weight
pattern scaled by its per-leg sensor (or activation) value S_k. The products
P_h · S_k are the "shunting inhibition" neurons B_k of the thesis. S_k = 0, or
switching the module off through its enable input, removes the module exactly.

Weight layout (C-order; ``j`` = joint type 0 BC, 1 CF, 2 FT; ``h`` = kernel):

* ``"indirect"``: array (3, H) shared by all legs (60 weights for H = 20).
  Flattened, index ``j*H + h``, the index convention of the reference
  implementation's ``ParameterSet``.
* ``"semi_indirect"``: array (L/2, 3, H), one set per leg pair front, middle,
  hind = legs (0, L/2), (1, L/2 + 1), ... (180 weights for MORF).
* ``"direct"``: array (L, 3, H), one set per leg (360 weights for MORF).

Leg order: legs 0..L/2−1 are the left legs front to back, L/2..L−1 the right
legs front to back (MORF: 0, 1, 2 = left front, middle, hind; 3, 4, 5 = right).
Joint vectors are leg-major (BC0, CF0, FT0, BC1, ...).

Gait: the legs in ``delayed_legs`` receive the kernel activations of the CPG
state half a period away (input ``kernels_delayed``). The default alternates
along each side and across the body: tripod {1, 3, 5} for six legs, trot
{1, 2} (left hind, right front) for four legs. The relationship is applied in
all three encodings (semi-indirect and direct weights may still shift the
phase of a leg during learning).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence

import numpy as np
from pydrake.symbolic import Variable
from pydrake.systems.framework import BasicVector, Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    MatrixGain,
    MultilayerPerceptron,
    Multiplexer,
    PassThrough,
    PerceptronActivationType,
    Saturation,
    SymbolicVectorSystem,
)

from morf_drake.layout import morf_joint_limits
from morf_drake.pyleaf import no_witness_lookup
from morf_drake.systems.premotor import DEFAULT_NUM_KERNELS, bind_arguments
from morf_drake.systems.symbolic import (
    parameter_source,
    read_parameters,
    variables,
    write_parameters,
)
from morf_drake.validation import check_array, check_choice, check_int

ENCODINGS: tuple[str, ...] = ("indirect", "semi_indirect", "direct")
#: Module names of the reference implementation, in its order (mechanisms §2.7/2.8).
REFERENCE_MODULES: tuple[str, ...] = (
    "direction",
    "obstacle",
    "tilt",
    "high",
    "low",
    "narrow",
    "pipe",
    "wall",
)
JOINTS_PER_LEG: int = 3
_RESERVED_PORT_NAMES = ("kernels", "kernels_delayed", "raw_motor", "joint_targets")
_MODULE_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


def check_num_legs(num_legs: int) -> int:
    """An even number of legs, at least 2 (left and right halves)."""
    n = check_int("num_legs", num_legs, low=2)
    if n % 2:
        raise ValueError(f"num_legs must be an even integer in [2, inf], got {num_legs!r}")
    return n


def weight_shape(
    encoding: str, num_kernels: int = DEFAULT_NUM_KERNELS, num_legs: int = 6
) -> tuple[int, ...]:
    """Shape of one weight set (base or module) for ``encoding``."""
    check_choice("encoding", encoding, ENCODINGS)
    h = check_int("num_kernels", num_kernels, low=2)
    n = check_num_legs(num_legs)
    if encoding == "indirect":
        return (JOINTS_PER_LEG, h)
    if encoding == "semi_indirect":
        return (n // 2, JOINTS_PER_LEG, h)
    return (n, JOINTS_PER_LEG, h)


def num_weights(encoding: str, num_kernels: int = DEFAULT_NUM_KERNELS, num_legs: int = 6) -> int:
    """Number of weights in one set: 60 / 180 / 360 for MORF with H = 20."""
    return int(np.prod(weight_shape(encoding, num_kernels, num_legs)))


def check_weights(
    name: str, value, encoding: str, num_kernels: int = DEFAULT_NUM_KERNELS, num_legs: int = 6
) -> np.ndarray:
    """A weight set in the documented shape; a flat vector of the right size is reshaped.

    Raises ``ValueError`` naming ``name``, the encoding and the expected shape.
    """
    shape = weight_shape(encoding, num_kernels, num_legs)
    arr = np.asarray(value, dtype=float)
    size = int(np.prod(shape))
    if arr.shape == (size,):
        arr = arr.reshape(shape)
    if arr.shape != shape:
        raise ValueError(
            f"{name} must have shape {shape} for {encoding} encoding "
            f"(H = {num_kernels}, {num_legs} legs) or be a flat vector of {size}, "
            f"got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must contain only finite numbers")
    return arr.copy()


def weights_to_vector(weights) -> np.ndarray:
    """Flat parameter vector θ (C-order) of a weight array, e.g. for PIBB."""
    return np.array(weights, dtype=float).ravel()


def vector_to_weights(
    theta, encoding: str, num_kernels: int = DEFAULT_NUM_KERNELS, num_legs: int = 6
) -> np.ndarray:
    """Inverse of :func:`weights_to_vector`: θ → weight array of the encoding's shape."""
    shape = weight_shape(encoding, num_kernels, num_legs)
    theta = check_array("theta", theta, (int(np.prod(shape)),))
    return theta.reshape(shape)


def default_delayed_legs(num_legs: int = 6) -> tuple[int, ...]:
    """Legs fed the half-period-delayed kernels: tripod (1, 3, 5) / trot (1, 2)."""
    n = check_num_legs(num_legs)
    m = n // 2
    left = [i for i in range(m) if i % 2 == 1]
    right = [m + i for i in range(m) if i % 2 == 0]
    return tuple(left + right)


def _check_module_names(modules: Iterable[str]) -> tuple[str, ...]:
    names = tuple(modules)
    for name in names:
        if not isinstance(name, str) or not _MODULE_NAME.match(name):
            raise ValueError(
                f"module names must be lowercase identifiers ([a-z][a-z0-9_]*), got {name!r}"
            )
        if name in _RESERVED_PORT_NAMES or name.startswith("enable_"):
            raise ValueError(
                f"module name {name!r} is reserved; it must not be one of "
                f"{list(_RESERVED_PORT_NAMES)} nor start with 'enable_'"
            )
    if len(set(names)) != len(names):
        raise ValueError(f"module names must be unique, got {list(names)}")
    return names


class MotorLayout:
    """Layout shared by :class:`MotorLayer` and :class:`PythonMotorLayer`.

    Validates the construction arguments and holds what both need: encoding,
    shapes, the delayed legs, the weight set each leg reads, the joint limits
    and the right-side BC flip; the parameter-vector helpers on top of the
    classes' ``get/set_base_weights`` and ``get/set_module_weights``.
    """

    def _init_layout(
        self, num_kernels, encoding, modules, num_legs, delayed_legs, joint_limits, flip_right_bc
    ) -> None:
        self.encoding = check_choice("encoding", encoding, ENCODINGS)
        self.num_kernels = check_int("num_kernels", num_kernels, low=2)
        self.num_legs = check_num_legs(num_legs)
        self.modules = _check_module_names(modules)
        self.weight_shape = weight_shape(self.encoding, self.num_kernels, self.num_legs)
        self.num_weights = int(np.prod(self.weight_shape))
        n, m = self.num_legs, self.num_legs // 2
        if delayed_legs is None:
            delayed_legs = default_delayed_legs(n)
        delayed = np.zeros(n, dtype=bool)
        for leg in delayed_legs:
            delayed[check_int("delayed_legs entry", leg, low=0, high=n - 1)] = True
        self.delayed_legs = tuple(int(i) for i in np.nonzero(delayed)[0])
        self._delayed = delayed
        self._leg_row = delayed.astype(np.intp) if delayed.any() else np.zeros(n, dtype=np.intp)
        if self.encoding == "indirect":
            self._set_of_leg = np.zeros(n, dtype=int)
        elif self.encoding == "semi_indirect":
            self._set_of_leg = np.arange(n) % m
        else:
            self._set_of_leg = np.arange(n)
        if joint_limits is None:
            joint_limits = morf_joint_limits() if n == 6 else [(-np.inf, np.inf)] * (3 * n)
        lim = np.asarray(joint_limits, dtype=float)
        if lim.shape != (3 * n, 2) or np.any(np.isnan(lim)) or np.any(lim[:, 0] > lim[:, 1]):
            raise ValueError(
                f"joint_limits must have shape ({3 * n}, 2) with low <= high per joint, "
                f"got shape {lim.shape}"
            )
        self._lower, self._upper = lim[:, 0].copy(), lim[:, 1].copy()
        self._flip = np.ones(3 * n)
        if flip_right_bc:
            self._flip[[3 * leg for leg in range(m, n)]] = -1.0

    def _initial_weights(self, base_weights, module_weights) -> tuple[np.ndarray, dict]:
        """(base, {module: weights}) checked, zeros where not given."""
        base = np.zeros(self.weight_shape) if base_weights is None else base_weights
        base = self._check(base, "base_weights")
        module_weights = dict(module_weights or {})
        for name in module_weights:
            self._check_module(name)
        out = {}
        for name in self.modules:
            w = module_weights.get(name)
            out[name] = (
                np.zeros(self.weight_shape) if w is None else self._check(w, f"{name} weights")
            )
        return base, out

    # -- validation helpers -------------------------------------------------
    def _check(self, w, name: str) -> np.ndarray:
        return check_weights(name, w, self.encoding, self.num_kernels, self.num_legs)

    def _check_module(self, name: str) -> str:
        if name not in self.modules:
            raise ValueError(f"module must be one of {list(self.modules)}, got {name!r}")
        return name

    # -- ports --------------------------------------------------------------
    def get_sensor_input_port(self, name: str):
        """Input port ``<name>`` carrying S_k per leg."""
        return self._sensor_ports[self._check_module(name)]

    def get_enable_input_port(self, name: str):
        """Input port ``enable_<name>``."""
        return self._enable_ports[self._check_module(name)]

    def set_sensor(self, context, name: str, values) -> None:
        """Fix the ``<name>`` input to a per-leg vector (validated, shape (L,))."""
        s = check_array(f"{name} sensor", values, (self.num_legs,))
        self.get_sensor_input_port(name).FixValue(context, s)

    def set_enabled(self, context, name: str, enabled: bool) -> None:
        """Fix the ``enable_<name>`` input to 1 (on) or 0 (off)."""
        self.get_enable_input_port(name).FixValue(context, [1.0 if enabled else 0.0])

    # -- parameter vector ---------------------------------------------------
    def _parts(self, parts: Sequence[str]) -> tuple[str, ...]:
        parts = (parts,) if isinstance(parts, str) else tuple(parts)
        for p in parts:
            if p != "base":
                self._check_module(p)
        return parts

    def get_parameter_vector(self, context, parts: Sequence[str] = ("base",)) -> np.ndarray:
        """θ: the flat weights of ``parts`` ("base" and/or module names), concatenated."""
        out = []
        for p in self._parts(parts):
            w = (
                self.get_base_weights(context)
                if p == "base"
                else self.get_module_weights(context, p)
            )
            out.append(w.ravel())
        return np.concatenate(out)

    def set_parameter_vector(self, context, theta, parts: Sequence[str] = ("base",)) -> None:
        """Inverse of :meth:`get_parameter_vector`."""
        parts = self._parts(parts)
        theta = check_array("theta", theta, (self.num_weights * len(parts),))
        for k, p in enumerate(parts):
            chunk = theta[k * self.num_weights : (k + 1) * self.num_weights]
            if p == "base":
                self.set_base_weights(context, chunk)
            else:
                self.set_module_weights(context, p, chunk)


@no_witness_lookup
class _ModuleGains(LeafSystem):
    """S_k per leg for every module, 0 where a module is off (disabled or unconnected).

    Ports: ``<module>`` (input, L) and ``enable_<module>`` (input, 1) per
    module; ``gains`` (output, K·L): module k's gains at ``k·L … k·L + L − 1``.
    The output depends on the inputs only.
    """

    def __init__(self, modules: Sequence[str], num_legs: int):
        super().__init__()
        self._n = num_legs
        self._sensors = [self.DeclareVectorInputPort(m, num_legs) for m in modules]
        self._enables = [self.DeclareVectorInputPort(f"enable_{m}", 1) for m in modules]
        self._zero = np.zeros(num_legs)
        self.DeclareVectorOutputPort(
            "gains",
            num_legs * len(modules),
            self._calc,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )

    def _calc(self, context, output) -> None:
        n = self._n
        for k, (sensor, enable) in enumerate(zip(self._sensors, self._enables, strict=True)):
            on = sensor.HasValue(context) and not (
                enable.HasValue(context) and enable.Eval(context)[0] < 0.5
            )
            output.get_mutable_value()[k * n : (k + 1) * n] = (
                sensor.Eval(context) if on else self._zero
            )


class PerceptronMotor:
    """The motor neurons as Drake's C++ systems, and their weights in the Context.

    Shared by :class:`MotorLayer` and the fused network
    (:class:`~morf_drake.systems.cpg_rbf.CpgRbfNetwork`): needs the
    :class:`MotorLayout` attributes. :meth:`_add_motor_core` adds, for a
    kernel vector ``x``, the construction weights ``W0`` (a constant
    ``MatrixGain``), the perceptron ``W`` (its Context parameter, zero by
    default), the flag ``f`` (``use_default_weights``, a Context parameter, 1
    by default), the module gains and the ``motor`` law ``y = f·W0 x + W x``
    with the modules added; it returns the law's output (the motor output
    with the right-side BC rows negated, before the limits). The getters and
    setters translate between the weight sets and the expanded matrix;
    every setter calls :meth:`_weights_changed` (a hook).
    """

    def _index_map(self, *, full: bool) -> None:
        """Where each weight of one set sits in a 3L × |x| block (row, column).

        ``full``: x is always (kernels, kernels_delayed) (2H columns); else x is
        the kernels alone (H) when no leg is delayed.
        """
        n, h = self.num_legs, self.num_kernels
        self._x_size = 2 * h if (full or self.delayed_legs) else h
        rows, cols, src = [], [], []
        for leg in range(n):
            off = h if self._delayed[leg] else 0
            for j in range(JOINTS_PER_LEG):
                for kk in range(h):
                    rows.append(3 * leg + j)
                    cols.append(off + kk)
                    if self.encoding == "indirect":
                        src.append(j * h + kk)
                    else:
                        src.append((self._set_of_leg[leg] * JOINTS_PER_LEG + j) * h + kk)
        self._rows, self._cols, self._src = (np.array(a, dtype=np.intp) for a in (rows, cols, src))
        # The first slot of every weight (to read it back).
        _, first = np.unique(self._src, return_index=True)
        self._first = first

    def _block(self, w: np.ndarray) -> np.ndarray:
        block = np.zeros((3 * self.num_legs, self._x_size))
        block[self._rows, self._cols] = self._flip[self._rows] * np.ravel(w)[self._src]
        return block

    def _expand(self, sets) -> np.ndarray:
        return np.vstack([self._block(w) for w in sets])

    def _add_motor_core(self, builder, x_port, base, module_w, *, mix: bool = True):
        """Add the motor neurons fed by ``x_port``; return the (flipped) motor output port.

        Exports the module inputs ``<module>``/``enable_<module>``. ``mix``
        False: no module gains; the output is every set's own motor output
        (the base's, then each module's: (1 + K)·3L rows).
        """
        n, k = self.num_legs, len(self.modules)
        rows = 3 * n
        self._default_w = self._expand([base, *(module_w[m] for m in self.modules)])
        # y = f · (W0 x) + W x: W0 the construction weights (a constant gain), W the
        # perceptron's Context parameter (zero by default), f a Context parameter
        # (1 by default; the setters write W and set f = 0).
        fixed = builder.AddNamedSystem("default_weights", MatrixGain(self._default_w))
        mlp = builder.AddNamedSystem(
            "weights",
            MultilayerPerceptron(
                [self._x_size, rows * (1 + k)], [PerceptronActivationType.kIdentity]
            ),
        )
        self._mlp = mlp
        self._use_default = parameter_source(builder, [1.0], "use_default_weights")
        for sys in (fixed, mlp):
            builder.Connect(x_port, sys.get_input_port())
        a = variables("a", rows * (1 + k))
        w = variables("w", rows * (1 + k))
        f = Variable("f")
        g = variables("g", n * k)
        y = [f * a[i] + w[i] for i in range(rows * (1 + k))]
        sets = rows * (1 + k)
        if not mix:
            k, g = 0, []
        out = []
        for j in range(rows):
            e = y[j]
            for kk in range(k):
                e = e + g[kk * n + j // 3] * y[(kk + 1) * rows + j]
            out.append(e)
        if not mix:
            out += y[rows:]
        groups = [sets, sets, 1] + ([n * k] if k else [])
        inputs = builder.AddNamedSystem("motor_inputs", Multiplexer(groups))
        law = builder.AddNamedSystem(
            "motor", SymbolicVectorSystem(input=[*a, *w, f, *g], output=out)
        )
        builder.Connect(fixed.get_output_port(), inputs.get_input_port(0))
        builder.Connect(mlp.get_output_port(), inputs.get_input_port(1))
        builder.Connect(self._use_default.get_output_port(), inputs.get_input_port(2))
        builder.Connect(inputs.get_output_port(), law.get_input_port())
        if k:
            gains = builder.AddNamedSystem("module_gains", _ModuleGains(self.modules, n))
            builder.Connect(gains.get_output_port(), inputs.get_input_port(3))
            for name in self.modules:
                builder.ExportInput(gains.GetInputPort(name), name)
                builder.ExportInput(gains.GetInputPort(f"enable_{name}"), f"enable_{name}")
        return law.get_output_port()

    def _weights_changed(self, context) -> None:
        """Called after every weight setter (``context``: this system's)."""

    def _matrix(self, context) -> np.ndarray:
        """The weight matrix in use (all sets, expanded) in ``context``."""
        if read_parameters(self, self._use_default, context)[0] != 0.0:
            return self._default_w.copy()
        return np.array(self._mlp.GetWeights(self.GetSubsystemContext(self._mlp, context), 0))

    def _read(self, context, k: int) -> np.ndarray:
        rows = 3 * self.num_legs
        block = self._matrix(context)[k * rows : (k + 1) * rows]
        f = self._first
        r, c = self._rows[f], self._cols[f]
        return (self._flip[r] * block[r, c]).reshape(self.weight_shape)

    def _write(self, context, k: int, w: np.ndarray) -> None:
        rows = 3 * self.num_legs
        full = self._matrix(context)
        full[k * rows : (k + 1) * rows] = self._block(w)
        self._mlp.SetWeights(self.GetMutableSubsystemContext(self._mlp, context), 0, full)
        write_parameters(self, self._use_default, context, [0.0])
        self._weights_changed(context)

    # -- parameters ---------------------------------------------------------
    def get_base_weights(self, context) -> np.ndarray:
        return self._read(context, 0)

    def set_base_weights(self, context, weights) -> None:
        self._write(context, 0, self._check(weights, "base_weights"))

    def get_module_weights(self, context, name: str) -> np.ndarray:
        return self._read(context, 1 + self.modules.index(self._check_module(name)))

    def set_module_weights(self, context, name: str, weights) -> None:
        k = 1 + self.modules.index(self._check_module(name))
        self._write(context, k, self._check(weights, f"{name} weights"))


class MotorLayer(PerceptronMotor, MotorLayout, Diagram):
    """Motor neurons: kernels × (base + sensor-scaled module weights) → joint targets.

    .. code-block:: text

                            ┌────────────┐
        kernels ───────────►│            ├────► raw_motor      (3L)
        kernels_delayed ───►│ MotorLayer │
        <module> ──────────►│            ├────► joint_targets  (3L)
        enable_<module> ───►│            │
                            └────────────┘

    Ports:
        kernels (input, H): P_h(n) from :class:`~morf_drake.systems.premotor.RbfLayer`.
        kernels_delayed (input, H): kernels half a CPG period away, for the
            legs in ``delayed_legs`` (RbfLayer's ``kernels_delayed``, or a
            second RbfLayer behind a delay line). Unused when no leg is delayed.
        <module> (input, L), one per module: S_k per leg (sensor or activation,
            dimensionless). Unconnected means 0 (module off).
        enable_<module> (input, 1), one per module: ≥ 0.5 enables the module,
            < 0.5 forces S_k = 0 exactly. Unconnected means enabled.
        raw_motor (output, 3L, rad): M_j before the sign flip and the limits,
            leg-major (BC0, CF0, FT0, BC1, ...).
        joint_targets (output, 3L, rad): raw_motor with the right-side BC
            commands negated (so positive BC moves the foot backward on both
            sides) and then clipped to the joint limits.

    State: none (direct feedthrough from the kernels).

    Parameters (Context):
        base weights Wb0 and one weight set Wbk per module, in the encoding's
        shape (see the module docstring); set them with
        :meth:`set_base_weights` / :meth:`set_module_weights` or as one flat
        vector with :meth:`set_parameter_vector`. They are stored, expanded
        per leg and joint (and with the right-side BC rows negated), as the
        weight matrix of a ``MultilayerPerceptron``; the setters and getters
        translate.

    Built of Drake's C++ systems (no Python while it runs, except the module
    gains when modules exist):

    .. code-block:: text

        kernels ───────┐           ┌─► MatrixGain W0 ──┐ a
                       ├─ Mux (x) ─┤                   ├─► motor ─┬─► Saturation ─► joint_targets
        kernels_delayed┘           └─► Perceptron W ───┘ w   ▲    └─► MatrixGain ─► raw_motor
                                                             │        (flip)
        use_default_weights (f) ─────────────────────────────┤
        <module>, enable_<module> ─► module_gains (g) ───────┘

    ``x`` = (kernels, kernels_delayed); every weight set (the base, then each
    module) is a block of 3L rows, expanded per leg and joint and with the
    right-side BC rows negated. ``motor`` (a ``SymbolicVectorSystem``)
    computes y = f·a + w per row and the base rows plus ``g_k,l · y_k`` per
    module. ``W0`` holds the construction weights in a constant gain, ``W``
    the perceptron's Context parameter (zero by default) and ``f`` a Context
    parameter, 1 by default: a default Context runs ``W0``; the setters write
    the whole matrix into ``W`` and set f = 0 (Drake's perceptron has no
    settable default weights). The module gains g are S_k, or 0 where the
    sensor input is unconnected or the module disabled (a gain of 0 adds
    exactly 0: the base output is kept bit for bit). A test compares every
    output with :class:`PythonMotorLayer`, the numpy formulation, within
    1e-12.

    Joint limits: for L = 6 the MORF reference limits of
    :func:`morf_drake.layout.morf_joint_limits` (limits of the joint angle,
    applied after the flip); for other leg counts none unless given as a
    (3L, 2) array of (low, high) in radians.

    mechanisms §2.7.
    """

    def __init__(
        self,
        num_kernels: int = DEFAULT_NUM_KERNELS,
        encoding: str = "indirect",
        modules: Sequence[str] = (),
        *,
        num_legs: int = 6,
        delayed_legs: Sequence[int] | None = None,
        base_weights=None,
        module_weights: Mapping[str, object] | None = None,
        joint_limits=None,
        flip_right_bc: bool = True,
    ):
        Diagram.__init__(self)
        self._init_layout(
            num_kernels, encoding, modules, num_legs, delayed_legs, joint_limits, flip_right_bc
        )
        base, module_w = self._initial_weights(base_weights, module_weights)
        h = self.num_kernels
        self._index_map(full=False)
        builder = DiagramBuilder()
        if self.delayed_legs:
            mux = builder.AddNamedSystem("kernels_both", Multiplexer([h, h]))
            builder.ExportInput(mux.get_input_port(0), "kernels")
            builder.ExportInput(mux.get_input_port(1), "kernels_delayed")
        else:
            # No leg reads the delayed kernels: x = kernels; the delayed input is
            # accepted (connected or not) and read by nothing.
            mux = builder.AddNamedSystem("kernels_in", PassThrough(h))
            unused = builder.AddNamedSystem("kernels_delayed_unused", PassThrough(h))
            builder.ExportInput(mux.get_input_port(), "kernels")
            builder.ExportInput(unused.get_input_port(), "kernels_delayed")
        flipped = self._add_motor_core(builder, mux.get_output_port(), base, module_w)
        limits = builder.AddNamedSystem("joint_limits", Saturation(self._lower, self._upper))
        unflip = builder.AddNamedSystem("unflip", MatrixGain(np.diag(self._flip)))
        builder.Connect(flipped, limits.get_input_port())
        builder.Connect(flipped, unflip.get_input_port())
        builder.ExportOutput(unflip.get_output_port(), "raw_motor")
        builder.ExportOutput(limits.get_output_port(), "joint_targets")
        builder.BuildInto(self)
        self.kernels_input_port = self.GetInputPort("kernels")
        self.kernels_delayed_input_port = self.GetInputPort("kernels_delayed")
        self.raw_motor_output_port = self.GetOutputPort("raw_motor")
        self.joint_targets_output_port = self.GetOutputPort("joint_targets")
        self._sensor_ports = {m: self.GetInputPort(m) for m in self.modules}
        self._enable_ports = {m: self.GetInputPort(f"enable_{m}") for m in self.modules}


@no_witness_lookup
class PythonMotorLayer(MotorLayout, LeafSystem):
    """The motor layer as one Python ``LeafSystem`` (numpy, once per controller step).

    Same construction arguments, ports, parameters and setters as
    :class:`MotorLayer`, whose C++ Diagram is what the scenarios use; this is
    the direct numpy formulation of mechanisms §2.7, kept as the reference the C++
    version is tested against (and usable where a single LeafSystem is
    wanted).

    Ports: as :class:`MotorLayer` (``kernels``, ``kernels_delayed``, ``<module>``,
    ``enable_<module>``; ``raw_motor``, ``joint_targets``).

    State: none (direct feedthrough from the kernels).

    Parameters (Context): the base weights and one set per module (numeric
    parameters in the encoding's shape, flattened).
    """

    def __init__(self, *args, **kwargs):
        """The arguments of :class:`MotorLayer`."""
        a = bind_arguments(MotorLayer, self, args, kwargs)
        LeafSystem.__init__(self)
        self._init_layout(
            a["num_kernels"],
            a["encoding"],
            a["modules"],
            a["num_legs"],
            a["delayed_legs"],
            a["joint_limits"],
            a["flip_right_bc"],
        )
        base_weights, module_weights = a["base_weights"], a["module_weights"]
        n = self.num_legs
        base, module_w = self._initial_weights(base_weights, module_weights)
        self._base_param = self.DeclareNumericParameter(BasicVector(base.ravel()))
        self._module_params = {
            name: self.DeclareNumericParameter(BasicVector(module_w[name].ravel()))
            for name in self.modules
        }

        h = self.num_kernels
        self.kernels_input_port = self.DeclareVectorInputPort("kernels", h)
        self.kernels_delayed_input_port = self.DeclareVectorInputPort("kernels_delayed", h)
        self._sensor_ports = {}
        self._enable_ports = {}
        for name in self.modules:
            self._sensor_ports[name] = self.DeclareVectorInputPort(name, n)
            self._enable_ports[name] = self.DeclareVectorInputPort(f"enable_{name}", 1)
        prereq = {self.all_input_ports_ticket(), self.all_parameters_ticket()}
        self.raw_motor_output_port = self.DeclareVectorOutputPort(
            "raw_motor", 3 * n, self.CalcRawMotor, prerequisites_of_calc=prereq
        )
        self.joint_targets_output_port = self.DeclareVectorOutputPort(
            "joint_targets", 3 * n, self.CalcJointTargets, prerequisites_of_calc=prereq
        )

    # -- parameters ---------------------------------------------------------
    def get_base_weights(self, context) -> np.ndarray:
        v = context.get_numeric_parameter(self._base_param).get_value()
        return np.array(v).reshape(self.weight_shape)

    def set_base_weights(self, context, weights) -> None:
        w = self._check(weights, "base_weights")
        context.get_mutable_numeric_parameter(self._base_param).SetFromVector(w.ravel())

    def get_module_weights(self, context, name: str) -> np.ndarray:
        param = self._module_params[self._check_module(name)]
        return np.array(context.get_numeric_parameter(param).get_value()).reshape(
            self.weight_shape
        )

    def set_module_weights(self, context, name: str, weights) -> None:
        param = self._module_params[self._check_module(name)]
        w = self._check(weights, f"{name} weights")
        context.get_mutable_numeric_parameter(param).SetFromVector(w.ravel())

    # -- outputs ------------------------------------------------------------
    def _module_gain(self, context, name: str) -> np.ndarray | None:
        """S_k per leg, or None when the module contributes nothing."""
        enable = self._enable_ports[name]
        if enable.HasValue(context) and enable.Eval(context)[0] < 0.5:
            return None
        sensor = self._sensor_ports[name]
        if not sensor.HasValue(context):
            return None
        s = np.asarray(sensor.Eval(context))
        return s if s.any() else None

    def _motor(self, w: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Σ_h P_h · w[j, h] per leg (L, 3) for one weight set ``w`` (flat, in place)."""
        w = w.reshape(self.weight_shape)
        if self.encoding == "indirect":
            # One (2, H) × (H, 3) product; each leg takes its row.
            return (rows @ w.T)[self._leg_row]
        return np.einsum("ljh,lh->lj", w[self._set_of_leg], rows[self._leg_row])

    def _raw_motor(self, context) -> np.ndarray:
        p = self.kernels_input_port.Eval(context)
        if self.delayed_legs:
            # Row 0: kernels, row 1: delayed kernels; leg l reads row _leg_row[l].
            rows = np.array((p, self.kernels_delayed_input_port.Eval(context)))
        else:
            rows = p.reshape(1, -1)
        raw = self._motor(context.get_numeric_parameter(self._base_param).get_value(), rows)
        # Modules add S_k · (their own motor output): a leg with S_k = 0 keeps the
        # base output bit for bit.
        for name in self.modules:
            s = self._module_gain(context, name)
            if s is not None:
                wk = context.get_numeric_parameter(self._module_params[name]).get_value()
                raw += s[:, None] * self._motor(wk, rows)
        return raw.ravel()

    def CalcRawMotor(self, context, output):
        output.SetFromVector(self._raw_motor(context))

    def CalcJointTargets(self, context, output):
        # Computed here rather than read from raw_motor: one Python call per step.
        raw = self._raw_motor(context)
        raw *= self._flip
        # np.clip's result (low <= high is checked at construction), in place.
        np.maximum(raw, self._lower, out=raw)
        output.SetFromVector(np.minimum(raw, self._upper, out=raw))
