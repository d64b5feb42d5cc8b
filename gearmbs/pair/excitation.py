"""Periodic mesh excitations as Fourier series: k(t) (Eq. 7, 17) and e(t) (Eq. 8).

A series is a mean plus harmonics ``(a_j, phi_j)``:
``s(phase) = mean + sum_j a_j cos(j * phase + phi_j)``, with ``phase = omega_e t``
(physical) or ``Omega tau`` (dimensionless). :func:`fourier_series` is the one
evaluation used everywhere; the ``cos`` argument lets the same code run on
NumPy arrays, floats (``math.cos``) and exudyn symbolic expressions.
Derivatives are series too (:func:`derivative_harmonics`), so the error forcing
``-m_e e''(t)`` of Eq. 6 and ``e'(t)`` of Eq. 1 need no second formula.
"""

import math

import numpy as np

from ..errors import GearParameterError


def as_harmonics(harmonics, name):
    """Validate and normalise harmonics to a tuple of ``(amplitude, phase)`` floats.

    Parameters
    ----------
    harmonics : sequence of (float, float)
        ``(a_j, phi_j)`` for j = 1, 2, ...; amplitudes must be >= 0 (a sign
        belongs in the phase, ``pi``), everything finite.
    name : str
        Argument name used in error messages.
    """
    try:
        pairs = [tuple(float(v) for v in h) for h in harmonics]
    except (TypeError, ValueError):
        raise GearParameterError(
            name, harmonics, "a sequence of (amplitude, phase) pairs of numbers"
        ) from None
    for j, pair in enumerate(pairs, start=1):
        if len(pair) != 2:
            raise GearParameterError(f"{name}[{j - 1}]", pair, "an (amplitude, phase) pair")
        amp, phase = pair
        if not (math.isfinite(amp) and math.isfinite(phase)):
            raise GearParameterError(f"{name}[{j - 1}]", pair, "finite numbers")
        if amp < 0:
            raise GearParameterError(
                f"{name}[{j - 1}] amplitude", amp, ">= 0 (put a sign into the phase as pi)"
            )
    return tuple(pairs)


def fourier_series(phase, harmonics, mean=0.0, cos=np.cos, cache=None):
    """Evaluate ``mean + sum_j a_j cos(j * phase + phi_j)`` (Eqs. 7, 8, 13, 17).

    Parameters
    ----------
    phase : float, ndarray or exudyn symbolic Real
        Fundamental phase, ``omega_e t`` (rad) or ``Omega tau``.
    harmonics : sequence of (a_j, phi_j)
        Harmonic j = 1, 2, ... amplitude and phase (rad).
    mean : float
        Constant term (k_m, e_m, 1, ...).
    cos : callable
        Cosine for the argument type: ``np.cos``, ``math.cos`` or ``exudyn.symbolic.cos``.
    cache : dict, optional
        Cosines ``cos(j * phase + phi_j)`` by ``(j, phi_j)``, shared between calls on the
        *same* `phase` (a batch of series that differ in their amplitudes only, such as
        the forcing of Eq. 13 across Omega); the sum is the same to the bit.

    Examples
    --------
    >>> float(fourier_series(0.0, [(0.4, 0.0)], mean=1.0))
    1.4
    """
    # arrays in, arrays out, even without harmonics
    total = np.full(np.shape(phase), mean, dtype=float) if isinstance(phase, np.ndarray) else mean
    for j, (amp, ph) in enumerate(harmonics, start=1):
        if cache is None:
            c = cos((phase if j == 1 else j * phase) + ph)
        elif (c := cache.get((j, ph))) is None:
            c = cache[(j, ph)] = cos((phase if j == 1 else j * phase) + ph)
        term = amp * c
        # a literal zero mean adds nothing (and no node to a symbolic expression tree)
        total = (
            term if (j == 1 and isinstance(total, (int, float)) and total == 0) else total + term
        )
    return total


def derivative_harmonics(harmonics, omega, order=1):
    """Harmonics of the `order`-th time derivative of a series with fundamental `omega`.

    ``d/dt a cos(j w t + phi) = a j w cos(j w t + phi + pi/2)``; the mean drops out.
    """
    return tuple(
        (amp * (j * omega) ** order, ph + order * math.pi / 2)
        for j, (amp, ph) in enumerate(harmonics, start=1)
    )


def error_forcing_harmonics(error, Omega):
    """Right-hand-side harmonics of Eq. 13, ``Omega^2 sum j^2 e_bj cos(j Omega tau + theta_j)``.

    This is ``-e''(tau)`` of the dimensionless error (Eq. 6 divided by ``m_e l omega_0^2``):
    the second-derivative harmonics with the sign turned back into the phase.
    """
    return tuple((a, ph - math.pi) for a, ph in derivative_harmonics(error, Omega, order=2))


def series_minimum(harmonics, mean, n=4096):
    """Minimum of a series over one period, sampled at `n` points (for positivity checks)."""
    phase = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return float(np.min(fourier_series(phase, harmonics, mean)))
