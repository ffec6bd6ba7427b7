"""Judging a sub-behaviour module: trials of base + module beside the base alone (E10, E11).

One protocol serves the reference's learned modules
(``benchmarks/reference_modules.py``) and the modules learned here (the E10
and E11 learning studies, ``morf_drake.study.module_trials``), so that both
are judged identically:

* obstacle (plate 0.04 m, 14 s): whether all feet end on the plate
  (beyond its front edge), whether the front and middle feet do, the final
  body x;
* tilt (right legs on a 0.04 m platform, 6 s; E11: its height drawn per
  trial in [0.035, 0.075] m): mean |roll| over t ≥ 1.3 s;
* direction (target 45° right at 1.5 m, appearing at 2 s, 10 s): the final
  |heading error|.

Trials differ in the CPG's warm-up, 301–600 steps drawn from the trial's
seed (:func:`warmup_steps`), as the reference's roll-outs did. A
:class:`ModuleTrials` builds one Diagram (the module's weights and the
height are Context parameters, the warm-up a scenario value read at
initialisation), so base-alone and with-module trials differ only in the
weights set in the Context.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from morf_drake.build import BuiltScenario, build_scenario
from morf_drake.build_modules import (
    REFERENCE_HEADING_SIGN,
    REFERENCE_ROLL_SIGN,
    ModuleSensing,
    module_scenario,
)
from morf_drake.monitor import RunAborted
from morf_drake.robots.behaviour_scenes import BEHAVIOUR_PRESETS
from morf_drake.robots.scenes import environment
from morf_drake.runner import Runner

#: Statistics skip the samples before this time (s), mechanisms §2.10.
STATS_START = 1.3
#: The CPG warm-up range of a trial (steps, both ends included): the reference's.
WARMUP_RANGE: tuple[int, int] = (301, 600)


@dataclass(frozen=True)
class ModuleSetup:
    """A module's environment preset, roll-out length (s) and reference job file."""

    environment: str
    duration: float
    reference_job: str


#: The reference protocol per module (roll-out lengths as the reference's module jobs).
MODULE_SETUP: dict[str, ModuleSetup] = {
    "obstacle": ModuleSetup("plate", 14.0, "RL_job_obstacle.json"),
    "tilt": ModuleSetup("platform", 6.0, "RL_job_tilt.json"),
    "direction": ModuleSetup("target_right", 10.0, "RL_job_direction.json"),
    # The advanced behaviours (E13): roll-out lengths as Paper IV's supplement.
    "high": ModuleSetup(BEHAVIOUR_PRESETS["high"], 6.0, "RL_job_high.json"),
    "low": ModuleSetup(BEHAVIOUR_PRESETS["low"], 6.0, "RL_job_low.json"),
    "narrow": ModuleSetup(BEHAVIOUR_PRESETS["narrow"], 6.0, "RL_job_narrow.json"),
    "pipe": ModuleSetup(BEHAVIOUR_PRESETS["pipe"], 14.0, "RL_job_pipe.json"),
    "wall": ModuleSetup(BEHAVIOUR_PRESETS["wall"], 12.0, "RL_job_wall.json"),
}

#: Each advanced behaviour's success measure (a key of its scene's ``outcome``, E13).
BEHAVIOUR_MEASURES: dict[str, str] = {
    "high": "passed",
    "low": "passed",
    "narrow": "passed",
    "pipe": "distance_on_pipe",
    "wall": "gap_cleared",
}


def warmup_steps(seed: int, low: int = WARMUP_RANGE[0], high: int = WARMUP_RANGE[1]) -> int:
    """The CPG warm-up of trial ``seed``: uniform in [low, high] steps, as the reference."""
    return int(np.random.default_rng(seed).integers(low, high + 1))


def trial_outcome(module: str, table: Mapping[str, np.ndarray], scenes) -> dict:
    """What a trial of ``module`` achieved, from its logged table (see the module docstring).

    obstacle: ``all_on``, ``front_middle_on`` (bool), ``final_x`` (m);
    tilt: ``mean_abs_roll_deg``; direction: ``final_abs_heading_error_deg``;
    the advanced behaviours: their scene's ``outcome``
    (:mod:`morf_drake.robots.behaviour_scenes`, as floats); every module: ``final_x``.
    """
    t = np.asarray(table["time"])
    keep = t >= STATS_START
    out: dict = {"final_x": float(table["body_x"][-1])}
    if module == "obstacle":
        plate = [s for s in scenes if getattr(s, "module", None) == "obstacle"][0]
        x0 = plate.environment.x_start
        feet = np.array([table[f"foot{k}_x"][-1] for k in range(6)])
        out["all_on"] = bool(np.all(feet > x0))
        out["front_middle_on"] = bool(np.all(feet[[0, 1, 3, 4]] > x0))
    elif module == "tilt":
        roll = np.asarray(table["imu_roll"])[keep]
        out["mean_abs_roll_deg"] = (
            float(np.degrees(np.mean(np.abs(roll)))) if roll.size else math.nan
        )
    elif module == "direction":
        out["final_abs_heading_error_deg"] = float(np.degrees(abs(table["heading_error"][-1])))
    elif module in BEHAVIOUR_MEASURES:
        found = [s for s in scenes if getattr(s, "module", None) == module]
        if not found:
            raise ValueError(f"the {module} module is judged in its environment; none was built")
        out.update({k: float(v) for k, v in found[0].outcome(table).items()})
    else:
        raise ValueError(f"module must be one of {list(MODULE_SETUP)}, got {module!r}")
    return out


