"""Planetary gear stages: sun, ring, carrier and N planets (Lin & Parker's lumped model).

- :mod:`.description`: the ``[[planetary]]`` table as frozen dataclasses
  (:class:`PlanetaryStage`), mesh phases, speed ratios;
- :mod:`.lumped`: the linear lumped model of the literature in the carrier frame
  (Lin & Parker's coordinates): M, K, C, G, K_Omega, structured modes, Campbell;
- :mod:`.dynamics`: the nonlinear stage in absolute coordinates (mesh forces from
  :mod:`gearmbs.mesh`), its static load sharing and the standalone RK4 solver;
- :mod:`gearmbs.mbs.planetary`: the exudyn model.
"""

from ..errors import GearParameterError
from .description import (
    CENTRAL,
    PHASINGS,
    PlanetaryStage,
    StageBearing,
    StageMember,
    check_operation,
)


def read_stages(tables):
    """Validate the ``[[planetary]]`` array of tables into a tuple of stages."""
    if isinstance(tables, dict):
        tables = [tables]
    if not isinstance(tables, (list, tuple)):
        raise GearParameterError("planetary", tables, "an array of tables ([[planetary]] in TOML)")
    stages = tuple(PlanetaryStage.from_dict(t, i) for i, t in enumerate(tables))
    names = [s.name for s in stages]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise GearParameterError("planetary.name", dup[0], "a name used once")
    return stages


def check_stage_config(cfg):
    """Validate a :class:`gearmbs.gearbox.GearboxConfig` holding planetary stages."""
    for t in ("shafts", "gears", "bearings", "meshes"):
        if getattr(cfg, t):
            raise GearParameterError(t, [o.name for o in getattr(cfg, t)],
                                     "empty next to [[planetary]]: stages inside a larger "
                                     "gearbox (shafts, parallel-axis meshes) are not modelled "
                                     "yet")  # fmt: skip
    if len(cfg.planetary) != 1:
        raise GearParameterError("planetary", [s.name for s in cfg.planetary],
                                 "one stage (multi-stage trains are not modelled yet)")  # fmt: skip
    check_operation(cfg.planetary[0], cfg.operation)


def stage_of(config):
    """The :class:`PlanetaryStage` of a config (dict or GearboxConfig), or None."""
    from ..gearbox.description import GearboxConfig

    cfg = GearboxConfig.from_dict(config)
    return cfg.planetary[0] if getattr(cfg, "planetary", ()) else None


def _has_stage(config):
    return bool(config.get("planetary") if isinstance(config, dict)
                else getattr(config, "planetary", ()))  # fmt: skip


def _register():
    """Plug stages into the gearbox description, the batch solver and the HB dispatch."""
    from ..gearbox.description import register_table
    from ..gearbox.solver import BATCH_EXTENSIONS
    from ..periodic.oscillator import HB_EXTENSIONS
    from .dynamics import simulate_stage_batch
    from .harmonic import stage_frequency_response

    register_table("planetary", read_stages, check_stage_config)
    BATCH_EXTENSIONS.append((_has_stage, simulate_stage_batch))
    HB_EXTENSIONS.append((_has_stage, stage_frequency_response))


_register()

__all__ = [
    "CENTRAL",
    "PHASINGS",
    "PlanetaryStage",
    "StageBearing",
    "StageMember",
    "check_operation",
    "check_stage_config",
    "read_stages",
    "stage_of",
]
