"""Simulate a built scenario, derive the table's columns and write the run's outputs.

``run_scenario`` is what ``morf-drake run`` does: build (``morf_drake.build``),
simulate, summarise (``morf_drake.metrics``) and write ``summary.json``,
``timeseries.csv``, ``scenario.yaml``, ``overview.png`` and, when asked, a
Meshcat HTML replay.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from morf_drake.build import BuiltScenario, build_scenario, forward_model_delay_steps
from morf_drake.robots import registry as robots_registry
from morf_drake.scenario import Scenario, dump_scenario
from morf_drake.timing import CONTROL_RATE_HZ

#: Horizontal foot speed above which a foot in contact counts as slipping (m/s, SPEC 2.10).
SLIP_SPEED = 0.025


def _set_initial_conditions(built: BuiltScenario, context) -> None:
    sc = built.scenario
    robots_registry.set_initial_state(sc.robot, built.robot, context)
    warm = sc.controller.warmup_steps
    if warm:
        # Run the SO(2) map ahead (the reference warmed the CPG up before a
        # roll-out); build_scenario allows warm-up with the SO(2) CPG only.
        from morf_drake.systems.so2 import so2_step

        cpg = built.systems["cpg"]
        cctx = cpg.GetMyMutableContextFromRoot(context)
        o = np.array(cpg.cpg_output_port.Eval(cctx))
        for _ in range(warm):
            o = so2_step(o, sc.controller.phi0, sc.controller.alpha)
        cpg.set_state(cctx, o)


def simulate(built: BuiltScenario, progress: bool = False, context=None) -> dict[str, np.ndarray]:
    """Run the built scenario for its duration; return the logged table."""
    sc = built.scenario
    # context: a Context of built.diagram to run in (a study sets parameters
    # in it to reuse the Diagram for another point); by default a new one.
    sim = Simulator(built.diagram) if context is None else Simulator(built.diagram, context)
    context = sim.get_mutable_context()
    _set_initial_conditions(built, context)
    sim.Initialize()
    viz = built.systems.get("visualizer")
    if viz is not None:
        viz.StartRecording()
    show = progress and sc.duration >= 3.0
    chunks = max(1, min(100, int(sc.duration)))
    t0 = time.monotonic()
    for i in range(1, chunks + 1):
        sim.AdvanceTo(sc.duration * i / chunks)
        if show:
            _progress_bar(i / chunks, time.monotonic() - t0, sc.duration * i / chunks)
    if show:
        sys.stderr.write("\n")
    if viz is not None:
        viz.StopRecording()
        viz.PublishRecording()
    table: dict[str, np.ndarray] = {}
    for names, sink in built.logs:
        log = sink.FindLog(context)
        if "time" not in table:
            table["time"] = np.array(log.sample_times())
        data = np.array(log.data())
        for i, name in enumerate(names):
            table[name] = data[i, : len(table["time"])]
    _derive_columns(table, built)
    return table


def _progress_bar(frac: float, wall: float, t_sim: float) -> None:
    width = 30
    done = int(round(frac * width))
    sys.stderr.write(
        f"\r[{'#' * done}{'.' * (width - done)}] {frac * 100:5.1f}%  "
        f"t = {t_sim:7.2f} s  wall {wall:6.1f} s"
    )
    sys.stderr.flush()


def _derive_columns(table: dict, built: BuiltScenario) -> None:
    """Frequency in Hz, raw tracking error, body Euler angles."""
    if "phi" in table:
        table["frequency_hz"] = table["phi"] * CONTROL_RATE_HZ / (2 * math.pi)
    adapt = built.scenario.controller.adaptation
    d = forward_model_delay_steps(built.scenario) if adapt.error == "forward_model" else 0
    errs = []
    for j in adapt.feedback_joints:
        tgt, pos = table.get(f"target_{j}"), table.get(f"position_{j}")
        if tgt is None or pos is None:
            continue
        expected = (
            np.concatenate([np.full(d, tgt[0]), tgt[: len(tgt) - d]]) * adapt.forward_model_gain
        )
        errs.append(np.abs(expected - pos))
    if errs:
        table["tracking_error"] = np.mean(errs, axis=0)
    radius = robots_registry.foot_radius(built.robot)
    leg = 0
    while f"foot{leg}_z" in table and radius is not None:
        # A foot is in contact when its sphere centre is within 1 mm of touching
        # the ground; it slips when it then moves faster than 0.025 m/s
        # horizontally (SPEC 2.10).
        contact = table[f"foot{leg}_z"] < radius + 1e-3
        t = table["time"]
        vx = np.gradient(table[f"foot{leg}_x"], t)
        vy = np.gradient(table[f"foot{leg}_y"], t)
        table[f"foot_contact_{leg}"] = contact.astype(float)
        table[f"foot_slip_{leg}"] = (contact & (np.hypot(vx, vy) > SLIP_SPEED)).astype(float)
        leg += 1
    if "body_qw" in table:
        from pydrake.common.eigen_geometry import Quaternion
        from pydrake.math import RollPitchYaw

        rpy = np.array(
            [
                RollPitchYaw(Quaternion(q / np.linalg.norm(q))).vector()
                for q in np.column_stack(
                    [table["body_qw"], table["body_qx"], table["body_qy"], table["body_qz"]]
                )
            ]
        )
        table["body_roll"], table["body_pitch"], table["body_yaw"] = rpy.T


@dataclass
class RunResult:
    out_dir: Path
    summary: dict
    table: dict
    html: Path | None = None
    meshcat: object = None

    def report(self) -> str:
        lines = [f"wrote {self.out_dir}/summary.json, timeseries.csv, scenario.yaml, overview.png"]
        if self.html:
            lines.append(f"wrote {self.html}")
        for key in (
            "mean_tracking_error",
            "final_phi",
            "final_frequency",
            "distance",
            "mean_speed",
            "cost_of_transport",
        ):
            if key in self.summary and self.summary[key]["value"] is not None:
                e = self.summary[key]
                lines.append(f"  {key}: {e['value']:.4g} {e['unit']}")
        return "\n".join(lines)


def write_timeseries_csv(table: dict, path: Path) -> None:
    cols = list(table)
    data = np.column_stack([table[c] for c in cols])
    np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.17g")


def run_scenario(
    scenario: Scenario,
    out_dir: Path,
    html: Path | None = None,
    meshcat: bool = False,
    progress: bool = True,
) -> RunResult:
    """Build, simulate and write the outputs of one scenario (see ``morf-drake run``)."""
    from morf_drake.metrics import summarize
    from morf_drake.viz.figures import overview_figure

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    mc = None
    if html is not None or meshcat:
        from pydrake.geometry import MeshcatParams

        from morf_drake.viz.meshcat import start_meshcat

        mc = start_meshcat(MeshcatParams(host="localhost", port=0))
        if meshcat:
            print(f"Meshcat: {mc.web_url()}", flush=True)
    built = build_scenario(scenario, meshcat=mc)
    table = simulate(built, progress=progress)
    summary = summarize(
        table,
        total_mass=built.robot.total_mass,
        perturbation_times=built.perturbation_times,
        skip_time=scenario.controller.hold_time,
    )
    summary = {
        "scenario": scenario.description,
        "robot": scenario.robot.name,
        "seed": scenario.seed,
        **summary,
    }
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2))
    write_timeseries_csv(table, out_dir / "timeseries.csv")
    dump_scenario(scenario, out_dir / "scenario.yaml")
    overview_figure(table, out_dir / "overview.png", title=scenario.description)
    html_path = None
    if html is not None and mc is not None:
        html_path = Path(html)
        html_path.parent.mkdir(parents=True, exist_ok=True)
        html_path.write_text(mc.StaticHtml())
    return RunResult(out_dir, summary, table, html_path, mc if meshcat else None)
