"""How walking MORF's cost of transport depends on the plant step (E5's CoT against Paper II's).

    python benchmarks/cot_plant_step.py [--workers 2] [--duration 15]

Runs walking MORF at 15.5 V (``morf_supply_drop_dil`` without the drop)
with AFDC (Δφ = 0.2π, learning rate 8, as in E5) from φ0 = 0.30 on several
plant steps, and prints the mechanical and electrical CoT over the run,
the mean electrical power, the mean speed and the final φ. The steps that
divide the 60 Hz controller period (1/240, 1/480, 1/960, 1/1920 s) have a
new target reach the plant one step after its tick, so the smaller the step,
the smaller that delay; 4 ms (sampled output ports) is MORF's former step.
The CoT of the smallest step is the reference the others are read against.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor

CASES = (
    (
        "4 ms, sampled (former)",
        ["robot.time_step=0.004", "robot.plant.use_sampled_output_ports=true"],
    ),
    ("1/240 s (MORF's default)", []),
    ("1/480 s", [f"robot.time_step={1 / 480}"]),
    ("1/960 s", [f"robot.time_step={1 / 960}"]),
    ("1/1920 s", [f"robot.time_step={1 / 1920}"]),
)


def run_case(args) -> tuple:
    label, extra, duration = args
    from morf_drake.build import build_scenario
    from morf_drake.metrics import summarize
    from morf_drake.scenario import load_scenario
    from morf_drake.simulation import electrical_power, simulate

    sc = load_scenario(
        "morf_supply_drop_dil",
        [
            "perturbations.supply=[]",
            f"duration={duration}",
            "controller.tracking_error={joints: [BC0], form: amplitude}",
            "controller.adaptation=!Afdc {phase_shift: 0.6283185307179586, phi_min: 0.03, "
            "phi_max: 0.6, learning_rate: 8}",
            "controller.phi0=0.30",
            *extra,
        ],
    )
    built = build_scenario(sc)
    table = simulate(built)
    s = summarize(
        table,
        total_mass=built.robot.total_mass,
        perturbation_times=built.perturbation_times,
        skip_time=sc.controller.hold_time,
        electrical_power=electrical_power(table, built),
    )

    def value(key):
        return float(s[key]["value"])

    return (
        label,
        value("cost_of_transport"),
        value("electrical_cost_of_transport"),
        value("mean_electrical_power"),
        value("mean_speed"),
        float(table["phi"][-1]),
    )


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--duration", type=float, default=15.0, help="s per run")
    args = p.parse_args(argv)
    tasks = [(label, extra, args.duration) for label, extra in CASES]
    with ProcessPoolExecutor(args.workers) as ex:
        rows = list(ex.map(run_case, tasks))
    ref = rows[-1]
    print(
        f"{'plant step':<26} {'CoT mech':>9} {'CoT el':>8} {'P_el (W)':>9} {'speed':>7} {'phi':>7}"
    )
    for label, mech, el, p_el, speed, phi in rows:
        print(
            f"{label:<26} {mech:9.3f} {el:8.3f} {p_el:9.2f} {speed:7.4f} {phi:7.4f}"
            f"   against {ref[0]}: mech {100 * (mech / ref[1] - 1):+.1f} %,"
            f" el {100 * (el / ref[2] - 1):+.1f} %"
        )


if __name__ == "__main__":
    main()
