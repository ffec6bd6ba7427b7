"""E10: MORF's body height, body collision shapes and foot placement against the reference.

Measures, for the model the toolkit builds (``urdf/morf/morf.sdf``), on flat
ground in the standing posture of the no-prior base weights (the start of
every base-learning run and the posture the obstacle runs walk from), after
``--settle`` s at an 8 ms plant step:

* the body origin's height; the lowest point and the front-most point of the
  body's collision boxes; the knees (FT joints), the highest point of the legs;
* the feet's positions in the body frame (x forward, y left);

and puts beside them the reference:

* the decoded reference scene (``morf_coppeliasim_model.json``): its one
  respondable body shape (``morfHexapod``: a pure cuboid at its shape frame,
  which is the body frame origin) and the feet at all joints 0 against our
  plant's feet at all joints 0 (the same kinematics or not);
* the thesis (Paper IV supplement S2): high locomotion clears 0.08 m, "an
  increase of 128.6 % in height when compared to the base control", and the
  cleared height "corresponds to the minimum distance from the bottom of the
  robot to the walking ground": the base gait's ground clearance is
  0.08 / 2.286 = 0.035 m; 0.095 m is "70.4 % of MORF's body height" and
  0.146 m is "8.9 % taller than MORF's body height": MORF stands 0.135 m
  (0.134 m) tall.

Writes ``OUT/body_geometry.json`` and ``OUT/body_geometry.md`` (the table
the E10 report includes)::

    python studies/e10_body_geometry.py --into studies/e10_modules.md --out results/e10_geometry
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.geometry import Box
from pydrake.math import RotationMatrix
from pydrake.systems.framework import DiagramBuilder

from morf_drake.build import build_scenario
from morf_drake.learning.rollout import simulate_rollout
from morf_drake.learning.task import load_task, rollout_scenario
from morf_drake.paths import reference_file
from morf_drake.policy.files import policy_from_reference, read_policy, write_policy
from morf_drake.robots.morf import add_morf
from morf_drake.study.report import splice_generated

#: Paper IV supplement S2: the base gait's ground clearance (m), 0.08 m / (1 + 1.286).
THESIS_CLEARANCE = 0.08 / 2.286
#: Paper IV supplement S2: MORF's body height (m), 0.095 m / 0.704 and 0.146 m / 1.089.
THESIS_BODY_HEIGHT = (0.095 / 0.704, 0.146 / 1.089)


def _plant():
    robot = add_morf(DiagramBuilder())
    plant, sg = robot.plant, robot.scene_graph
    return robot, plant, sg, plant.CreateDefaultContext()


def body_boxes(plant, sg, instance) -> list[dict]:
    """The body's collision boxes: name, centre (body frame) and size (m)."""
    inspector = sg.model_inspector()
    body = plant.GetBodyByName("body", instance)
    out = []
    for gid in plant.GetCollisionGeometriesForBody(body):
        shape = inspector.GetShape(gid)
        if isinstance(shape, Box):
            X = inspector.GetPoseInFrame(gid)
            out.append(
                {
                    "name": inspector.GetName(gid).split("::")[-1],
                    "centre": X.translation().tolist(),
                    "size": [shape.width(), shape.depth(), shape.height()],
                }
            )
    return out


def standing(settle: float) -> dict:
    """Body pose and joint positions after ``settle`` s of the no-prior posture, flat ground."""
    task = load_task(
        "base_walking",
        [
            f"rollout.duration={settle!r}",
            "rollout.set=[robot.time_step=0.008]",
            "rollout.lean=false",
        ],
    )
    built = build_scenario(rollout_scenario(task))
    table, status, _ = simulate_rollout(built, np.asarray(task.initial.weights), 0)
    if status != "ok":
        raise SystemExit(f"the standing roll-out did not finish: {status}")
    last = {k: float(np.asarray(v)[-1]) for k, v in table.items() if np.ndim(v) == 1}
    return last


