"""E5 through the scenario layer: MORF walking with DIL through a supply drop."""

import numpy as np
import pytest

from morf_drake.build import build_scenario
from morf_drake.metrics import summarize
from morf_drake.paths import scenarios_dir
from morf_drake.scenario import load_scenario
from morf_drake.simulation import simulate

DROP, BUNDLED_RESTORE = 10.0, 30.0  # s, as in diagrams/morf_supply_drop_*.yaml
#: The supply is restored after 5 s at 12.8 V here (20 s in the files): φ has
#: long settled by then (≈ 1.3 s after the drop), and the run is 22 s shorter.
RESTORE = 15.0
END = RESTORE + 8.0  # within 8 s after the supply is restored


def _run(name):
    path = scenarios_dir() / f"{name}.yaml"
    bundled = load_scenario(path)
    assert [s.time for s in bundled.perturbations.supply] == [DROP, BUNDLED_RESTORE]
    sc = load_scenario(path, [f"duration={END}", f"perturbations.supply[1].time={RESTORE}"])
    assert [(s.time, s.voltage) for s in sc.perturbations.supply] == [
        (DROP, 12.8),
        (RESTORE, 15.5),
    ]
    built = build_scenario(sc)
    table = simulate(built)
    summary = summarize(
        table, total_mass=built.robot.total_mass, perturbation_times=built.perturbation_times
    )
    return table, summary


@pytest.fixture(scope="module")
def dil():
    return _run("morf_supply_drop_dil")


@pytest.fixture(scope="module")
def open_loop():
    return _run("morf_supply_drop_none")


def _mean(table, col, a, b):
    t = table["time"]
    return float(np.mean(table[col][(t >= a) & (t < b)]))


def test_phi_falls_during_the_drop_and_returns(dil):
    table, _ = dil
    before = _mean(table, "phi", DROP - 2.0, DROP)
    during = _mean(table, "phi", RESTORE - 2.0, RESTORE)
    after = _mean(table, "phi", END - 0.5, END)
    print(f"\nE5 DIL: phi before {before:.3f}, during drop {during:.3f}, 8 s after {after:.3f}")
    assert during < 0.95 * before
    assert after == pytest.approx(before, rel=0.10)


def test_dil_tracks_better_than_fixed_frequency_and_reports_it(dil, open_loop):
    _, s_dil = dil
    _, s_na = open_loop
    e_dil = s_dil["mean_tracking_error"]["value"]
    e_na = s_na["mean_tracking_error"]["value"]
    print(f"\nE5 mean tracking error: DIL {e_dil:.4f} rad, NA {e_na:.4f} rad")
    assert s_dil["mean_tracking_error"]["unit"] == "rad"
    assert e_dil < e_na
    # The summary times the adaptation after each supply step: φ moves by
    # ≈ 15 % and settles within a few seconds (SPEC 2.4: "within about 5 s";
    # here ≈ 2.3 s after the drop and ≈ 5.3 s after the restore, where φ
    # overshoots to 0.368 and settles back to 0.349 over the next 3 s).
    assert [a["time"] for a in s_dil["adaptation"]] == [DROP, RESTORE]
    for a in s_dil["adaptation"]:
        assert a["time_to_adapt"]["unit"] == "s"
        assert 0.5 < a["time_to_adapt"]["value"] < 6.0, a
