"""Nonlinear-dynamics analysis of gear-pair responses: plain functions returning data.

Nothing here imports matplotlib; see :mod:`gearmbs.plotting` for figures.
"""

from .bifurcation import Bifurcation, bifurcation, frequency_response
from .classify import (Classification, classify, classify_many, classify_system, detect_period, is_closed_curve,
                       period_residuals, settled)
from .energy import EnergyBalance, GearboxEnergyBalance, energy_balance, gearbox_energy_balance
from .lyapunov import largest_lyapunov
from .spectrum import Spectrum, amplitude_spectrum, signal_spectrum

__all__ = [
    "Bifurcation",
    "Classification",
    "EnergyBalance",
    "GearboxEnergyBalance",
    "Spectrum",
    "amplitude_spectrum",
    "bifurcation",
    "classify",
    "classify_many",
    "classify_system",
    "detect_period",
    "energy_balance",
    "gearbox_energy_balance",
    "frequency_response",
    "is_closed_curve",
    "period_residuals",
    "settled",
    "largest_lyapunov",
    "signal_spectrum",
]
