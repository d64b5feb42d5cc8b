"""Closed-form answers and shared constants for the tests."""

import math

PAPER_ERROR = [(3.45, 0.0), (0.26, math.pi), (0.45, 0.0)]


def linear_amplitude(Omega, zeta, e1):
    """Closed-form steady amplitude of u'' + 2 zeta u' + u = Omega^2 e1 cos(Omega tau)."""
    return Omega**2 * e1 / math.sqrt((1 - Omega**2) ** 2 + (2 * zeta * Omega) ** 2)
