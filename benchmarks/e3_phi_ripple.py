"""Why DIL's φ ripples on the stand (E3): the amplitude extraction's sampling ripple.

    python benchmarks/e3_phi_ripple.py [--duration 90] [--phi0 0.45 0.05]

Runs ``morf_stand_dil_high_phi`` (DIL, Paper II set, amplitude error) and
prints, over the last 30 s: φ's mean and ripple (half peak-to-peak), the
amplitude error ε's mean and ripple, the dominant frequency of φ's ripple
against the beat ``f_cpg · frac(60 / f_cpg)`` between the stepping frequency
and the 60 Hz controller, and the DIL's proportional gain. Variants of the
amplitude extractor (``AmplitudeExtractor(peak=...)``): ``parabolic`` (the
default: each extremum at the vertex of the parabola through the three
samples around it), ``sample`` (the reference unit's extremal sample: a
sampling ripple at the beat) and ``a=0.99`` (parabolic, the raw amplitude
smoothed more: a counterfactual, lag added).
``--open-loop PHI`` holds φ at PHI (no learner) to measure ε's own ripple.
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np

VARIANTS = ("parabolic", "sample", "a=0.99")


def _extractor(peak: str, a: float | None = None):
    """The AmplitudeExtractor with its extrema valued by ``peak`` (and low-pass ``a``)."""
    from morf_drake.systems import signal

    base = signal.AmplitudeExtractor

    class Variant(base):
        def __init__(self, size=1, a_=signal.SIGNAL_FILTER_COEFFICIENT, *, period=None, **_):
            super().__init__(
                size, a if a is not None else a_, period=period or signal.CONTROL_PERIOD, peak=peak
            )

    return Variant


def run(phi0: float, duration: float, variant: str, open_loop: bool = False) -> dict:
    from morf_drake.build import build_scenario
    from morf_drake.paths import scenarios_dir
    from morf_drake.scenario import load_scenario
    from morf_drake.simulation import simulate
    from morf_drake.systems import signal
    from morf_drake.systems.learners import LEARNER_PARAMETER_SETS

    if variant == "sample":
        signal.AmplitudeExtractor = _extractor("sample")
    elif variant == "a=0.99":
        signal.AmplitudeExtractor = _extractor("parabolic", 0.99)
    path = scenarios_dir() / "morf_stand_dil_high_phi.yaml"
    sc = load_scenario(
        path,
        [f"duration={duration}", f"controller.phi0={phi0}"]
        + (["controller.adaptation=!NoAdaptation {}"] if open_loop else []),
    )
    tab = simulate(build_scenario(sc))
    # The file's learner set (also for the run with φ held, which has none).
    p = LEARNER_PARAMETER_SETS[load_scenario(path).controller.adaptation.parameter_set]
    gain = p.B_f / (1 - p.A_f) + p.B_s / (1 - p.A_s)
    t, phi, eps = tab["time"], tab["phi"], tab["tracking_error_filtered"]
    m = t >= t[-1] - 30.0
    f = np.fft.rfftfreq(int(m.sum()), t[1] - t[0])

    def peak(y):
        spec = np.abs(np.fft.rfft((y - y.mean()) * np.hanning(y.size)))
        return f[1:][np.argmax(spec[1:])]

    f_cpg = phi[m].mean() * 60 / (2 * math.pi)
    n = 60 / f_cpg
    return {
        "phi0": phi0,
        "variant": variant + (" (φ fixed)" if open_loop else ""),
        "phi_mean": phi[m].mean(),
        "phi_ripple": np.ptp(phi[m]) / 2,
        "phi_final": phi[-1],
        "eps_mean": eps[m].mean(),
        "eps_ripple": np.ptp(eps[m]) / 2,
        "f_ripple": peak(phi[m]) if np.ptp(phi[m]) > 0 else math.nan,
        "f_eps": peak(eps[m]),
        "f_beat": f_cpg * min(n % 1, 1 - n % 1),
        "gain": gain,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=90.0)
    ap.add_argument("--phi0", type=float, nargs="+", default=[0.45, 0.05])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--variants", nargs="+", choices=VARIANTS, default=list(VARIANTS))
    ap.add_argument(
        "--open-loop",
        type=float,
        default=None,
        metavar="PHI",
        help="instead: φ fixed at PHI (NA), to measure ε's ripple without the learner",
    )
    args = ap.parse_args()
    if args.open_loop is not None:
        jobs = [(args.open_loop, args.duration, v, True) for v in args.variants]
    else:
        jobs = [(p, args.duration, v, False) for v in args.variants for p in args.phi0]
    with ProcessPoolExecutor(args.workers) as ex:
        rows = list(ex.map(run, *zip(*jobs, strict=True)))
    gain = rows[0]["gain"]
    print(f"DIL proportional gain B_f/(1-A_f) + B_s/(1-A_s) = {gain:.2f} rad/step per rad")
    print(
        "| extractor | φ0 | φ mean | φ ripple ± | final φ | ε mean | ε ripple ± | "
        "φ ripple f (Hz) | ε ripple f (Hz) | beat f (Hz) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    finals = np.array([r["phi_final"] for r in rows if "fixed" not in r["variant"]])
    for r in rows:
        print(
            f"| {r['variant']} | {r['phi0']} | {r['phi_mean']:.4f} | {r['phi_ripple']:.4f} | "
            f"{r['phi_final']:.4f} | {r['eps_mean']:.4f} | {r['eps_ripple']:.4f} | "
            f"{r['f_ripple']:.2f} | {r['f_eps']:.2f} | {r['f_beat']:.2f} |"
        )
    if len(args.variants) == 1 and finals.size > 1:
        print(
            f"final φ over the φ0: mean {finals.mean():.4f}, range {finals.min():.4f}–"
            f"{finals.max():.4f} ({100 * np.ptp(finals) / finals.mean():.1f} % of the mean), "
            f"std {finals.std(ddof=1):.4f}"
        )


if __name__ == "__main__":
    main()
