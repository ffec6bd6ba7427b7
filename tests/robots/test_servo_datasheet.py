"""Servo datasheet points pinned to SPEC 3 (every number written out as the SPEC gives it)."""

import math

import pytest

from morf_drake.robots.servo import MX_106, SERVO_SPECS, XM430_W350

RPM = 2 * math.pi / 60  # rad/s per rpm

# SPEC 3.1: XM430-W350 datasheet, stall torque 3.8 / 4.1 / 4.8 N·m and no-load
# speed 43 / 46 / 57 rpm at 11.1 / 12 / 14.8 V; physical MORF at 15.5 V:
# 5.0 N·m, 59.6 rpm; at 12.8 V: 4.3 N·m, 49.3 rpm. 353.5:1, 82 g.
XM430_POINTS = [(11.1, 3.8, 43.0), (12.0, 4.1, 46.0), (14.8, 4.8, 57.0), (15.5, 5.0, 59.6)]
# SPEC 3.2: MX-106, stall 8.0 / 8.4 / 10.0 N·m, no-load 41 / 45 / 55 rpm at
# 11.1 / 12 / 14.8 V; 225:1, 153 g; kt 2.19 N·m/A, armature 0.0266 kg·m².
MX106_POINTS = [(11.1, 8.0, 41.0), (12.0, 8.4, 45.0), (14.8, 10.0, 55.0)]


@pytest.mark.parametrize(
    "spec, points",
    [(XM430_W350, XM430_POINTS), (MX_106, MX106_POINTS)],
    ids=["XM430-W350", "MX-106"],
)
def test_datasheet_points(spec, points):
    for volts, stall, no_load_rpm in points:
        assert spec.stall_torque(volts) == pytest.approx(stall, rel=1e-12), volts
        assert spec.no_load_speed(volts) == pytest.approx(no_load_rpm * RPM, rel=1e-12), volts
    # Between two points the curves are linear (SPEC 3.1: both intercepts ∝ V).
    (v0, t0, w0), (v1, t1, w1) = points[0], points[1]
    mid = 0.5 * (v0 + v1)
    assert spec.stall_torque(mid) == pytest.approx(0.5 * (t0 + t1), rel=1e-12)
    assert spec.no_load_speed(mid) == pytest.approx(0.5 * (w0 + w1) * RPM, rel=1e-12)


@pytest.mark.parametrize(
    "name, gear_ratio, mass", [("XM430-W350", 353.5, 0.082), ("MX-106", 225.0, 0.153)]
)
def test_gear_ratio_and_mass(name, gear_ratio, mass):
    spec = SERVO_SPECS[name]
    assert (spec.name, spec.gear_ratio, spec.mass) == (name, gear_ratio, mass)


def test_xm430_spec_3_1():
    s = XM430_W350
    # The reference simulation's servo: at most 4.8 N·m (the 14.8 V point,
    # the nominal supply of a 4-cell LiPo).
    assert s.nominal_voltage == 14.8
    assert s.stall_torque(s.nominal_voltage) == pytest.approx(4.8, rel=1e-12)
    # Physical-robot power experiment: 12.8 V ≈ 4.3 N·m, 49.3 rpm.
    assert s.stall_torque(12.8) == pytest.approx(4.3, abs=0.02)
    assert s.no_load_speed(12.8) == pytest.approx(49.3 * RPM, rel=0.01)
    # Position-mode default P = 800: ≈ 18.7 N·m/rad at 12 V, 23 at 15.5 V;
    # back-EMF damping ≈ 0.84 N·m·s/rad.
    assert s.kp(12.0) == pytest.approx(18.7, rel=0.02)
    assert s.kp(15.5) == pytest.approx(23.0, rel=0.02)
    assert s.back_emf_damping == pytest.approx(0.84, rel=0.03)
    # b = τ_stall/ω_noload at each datasheet point (mean of the four).
    b = sum(t / (w * RPM) for _, t, w in XM430_POINTS) / len(XM430_POINTS)
    assert s.back_emf_damping == pytest.approx(b, rel=1e-12)


def test_mx106_spec_3_2():
    s = MX_106
    assert s.torque_constant == 2.19
    assert s.reflected_inertia == pytest.approx(0.0266, rel=1e-12)
    # Paper I's power drop lowers the current by 1.5 A: at 12 V the stall
    # current is 8.4 / 2.19 = 3.84 A, so the drop limits the torque to
    # 2.19 · (3.84 − 1.5) N·m.
    assert s.stall_current(12.0) == pytest.approx(8.4 / 2.19, rel=1e-12)
    i_lim = 8.4 / 2.19 - 1.5
    assert s.max_torque(12.0, i_lim) == pytest.approx(2.19 * i_lim, rel=1e-12)
