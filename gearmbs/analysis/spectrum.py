"""Amplitude spectrum with the frequency axis in multiples of the mesh frequency."""

from dataclasses import dataclass

import numpy as np

from ..errors import GearParameterError
from ..results import Result
from ..deprecation import positional_for_now


@dataclass
class Spectrum(Result):
    """One-sided amplitude spectrum.

    Attributes
    ----------
    order : ndarray
        Frequency in multiples of the mesh frequency (``omega / omega_e``).
    amplitude : ndarray
        Amplitude of each component (units of the signal; a pure cosine of amplitude A
        on a bin shows as A).
    """

    plot_function = "plot_spectrum"

    order: np.ndarray
    amplitude: np.ndarray

    def peak(self, exclude_dc=True):
        """``(order, amplitude)`` of the largest component."""
        a = self.amplitude.copy()
        if exclude_dc:
            a[0] = -np.inf
        i = int(np.argmax(a))
        return float(self.order[i]), float(self.amplitude[i])


@positional_for_now("window")
def amplitude_spectrum(result, signal="u", *, window="hann"):
    """Windowed amplitude spectrum of a recorded response (after its transient).

    Parameters
    ----------
    result : SDOFResult or MBSResult
        A run whose recorded window spans whole mesh periods.
    signal : str
        Attribute to analyse: ``"u"`` (default), ``"q"``, ``"x"``, ``"mesh_force"``, ...
    window : {"hann", "rect"}
        Hann (default; amplitude-corrected) or rectangular.

    Returns
    -------
    Spectrum
        With ``order = omega / omega_e``; components at multiples of the mesh frequency
        fall on bins, because the window spans an integer number of mesh periods.

    Examples
    --------
    >>> import gearmbs as gm
    >>> p = gm.DimensionlessParams(zeta=0.05, Omega=0.85, F0=3.0, b=1.0, error=[(0.2, 0.0)])
    >>> r = gm.simulate(p, periods=32, transient=100, steps_per_period=64)
    >>> round(amplitude_spectrum(r).peak()[0], 6)
    1.0
    """
    return signal_spectrum(getattr(result, signal), result.steps_per_period, window=window)


@positional_for_now("window")
def signal_spectrum(y, steps_per_period, *, window="hann"):
    """Amplitude spectrum of a signal sampled `steps_per_period` times per mesh period
    (see :func:`amplitude_spectrum`; e.g. a bearing-force component of a gearbox run)."""
    if window not in ("hann", "rect"):
        raise GearParameterError("window", window, "'hann' or 'rect'")
    y = np.asarray(y, dtype=float)
    N = steps_per_period
    if y.ndim != 1:
        raise GearParameterError("signal", f"shape {y.shape}", "a 1-D signal (one mesh, one component)")
    n = (y.size - 1) // N * N  # drop the closing sample: whole periods only
    if n < N:
        raise GearParameterError("result", f"{y.size} samples", f"at least one period of {N}")
    y = y[:n]
    w = np.hanning(n + 1)[:n] if window == "hann" else np.ones(n)  # periodic Hann
    Y = np.fft.rfft((y - y.mean()) * w)
    amp = 2.0 * np.abs(Y) / w.sum()
    amp[0] = abs(y.mean())
    periods = n // N
    order = np.arange(amp.size) / periods
    return Spectrum(order, amp)
