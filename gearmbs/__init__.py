"""gearmbs: nonlinear dynamics of spur gear pairs, standalone and in exudyn.

The dimensionless oscillator of Eq. 13 (:func:`simulate`, :func:`simulate_batch`),
its physical parameters (:class:`GearPairParams`), the exudyn two-rotor model
(:mod:`gearmbs.mbs`, imported on first use) and nonlinear-dynamics analysis.
"""

from .version import __version__  # noqa: F401

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

from . import analysis, gearbox, geometry, io, pair, periodic, planetary, presets, system  # noqa: F401,E501
from .pair.backlash import dead_zone
from .errors import DivergenceError, GearParameterError, GearUnitWarning
from .pair.excitation import fourier_series
from .pair.params import DimensionlessParams, Gear, GearPairParams
from .pair.sdof import BatchResult, SDOFResult, simulate, simulate_batch, static_deflection
from .periodic import (
    Branch,
    PeriodicOrbit,
    frequency_response_hb,
    harmonic_balance,
    periodic_orbit,
)
from .analysis import (
    Bifurcation,
    Classification,
    EnergyBalance,
    GearboxEnergyBalance,
    Spectrum,
    amplitude_spectrum,
    energy_balance,
    bifurcation,
    classify,
    frequency_response,
    largest_lyapunov,
)

# every result type at the top level (gearmbs.mbs.MBSResult stays with exudyn)
from .gearbox import (  # noqa: E402
    Campbell,
    GearboxConfig,
    GearboxResult,
    LateralBatch,
    Modes,
)
from .geometry import FaceLoad, MeshStiffness, TransmissionError  # noqa: E402
from .periodic import GearboxBranch  # noqa: E402
from .results import Result  # noqa: E402
from .system import Sections, System, as_system  # noqa: E402

__all__ = [
    "BatchResult",
    "Campbell",
    "EnergyBalance",
    "FaceLoad",
    "GearboxBranch",
    "GearboxConfig",
    "GearboxEnergyBalance",
    "GearboxResult",
    "LateralBatch",
    "MeshStiffness",
    "Modes",
    "Result",
    "Sections",
    "Spectrum",
    "System",
    "TransmissionError",
    "as_system",
    "energy_balance",
    "Branch",
    "PeriodicOrbit",
    "frequency_response_hb",
    "harmonic_balance",
    "periodic_orbit",
    "Bifurcation",
    "Classification",
    "DimensionlessParams",
    "DivergenceError",
    "Gear",
    "GearPairParams",
    "GearParameterError",
    "GearUnitWarning",
    "SDOFResult",
    "amplitude_spectrum",
    "bifurcation",
    "classify",
    "dead_zone",
    "fourier_series",
    "frequency_response",
    "largest_lyapunov",
    "presets",
    "simulate",
    "simulate_batch",
    "static_deflection",
]



# Modules that moved into the family folders: the old flat names still import, as the very
# same module objects. ``gearmbs.lateral`` is kept as a permanent short name of the gearbox
# solver; the others warn once (DeprecationWarning) and go in the next release.
MOVED_MODULES = {
    "params": "gearmbs.pair.params",
    "excitation": "gearmbs.pair.excitation",
    "backlash": "gearmbs.pair.backlash",
    "mesh": "gearmbs.pair.mesh",
    "sdof": "gearmbs.pair.sdof",
    "beam": "gearmbs.gearbox.beam",
    "assembly": "gearmbs.gearbox.assembly",
    "lateral": "gearmbs.gearbox.solver",
    "periodic_gearbox": "gearmbs.periodic.gearbox",
}
_PERMANENT = {"lateral"}


def _moved(short):
    if short not in _PERMANENT:
        warnings.warn(f"gearmbs.{short} moved to {MOVED_MODULES[short]}; the old name goes in "
                      "the next release", DeprecationWarning, stacklevel=3)  # fmt: skip
    return importlib.import_module(MOVED_MODULES[short])


class _MovedModuleFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """``import gearmbs.sdof`` gives ``gearmbs.pair.sdof`` itself."""

    def find_spec(self, fullname, path=None, target=None):
        head, _, short = fullname.partition(".")
        if head == __name__ and short in MOVED_MODULES:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        return _moved(spec.name.partition(".")[2])

    def exec_module(self, module):
        pass


if not any(isinstance(f, _MovedModuleFinder) for f in sys.meta_path):
    sys.meta_path.append(_MovedModuleFinder())


def __getattr__(name):
    if name in MOVED_MODULES:
        module = _moved(name)
        globals()[name] = module
        return module
    if name == "mbs":  # exudyn is imported only when the multibody model is asked for
        return importlib.import_module(f"{__name__}.mbs")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
