"""Robots by scenario name: builders, default CPG gaits, initial states, blocking hooks.

This is the robot side of ``morf_drake.build``: it maps a scenario's
:class:`~morf_drake.scenario.RobotConfig` onto the robot builders and their
options (:func:`robot_kind`), adds the robot, its terrain and any scene to one
plant (:func:`add_robot`), and knows per robot

* the default **CPG gait**: joint targets as an affine map of the SO(2)
  outputs, ``q_d = D · (o0, o1) + y0`` (numbers only; no mechanism is
  imported here), used by the scenario pattern ``cpg``;
* the body names a scenario may block (``foot0`` … ``foot5`` and ``body`` on
  MORF, ``foot`` and ``body`` on a sled leg, link names on the GummiArm);
* how to set a run's initial state.

``None`` in a ``RobotConfig`` field means "the robot's own default".
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig

from morf_drake.layout import NUM_LEGS
from morf_drake.robots import gaits
from morf_drake.robots.gaits import (  # noqa: F401  (the gait numbers live in gaits; re-exported)
    CPG_AMPLITUDE,
    GUMMIARM_SAW_AMPLITUDE,
    MORF_BC_AMPLITUDE,
    MORF_CF_LIFT,
    MORF_FT_OFFSET,
    SLED_CF_LIFT_GAIN,
    SLED_CF_STANCE,
    SLED_FT_STANCE,
)
from morf_drake.robots.handles import RobotHandles
from morf_drake.robots.terrain import ContactMaterial, add_terrain

#: Delay (controller steps) between a joint target and the measured angle
#: following it, identified by the lag that minimises |target(n − d) − q(n)| in
#: open-loop runs (MORF walking at φ = 0.08–0.25: d = 2). The sled legs and the
#: GummiArm use the same servo family and controller rate; 2 is assumed there.
IDENTIFIED_DELAY_STEPS = {"morf": 2, "sled_light": 2, "sled_heavy": 2, "gummiarm": 2}


def forward_model_delay(cfg) -> int:
    """The identified forward-model delay d of the robot (controller steps)."""
    return IDENTIFIED_DELAY_STEPS[cfg.name]


def _check_known(name: str) -> None:
    from morf_drake.scenario import ROBOTS

    if name not in ROBOTS:
        raise ValueError(f"robot.name must be one of {sorted(ROBOTS)}, got {name!r}")


#: Which builder option each set (not None) ``RobotConfig`` field sets, per robot.
_OPTION_FIELDS = {
    "morf": {
        "time_step": "time_step",
        "total_mass": "total_mass",
        "friction": "ground_friction",
        "supply_voltage": "nominal_voltage",
    },
    "sled": {
        "time_step": "time_step",
        "total_mass": "body_mass",
        "friction": "sled_friction",
        "supply_voltage": "supply_voltage",
    },
    "gummiarm": {"time_step": "time_step", "supply_voltage": "supply_voltage"},
}


def _apply_config(opts, cfg, kind: str):
    """Copy the set (not None) RobotConfig fields onto the builder options."""
    fields = _OPTION_FIELDS[kind]
    for field in ("time_step", "total_mass", "friction", "supply_voltage"):
        value = getattr(cfg, field)
        if value is None:
            continue
        if field not in fields:
            raise ValueError(
                f"robot.{field} is not an option of robot {cfg.name!r}; it takes "
                f"{', '.join(f'robot.{f}' for f in fields)}"
            )
        setattr(opts, fields[field], value)
    return opts


@dataclass(frozen=True)
class RobotKind:
    """How to add one robot: its options, the model step, the wiring step, its ground."""

    options: Any
    add_model: Callable
    wire: Callable
    terrain: str
    ground: ContactMaterial | None


def robot_kind(cfg) -> RobotKind:
    """The builder options and steps of the robot a RobotConfig names (validated)."""
    _check_known(cfg.name)
    if cfg.name == "morf":
        from morf_drake.robots.morf import MorfOptions, add_morf_model, wire_morf

        opts = MorfOptions(
            on_stand=cfg.on_stand, morf_d=cfg.middle_legs_lifted, terrain=cfg.terrain
        )
        opts = _apply_config(opts, cfg, "morf").validate()
        return RobotKind(opts, add_morf_model, wire_morf, opts.terrain, opts.ground_material())
    if cfg.name in ("sled_light", "sled_heavy"):
        from morf_drake.robots.sled_leg import SledLegOptions, add_sled_leg_model, wire_sled_leg

        opts = SledLegOptions(variant=cfg.name.split("_")[1], on_stand=cfg.on_stand)
        opts = _apply_config(opts, cfg, "sled").validate()
        return RobotKind(opts, add_sled_leg_model, wire_sled_leg, "flat", opts.ground_material())
    from morf_drake.robots.gummiarm import GummiArmOptions, add_gummiarm_model, wire_gummiarm

    opts = _apply_config(GummiArmOptions(), cfg, "gummiarm").validate()
    return RobotKind(opts, add_gummiarm_model, wire_gummiarm, "none", None)


def add_robot(
    builder, cfg, plant_config: MultibodyPlantConfig | None = None, add_scene=None
) -> RobotHandles:
    """Add one plant with the robot a :class:`~morf_drake.scenario.RobotConfig` names.

    The plant is created once (``AddMultibodyPlant`` with ``plant_config``,
    default: the robot's own ``options.plant_config()``); the robot's model,
    its terrain (MORF: ``cfg.terrain``; sled legs: the floor; GummiArm: none)
    and, if given, ``add_scene(plant, scene_graph)`` (obstacles, platforms,
    targets) are added to it, then it is finalized and the robot wired.
    Returns the robot's typed handles.
    """
    kind = robot_kind(cfg)
    config = kind.options.plant_config() if plant_config is None else plant_config
    plant, scene_graph = AddMultibodyPlant(config, builder)
    model = kind.add_model(plant, scene_graph, kind.options)
    add_terrain(plant, kind.terrain, kind.ground)
    if add_scene is not None:
        add_scene(plant, scene_graph)
    plant.Finalize()
    return kind.wire(builder, plant, scene_graph, model)


def scenario_plant_config(cfg) -> MultibodyPlantConfig | None:
    """The plant configuration a RobotConfig asks for, or None for the robot's own.

    ``cfg.plant`` (a ``MultibodyPlantConfig``) with ``cfg.time_step`` as its
    step when that is set (the per-robot step takes precedence).
    """
    plant = getattr(cfg, "plant", None)
    if plant is None:
        return None
    config = copy.deepcopy(plant)
    if cfg.time_step is not None:
        config.time_step = float(cfg.time_step)
    return config


def nominal_voltage(handles: RobotHandles) -> float:
    """The supply voltage the robot's servos run at when nothing changes it (V)."""
    return float(handles.nominal_voltage)


def nominal_current_limit(handles: RobotHandles) -> float:
    """The current the servos can draw at the nominal supply (A).

    That is the smaller of the firmware limit and the stall current
    ``τ_stall(V)/k_t``: Paper I's power drop ("motor current lowered by 1.5 A")
    is taken from this value, since a limit above the stall current changes
    nothing.
    """
    if handles.current_limit is None:
        raise ValueError("perturbations.current: this robot's servos have no current-limit input")
    return handles.nominal_current_limit()


def cpg_gait(cfg, handles: RobotHandles) -> tuple[np.ndarray, np.ndarray]:
    """(D, y0) of the robot's default CPG gait, ``q_d = D · (o0, o1) + y0`` (rad).

    See :func:`morf_drake.robots.gaits.cpg_gait` (by robot name or handles) for the
    conventions; this is its forward gait for the robot ``cfg`` names.
    """
    gait = gaits.cpg_gait(handles if handles is not None else cfg.name)
    return gait.matrix.copy(), gait.offset.copy()


def foot_radius(handles: RobotHandles) -> float | None:
    """Radius of the robot's foot spheres (m), or None for a robot without feet logged."""
    return handles.foot_radius


def joint_limits(handles: RobotHandles) -> tuple[np.ndarray, np.ndarray]:
    """Position limits (rad) of the actuated joints, from the plant, in joint-vector order."""
    return gaits.joint_limits(handles)


def block_target(handles: RobotHandles, name: str):
    """(body, point in body frame, holds orientation) for a blocked body name."""
    return handles.block_target(name)


@functools.cache
def block_names(robot_name: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(names besides the links, link names) a block window of robot ``robot_name`` takes.

    ``body`` and the robot's own names (MORF: ``foot0`` … ``foot5``; a sled
    leg: ``foot``), and the bodies of its model instance; read once from a
    throwaway build of the robot, so a scenario's blocks are checked when it
    is loaded.
    """
    from pydrake.systems.framework import DiagramBuilder

    from morf_drake.scenario import RobotConfig

    handles = add_robot(DiagramBuilder(), RobotConfig(name=robot_name))
    plant = handles.plant
    links = tuple(plant.get_body(i).name() for i in plant.GetBodyIndices(handles.model_instance))
    special = ["body"]
    if robot_name == "morf":
        special += [f"foot{leg}" for leg in range(NUM_LEGS)]
    elif robot_name.startswith("sled"):
        special.append("foot")
    return tuple(special), links


def add_blocks(builder, handles: RobotHandles, windows, extra_ports=()) -> list:
    """A :class:`~morf_drake.robots.perturbations.BodyHold` per (name, start, end, stiffness).

    ``stiffness`` None → the hold's default (``BASE_HOLD_GAINS`` for ``body``).
    ``extra_ports``: more spatial-force outputs (e.g. switched holds) that
    share the plant's applied-force input with these holds.
    """
    from morf_drake.robots.perturbations import (
        BASE_HOLD_GAINS,
        BodyHold,
        connect_spatial_forces,
    )

    ports, holds = [], []
    for name, start, end, stiffness in windows:
        body, point, hold_rotation = block_target(handles, name)
        # The base is held in orientation too (BASE_HOLD_GAINS); a given stiffness wins.
        kwargs = {"point_in_body": point, **(BASE_HOLD_GAINS if hold_rotation else {})}
        if stiffness is not None:
            kwargs["stiffness"] = stiffness
        hold = BodyHold.connect(builder, handles.plant, body, start, end, **kwargs)
        holds.append(hold)
        ports.append(hold.spatial_forces_output_port)
    connect_spatial_forces(builder, handles.plant, ports + list(extra_ports))
    return holds


def set_initial_state(cfg, handles: RobotHandles, root_context) -> None:
    """Put the robot in its start state (and its options' Context parameters) in a context."""
    handles.set_initial_state(root_context)
