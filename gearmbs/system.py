"""The system interface every analysis takes.

An analysis (:func:`gearmbs.classify`, :func:`gearmbs.bifurcation`,
:func:`gearmbs.largest_lyapunov`, ...) takes a *system* first, the one quantity it needs
second and everything else by keyword. A system is anything :func:`as_system` turns into an
object with this interface:

``kind``
    ``"oscillator"`` (the dimensionless pair of Eq. 13), ``"gearbox"``, ...
``state_size``
    Number of first-order states integrated.
``value(name)``
    The current value of the parameter ``name``.
``sections(name, values, *, periods, transient, steps_per_period, initial_states=None)``
    Integrate one run per value of parameter ``name`` (a compiled batch), returning
    :class:`Sections`: the Poincare section once per mesh period of the dimensionless mesh
    deflection ``u`` and its rate, the largest Lyapunov exponent per unit dimensionless
    time ``tau = omega0 t``, contact-loss counts and the final states to continue from.
``describe()``
    One line naming the system and its parameters.

Each family registers an adapter for its own types (:func:`register`), so this module, at
the bottom of the import layers, knows none of them.
"""

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from .errors import GearParameterError
from .results import Result


@dataclass(frozen=True)
class Sections(Result):
    """A batch of runs of one system over values of one parameter.

    Attributes
    ----------
    name : str
        The parameter.
    values : ndarray
    poincare_u, poincare_du : ndarray, shape (values, periods + 1)
        Dimensionless mesh deflection ``u`` and ``du/dtau`` once per mesh period.
    lyapunov : ndarray
        Largest Lyapunov exponent per unit tau (NaN where not computed).
    separations, backside_impacts : ndarray of int
        Entries into the gap and onto the unloaded flank over the recorded window.
    diverged : ndarray of bool
    divergence_tau : ndarray
    final_states : ndarray or None
        State to continue each run from (None where the system cannot continue a run).
    mesh_period : ndarray
        Dimensionless mesh period ``2 pi / Omega`` of each run.
    u_mean, u_rms, u_peak_to_peak : ndarray
        Of ``u`` over every step of the recorded window (``u_rms`` about the mean).
    """

    name: str
    values: np.ndarray
    poincare_u: np.ndarray
    poincare_du: np.ndarray
    lyapunov: np.ndarray
    separations: np.ndarray
    backside_impacts: np.ndarray
    diverged: np.ndarray
    divergence_tau: np.ndarray
    final_states: object
    mesh_period: np.ndarray
    u_mean: np.ndarray
    u_rms: np.ndarray
    u_peak_to_peak: np.ndarray


@runtime_checkable
class System(Protocol):
    """What an analysis needs of a dynamical system (see the module docstring)."""

    kind: str
    state_size: int

    def value(self, name): ...

    def sections(self, name, values, *, periods, transient, steps_per_period,
                 initial_states=None): ...  # fmt: skip

    def describe(self): ...


_ADAPTERS = []


def register(accepts, adapter):
    """Make :func:`as_system` turn objects for which ``accepts(obj)`` into ``adapter(obj)``."""
    _ADAPTERS.append((accepts, adapter))


def as_system(obj, name="system"):
    """The :class:`System` of `obj`: a system itself, or a parameter set, gearbox, ... ."""
    if isinstance(obj, System):
        return obj
    for accepts, adapter in _ADAPTERS:
        if accepts(obj):
            return adapter(obj)
    raise GearParameterError(
        name, obj, "a gearmbs system: DimensionlessParams, GearPairParams, a gearbox "
        "(GearboxConfig, a dict of one, or a GearboxModel), or an object with the "
        "gearmbs.system.System interface")
