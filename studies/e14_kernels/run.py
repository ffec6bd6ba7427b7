"""Do the RBF kernels' centres have to follow φ? (E14; SPEC 2.1, 2.6; Paper V eq. 5)

The kernels' centres μ_h lie on the SO(2) limit cycle of one frequency
(Paper V eq. 5: T ≈ 1/0.30 Hz, the learning frequency; this toolkit's
default: the cycle at φ = 0.02π, the reference implementation's). The
cycle's size and shape change with φ (SPEC 2.1), so when the DIL raises the
frequency to about 1.1 Hz the CPG's state passes the centres off-centre and
each kernel peaks lower. Measured here, for centres on the cycle of φ_c and
the CPG running at φ:

* ``amplitude``: max |o0| of the cycle at φ;
* ``off_centre``: per kernel, the smallest distance from the running cycle
  (its states over 40 periods, which fill the cycle) to μ_h; ``peak`` =
  exp(−d²/σ²), the highest activation the kernel then reaches (1 on the
  learning cycle);
* ``shape_error``: the learned pattern over one period, in phase (64 bins),
  at φ against at φ_c: RMS difference over the pattern's RMS about its mean,
  per joint, the worst joint; with the centres kept (what runs) and with
  centres recomputed on the running cycle (centres that follow φ).

Pattern: the bundled learned base gait (``base_walking_s1``: BC, CF, FT rows
of leg 0, before the motor layer's limits). Decision: the centres must
follow φ if keeping them changes the pattern's shape by more than following
them does, by a margin that matters (the report states both numbers).

Usage::

    python studies/e14_kernels/run.py --out results/e14_kernels
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from morf_drake.paths import policies_dir
from morf_drake.policy.files import read_policy
from morf_drake.systems.premotor import (
    DEFAULT_CENTRE_PHI,
    DEFAULT_SIGMA2,
    compute_rbf_centres,
    rbf_activations,
    so2_limit_cycle,
)
from morf_drake.timing import CONTROL_PERIOD

#: Paper V's learning frequency (0.30 Hz) and the DIL's published straight-walking 1.13 Hz.
PHI_LEARN = 0.01 * math.pi
PHI_FAST = 1.1 * 2 * math.pi * CONTROL_PERIOD
BINS = 64


def hz(phi: float) -> float:
    return phi / (2 * math.pi * CONTROL_PERIOD)


def _phase_pattern(weights: np.ndarray, centres: np.ndarray, phi: float, sigma2: float):
    """(BINS, rows) pattern W·P(o) over one period of the cycle at φ, binned by phase."""
    period, orbit = so2_limit_cycle(phi)
    n = len(orbit)
    phase = np.mod(np.arange(n) / period, 1.0)
    acts = np.array([rbf_activations(o, centres, sigma2) for o in orbit])
    out = acts @ np.asarray(weights).T
    bins = np.minimum((phase * BINS).astype(int), BINS - 1)
    return np.array([out[bins == b].mean(axis=0) for b in range(BINS)])


def shape_error(reference: np.ndarray, other: np.ndarray) -> float:
    """Worst joint's RMS(other − reference) / RMS(reference − its mean)."""
    spread = np.sqrt(np.mean((reference - reference.mean(axis=0)) ** 2, axis=0))
    diff = np.sqrt(np.mean((other - reference) ** 2, axis=0))
    return float(np.max(diff / np.maximum(spread, 1e-12)))


def measure(phi_c: float, phi: float, weights: np.ndarray, sigma2: float = DEFAULT_SIGMA2):
    """The measures of the module docstring for centres at φ_c and the CPG at φ."""
    centres = compute_rbf_centres(weights.shape[1], phi_c)
    _, orbit = so2_limit_cycle(phi)
    d = np.min(np.linalg.norm(orbit[:, None, :] - centres[None, :, :], axis=2), axis=0)
    peak = np.exp(-(d**2) / sigma2)
    learned = _phase_pattern(weights, centres, phi_c, sigma2)
    kept = _phase_pattern(weights, centres, phi, sigma2)
    followed = _phase_pattern(weights, compute_rbf_centres(weights.shape[1], phi), phi, sigma2)
    return {
        "phi_centres": phi_c,
        "phi": phi,
        "hz_centres": hz(phi_c),
        "hz": hz(phi),
        "amplitude": float(np.max(np.abs(orbit[:, 0]))),
        "amplitude_centres": float(np.max(np.abs(so2_limit_cycle(phi_c)[1][:, 0]))),
        "off_centre_mean": float(d.mean()),
        "off_centre_max": float(d.max()),
        "peak_mean": float(peak.mean()),
        "peak_min": float(peak.min()),
        "shape_error_kept": shape_error(learned, kept),
        "shape_error_followed": shape_error(learned, followed),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    policy = read_policy(policies_dir() / "base_walking_s1.json")
    weights = np.asarray(policy.base_weights)
    rows = [
        measure(phi_c, phi, weights, policy.sigma2)
        for phi_c in (PHI_LEARN, DEFAULT_CENTRE_PHI)
        for phi in (PHI_LEARN, DEFAULT_CENTRE_PHI, PHI_FAST, 1.6 * 2 * math.pi * CONTROL_PERIOD)
    ]
    (out / "kernels.json").write_text(json.dumps(rows, indent=1), encoding="utf-8")
    lines = [
        "# Kernel centres and φ (E14)",
        "",
        "Command: `python studies/e14_kernels/run.py " + " ".join(argv or sys.argv[1:]) + "`",
        "",
        "| centres at (Hz) | CPG at (Hz) | amplitude (centres' → now) | off-centre mean / max"
        " | kernel peak mean / min | shape error, centres kept | shape error, centres follow |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['hz_centres']:.2f} | {r['hz']:.2f} | {r['amplitude_centres']:.3f} → "
            f"{r['amplitude']:.3f} | {r['off_centre_mean']:.4f} / {r['off_centre_max']:.4f} | "
            f"{r['peak_mean']:.5f} / {r['peak_min']:.5f} | {r['shape_error_kept']:.3f} | "
            f"{r['shape_error_followed']:.3f} |"
        )
    fast = next(r for r in rows if r["phi_centres"] == PHI_LEARN and r["phi"] == PHI_FAST)
    follow = fast["shape_error_followed"] < fast["shape_error_kept"] - 0.02
    of_sigma = fast["off_centre_max"] / math.sqrt(policy.sigma2)
    lines += [
        "",
        f"**Decision:** centres on the 0.30 Hz cycle, CPG at {fast['hz']:.2f} Hz: the state "
        f"passes at most {fast['off_centre_max']:.4f} from a centre ({of_sigma:.1%} "
        f"of σ), every kernel still peaks at ≥ {fast['peak_min']:.5f}; the pattern's time "
        f"course changes by {fast['shape_error_kept']:.3f} with the centres kept and by "
        f"{fast['shape_error_followed']:.3f} with centres that follow φ. "
        + (
            "Following φ keeps the shape better: the centres must follow φ."
            if follow
            else "Moving the centres does not keep the shape better (the change is the SO(2) "
            "cycle's own timing at a larger φ, not kernels firing off-centre): the centres "
            "stay on the learning cycle, as Paper V keeps them (eq. 5, T of the learning "
            "frequency)."
        ),
    ]
    (out / "report.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
