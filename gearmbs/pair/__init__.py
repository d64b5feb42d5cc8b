"""The gear pair: parameters, excitation (Fourier series), dead zone, mesh force, oscillator.

The one place of each formula the whole package uses:

- :mod:`.excitation`: the Fourier series of k(t) and e(t) (Eqs. 7-8);
- :mod:`.backlash`: the backlash dead zone f (Eq. 10);
- :mod:`.mesh`: the mesh force k f(delta - e) + c (delta' - e') (Eq. 9);
- :mod:`.params`: the physical pair (Eq. 1) and its non-dimensionalisation (Eqs. 11-14);
- :mod:`.sdof`: the standalone solver of Eq. 13, with :mod:`.kernel` its compiled batch.
"""

from .params import (  # noqa: F401
    Gear,
    DimensionlessParams,
    GearPairParams,
)
from .excitation import (  # noqa: F401
    as_harmonics,
    fourier_series,
    derivative_harmonics,
    error_forcing_harmonics,
    series_minimum,
)
from .backlash import (  # noqa: F401
    make_dead_zone,
    dead_zone_slope,
    dead_zone,
    contact_region,
    dead_zone_branch,
    make_flank_contact,
    make_radial_dead_zone,
    contact_indicator_symbolic,
)
from .mesh import (  # noqa: F401
    step_python,
    step_numpy,
    mesh_force_expression,
    mesh_force_at_phase,
    mesh_excitation,
    make_contact_force,
    make_net_load,
    make_two_flank_forces,
)
from .sdof import (  # noqa: F401
    METHODS,
    as_dimensionless,
    stiffness,
    forcing,
    static_deflection,
    excitation_tables,
    physical_bound,
    excitation_tables_batch,
    BatchResult,
    dynamic_factor,
    simulate_batch,
    SDOFResult,
    simulate,
)
from .system import (  # noqa: F401
    OscillatorSystem,
)

__all__ = [
    "BatchResult",
    "DimensionlessParams",
    "Gear",
    "GearPairParams",
    "METHODS",
    "OscillatorSystem",
    "SDOFResult",
    "as_dimensionless",
    "as_harmonics",
    "contact_indicator_symbolic",
    "contact_region",
    "dead_zone",
    "dead_zone_branch",
    "dead_zone_slope",
    "derivative_harmonics",
    "dynamic_factor",
    "error_forcing_harmonics",
    "excitation_tables",
    "excitation_tables_batch",
    "forcing",
    "fourier_series",
    "make_contact_force",
    "make_dead_zone",
    "make_flank_contact",
    "make_net_load",
    "make_radial_dead_zone",
    "make_two_flank_forces",
    "mesh_excitation",
    "mesh_force_at_phase",
    "mesh_force_expression",
    "physical_bound",
    "series_minimum",
    "simulate",
    "simulate_batch",
    "static_deflection",
    "step_numpy",
    "step_python",
    "stiffness",
]
