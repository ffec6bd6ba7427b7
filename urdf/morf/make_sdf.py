"""Regenerate ``morf.sdf`` and ``morf_decoded_scene.sdf`` from the decoded scene (SPEC 3.1).

Usage: ``python urdf/morf/make_sdf.py <path to morf_coppeliasim_model.json>``

Reads joint poses and axes, link masses, centres of mass and inertia tensors
(body frame, all joints at 0) and writes two SDFormat 1.9 models:

* ``morf_decoded_scene.sdf``: the reference scene as decoded (3.26 kg), no
  contact materials;
* ``morf.sdf``: the robot as ``add_morf`` builds it by default: 4.2 kg, the
  legs at the scene's masses and the body taking the rest (its inertia scaled
  by the same factor), and the reference contact materials on every collision
  geometry (foot μ 7, body boxes μ 1, point stiffness, Hunt–Crossley
  dissipation; ``morf_drake.robots.morf``'s defaults).

Both have:

* ``body``: the body shape plus the six BC servo housings (they sit on the body);
* per leg i: ``coxa_i`` (BC→CF), ``femur_i`` (CF→FT), ``tibia_i`` (FT→foot; the
  tibia, pipe and tip parts merged), revolute joints ``BC_i``, ``CF_i``, ``FT_i``
  at the decoded positions with the decoded axes;
* collision: two body boxes (the main box of SPEC 3.1 and the decoded scene's one
  respondable body shape, a 0.1 × 0.124 × 0.0785 m cuboid at the body origin) and
  one sphere foot per leg (Ø 0.01874 m); the head (SPEC's front box, ahead of the
  main box) is a visual only, as in the decoded scene, which has no respondable head;
* visuals: boxes and cylinders between the joints.

Every link frame sits at its joint with the body's orientation, so the inertias
(given in body axes about the centre of mass) are written unrotated.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

import morf_drake.layout as layout

FOOT_RADIUS = 0.01874 / 2
FRONT_BOX = (0.100, 0.124, 0.0785)
MAIN_BOX = (0.2985, 0.124, 0.069)
MAIN_BOX_X = 0.015  # centred between the leg mounts
#: The head: the front box drawn ahead of the main box (a visual only: the decoded
#: scene's one respondable body shape is the box below, at the body origin).
FRONT_BOX_X = MAIN_BOX_X + MAIN_BOX[0] / 2 + FRONT_BOX[0] / 2


def _combine(parts):
    """Mass, COM and inertia about the COM (body axes) of rigidly joined parts."""
    m = sum(p["mass"] for p in parts)
    com = sum(p["mass"] * np.array(p["com"]) for p in parts) / m
    inertia = np.zeros((3, 3))
    for p in parts:
        d = np.array(p["com"]) - com
        inertia += np.array(p["I_body_kgm2"]) + p["mass"] * (
            np.dot(d, d) * np.eye(3) - np.outer(d, d)
        )
    return m, com, inertia


def _rpy_z_to(d):
    """Roll-pitch-yaw of a rotation taking +z to the direction d."""
    d = np.asarray(d, float) / np.linalg.norm(d)
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, d)
    s, c = np.linalg.norm(axis), float(np.dot(z, d))
    if s < 1e-12:
        return (0.0, 0.0, 0.0) if c > 0 else (math.pi, 0.0, 0.0)
    k = axis / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    r = np.eye(3) + s * kx + (1 - c) * kx @ kx
    pitch = math.asin(-r[2, 0])
    roll = math.atan2(r[2, 1], r[2, 2])
    yaw = math.atan2(r[1, 0], r[0, 0])
    return roll, pitch, yaw


def _f(x):
    return " ".join(f"{v:.6g}" for v in x)


def _inertial(m, com_local, inertia, fmt=".6g"):
    i = inertia

    def el(tag, r, c):
        return f"<{tag}>{i[r, c]:{fmt}}</{tag}>"

    return (
        f"      <inertial>\n        <pose>{_f(com_local)} 0 0 0</pose>\n"
        f"        <mass>{m:{fmt}}</mass>\n        <inertia>\n"
        f"          {el('ixx', 0, 0)}{el('ixy', 0, 1)}{el('ixz', 0, 2)}\n"
        f"          {el('iyy', 1, 1)}{el('iyz', 1, 2)}{el('izz', 2, 2)}\n"
        "        </inertia>\n      </inertial>\n"
    )


def _rounded(x):
    """Values as the decoded scene file writes them (6 significant digits)."""
    return np.vectorize(lambda v: float(f"{v:.6g}"))(np.asarray(x, float))


def _contact(mu, stiffness, dissipation):
    return (
        "        <drake:proximity_properties>\n"
        f"          <drake:mu_dynamic>{mu:g}</drake:mu_dynamic>"
        f"<drake:mu_static>{mu:g}</drake:mu_static>\n"
        f"          <drake:point_contact_stiffness>{stiffness:g}</drake:point_contact_stiffness>\n"
        f"          <drake:hunt_crossley_dissipation>{dissipation:g}"
        "</drake:hunt_crossley_dissipation>\n"
        "        </drake:proximity_properties>\n"
    )


def _cylinder(name, a, b, radius, color):
    a, b = np.asarray(a), np.asarray(b)
    mid = (a + b) / 2
    length = float(np.linalg.norm(b - a))
    rpy = _rpy_z_to(b - a)
    return (
        f'      <visual name="{name}">\n        <pose>{_f(mid)} {_f(rpy)}</pose>\n'
        f"        <geometry><cylinder><radius>{radius}</radius><length>{length:.6g}</length>"
        f"</cylinder></geometry>\n"
        f"        <material><diffuse>{color}</diffuse></material>\n      </visual>\n"
    )


def _box(kind, name, center, size, color=None, contact=""):
    mat = f"        <material><diffuse>{color}</diffuse></material>\n" if color else ""
    return (
        f'      <{kind} name="{name}">\n        <pose>{_f(center)} 0 0 0</pose>\n'
        f"        <geometry><box><size>{_f(size)}</size></box></geometry>\n{mat}{contact}"
        f"      </{kind}>\n"
    )


def make_sdf(model: dict, robot: bool = False) -> str:
    """The decoded scene's SDF text, or (``robot``) the default 4.2 kg robot's."""
    if robot:
        from morf_drake.robots import morf as defaults

        body_contact = _contact(
            defaults.DEFAULT_GROUND_FRICTION,
            defaults.DEFAULT_CONTACT_STIFFNESS,
            defaults.DEFAULT_CONTACT_DISSIPATION,
        )
        foot_contact = _contact(
            defaults.DEFAULT_FOOT_FRICTION,
            defaults.DEFAULT_CONTACT_STIFFNESS,
            defaults.DEFAULT_CONTACT_DISSIPATION,
        )
    else:
        body_contact = foot_contact = ""
    links, legs = model["links"], model["legs"]
    tibias = {i: np.array(links[f"tibia_dyn{i}"]["com"]) for i in range(6)}

    def owner(part):  # the pipe parts are numbered out of leg order: nearest tibia
        c = np.array(part["com"])
        return min(tibias, key=lambda i: np.linalg.norm(tibias[i] - c))

    pipes = {i: [] for i in range(6)}
    for k in range(6):
        pipes[owner(links[f"pipe_dyn{k}"])].append(links[f"pipe_dyn{k}"])

    if robot:
        note = (
            "     3-5 right. The 4.2 kg robot as add_morf builds it by default: legs at the\n"
            "     scene's masses, the body takes the rest; reference contact materials. -->\n"
        )
    else:
        note = (
            "     3-5 right. The decoded reference scene (3.26 kg): masses as decoded, no\n"
            "     contact materials; morf.sdf is the robot add_morf builds. -->\n"
        )
    out = [
        '<?xml version="1.0"?>\n',
        "<!-- MORF hexapod (SPEC 3.1), generated by make_sdf.py from the decoded reference\n",
        "     scene model. x forward, y left, z up; legs 0-2 left front/middle/hind,\n",
        note,
        '<sdf version="1.9">\n  <model name="morf">\n',
    ]
    body_parts = [links["morfHexapod"]] + [links[f"bc_dyn{i}"] for i in range(6)]
    body = _combine(body_parts)
    out.append('    <link name="body">\n')
    body_inertial = len(out)
    out.append(None)  # the body's inertial, once the legs' masses (as written) are known
    legs_written = 0.0
    main_c = (MAIN_BOX_X, 0.0, 0.0)
    front_c = (FRONT_BOX_X, 0.0, 0.0)
    # The decoded scene's respondable body (morfHexapod): a pure cuboid at its shape
    # frame, which is the body frame origin (the model's "frame"); no respondable head.
    kind, size = links["morfHexapod"]["pure_primitive"]
    if kind != 3:
        raise SystemExit(f"morfHexapod: expected a pure cuboid (type 3), got type {kind}")
    out.append(_box("collision", "main_box", main_c, MAIN_BOX, contact=body_contact))
    out.append(_box("collision", "body_box", (0.0, 0.0, 0.0), size, contact=body_contact))
    out.append(_box("visual", "main_box", main_c, MAIN_BOX, "0.2 0.2 0.25 1"))
    out.append(_box("visual", "front_box", front_c, FRONT_BOX, "0.9 0.45 0.1 1"))
    for i in range(6):
        bc = links[f"bc_dyn{i}"]
        out.append(
            _box("visual", f"bc_servo_{i}", bc["com"], (0.034, 0.0285, 0.0465), "0.1 0.1 0.1 1")
        )
    out.append("    </link>\n")

    limits = layout.morf_joint_limits()
    for i in range(6):
        leg = legs[str(i)]
        p_bc, p_cf, p_ft = (np.array(leg[j]["pos"]) for j in ("TC", "CF", "FT"))
        tip = np.array(leg["tip_center"])
        parts = {
            "coxa": ([links[f"coxa_dyn{i}"]], p_bc),
            "femur": ([links[f"femur_dyn{i}"]], p_cf),
            "tibia": ([links[f"tibia_dyn{i}"], *pipes[i], links[f"tip_dyn{i}"]], p_ft),
        }
        for seg, (plist, origin) in parts.items():
            m, com, inertia = _combine(plist)
            legs_written += float(f"{m:.6g}")
            out.append(f'    <link name="{seg}_{i}">\n      <pose>{_f(origin)} 0 0 0</pose>\n')
            out.append(_inertial(m, com - origin, inertia))
            if seg == "coxa":
                out.append(_cylinder("coxa", (0, 0, 0), p_cf - p_bc, 0.012, "0.15 0.15 0.15 1"))
            elif seg == "femur":
                out.append(_cylinder("femur", (0, 0, 0), p_ft - p_cf, 0.010, "0.9 0.45 0.1 1"))
            else:
                out.append(_cylinder("tibia", (0, 0, 0), tip - p_ft, 0.008, "0.2 0.2 0.25 1"))
                foot = _f(tip - p_ft)
                out.append(
                    f'      <collision name="foot">\n        <pose>{foot} 0 0 0</pose>\n'
                    f"        <geometry><sphere><radius>{FOOT_RADIUS:.6g}</radius></sphere>"
                    f"</geometry>\n{foot_contact}      </collision>\n"
                    f'      <visual name="foot">\n        <pose>{foot} 0 0 0</pose>\n'
                    f"        <geometry><sphere><radius>{FOOT_RADIUS:.6g}</radius></sphere>"
                    "</geometry>\n        <material><diffuse>0.1 0.6 0.2 1</diffuse></material>\n"
                    "      </visual>\n"
                )
            out.append("    </link>\n")
        joints = (
            ("BC", "body", "coxa", "TC"),
            ("CF", "coxa", "femur", "CF"),
            ("FT", "femur", "tibia", "FT"),
        )
        for k, (jt, parent, child, key) in enumerate(joints):
            lo, hi = limits[3 * i + k]
            parent_name = "body" if parent == "body" else f"{parent}_{i}"
            out.append(
                f'    <joint name="{jt}{i}" type="revolute">\n'
                f"      <parent>{parent_name}</parent>\n      <child>{child}_{i}</child>\n"
                f"      <axis>\n        <xyz>{_f(leg[key]['axis'])}</xyz>\n"
                f"        <limit><lower>{lo:.12g}</lower><upper>{hi:.12g}</upper>"
                "<effort>5.0</effort></limit>\n"
                "      </axis>\n    </joint>\n"
            )
    m, com, inertia = body
    if robot:
        # The body takes the rest of the total mass; its inertia (as the
        # decoded file writes it) scales by the same factor.
        m_scene = float(f"{m:.6g}")
        scale = (defaults.DEFAULT_TOTAL_MASS - legs_written) / m_scene
        out[body_inertial] = _inertial(m_scene * scale, com, _rounded(inertia) * scale, ".10g")
    else:
        out[body_inertial] = _inertial(m, com, inertia)
    out.append("  </model>\n</sdf>\n")
    return "".join(out)


def main(argv: list[str]) -> None:
    model = json.loads(Path(argv[1]).read_text())
    here = Path(__file__).parent
    (here / "morf_decoded_scene.sdf").write_text(make_sdf(model))
    (here / "morf.sdf").write_text(make_sdf(model, robot=True))


if __name__ == "__main__":
    main(sys.argv)
