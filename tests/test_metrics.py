import math

import numpy as np
import pytest

from morf_drake.metrics import G_PAPERS, mechanical_power, summarize, time_to_adapt

#: Gravity of the cost of transport, as in the papers (SPEC 2.11: g = 9.82 m/s²).
#: Written out here so that the test does not inherit a wrong constant.
G_SPEC = 9.82


def _walk_table(speed=0.1, torque=2.0, omega=1.5):
    t = np.linspace(0, 10, 601)
    return {
        "time": t,
        "body_x": speed * t,
        "body_y": np.zeros_like(t),
        "body_z": np.full_like(t, 0.08),
        "body_yaw": np.zeros_like(t),
        "body_roll": 0.01 * np.sin(t),
        "body_pitch": np.zeros_like(t),
        "torque_BC0": np.full_like(t, torque),
        "velocity_BC0": np.full_like(t, omega),
        "target_BC0": np.sin(t),
        "position_BC0": np.sin(t) - 0.1,
    }


def test_speed_distance_and_cost_of_transport():
    s = summarize(_walk_table(), total_mass=4.2)
    assert s["distance"]["value"] == pytest.approx(1.0)
    assert s["mean_speed"]["value"] == pytest.approx(0.1)
    assert s["mean_mechanical_power"]["value"] == pytest.approx(3.0)
    assert s["cost_of_transport"]["value"] == pytest.approx(3.0 / (4.2 * G_PAPERS * 0.1))
    assert s["mean_joint_tracking_error"]["value"] == pytest.approx(0.1)
    assert s["mean_speed"]["unit"] == "m/s"


def test_gravity_is_the_papers():
    assert G_PAPERS == G_SPEC


def _signed_power_table():
    """Two joints with torques and velocities of both signs, forward speed 0.1 m/s.

    Joint A: τ = +2 N·m, ω = −1.5 rad/s in the first half (τω = −3 W, braking),
    τ = −2 N·m in the second half (τω = +3 W). Joint B: τ = −1 N·m, ω = +0.5 rad/s
    throughout (τω = −0.5 W). Σ|τω| = 3 + 0.5 = 3.5 W at every sample, whereas a
    signed sum would give −3.5 W and then +2.5 W.
    """
    t = np.linspace(0.0, 10.0, 1001)
    first = t < 5.0
    return {
        "time": t,
        "body_x": 0.1 * t,
        "body_y": np.zeros_like(t),
        "torque_A": np.where(first, 2.0, -2.0),
        "velocity_A": np.full_like(t, -1.5),
        "torque_B": np.full_like(t, -1.0),
        "velocity_B": np.full_like(t, 0.5),
        # A torque without a velocity column is left out of the power.
        "torque_C": np.full_like(t, 7.0),
    }


def test_mechanical_power_counts_negative_work_positive():
    tab = _signed_power_table()
    np.testing.assert_allclose(mechanical_power(tab), 3.5, rtol=0, atol=1e-12)
    assert mechanical_power({"time": tab["time"], "torque_A": tab["torque_A"]}) is None


def test_cost_of_transport_by_hand_with_signed_torques():
    s = summarize(_signed_power_table(), total_mass=4.2)
    assert s["mean_mechanical_power"]["value"] == pytest.approx(3.5, rel=1e-12)
    assert s["mean_speed"]["value"] == pytest.approx(0.1, rel=1e-12)
    # CoT = P̄ / (m g v̄) = 3.5 W / (4.2 kg · 9.82 m/s² · 0.1 m/s) = 0.84861...
    assert s["cost_of_transport"]["value"] == pytest.approx(3.5 / (4.2 * G_SPEC * 0.1), rel=1e-12)
    assert s["cost_of_transport"]["value"] == pytest.approx(0.848608, abs=1e-6)
    assert s["cost_of_transport"]["unit"] == "1"


