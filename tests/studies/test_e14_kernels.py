"""E14: at 1.1 Hz the kernels learned at 0.30 Hz still fire on-centre; moving them does not
keep the pattern's shape better (the evidence for keeping the centres fixed)."""

from morf_drake.paths import policies_dir
from morf_drake.policy.files import read_policy
from studies.e14_kernels.run import PHI_FAST, PHI_LEARN, measure


def test_centres_from_030_hz_at_11_hz():
    policy = read_policy(policies_dir() / "base_walking_s1.json")
    r = measure(PHI_LEARN, PHI_FAST, policy.base_weights, policy.sigma2)
    assert 1.05 < r["hz"] < 1.15 and abs(r["hz_centres"] - 0.30) < 0.01
    # The cycle keeps its size (α = 1.01): the state passes within 2 % of σ of every centre.
    assert abs(r["amplitude"] - r["amplitude_centres"]) < 1e-3
    assert r["off_centre_max"] < 0.02 * policy.sigma2**0.5
    assert r["peak_min"] > 0.999
    # What changes is the cycle's timing, not where the kernels sit: centres that follow φ
    # change the pattern no less than kept ones.
    assert r["shape_error_followed"] >= r["shape_error_kept"] - 0.02
