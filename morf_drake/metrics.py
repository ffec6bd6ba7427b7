"""Run metrics from logged time series (mechanisms §2.11).

The input is a table: a mapping from column name to a 1-D array, all of one
length, with a ``time`` column in seconds. Column names used here:

* ``phi`` (rad/step), ``frequency_hz``
* ``tracking_error`` (rad, raw |expected − actual| averaged over the fed-back
  joints) and ``tracking_error_filtered``
* ``target_<joint>``, ``position_<joint>``, ``velocity_<joint>``, ``torque_<joint>``
* ``body_x``, ``body_y``, ``body_z`` (m), ``body_roll``, ``body_pitch``,
  ``body_yaw`` (rad)
* ``supply_voltage`` (V)
* ``foot_slip_<leg>`` (1 when a foot in contact slides faster than 0.025 m/s)

The electrical power of the servos is not a column: the robot side computes
it from the torques, speeds and supply with its servos' datasheet constants
(:meth:`morf_drake.robots.servo.ServoSpec.electrical_power`, the formula
:func:`servo_electrical_power` here) and hands it to :func:`summarize`.

Missing columns simply leave the corresponding metrics out of the summary.
Every value in the summary carries its unit: ``{"value": ..., "unit": ...}``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from morf_drake.measures import settling_time

#: Gravity used for the cost of transport, as in the papers (mechanisms §2.11).
G_PAPERS = 9.82


def _joint_columns(table: Mapping[str, np.ndarray], prefix: str) -> list[str]:
    return [k for k in table if k.startswith(prefix)]


#: The unit string of a dimensionless metric (summary.json, units.json).
DIMENSIONLESS = "1"


def display_unit(unit: str) -> str:
    """A metric's unit as the console prints it: "(dimensionless)" for the unit "1"."""
    return "(dimensionless)" if unit == DIMENSIONLESS else unit


def _entry(value: float, unit: str) -> dict:
    v = float(value)
    return {"value": v if math.isfinite(v) else None, "unit": unit}


def mechanical_power(table: Mapping[str, np.ndarray]) -> np.ndarray | None:
    """P(t) = Σ_joints |τ ω| (W), or None without torques and velocities."""
    torques = _joint_columns(table, "torque_")
    if not torques:
        return None
    total = np.zeros_like(np.asarray(table["time"], dtype=float))
    used = 0
    for col in torques:
        vel = "velocity_" + col[len("torque_") :]
        if vel in table:
            total += np.abs(np.asarray(table[col]) * np.asarray(table[vel]))
            used += 1
    return total if used else None


def servo_electrical_power(
    torque,
    velocity,
    voltage,
    *,
    stall_torque,
    no_load_speed,
    stall_current,
    standby_current: float = 0.0,
    regeneration: bool = False,
) -> np.ndarray:
    """Supply power (W) of a DC-motor servo on its datasheet torque–speed line.

    With the output torque ``τ`` (N·m, what reaches the joint), the joint speed
    ``ω`` (rad/s) and the supply ``V``, and the datasheet's stall torque
    ``τ_stall``, no-load speed ``ω_noload`` (rad/s) and stall current
    ``I_stall`` at that supply: the motor current is ``I = τ · I_stall /
    τ_stall`` (the stall torque constant), the terminal resistance ``R = V /
    I_stall`` and the back-EMF constant ``k = V / ω_noload``, so the supply
    delivers ``R · I² + k · ω · I`` (copper loss plus converted power; equal to
    ``d · V · I`` at the PWM duty ``d = τ/τ_stall + ω/ω_noload``) plus the
    standby draw ``V · standby_current``.

    ``regeneration``: False (default) counts a servo that is being back-driven
    (negative drive power) as drawing nothing, as the mechanical cost of
    transport counts negative work as a cost: the energy is burnt in the servo,
    not returned to the supply; True lets it offset the others (a bus that
    takes regenerated energy back). Arrays broadcast elementwise.
    """
    tau = np.asarray(torque, dtype=float)
    w = np.asarray(velocity, dtype=float)
    v = np.asarray(voltage, dtype=float)
    i = tau * np.asarray(stall_current, dtype=float) / np.asarray(stall_torque, dtype=float)
    duty = tau / np.asarray(stall_torque, dtype=float) + w / np.asarray(no_load_speed, dtype=float)
    drive = duty * v * i
    if not regeneration:
        drive = np.maximum(drive, 0.0)
    return drive + v * float(standby_current)


