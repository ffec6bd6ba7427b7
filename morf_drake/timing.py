"""Time base shared by every mechanism (mechanisms §1).

All neural mechanisms are discrete-time systems updated once per controller
step, at 60 Hz as on the real MORF and in the reference simulation.
"""

CONTROL_RATE_HZ: float = 60.0
CONTROL_PERIOD: float = 1.0 / CONTROL_RATE_HZ


def phi_to_hz(phi: float, rate_hz: float = CONTROL_RATE_HZ) -> float:
    """Approximate SO(2) frequency in Hz for a given φ (rad per controller step)."""
    import math

    return phi * rate_hz / (2.0 * math.pi)


def hz_to_phi(frequency_hz: float, rate_hz: float = CONTROL_RATE_HZ) -> float:
    """Inverse of :func:`phi_to_hz`."""
    import math

    return frequency_hz * 2.0 * math.pi / rate_hz
