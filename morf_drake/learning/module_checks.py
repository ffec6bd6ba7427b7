"""The checks of a learning task's ``module`` section (mechanisms §2.7–2.10).

:func:`validate_module` range-checks the section and what it implies for the
rest of the task (encoding, robot, initial weights) and reads the fixed base
policy (:func:`base_weights_of`); :func:`morf_drake.learning.task.validate_task`
calls it for every task with a module. Errors are :class:`ModuleTaskError`
naming the dotted key.
"""

from __future__ import annotations

import numpy as np

from morf_drake.learning.encodings import Encoding
from morf_drake.learning.module_eval import MODULE_SETUP
from morf_drake.policy.names import bundled_policies, read_base_weights, resolve_policy_name
from morf_drake.robots.behaviour_scenes import BEHAVIOUR_PRESETS
from morf_drake.robots.scenes import ENVIRONMENTS, MAX_OBSTACLE_HEIGHT

#: Modules a task can learn: those with a sensor, and the advanced behaviours (E13),
#: each with an environment (``module_eval.MODULE_SETUP``).
LEARNABLE_MODULES: tuple[str, ...] = ("obstacle", "tilt", "direction")
LEARNABLE_MODULES += tuple(BEHAVIOUR_PRESETS)


class ModuleTaskError(ValueError):
    """A module section value a user can fix (the message names the dotted key)."""


def environment_preset(task) -> str:
    """The environment preset of the task (``module.environment.preset`` or the module's)."""
    return task.module.environment.preset or MODULE_SETUP[task.module.name].environment


def base_weights_of(task) -> np.ndarray:
    """The task's fixed base pattern (checked: file present, encoding and shape the run's)."""
    m = task.module
    path = resolve_policy_name(m.base_policy, task.base_dir)
    if not path.is_file():
        raise ModuleTaskError(
            f"module.base_policy: policy file not found: {path} (a file, reference:REL or a "
            f"bundled policy: {', '.join(bundled_policies())})"
        )
    try:
        w, enc = read_base_weights(path, task.kernels)
    except (ValueError, KeyError, OSError) as e:
        raise ModuleTaskError(f"module.base_policy: cannot read {path}: {e}") from None
    encoding = Encoding(task.encoding, task.kernels, phi=task.rollout.phi, sigma2=task.sigma2)
    if enc != encoding.motor or w.size != encoding.dimension:
        raise ModuleTaskError(
            f"module.base_policy: {path} is a {enc} policy of {w.size} weights; the task "
            f"learns {encoding.motor} weights of {encoding.dimension} (encoding, kernels)"
        )
    return w.reshape(encoding.shape)


def validate_module(task) -> None:
    """Range-check the ``module`` section (and what it implies for the rest of the task)."""
    m = task.module
    if m.name not in LEARNABLE_MODULES:
        raise ModuleTaskError(
            f"module.name must be one of {list(LEARNABLE_MODULES)}, got {m.name!r}"
        )
    if task.encoding == "cpg_only":
        raise ModuleTaskError("encoding: a module is learned as motor weights, not cpg_only")
    if task.rollout.robot != "morf" or task.rollout.middle_legs_lifted:
        raise ModuleTaskError("rollout.robot: module environments need MORF (six legs walking)")
    if not m.base_policy:
        raise ModuleTaskError("module.base_policy: give the fixed base policy (file or name)")
    if task.initial.policy or task.initial.cpg_only:
        raise ModuleTaskError(
            "initial: a module task starts from initial.weights (the module's; default 0)"
        )
    env = m.environment
    preset = environment_preset(task)
    if preset not in ENVIRONMENTS:
        raise ModuleTaskError(
            f"module.environment.preset must be one of {sorted(ENVIRONMENTS)}, got {preset!r}"
        )
    trains = {getattr(e, "module", None) for e in ENVIRONMENTS[preset]}
    if m.name not in trains:
        raise ModuleTaskError(f"module.environment.preset: {preset!r} has no {m.name} environment")
    # A preset of one environment with a height (plate, platform, E13's bars).
    envs = ENVIRONMENTS[preset]
    has_height = len(envs) == 1 and hasattr(envs[0], "height")
    for key, value in (("height", env.height),):
        if value is not None and not has_height:
            raise ModuleTaskError(f"module.environment.{key}: the {preset!r} preset has no height")
        if value is not None and not (
            isinstance(value, int | float) and 0.0 < value <= MAX_OBSTACLE_HEIGHT
        ):
            raise ModuleTaskError(
                f"module.environment.{key} must be in (0, {MAX_OBSTACLE_HEIGHT:g}] m, "
                f"got {value!r}"
            )
    if env.random_heights:
        if not has_height:
            raise ModuleTaskError(
                f"module.environment.random_heights: the {preset!r} preset has no height"
            )
        r = env.height_range
        if len(r) != 2 or not (0.0 < r[0] <= r[1] <= MAX_OBSTACLE_HEIGHT):
            raise ModuleTaskError(
                "module.environment.height_range must be [low, high] with 0 < low <= high <= "
                f"{MAX_OBSTACLE_HEIGHT:g} m, got {list(r)}"
            )
    if m.warmup:
        w = m.warmup
        if len(w) != 2 or not (0 <= w[0] <= w[1] <= 100_000):
            raise ModuleTaskError(
                f"module.warmup must be [low, high] steps with 0 <= low <= high <= 100000, got {w}"
            )
    for key in ("roll_sign", "heading_sign"):
        if getattr(m, key) not in (1, -1):
            raise ModuleTaskError(f"module.{key} must be one of [-1, 1], got {getattr(m, key)!r}")
    base_weights_of(task)


__all__ = [
    "LEARNABLE_MODULES",
    "ModuleTaskError",
    "base_weights_of",
    "environment_preset",
    "validate_module",
]