def walking_heights(boxes: list[dict], policy: str, duration: float = 6.0) -> dict:
    """The body origin's and the body boxes' lowest point's height while walking ``policy``.

    One base-walking roll-out (8 ms) of the policy file; means over the reward window
    (from 1.3 s) of the body origin's height and of the lowest box corner's height.
    """
    task = load_task(
        "base_walking",
        [f"rollout.duration={duration!r}", "rollout.set=[robot.time_step=0.008]"]
        + ["rollout.lean=false"],
    )
    built = build_scenario(rollout_scenario(task))
    weights = read_policy(policy).base_weights
    table, status, _ = simulate_rollout(built, weights, 0)
    keep = np.asarray(table["time"]) >= task.reward.settings().start
    corners = np.array(
        [
            np.array(b["centre"]) + np.array(b["size"]) / 2 * np.array([i, j, k])
            for b in boxes
            for i in (-1, 1)
            for j in (-1, 1)
            for k in (-1, 1)
        ]
    )
    lows = []
    for n in np.flatnonzero(keep):
        q = Quaternion([float(table[f"body_q{a}"][n]) for a in "wxyz"])
        R = RotationMatrix(q).matrix()
        lows.append(float(table["body_z"][n]) + float(np.min(corners @ R.T[:, 2])))
    return {
        "status": status,
        "body_origin_height_mean": float(np.mean(np.asarray(table["body_z"])[keep])),
        "lowest_point_mean": float(np.mean(lows)),
        "lowest_point_min": float(np.min(lows)),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    p.add_argument(
        "--into",
        metavar="FILE",
        help="also splice the table into FILE (its <!-- generated:NAME --> block)",
    )
    p.add_argument("--name", default="e10_body_geometry", help="the block's NAME")
    p.add_argument("--settle", type=float, default=3.0, help="standing time (s)")
    args = p.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    robot, plant, sg, ctx = _plant()
    inst = robot.model_instance
    body = plant.GetBodyByName("body", inst)
    boxes = body_boxes(plant, sg, inst)

    # Our feet at all joints 0 in the body frame, against the decoded scene's tips.
    plant.SetPositions(ctx, inst, np.r_[1.0, 0, 0, 0, 0, 0, 0, np.zeros(18)])
    X_WB = plant.EvalBodyPoseInWorld(ctx, body)
    feet0 = []
    for i in range(6):
        tib = plant.GetBodyByName(f"tibia_{i}", inst)
        (gid,) = [
            g
            for g in plant.GetCollisionGeometriesForBody(tib)
            if sg.model_inspector().GetName(g).endswith("foot")
        ]
        p_T = sg.model_inspector().GetPoseInFrame(gid).translation()
        p_W = plant.EvalBodyPoseInWorld(ctx, tib).multiply(p_T)
        feet0.append(X_WB.inverse().multiply(p_W))
    model = json.loads(reference_file("morf_coppeliasim_model.json").read_text())
    tips = [np.array(model["legs"][str(i)]["tip_center"]) for i in range(6)]
    kind, size = model["links"]["morfHexapod"]["pure_primitive"]

    # Standing: set the logged body pose and joints, then read the geometry in the world.
    st = standing(args.settle)
    q = [st["body_qw"], st["body_qx"], st["body_qy"], st["body_qz"]]
    q += [st["body_x"], st["body_y"], st["body_z"]]
    joints = [st[f"position_{j}{i}"] for i in range(6) for j in ("BC", "CF", "FT")]
    plant.SetPositions(ctx, inst, np.r_[q, joints])
    X_WB = plant.EvalBodyPoseInWorld(ctx, body)
    lows, fronts = {}, {}
    for b in boxes:
        c, s = np.array(b["centre"]), np.array(b["size"]) / 2
        corners = [c + s * np.array([i, j, k]) for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]
        w = np.array([X_WB.multiply(x) for x in corners])
        lows[b["name"]] = float(w[:, 2].min())
        fronts[b["name"]] = float(w[:, 0].max() - X_WB.translation()[0])
    knees = [
        plant.GetJointByName(f"FT{i}", inst).frame_on_child().CalcPoseInWorld(ctx).translation()
        for i in range(6)
    ]
    feet = [np.array([st[f"foot{i}_{a}"] for a in "xyz"]) for i in range(6)]
    X_BW = X_WB.inverse()
    feet_b = [X_BW.multiply(f) for f in feet]
    with tempfile.TemporaryDirectory() as d:
        ref = reference_file("cpg_rbfn_framework/RL_job_base.json")
        ref_policy = write_policy(Path(d) / "ref.json", policy_from_reference(ref))
        walking = walking_heights(boxes, ref_policy)
    result = {
        "walking_reference_base": walking,
        "settle_s": args.settle,
        "body_origin_height": float(X_WB.translation()[2]),
        "body_boxes": boxes,
        "box_lowest_point_height": lows,
        "box_front_x_from_origin": fronts,
        "knee_height_max": float(max(k[2] for k in knees)),
        "front_feet_x_in_body": [float(feet_b[i][0]) for i in (0, 3)],
        "feet_in_body": [f.tolist() for f in feet_b],
        "feet_at_zero_vs_reference_max_m": float(
            max(np.linalg.norm(a - b) for a, b in zip(feet0, tips, strict=True))
        ),
        "reference_body_primitive": {"type": kind, "size": size, "centre": [0.0, 0.0, 0.0]},
        "thesis_clearance": THESIS_CLEARANCE,
        "thesis_body_height": list(THESIS_BODY_HEIGHT),
    }
    (out / "body_geometry.json").write_text(json.dumps(result, indent=1))
    lines = [
        f"Standing posture of the no-prior weights after {args.settle:g} s on flat ground "
        "(8 ms), `python studies/e10_body_geometry.py`:",
        "",
        "| quantity | ours | reference |",
        "|---|---|---|",
        f"| body origin height (m) | {result['body_origin_height']:.4f} | — |",
    ]
    for b in boxes:
        lines.append(
            f"| collision box `{b['name']}`: size (m), centre x (m) | "
            f"{' × '.join(f'{v:.4g}' for v in b['size'])}, {b['centre'][0]:.4g} | "
            + (
                f"scene: {' × '.join(f'{v:.4g}' for v in size)} at the body origin (x 0)"
                if b["name"] != "main_box"
                else "SPEC 3.1 (not in the decoded scene's respondable shapes)"
            )
            + " |"
        )
        lines.append(
            f"| `{b['name']}`: lowest point above ground (m) / front from the body origin (m) | "
            f"{lows[b['name']]:.4f} / {fronts[b['name']]:.4f} | — |"
        )
    lines += [
        f"| lowest point of the body above ground (m) | {min(lows.values()):.4f} | "
        f"thesis: {THESIS_CLEARANCE:.4f} (0.08 m / 2.286) |",
        f"| walking the reference base gait (`RL_job_base.json`, from 1.3 s): body origin "
        f"height, mean (m) | {walking['body_origin_height_mean']:.4f} | — |",
        f"| walking the reference base gait: lowest point of the body above ground, mean / "
        f"min (m) | {walking['lowest_point_mean']:.4f} / {walking['lowest_point_min']:.4f} | "
        f"thesis: {THESIS_CLEARANCE:.4f} |",
        f"| highest knee (FT joint) above ground (m) | {result['knee_height_max']:.4f} | "
        f"thesis body height: {THESIS_BODY_HEIGHT[0]:.3f} / {THESIS_BODY_HEIGHT[1]:.3f} |",
        f"| front feet x in the body frame (m) | "
        f"{result['front_feet_x_in_body'][0]:.4f}, {result['front_feet_x_in_body'][1]:.4f} | — |",
        f"| feet at all joints 0: largest distance from the scene's tips (m) | "
        f"{result['feet_at_zero_vs_reference_max_m']:.2e} | 0 |",
    ]
    (out / "body_geometry.md").write_text("\n".join(lines) + "\n")
    if args.into:
        splice_generated(args.into, args.name, (out / "body_geometry.md").read_text())
    print("\n".join(lines))


if __name__ == "__main__":
    main()
