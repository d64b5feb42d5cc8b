"""Gear geometry: involute spur gears, mesh stiffness (ISO 6336-1, potential energy) and TE.

:mod:`.spur` holds the spur-gear geometry, tooth compliance and the loaded transmission error.
"""

from .spur import (  # noqa: F401
    ISO_Q_CONSTANTS,
    ISO_STEEL_E,
    SAINSOT_COEFFICIENTS,
    SAINSOT_HF_RANGE,
    SHEAR_FACTOR,
    involute,
    inverse_involute,
    TipRelief,
    SpurGear,
    cantilever_compliance,
    hertz_compliance,
    fillet_foundation_compliance,
    ROOTS,
    tooth_compliance,
    MeshStiffness,
    TransmissionError,
    GearPairGeometry,
    seed_paper_geometry,
    GEAR_KEYS,
    PAIR_KEYS,
    gear_from_dict,
    pair_from_dict,
)

__all__ = [
    "GEAR_KEYS",
    "GearPairGeometry",
    "ISO_Q_CONSTANTS",
    "ISO_STEEL_E",
    "MeshStiffness",
    "PAIR_KEYS",
    "ROOTS",
    "SAINSOT_COEFFICIENTS",
    "SAINSOT_HF_RANGE",
    "SHEAR_FACTOR",
    "SpurGear",
    "TipRelief",
    "TransmissionError",
    "cantilever_compliance",
    "fillet_foundation_compliance",
    "gear_from_dict",
    "hertz_compliance",
    "inverse_involute",
    "involute",
    "pair_from_dict",
    "seed_paper_geometry",
    "tooth_compliance",
]
