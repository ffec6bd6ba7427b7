"""Motor neurons of the CPG-RBF network with sub-behaviour modules (SPEC 2.7; Paper IV eq. 5).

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
from pydrake.systems.framework import BasicVector, LeafSystem

from morf_drake.layout import morf_joint_limits
from morf_drake.systems.premotor import DEFAULT_NUM_KERNELS
from morf_drake.validation import check_array, check_choice, check_int

ENCODINGS: tuple[str, ...] = ("indirect", "semi_indirect", "direct")
#: Module names of the reference implementation, in its order (SPEC 2.7/2.8).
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


class MotorLayer(LeafSystem):
    """Motor neurons: kernels × (base + sensor-scaled module weights) → joint targets.

    .. code-block:: text

                            ┌────────────┐
        kernels ───────────►│            ├────► raw_motor      (3L)
        kernels_delayed ───►│ MotorLayer │
        <module> ──────────►│            ├────► joint_targets  (3L)
        enable_<module> ───►│            │
                            └────────────┘

    Ports:
        kernels (input, H): P_h(n) from :class:`RbfLayer`.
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
        vector with :meth:`set_parameter_vector`.

    Joint limits: for L = 6 the MORF reference limits of
    :func:`morf_drake.layout.morf_joint_limits` (limits of the joint angle,
    applied after the flip); for other leg counts none unless given as a
    (3L, 2) array of (low, high) in radians.

    SPEC 2.7.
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
        super().__init__()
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

        base = np.zeros(self.weight_shape) if base_weights is None else base_weights
        base = self._check(base, "base_weights")
        self._base_param = self.DeclareNumericParameter(BasicVector(base.ravel()))
        module_weights = dict(module_weights or {})
        for name in module_weights:
            self._check_module(name)
        self._module_params = {}
        for name in self.modules:
            w = module_weights.get(name)
            w = np.zeros(self.weight_shape) if w is None else self._check(w, f"{name} weights")
            self._module_params[name] = self.DeclareNumericParameter(BasicVector(w.ravel()))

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