class ModuleTrials:
    """One built Diagram of ``module`` in its environment; :meth:`run` runs a trial.

    ``base_weights``: the base pattern; ``environment``: a preset name
    (default the module's, :data:`MODULE_SETUP`) or environments;
    ``height``: the plate's / platform's height (m) at build (None: the
    preset's); ``duration`` (s, default the module's); ``time_step``: the
    plant step (s; None: the robot's default); ``roll_sign``,
    ``heading_sign``: as :class:`~morf_drake.build_modules.ModuleSensing`
    (default the reference's conventions); ``scenario``: a scenario to use instead of
    :func:`module_scenario` (its robot, controller and logging).
    """

    def __init__(
        self,
        module: str,
        base_weights,
        *,
        environment_name=None,
        height: float | None = None,
        duration: float | None = None,
        time_step: float | None = None,
        roll_sign: float = REFERENCE_ROLL_SIGN,
        heading_sign: float = REFERENCE_HEADING_SIGN,
        encoding: str = "indirect",
        scenario=None,
    ):
        if module not in MODULE_SETUP:
            raise ValueError(f"module must be one of {list(MODULE_SETUP)}, got {module!r}")
        setup = MODULE_SETUP[module]
        self.module = module
        if scenario is None:
            robot = {} if time_step is None else {"time_step": float(time_step)}
            scenario = module_scenario(
                setup.duration if duration is None else duration, seed=0, **robot
            )
            scenario.controller.policy.encoding = encoding
        envs = setup.environment if environment_name is None else environment_name
        if height is not None:
            envs = environment(envs, height=height)
        zeros = np.zeros_like(np.asarray(base_weights, dtype=float))
        self._attach(
            build_scenario(
                scenario,
                scenes=envs,
                sensing=ModuleSensing(roll_sign=roll_sign, heading_sign=heading_sign),
                modules=[module],
                base_weights=base_weights,
                module_weights={module: zeros},
            )
        )

    def _attach(self, built: BuiltScenario) -> None:
        self.built, self.scenario = built, built.scenario
        self.scenes = built.scenes
        self.motor = built.motor
        # One Simulator for every trial; each starts from the Diagram's own Context.
        self.runner = Runner(built)

    @classmethod
    def of_built(cls, module: str, built: BuiltScenario) -> ModuleTrials:
        """Trials on a built module Diagram (scenes and module sensing with ``module``)."""
        if module not in MODULE_SETUP:
            raise ValueError(f"module must be one of {list(MODULE_SETUP)}, got {module!r}")
        trials = cls.__new__(cls)
        trials.module = module
        trials._attach(built)
        return trials

    def height_scene(self):
        found = [s for s in self.scenes if hasattr(s, "set_height")]
        return found[0] if found else None

    def simulate(
        self,
        module_weights,
        *,
        warmup: int,
        seed: int = 0,
        height: float | None = None,
        base_weights=None,
    ):
        """Simulate one trial from the Diagram's default Context; (table, status, message).

        ``module_weights``: the module's weights (zeros: the base alone);
        ``warmup``: CPG warm-up steps; ``height`` (m): set in the Context
        (None: as built); ``base_weights``: set in the Context (None: as built).
        """
        ctrl = dataclasses.replace(self.scenario.controller, warmup_steps=int(warmup))
        sc = dataclasses.replace(self.scenario, controller=ctrl, seed=int(seed))
        context = self.runner.restore()
        mctx = self.motor.GetMyMutableContextFromRoot(context)
        if base_weights is not None:
            self.motor.set_base_weights(mctx, base_weights)
        self.motor.set_module_weights(mctx, self.module, module_weights)
        if height is not None:
            scene = self.height_scene()
            if scene is None:
                raise ValueError(f"the {self.module} environment has no height to set")
            scene.set_height(context, float(height))
        try:
            return self.runner.simulate(sc), "ok", ""
        except RunAborted as e:
            return e.table, e.status.value, str(e)

    def run(self, module_weights, seed: int, height: float | None = None) -> dict:
        """One trial (warm-up from ``seed``): status, wall time, height and the outcome."""
        t0 = time.perf_counter()
        table, status, _ = self.simulate(
            module_weights, warmup=warmup_steps(seed), seed=seed, height=height
        )
        out = {"seed": int(seed), "status": status, "wall": time.perf_counter() - t0}
        out["height"] = height
        out.update(trial_outcome(self.module, table, self.scenes))
        return out


