"""The servos' electrical power model against hand computations (datasheet numbers written out)."""

import math

import numpy as np
import pytest

from morf_drake.metrics import electrical_cost_of_transport, summarize
from morf_drake.robots.servo import AX_12, MX_64, MX_106, XM430_W350

RPM = 2 * math.pi / 60

# ROBOTIS e-Manual, XM430-W350 at 12 V: stall 4.1 N·m at 2.3 A, no-load 46 rpm,
# standby 40 mA. The textbook DC motor: P = R·I² + k_e·ω·I + V·I_standby with
# I = τ/k_t, k_t = 4.1/2.3 N·m/A, R = 12/2.3 Ω, k_e = 12 V / (46 rpm).
V, TAU_STALL, I_STALL, W_NL, I_SB = 12.0, 4.1, 2.3, 46.0 * RPM, 0.040


def _by_hand(tau: float, omega: float) -> float:
    i = tau / (TAU_STALL / I_STALL)
    r = V / I_STALL
    k_e = V / W_NL
    return max(r * i * i + k_e * omega * i, 0.0) + V * I_SB


def test_xm430_power_at_a_known_torque_and_speed():
    # 1 N·m at 2 rad/s: I = 0.561 A; 1.642 W copper + 2.795 W back-EMF + 0.48 W standby.
    p = XM430_W350.electrical_power(1.0, 2.0, V)
    assert float(p) == pytest.approx(_by_hand(1.0, 2.0), rel=1e-12)
    assert float(p) == pytest.approx(4.917, abs=2e-3)


def test_stall_draws_the_datasheet_stall_current():
    # At stall (τ = τ_stall, ω = 0) the supply gives V · I_stall, plus the standby draw.
    for spec, v, i_stall in ((XM430_W350, 12.0, 2.3), (MX_106, 12.0, 5.2), (MX_64, 14.8, 5.2)):
        p = spec.electrical_power(spec.stall_torque(v), 0.0, v)
        assert float(p) == pytest.approx(v * i_stall + v * spec.standby_current, rel=1e-9)


def test_no_load_runs_on_standby_only_and_regeneration_is_optional():
    # Free running at the no-load speed: no torque, no current, only the electronics.
    assert float(XM430_W350.electrical_power(0.0, W_NL, V)) == pytest.approx(V * I_SB)
    # Back-driven (torque against the motion): drive power negative by hand ...
    tau, omega = -0.5, 3.0
    i = tau / (TAU_STALL / I_STALL)
    signed = (V / I_STALL) * i * i + (V / W_NL) * omega * i
    assert signed < 0
    # ... counted as zero by default, credited with regeneration.
    assert float(XM430_W350.electrical_power(tau, omega, V)) == pytest.approx(V * I_SB)
    regen = XM430_W350.electrical_power(tau, omega, V, regeneration=True)
    assert float(regen) == pytest.approx(signed + V * I_SB)


def test_power_follows_the_supply_per_sample():
    volts = np.array([14.8, 14.8, 12.0])
    p = XM430_W350.electrical_power(np.full(3, 1.0), np.full(3, 2.0), volts)
    assert p[2] == pytest.approx(_by_hand(1.0, 2.0))
    assert p[0] == p[1] and p[0] != p[2]


def test_a_spec_without_electrical_data_says_so():
    assert not AX_12.has_electrical_data
    with pytest.raises(ValueError, match="stall_currents"):
        AX_12.electrical_power(1.0, 1.0, 12.0)


def test_electrical_cot_by_hand_and_in_the_summary():
    t = np.linspace(0.0, 10.0, 601)
    table = {"time": t, "body_x": 0.1 * t, "body_y": 0 * t}
    power = np.full_like(t, 30.0)
    # CoT = P / (m g v) = 30 / (4.2 · 9.82 · 0.1), written out.
    expected = 30.0 / (4.2 * 9.82 * 0.1)
    assert electrical_cost_of_transport(power, 4.2, 0.1) == pytest.approx(expected)
    assert math.isnan(electrical_cost_of_transport(power, 4.2, 0.0))
    out = summarize(table, total_mass=4.2, electrical_power=power)
    assert out["electrical_cost_of_transport"]["value"] == pytest.approx(expected)
    assert out["mean_electrical_power"] == {"value": pytest.approx(30.0), "unit": "W"}
    assert "electrical_cost_of_transport" not in summarize(table, total_mass=4.2)
