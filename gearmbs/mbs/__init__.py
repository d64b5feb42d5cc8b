"""The exudyn multibody model of the gear pair (the only package that imports exudyn).

Entry points: :class:`GearPairModel` (the whole pair), :func:`add_mesh` (the mesh
connector between rotors of your own model), :func:`add_rotor`.
"""

from ..pair.mesh import mesh_force_expression
from .connector import USER_FUNCTIONS, MeshConnector, add_mesh
from .planetary import PlanetaryModel
from .model import ROTORS, SOLVERS, GearPairModel, MBSResult, Rotor, add_rotor
from .gearbox import (
    MESHES,
    GearboxModel,
    add_bearing,
    add_gear_body,
    add_lateral_mesh,
    add_shaft,
    carrier_positions,
    rotor_positions,
    lateral_mesh_force,
)

__all__ = [
    "GearboxModel",
    "PlanetaryModel",
    "MESHES",
    "add_bearing",
    "add_gear_body",
    "add_lateral_mesh",
    "add_shaft",
    "carrier_positions",
    "rotor_positions",
    "lateral_mesh_force",
    "GearPairModel",
    "MBSResult",
    "MeshConnector",
    "ROTORS",
    "Rotor",
    "SOLVERS",
    "USER_FUNCTIONS",
    "add_mesh",
    "add_rotor",
    "mesh_force_expression",
]