def electrical_cost_of_transport(power: np.ndarray, total_mass: float, speed: float) -> float:
    """Paper II's CoT ``P̄ / (m g v̄)`` from the servos' electrical power ``power`` (W).

    ``P̄`` is the mean of ``power`` (the samples to average over, already
    selected), ``m`` the robot's mass (kg), ``g`` :data:`G_PAPERS` and ``v̄``
    the mean speed (m/s); NaN for a robot that does not move (|v̄| ≤ 1e-6).
    """
    if not total_mass or not math.isfinite(speed) or speed <= 1e-6:
        return float("nan")
    return float(np.mean(power)) / (total_mass * G_PAPERS * speed)


def time_to_adapt(
    t: np.ndarray, phi: np.ndarray, start: float, end: float, band_fraction: float = 0.05
) -> float:
    """Seconds after ``start`` until φ stays within ±band of its value at ``end``.

    The band is ``band_fraction`` of that final value (at least 1e-4 rad/step).
    NaN when φ never settles inside the window.
    """
    mask = (t >= start) & (t <= end)
    if mask.sum() < 3:
        return float("nan")
    tw, pw = t[mask], phi[mask]
    final = float(np.mean(pw[-max(3, len(pw) // 50) :]))
    band = max(abs(final) * band_fraction, 1e-4)
    ts = settling_time(tw, pw, final, band)
    return ts - start if math.isfinite(ts) else float("nan")


def summarize(
    table: Mapping[str, np.ndarray],
    *,
    total_mass: float | None = None,
    perturbation_times: Sequence[float] = (),
    skip_time: float = 0.0,
    electrical_power: np.ndarray | None = None,
) -> dict:
    """Summary metrics of one run, each with its unit.

    ``electrical_power``: the servos' supply power at each sample (W), from the
    robot side (see the module docstring); with it the summary has
    ``mean_electrical_power`` and ``electrical_cost_of_transport`` beside the
    mechanical ones.

    ``skip_time``: seconds at the start left out of averages (e.g. the hold
    phase). ``perturbation_times``: times at which something changed (a
    supply step, a block start or end); for each, the time φ took to settle
    until the next one is reported.
    """
    t = np.asarray(table["time"], dtype=float)
    keep = t >= skip_time
    out: dict = {"duration": _entry(t[-1] - t[0] if t.size else 0.0, "s")}

    if "tracking_error" in table:
        out["mean_tracking_error"] = _entry(
            np.mean(np.asarray(table["tracking_error"])[keep]), "rad"
        )
    if "tracking_error_filtered" in table:
        f = np.asarray(table["tracking_error_filtered"])[keep]
        out["mean_tracking_error_filtered"] = _entry(np.mean(f), "rad")
        out["final_tracking_error_filtered"] = _entry(f[-1], "rad")
    targets = _joint_columns(table, "target_")
    errs = []
    for col in targets:
        pos = "position_" + col[len("target_") :]
        if pos in table:
            errs.append(np.abs(np.asarray(table[col]) - np.asarray(table[pos]))[keep])
    if errs:
        out["mean_joint_tracking_error"] = _entry(np.mean(errs), "rad")

    if "phi" in table:
        phi = np.asarray(table["phi"], dtype=float)
        out["final_phi"] = _entry(phi[-1], "rad/step")
        if "frequency_hz" in table:
            out["final_frequency"] = _entry(np.asarray(table["frequency_hz"])[-1], "Hz")
        events = sorted(x for x in perturbation_times if t[0] < x < t[-1])
        bounds = [*events, float(t[-1])]
        adapt = []
        for start, end in zip(bounds[:-1], bounds[1:], strict=True):
            adapt.append(
                {"time": start, "time_to_adapt": _entry(time_to_adapt(t, phi, start, end), "s")}
            )
        if adapt:
            out["adaptation"] = adapt

    if {"body_x", "body_y"} <= table.keys():
        x = np.asarray(table["body_x"])[keep]
        y = np.asarray(table["body_y"])[keep]
        yaw0 = float(np.asarray(table["body_yaw"])[keep][0]) if "body_yaw" in table else 0.0
        dx, dy = x[-1] - x[0], y[-1] - y[0]
        # Distance along the initial heading.
        dist = dx * math.cos(yaw0) + dy * math.sin(yaw0)
        span = t[keep][-1] - t[keep][0]
        speed = dist / span if span > 0 else float("nan")
        out["distance"] = _entry(dist, "m")
        out["mean_speed"] = _entry(speed, "m/s")
        if "body_yaw" in table:
            yaw = np.unwrap(np.asarray(table["body_yaw"])[keep])
            out["heading_error"] = _entry(yaw[-1] - yaw[0], "rad")
        for name in ("roll", "pitch"):
            col = f"body_{name}"
            if col in table:
                out[f"mean_abs_{name}"] = _entry(
                    np.mean(np.abs(np.asarray(table[col])[keep])), "rad"
                )
        if "body_z" in table:
            out["mean_body_height"] = _entry(np.mean(np.asarray(table["body_z"])[keep]), "m")
    power = mechanical_power(table)
    if power is not None:
        p_mean = float(np.mean(power[keep]))
        out["mean_mechanical_power"] = _entry(p_mean, "W")
        speed = out.get("mean_speed", {}).get("value")
        if total_mass and speed is not None and speed > 1e-6:
            out["cost_of_transport"] = _entry(p_mean / (total_mass * G_PAPERS * speed), "1")
    if electrical_power is not None:
        p_el = np.asarray(electrical_power, dtype=float)[keep]
        out["mean_electrical_power"] = _entry(float(np.mean(p_el)), "W")
        speed = out.get("mean_speed", {}).get("value")
        if total_mass and speed is not None and speed > 1e-6:
            out["electrical_cost_of_transport"] = _entry(
                electrical_cost_of_transport(p_el, total_mass, speed), "1"
            )
    slips = _joint_columns(table, "foot_slip_")
    if slips:
        worst = max(float(np.mean(np.asarray(table[c])[keep])) for c in slips)
        out["slippage"] = _entry(worst, "1")
    if "course_remaining" in table:
        out.update(course_summary(table, total_mass=total_mass, skip_time=skip_time))
    return out


#: "Stuck" on a step (E14): while MORF climbs it, a span of at least
#: STUCK_TIME seconds over which its path position advances less than
#: STUCK_PROGRESS metres (a body length per 20 s: no forward progress).
STUCK_TIME = 2.0
STUCK_PROGRESS = 0.02
#: Steps of Paper V's course (``course_step`` 0, 1, 2).
COURSE_STEPS = 3
#: Horizontal foot speed above which a foot in plant contact slips (m/s, SPEC 2.10).
COURSE_SLIP_SPEED = 0.025


def stuck_mask(t, position, climbing, *, span: float = STUCK_TIME, progress=STUCK_PROGRESS):
    """Samples in a stuck span: within ``span`` s of a climbing sample after which the
    path ``position`` gains less than ``progress`` m over ``span`` s (see :data:`STUCK_TIME`)."""
    t = np.asarray(t, dtype=float)
    s = np.asarray(position, dtype=float)
    climbing = np.asarray(climbing, dtype=bool)
    stuck = np.zeros(t.size, dtype=bool)
    ends = np.searchsorted(t, t + span - 1e-9)
    for i in np.flatnonzero(climbing):
        j = ends[i]
        if j >= t.size:
            break  # the run ends before the span does: not judged
        if s[j] - s[i] < progress:
            stuck[i : j + 1] = True
    return stuck & climbing


def course_summary(
    table: Mapping[str, np.ndarray], *, total_mass: float | None = None, skip_time: float = 0.0
) -> dict:
    """Course metrics (E14) from a course run's columns (``morf_drake.robots.course``).

    ``time_to_finish`` (s, NaN if not finished): the first time the path left
    to the finish is ≤ 0; ``course_progress`` (m): path gained from
    ``skip_time`` to the finish (or the end); ``course_speed`` (m/s) over that
    span; ``course_cost_of_transport``: P / (m·g·v) with P the mean Σ|τ·ω|
    over it, m the robot's mass, g = 9.82 (Paper V); ``mean_abs_heading_error``
    (rad, from ``heading_error`` when logged); ``course_slippage``: worst leg's
    fraction of plant-contact samples with horizontal foot speed > 0.025 m/s;
    per step k: ``reached_step<k>`` (0/1), ``stuck_step<k>`` (0/1) and
    ``stuck_time_step<k>`` (s) by :func:`stuck_mask`; ``stuck_steps``
    (count), ``stuck_fraction`` (of the steps).
    """
    t = np.asarray(table["time"], dtype=float)
    s = np.asarray(table["path_position"], dtype=float)
    remaining = np.asarray(table["course_remaining"], dtype=float)
    done = np.flatnonzero(remaining <= 0.0)
    finish = float(t[done[0]]) if done.size else math.nan
    end = done[0] if done.size else t.size - 1
    span = (t >= skip_time) & (np.arange(t.size) <= end)
    out: dict = {"time_to_finish": _entry(finish, "s")}
    progress = float(s[end] - s[span][0]) if span.any() else math.nan
    duration = float(t[end] - t[span][0]) if span.any() else math.nan
    speed = progress / duration if duration > 0 else math.nan
    out["course_progress"] = _entry(progress, "m")
    out["course_speed"] = _entry(speed, "m/s")
    power = mechanical_power(table)
    if power is not None and total_mass and speed > 1e-6:
        p = float(np.mean(power[span]))
        out["course_cost_of_transport"] = _entry(p / (total_mass * G_PAPERS * speed), "1")
    if "heading_error" in table:
        e = np.abs(np.asarray(table["heading_error"], dtype=float))[span]
        out["mean_abs_heading_error"] = _entry(float(np.mean(e)), "rad")
    legs = [k for k in range(6) if f"foot_in_contact_{k}" in table and f"foot{k}_x" in table]
    if legs:
        worst = 0.0
        for k in legs:
            c = (np.asarray(table[f"foot_in_contact_{k}"]) > 0.5) & span
            if not c.any():
                continue
            v = np.hypot(np.gradient(table[f"foot{k}_x"], t), np.gradient(table[f"foot{k}_y"], t))
            worst = max(worst, float(np.mean(v[c] > COURSE_SLIP_SPEED)))
        out["course_slippage"] = _entry(worst, "1")
    step = np.asarray(table["course_step"], dtype=float)
    stuck_steps = 0
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    for k in range(COURSE_STEPS):
        climbing = step == k
        out[f"reached_step{k}"] = _entry(float(climbing.any()), "1")
        mask = stuck_mask(t, s, climbing)
        out[f"stuck_step{k}"] = _entry(float(mask.any()), "1")
        out[f"stuck_time_step{k}"] = _entry(float(mask.sum() * dt), "s")
        stuck_steps += int(mask.any())
    out["stuck_steps"] = _entry(float(stuck_steps), "1")
    out["stuck_fraction"] = _entry(stuck_steps / COURSE_STEPS, "1")
    return out