def test_power_and_cot_skip_the_hold_phase():
    tab = _signed_power_table()
    # Only the second half (τ_A = −2, P = 3.5 W still; speed 0.1 m/s) is averaged;
    # make the first half's power different so that skipping it shows.
    tab["velocity_B"] = np.where(tab["time"] < 5.0, -4.0, 0.5)  # |τω|_B = 4 W, then 0.5 W
    full = summarize(tab, total_mass=2.0)
    late = summarize(tab, total_mass=2.0, skip_time=5.0)
    n_first = int(np.sum(tab["time"] < 5.0))
    assert full["mean_mechanical_power"]["value"] == pytest.approx(
        (n_first * 7.0 + (tab["time"].size - n_first) * 3.5) / tab["time"].size, rel=1e-12
    )
    assert late["mean_mechanical_power"]["value"] == pytest.approx(3.5, rel=1e-12)
    assert late["cost_of_transport"]["value"] == pytest.approx(3.5 / (2.0 * G_SPEC * 0.1))


def test_distance_is_along_initial_heading():
    tab = _walk_table()
    tab["body_yaw"] = np.full_like(tab["time"], math.pi / 2)  # facing +y, moving +x
    s = summarize(tab, total_mass=4.2)
    assert abs(s["distance"]["value"]) < 1e-9
    assert "cost_of_transport" not in s  # no forward progress, no CoT


def test_time_to_adapt_measures_settling():
    t = np.linspace(0, 20, 2001)
    phi = np.where(t < 5, 0.3, 0.2 + 0.1 * np.exp(-(t - 5) / 1.0))
    ta = time_to_adapt(t, phi, 5.0, 20.0, band_fraction=0.05)
    # 0.1 e^{-τ} < 0.01 → τ = ln 10 ≈ 2.30 s
    assert ta == pytest.approx(math.log(10), abs=0.05)


def test_time_to_adapt_is_nan_when_phi_never_settles():
    t = np.linspace(0, 20, 2001)
    phi = 0.2 + 0.05 * (-1.0) ** np.arange(t.size)  # chatters ±25 % to the end
    assert math.isnan(time_to_adapt(t, phi, 5.0, 20.0))


def test_adaptation_reported_per_perturbation():
    # φ decays exponentially to a new value after each perturbation:
    # at 10 s from 0.25 towards 0.2 (τ = 1 s), at 20 s from 0.2 back to 0.25 (τ = 0.5 s).
    t = np.linspace(0, 30, 3001)
    phi = np.where(
        t < 10,
        0.25,
        np.where(
            t < 20,
            0.2 + 0.05 * np.exp(-(t - 10) / 1.0),
            0.25 - 0.05 * np.exp(-(t - 20) / 0.5),
        ),
    )
    s = summarize({"time": t, "phi": phi}, perturbation_times=[10.0, 20.0, 45.0])
    times = [a["time"] for a in s["adaptation"]]
    assert times == [10.0, 20.0]  # 45 s is after the end of the run
    # Band ±5 % of the final value: 0.05 e^{-s/τ} < 0.05 · final.
    #   first: 0.05 e^{-s} < 0.01 → s = ln 5;  second: 0.05 e^{-2s} < 0.0125 → s = ln(4)/2
    got = [a["time_to_adapt"] for a in s["adaptation"]]
    assert all(g["unit"] == "s" for g in got)
    assert got[0]["value"] == pytest.approx(math.log(5.0), abs=0.02)
    assert got[1]["value"] == pytest.approx(math.log(4.0) / 2, abs=0.02)
    assert s["final_phi"]["value"] == pytest.approx(0.25, abs=1e-6)


def test_slippage_is_the_worst_legs_fraction():
    t = np.linspace(0, 1, 101)
    slip0 = (t > 0.5).astype(float)  # slips half the time
    slip1 = (t > 0.9).astype(float)
    s = summarize({"time": t, "foot_slip_0": slip0, "foot_slip_1": slip1})
    assert s["slippage"]["value"] == pytest.approx(np.mean(slip0))
