"""morf_drake.robots: MultibodyPlant builders, servo models, terrains, perturbation hooks."""

from morf_drake.robots.gummiarm import (
    GUMMIARM_JOINT_NAMES,
    GummiArmHandles,
    GummiArmOptions,
    add_gummiarm,
    add_gummiarm_model,
    wire_gummiarm,
)
from morf_drake.robots.handles import RobotHandles
from morf_drake.robots.morf import (
    MorfHandles,
    MorfOptions,
    add_morf,
    add_morf_model,
    body_roll_pitch_yaw,
    set_morf_mass,
    set_morf_state,
    wire_morf,
)
from morf_drake.robots.perturbations import (
    BodyHold,
    JointSensorNoise,
    connect_spatial_forces,
    supply_voltage_schedule,
)
from morf_drake.robots.servo import (
    AX_12,
    MX_64,
    MX_106,
    SERVO_SPECS,
    XM430_W350,
    DynamixelServo,
    ServoSpec,
    add_servos,
    configure_servo_joints,
)
from morf_drake.robots.sled_leg import (
    SLED_LEG_VARIANTS,
    SledLegHandles,
    SledLegOptions,
    add_sled_leg,
    add_sled_leg_model,
    wire_sled_leg,
)

__all__ = [
    "GUMMIARM_JOINT_NAMES",
    "GummiArmHandles",
    "GummiArmOptions",
    "MorfHandles",
    "SLED_LEG_VARIANTS",
    "SledLegHandles",
    "SledLegOptions",
    "add_gummiarm",
    "add_gummiarm_model",
    "add_morf_model",
    "add_sled_leg",
    "add_sled_leg_model",
    "set_morf_mass",
    "wire_gummiarm",
    "wire_morf",
    "wire_sled_leg",
    "BodyHold",
    "JointSensorNoise",
    "MorfOptions",
    "add_morf",
    "body_roll_pitch_yaw",
    "connect_spatial_forces",
    "set_morf_state",
    "supply_voltage_schedule",
    "AX_12",
    "MX_64",
    "MX_106",
    "SERVO_SPECS",
    "XM430_W350",
    "DynamixelServo",
    "RobotHandles",
    "ServoSpec",
    "add_servos",
    "configure_servo_joints",
]