def evaluate(
    module: str,
    base_weights,
    module_weights,
    seeds: Sequence[int],
    *,
    heights: Sequence[float | None] | None = None,
    on_trial=None,
    **kwargs,
) -> dict[str, list[dict]]:
    """Trials of the base alone and of base + module; {"base": rows, "module": rows}.

    ``heights``: one per seed (E11's random platforms), or None for the
    environment's; ``on_trial(label, row)`` is called after each trial;
    ``kwargs`` go to :class:`ModuleTrials`.
    """
    trials = ModuleTrials(module, base_weights, **kwargs)
    w = np.asarray(module_weights, dtype=float)
    heights = [None] * len(seeds) if heights is None else list(heights)
    if len(heights) != len(seeds):
        raise ValueError(f"heights must hold one height per seed ({len(seeds)})")
    rows: dict[str, list[dict]] = {"base": [], "module": []}
    for seed, h in zip(seeds, heights, strict=True):
        for label, weights in (("base", np.zeros_like(w)), ("module", w)):
            r = trials.run(weights, seed, h)
            rows[label].append(r)
            if on_trial is not None:
                on_trial(label, r)
    return rows


def summarise(module: str, rows: Sequence[dict]) -> dict:
    """Summary figures of one set of trials (``n`` and the module's outcome statistics)."""
    s: dict = {"n": len(rows)}
    xs = [r["final_x"] for r in rows]
    s["final_x_mean"], s["final_x_sd"] = float(np.mean(xs)), float(np.std(xs))
    if module == "obstacle":
        s["all_on"] = int(sum(r["all_on"] for r in rows))
        s["front_middle_on"] = int(sum(r["front_middle_on"] for r in rows))
    elif module == "tilt":
        v = [r["mean_abs_roll_deg"] for r in rows]
        s["roll_mean"], s["roll_sd"] = float(np.mean(v)), float(np.std(v))
    elif module in BEHAVIOUR_MEASURES:
        v = [r[BEHAVIOUR_MEASURES[module]] for r in rows]
        s["measure_mean"], s["measure_sd"] = float(np.mean(v)), float(np.std(v))
        s["measure_sum"] = float(np.sum(v))
    else:
        v = [r["final_abs_heading_error_deg"] for r in rows]
        s["heading_mean"], s["heading_sd"] = float(np.mean(v)), float(np.std(v))
        s["heading_max"] = float(np.max(v))
    s["failed"] = int(sum(r["status"] != "ok" for r in rows))
    return s


def summary_line(module: str, label: str, s: Mapping) -> str:
    """One line of text for a :func:`summarise` result."""
    n = s["n"]
    if module == "obstacle":
        return (
            f"{module}: {label}: all feet on the plate {s['all_on']}/{n}, front+middle feet "
            f"on it {s['front_middle_on']}/{n}, final body x {s['final_x_mean']:.3f} ± "
            f"{s['final_x_sd']:.3f} m"
        )
    if module == "tilt":
        return f"{module}: {label}: mean |roll| {s['roll_mean']:.2f} ± {s['roll_sd']:.2f}°"
    if module in BEHAVIOUR_MEASURES:
        return (
            f"{module}: {label}: {BEHAVIOUR_MEASURES[module]} {s['measure_mean']:.3f} ± "
            f"{s['measure_sd']:.3f} (sum {s['measure_sum']:.3f} over {n})"
        )
    return (
        f"{module}: {label}: final |heading error| {s['heading_mean']:.1f} ± "
        f"{s['heading_sd']:.1f}° (max {s['heading_max']:.1f}°)"
    )


def roll_reduction(base: Mapping, with_module: Mapping) -> float:
    """The tilt module's reduction of the mean |roll| (percent of the base alone's)."""
    return 100.0 * (1.0 - with_module["roll_mean"] / base["roll_mean"])


__all__ = [
    "BEHAVIOUR_MEASURES",
    "MODULE_SETUP",
    "STATS_START",
    "WARMUP_RANGE",
    "ModuleSetup",
    "ModuleTrials",
    "evaluate",
    "roll_reduction",
    "summarise",
    "summary_line",
    "trial_outcome",
    "warmup_steps",
]
