import math

import numpy as np
import pytest

from gearmbs import GearParameterError
from gearmbs.pair.excitation import (
    as_harmonics,
    derivative_harmonics,
    error_forcing_harmonics,
    fourier_series,
)

H = ((3.45, 0.0), (0.26, math.pi), (0.45, 0.3))


def test_series_matches_explicit_sum():
    ph = np.linspace(0, 7, 50)
    expected = 20 + sum(a * np.cos(j * ph + p) for j, (a, p) in enumerate(H, start=1))
    np.testing.assert_allclose(fourier_series(ph, H, 20.0), expected, rtol=1e-15)


def test_math_cos_path_agrees_with_numpy():
    for ph in (0.0, 0.4, 5.0):
        assert math.isclose(
            fourier_series(ph, H, 1.0, math.cos), float(fourier_series(ph, H, 1.0)), rel_tol=1e-15
        )


@pytest.mark.parametrize("order", [1, 2])
def test_derivative_harmonics_against_finite_differences(order):
    w = 2.3
    t = np.linspace(0, 3, 31)
    dt = 1e-4

    def s(tt):
        return fourier_series(w * tt, H, 1.0)

    fd = (
        (s(t + dt) - s(t - dt)) / (2 * dt)
        if order == 1
        else (s(t + dt) - 2 * s(t) + s(t - dt)) / dt**2
    )
    exact = fourier_series(w * t, derivative_harmonics(H, w, order))
    np.testing.assert_allclose(exact, fd, rtol=0, atol=1e-5 * np.abs(exact).max())


def test_error_forcing_is_minus_second_derivative():
    Om = 0.85
    ph = np.linspace(0, 10, 40)
    np.testing.assert_allclose(
        fourier_series(ph, error_forcing_harmonics(H, Om)),
        -fourier_series(ph, derivative_harmonics(H, Om, 2)),
        atol=1e-12,
    )


@pytest.mark.parametrize(
    "bad, fragment",
    [
        ([(1.0,)], "pair"),
        ([(-1.0, 0.0)], ">= 0"),
        ([(float("nan"), 0.0)], "finite"),
        (3.0, "sequence"),
    ],
)
def test_bad_harmonics_rejected(bad, fragment):
    with pytest.raises(GearParameterError, match=fragment):
        as_harmonics(bad, "error")
