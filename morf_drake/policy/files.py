"""Policy files: the reference CPG-RBFN-framework JSON jobs and the project's own format.

Reference format (read only). A JSON object with, among others,

* ``ParameterSet``: the base weights Wb0, flat, index ``j*H + h`` (j = 0 BC,
  1 CF, 2 FT; h = kernel) for indirect encoding — exactly the C-order
  flattening of this project's (3, H) layout;
* ``SensorParameterSet``: the weights of the module learned in that job (in
  the module files of the reference only this one is meaningful; their
  ``ParameterSet`` is the seed the module was learned on);
* ``checked``: the encoding (``"indirect"``, ``"sindirect"``, ``"direct"``);
  ``iteration`` and ``rollouts`` of PIBB; ``noise_*`` exploration samples.

Semi-indirect reference sets (``"sindirect"``) are indexed
``(3*j + pair)*H + h`` (joint type major, then leg pair front/middle/hind)
in the reference implementation; they are transposed to this project's
(pair, joint, H) layout. Direct reference sets are not supported (the
reference indexing for them is not documented).

Project format (read and write), JSON::

    {"format": "morf-drake-policy", "version": 1,
     "encoding": "indirect", "num_kernels": 20, "num_legs": 6,
     "sigma2": 0.04, "phi": 0.0471238898, "alpha": 1.01,
     "base_weights": [[...], ...],            # nested lists, documented shape
     "modules": {"obstacle": [[...], ...]},   # per module, same shape
     "metadata": {...}}                       # free-form (str/number/list/dict)

Floats are written with Python's shortest round-trip repr, so a write → read
round trip is lossless.

Export to the reference format (:func:`export_reference_job`) writes the
fields a reference job has: ``ParameterSet`` (base weights in the reference
index convention), ``SensorParameterSet`` (a module's weights, zeros when
none is exported), ``checked``, ``iteration``, ``rollouts`` and the
exploration samples ``noise_0``..``noise_{K-1}`` (``noise_sensor_k`` for a
module job; zeros: a finished policy has no pending exploration).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from morf_drake.systems.motor import ENCODINGS, check_weights, weight_shape
from morf_drake.systems.premotor import DEFAULT_NUM_KERNELS, DEFAULT_SIGMA2
from morf_drake.validation import check_choice, check_int, check_phi, check_positive

POLICY_FORMAT = "morf-drake-policy"
POLICY_VERSION = 1
#: Encoding names of the reference implementation → this project's names.
REFERENCE_ENCODINGS = {"indirect": "indirect", "sindirect": "semi_indirect", "direct": "direct"}


def _load_json(path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"policy file not found: {path}")
    try:
        with path.open(encoding="utf-8") as f:
            data = json.load(f)
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: not valid JSON ({e})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a JSON object at the top level")
    return data


@dataclass
class ReferenceJob:
    """Weights read from a reference ``RL_job_*.json`` file (mechanisms §2.7, 2.9)."""

    path: Path
    encoding: str
    num_kernels: int
    base_weights: np.ndarray
    sensor_weights: np.ndarray | None
    iteration: int | None = None
    rollouts: int | None = None


def _reference_set(path, data, key, encoding, num_kernels) -> np.ndarray | None:
    if key not in data:
        return None
    flat = np.asarray(data[key], dtype=float)
    shape = weight_shape(encoding, num_kernels)
    size = int(np.prod(shape))
    if flat.shape != (size,):
        raise ValueError(
            f"{path}: field {key} must hold {size} numbers for {encoding} encoding "
            f"with H = {num_kernels}, got {flat.size}"
        )
    if encoding == "semi_indirect":
        return flat.reshape(3, shape[0], num_kernels).transpose(1, 0, 2).copy()
    return flat.reshape(shape)


def read_reference_job(path, num_kernels: int = DEFAULT_NUM_KERNELS) -> ReferenceJob:
    """Read a reference CPG-RBFN-framework job file into this project's weight arrays.

    Raises ``FileNotFoundError`` naming the path when it is missing and
    ``ValueError`` naming the path and field on a wrong size or encoding.
    """
    num_kernels = check_int("num_kernels", num_kernels, low=2)
    data = _load_json(path)
    path = Path(path)
    ref_enc = data.get("checked", "indirect")
    if ref_enc not in REFERENCE_ENCODINGS:
        raise ValueError(
            f"{path}: field checked must be one of {sorted(REFERENCE_ENCODINGS)}, got {ref_enc!r}"
        )
    encoding = REFERENCE_ENCODINGS[ref_enc]
    if encoding == "direct":
        raise ValueError(f"{path}: field checked = 'direct' is not supported (indexing unknown)")
    if "ParameterSet" not in data:
        raise ValueError(f"{path}: field ParameterSet is missing")
    base = _reference_set(path, data, "ParameterSet", encoding, num_kernels)
    sensor = _reference_set(path, data, "SensorParameterSet", encoding, num_kernels)
    return ReferenceJob(
        path=path,
        encoding=encoding,
        num_kernels=num_kernels,
        base_weights=base,
        sensor_weights=sensor,
        iteration=data.get("iteration"),
        rollouts=data.get("rollouts"),
    )


def _reference_flat(weights: np.ndarray, encoding: str) -> list[float]:
    """A weight set flattened in the reference index convention (inverse of the reader)."""
    if encoding == "semi_indirect":
        return weights.transpose(1, 0, 2).ravel().tolist()
    return weights.ravel().tolist()


def export_reference_job(
    policy: Policy, path, *, module: str | None = None, rollouts: int | None = None
) -> Path:
    """Write ``policy`` as a reference CPG-RBFN-framework job file (see the module docstring).

    ``module``: the module whose weights become ``SensorParameterSet`` (the
    reference keeps one module per job file). Direct encoding is refused (its
    reference indexing is not documented).
    """
    if policy.encoding == "direct":
        raise ValueError("policy encoding direct cannot be exported to the reference format")
    if module is not None and module not in policy.modules:
        raise ValueError(
            f"--module must be one of the policy's modules {sorted(policy.modules)}, "
            f"got {module!r}"
        )
    ref_encoding = {v: k for k, v in REFERENCE_ENCODINGS.items()}[policy.encoding]
    base = _reference_flat(policy.base_weights, policy.encoding)
    sensor = (
        _reference_flat(policy.modules[module], policy.encoding)
        if module is not None
        else [0.0] * len(base)
    )
    k = int(rollouts if rollouts is not None else policy.metadata.get("rollouts", 8))
    data = {"ParameterSet": base, "SensorParameterSet": sensor, "checked": ref_encoding}
    data["iteration"] = int(policy.metadata.get("iteration", 0))
    data["rollouts"] = k
    noise_key = "noise_sensor_" if module is not None else "noise_"
    for i in range(k):
        data[f"{noise_key}{i}"] = [0.0] * len(base)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", encoding="utf-8") as f:
        json.dump(data, f, indent=4)
        f.write("\n")
    return path


@dataclass
class Policy:
    """A CPG-RBF policy: encoding, RBF settings, base and module weights, metadata."""

    base_weights: np.ndarray
    encoding: str = "indirect"
    num_kernels: int = DEFAULT_NUM_KERNELS
    num_legs: int = 6
    sigma2: float = DEFAULT_SIGMA2
    phi: float = 0.015 * math.pi
    alpha: float = 1.01
    modules: dict[str, np.ndarray] = field(default_factory=dict)
    metadata: dict = field(default_factory=dict)

    def __post_init__(self):
        self.encoding = check_choice("encoding", self.encoding, ENCODINGS)
        self.num_kernels = check_int("num_kernels", self.num_kernels, low=2)
        self.num_legs = check_int("num_legs", self.num_legs, low=2)
        self.sigma2 = check_positive("sigma2", self.sigma2)
        self.phi = check_phi("phi", self.phi)
        self.alpha = check_positive("alpha", self.alpha)
        self.base_weights = self._check("base_weights", self.base_weights)
        self.modules = {
            str(k): self._check(f"modules.{k}", v) for k, v in dict(self.modules).items()
        }
        if not isinstance(self.metadata, dict):
            raise ValueError("metadata must be a dict")

    def _check(self, name, w) -> np.ndarray:
        return check_weights(name, w, self.encoding, self.num_kernels, self.num_legs)

    def to_dict(self) -> dict:
        return {
            "format": POLICY_FORMAT,
            "version": POLICY_VERSION,
            "encoding": self.encoding,
            "num_kernels": self.num_kernels,
            "num_legs": self.num_legs,
            "sigma2": self.sigma2,
            "phi": self.phi,
            "alpha": self.alpha,
            "base_weights": self.base_weights.tolist(),
            "modules": {k: v.tolist() for k, v in self.modules.items()},
            "metadata": self.metadata,
        }

    @classmethod
    def from_dict(cls, data: dict, source: str = "policy") -> Policy:
        if data.get("format") != POLICY_FORMAT:
            raise ValueError(
                f"{source}: field format must be {POLICY_FORMAT!r}, got {data.get('format')!r}"
            )
        if data.get("version") != POLICY_VERSION:
            raise ValueError(
                f"{source}: field version must be {POLICY_VERSION}, got {data.get('version')!r}"
            )
        for key in ("encoding", "num_kernels", "base_weights"):
            if key not in data:
                raise ValueError(f"{source}: field {key} is missing")
        try:
            return cls(
                base_weights=data["base_weights"],
                encoding=data["encoding"],
                num_kernels=data["num_kernels"],
                num_legs=data.get("num_legs", 6),
                sigma2=data.get("sigma2", DEFAULT_SIGMA2),
                phi=data.get("phi", 0.015 * math.pi),
                alpha=data.get("alpha", 1.01),
                modules=data.get("modules", {}),
                metadata=data.get("metadata", {}),
            )
        except ValueError as e:
            raise ValueError(f"{source}: {e}") from None

    def apply(self, motor_layer, context) -> None:
        """Set this policy's weights in a MotorLayer's Context (its own sub-context).

        Modules of the policy that the layer does not have raise ``ValueError``.
        φ, α and σ² are not MotorLayer parameters: set them on the
        SO2Oscillator and the RbfLayer (``set_phi``, ``set_sigma2``).
        """
        if motor_layer.encoding != self.encoding or motor_layer.weight_shape != (
            self.base_weights.shape
        ):
            raise ValueError(
                f"policy encoding {self.encoding} with weights {self.base_weights.shape} "
                f"does not match the layer ({motor_layer.encoding}, {motor_layer.weight_shape})"
            )
        motor_layer.set_base_weights(context, self.base_weights)
        for name, w in self.modules.items():
            motor_layer.set_module_weights(context, name, w)


def write_policy(path, policy: Policy) -> Path:
    """Write ``policy`` as JSON to ``path`` (parent folders are created)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", encoding="utf-8") as f:
        json.dump(policy.to_dict(), f, indent=1)
        f.write("\n")
    return path


def read_policy(path) -> Policy:
    """Read a project policy file; errors name the path and the field."""
    return Policy.from_dict(_load_json(path), source=str(path))


def policy_from_reference(
    base_job, module_jobs: dict | None = None, *, metadata: dict | None = None
) -> Policy:
    """A project Policy from a reference base job and module jobs ({name: path}).

    Each module job contributes its ``SensorParameterSet``; φ = 0.015π as used
    by the reference at run time.
    """
    base = read_reference_job(base_job)
    modules = {}
    for name, job_path in (module_jobs or {}).items():
        job = read_reference_job(job_path)
        if job.sensor_weights is None:
            raise ValueError(f"{job.path}: field SensorParameterSet is missing")
        modules[name] = job.sensor_weights
    meta = {"source": "CPG-RBFN-framework reference job", "base_job": Path(base_job).name}
    meta.update(metadata or {})
    return Policy(
        base_weights=base.base_weights,
        encoding=base.encoding,
        num_kernels=base.num_kernels,
        modules=modules,
        metadata=meta,
    )
