"""E4: what joint-sensor noise does to the Papers I/II amplitude extraction (open loop).

    python benchmarks/e4_noise_amplitude.py [--amplitude 0.225] [--phi 0.30 0.45]
    python benchmarks/e4_noise_amplitude.py --error-curve --phi 0.03 0.1 0.2 0.3 0.4 0.6

Feeds a clean sinusoid of the sled leg's BC amplitude (light sled: 0.225 rad,
half its 0.45 rad range) at a fixed CPG φ into the model's own
:class:`~morf_drake.systems.signal.AmplitudeExtractor` (the post-processing
unit the DIL's amplitude error uses), once clean and once with zero-mean
Gaussian noise added sample by sample at 60 Hz, as
``perturbations.sensor_noise_variance`` does. Two readings of Paper I's
"Gaussian noise with a variance of 5.0e-2 radians": variance 0.05 rad²
(σ = 0.224 rad, the scenario key taken literally) and σ = 0.05 rad
(variance 0.0025 rad²). Also with the signal low-pass filtered before the
extractor (:class:`~morf_drake.systems.signal.LowPassFilter`, the reference
code's a = 0.9 on the signals; Paper I: "the signals are low-pass filtered
prior to calculation of the amplitudes"), applied to a clean copy too so the
filter's own attenuation at that φ is seen.

Prints, per case, the extracted amplitude (mean of the extractor's filtered
output over the last half of a 60 s run) and its ratio to the clean value:
a ratio above 1 means the noise makes the joint look as if it moved *more*
than commanded, so the amplitude error G·A_cmd − A_sensor turns negative and
a DL/DIL raises φ.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

RATE = 60.0


def extracted_amplitude(
    signal: np.ndarray, prefilter: float | None = None, a: float | None = None
) -> float:
    """Mean of the model's AmplitudeExtractor output over the last half of ``signal``."""
    from morf_drake.systems.signal import (
        SIGNAL_FILTER_COEFFICIENT,
        AmplitudeExtractor,
        LowPassFilter,
    )

    ext = AmplitudeExtractor(1, SIGNAL_FILTER_COEFFICIENT if a is None else a)
    ctx = ext.CreateDefaultContext()
    lpf = ctx_f = None
    if prefilter is not None:
        lpf = LowPassFilter(prefilter)
        ctx_f = lpf.CreateDefaultContext()
    out = np.empty(len(signal))
    for n, x in enumerate(signal):
        if lpf is not None:
            lpf.get_input_port().FixValue(ctx_f, [x])
            y = float(lpf.get_output_port().Eval(ctx_f)[0])
            ctx_f.SetDiscreteState(lpf.EvalUniquePeriodicDiscreteUpdate(ctx_f).value())
            x = y
        ext.get_input_port().FixValue(ctx, [x])
        upd = ext.EvalUniquePeriodicDiscreteUpdate(ctx)
        for g in range(upd.num_groups()):
            ctx.SetDiscreteState(g, upd.get_vector(g).value())
        out[n] = float(ext.amplitude_output_port.Eval(ctx)[0])
    return float(np.mean(out[len(out) // 2 :]))


def _error_curve(args, n: int, rng) -> None:
    """The filtered amplitude error against φ under noise, and where it crosses β."""
    print(
        f"variance {args.variance:g} rad², filter a = 0.9 on both signals, bias {args.bias:g}; "
        "joint = command (open loop), 60 Hz"
    )
    print(f"{'A_cmd':>6} {'phi':>5} {'cmd_f':>7} {'sensor_f':>9} {'error':>7}  vs β")
    for amp in args.amplitudes:
        prev = None
        for phi in args.phi:
            clean = amp * np.sin(phi * np.arange(n))
            noisy = clean + rng.normal(0.0, math.sqrt(args.variance), n)
            cmd, sensor = extracted_amplitude(clean, 0.9), extracted_amplitude(noisy, 0.9)
            e = cmd - sensor
            side = "above β: φ falls" if e > args.bias else "below β: φ rises"
            cross = ""
            if prev is not None and (prev[1] - args.bias) * (e - args.bias) < 0:
                f = (prev[1] - args.bias) / (prev[1] - e)
                cross = f"  (crosses β near φ {prev[0] + f * (phi - prev[0]):.3f})"
            print(f"{amp:6.3f} {phi:5.2f} {cmd:7.4f} {sensor:9.4f} {e:7.4f}  {side}{cross}")
            prev = (phi, e)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--amplitude", type=float, default=0.225, help="rad (light sled BC: 0.225)")
    p.add_argument("--phi", type=float, nargs="+", default=[0.30, 0.45], help="rad/step")
    p.add_argument("--duration", type=float, default=60.0, help="s")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument(
        "--error-curve",
        action="store_true",
        help="print instead the amplitude error a DIL would read, with the a = 0.9 filter "
        "on both signals, for a joint that follows its command exactly: filtered clean "
        "command amplitude − filtered noisy sensor amplitude, per φ and amplitude",
    )
    p.add_argument("--amplitudes", type=float, nargs="+", default=[0.225, 0.25, 0.30])
    p.add_argument("--variance", type=float, default=0.05, help="rad² (for --error-curve)")
    p.add_argument("--bias", type=float, default=0.05, help="β (for --error-curve)")
    args = p.parse_args(argv)
    n = int(args.duration * RATE)
    rng = np.random.default_rng(args.seed)
    if args.error_curve:
        _error_curve(args, n, rng)
        return
    cases = [("no noise", 0.0), ("σ = 0.05 rad (var 0.0025)", 0.0025), ("var 0.05 rad²", 0.05)]
    print(f"sinusoid amplitude {args.amplitude} rad, {args.duration:g} s at 60 Hz")
    print(f"{'phi':>5} {'Hz':>5} {'noise':<26} {'pre-LPF':>8} {'A extracted':>12} {'ratio':>7}")
    for phi in args.phi:
        clean = args.amplitude * np.sin(phi * np.arange(n))
        for pre in (None, 0.9):
            ref = extracted_amplitude(clean, pre)
            for label, var in cases:
                x = clean + (rng.normal(0.0, math.sqrt(var), n) if var > 0 else 0.0)
                amp = extracted_amplitude(x, pre)
                hz = phi / (2 * math.pi) * RATE
                tag = "a=0.9" if pre else "none"
                print(f"{phi:5.2f} {hz:5.2f} {label:<26} {tag:>8} {amp:12.4f} {amp / ref:7.2f}")
    print(
        "ratio: extracted amplitude / the same extractor's value without noise "
        "(with the pre-filter, the clean value includes its attenuation)."
    )


if __name__ == "__main__":
    main()
