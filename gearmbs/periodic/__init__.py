"""Periodic orbits: harmonic balance, shooting, continuation and Floquet stability.

:mod:`.oscillator` for the dimensionless oscillator, :mod:`.gearbox` for gearboxes (the
harmonic balance condensed on the mesh deflections).
"""

from .oscillator import (  # noqa: F401
    sample_count,
    FourierBasis,
    newton_solve,
    PeriodicOrbit,
    floquet_multipliers,
    harmonic_balance,
    shooting,
    periodic_orbit,
    SpecialPoint,
    Branch,
    frequency_response_hb,
    branch_at_period_doubling,
    continuation,
    special_points,
)
from .gearbox import (  # noqa: F401
    GearboxHB,
    GearboxBranch,
    gearbox_frequency_response_hb,
    gearbox_harmonic_balance,
)

__all__ = [
    "Branch",
    "FourierBasis",
    "GearboxBranch",
    "GearboxHB",
    "PeriodicOrbit",
    "SpecialPoint",
    "branch_at_period_doubling",
    "continuation",
    "floquet_multipliers",
    "frequency_response_hb",
    "gearbox_frequency_response_hb",
    "gearbox_harmonic_balance",
    "harmonic_balance",
    "newton_solve",
    "periodic_orbit",
    "sample_count",
    "shooting",
    "special_points",
]
