"""Gearboxes: gears on Timoshenko shafts and bearings, lateral-torsional meshes.

- :mod:`.description`: the gearbox as data (frozen dataclasses read from TOML or dicts);
- :mod:`.beam`: shaft element and disc matrices;
- :mod:`.assembly`: the linear system (M, K, C, G) and modes, Campbell data;
- :mod:`.solver`: the standalone compiled solver (with :mod:`.kernel`), closed forms and
  :class:`GearboxResult`.

The exudyn builder of the same description is :mod:`gearmbs.mbs.gearbox`.
"""

from .description import (  # noqa: F401
    FLANKS,
    PHASES,
    DRIVES,
    Shaft,
    GearSpec,
    BearingSpec,
    MeshSpec,
    Operation,
    GEOMETRY_METHODS,
    mesh_pair_geometry,
    GearboxConfig,
    lumped_pair_config,
    disc_on_shaft_config,
)
from .beam import (  # noqa: F401
    cowper_shear_coefficient,
    section,
    timoshenko_element,
    disc_matrices,
    simply_supported_frequencies,
    pinned_shaft_frequencies,
)
from .assembly import (  # noqa: F401
    DOF_NAMES,
    GROUPS,
    Node,
    MeshVectors,
    Assembly,
    assemble,
    Modes,
    mode_kinds,
    modes_from_matrices,
    state_space_modes,
    modes,
    Campbell,
    whirl_direction,
    campbell,
)
from .solver import (  # noqa: F401
    TABLE_POINTS,
    lumped_pair_matrices,
    secular_equation,
    secular_roots,
    GearboxResult,
    excitation_tables,
    stage_tables,
    initial_state,
    dimensionless_start,
    max_frequency,
    mesh_frequency_at,
    check_rk4_step,
    simulate_lateral_batch,
    LateralBatch,
    simulate_lateral,
)
from .system import SPEED_PARAMETERS, GearboxSystem  # noqa: F401
from . import system  # noqa: F401  (registers gearboxes with gearmbs.system)

__all__ = [
    "GearboxSystem",
    "SPEED_PARAMETERS",
    "Assembly",
    "BearingSpec",
    "Campbell",
    "DOF_NAMES",
    "DRIVES",
    "FLANKS",
    "GEOMETRY_METHODS",
    "GROUPS",
    "GearSpec",
    "GearboxConfig",
    "GearboxResult",
    "LateralBatch",
    "MeshSpec",
    "MeshVectors",
    "Modes",
    "Node",
    "Operation",
    "PHASES",
    "Shaft",
    "TABLE_POINTS",
    "assemble",
    "campbell",
    "check_rk4_step",
    "cowper_shear_coefficient",
    "dimensionless_start",
    "disc_matrices",
    "disc_on_shaft_config",
    "excitation_tables",
    "initial_state",
    "lumped_pair_config",
    "lumped_pair_matrices",
    "max_frequency",
    "mesh_frequency_at",
    "mesh_pair_geometry",
    "mode_kinds",
    "modes",
    "modes_from_matrices",
    "pinned_shaft_frequencies",
    "section",
    "secular_equation",
    "secular_roots",
    "simply_supported_frequencies",
    "simulate_lateral",
    "simulate_lateral_batch",
    "stage_tables",
    "state_space_modes",
    "timoshenko_element",
    "whirl_direction",
]
