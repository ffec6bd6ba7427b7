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
) -> dict:
    """Summary metrics of one run, each with its unit.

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
    slips = _joint_columns(table, "foot_slip_")
    if slips:
        worst = max(float(np.mean(np.asarray(table[c])[keep])) for c in slips)
        out["slippage"] = _entry(worst, "1")
    return out
