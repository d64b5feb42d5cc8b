import numpy as np
import pytest

from gearmbs.pair.backlash import (
    contact_region,
    dead_zone,
    dead_zone_branch,
    dead_zone_slope,
    make_dead_zone,
)


def test_dead_zone_matches_eq10_piecewise():
    b = 0.7
    x = np.linspace(-3, 3, 1201)
    expected = np.where(x >= b, x - b, np.where(x <= -b, x + b, 0.0))
    np.testing.assert_array_equal(dead_zone(x, b), expected)


def test_dead_zone_builtin_primitives_agree_with_numpy():
    f = make_dead_zone(min, max)
    for x in (-2.5, -0.7, -0.1, 0.0, 0.3, 0.7, 4.0):
        assert f(x, 0.7) == dead_zone(x, 0.7)


def test_zero_backlash_is_identity():
    x = np.array([-1.5, 0.0, 2.0])
    np.testing.assert_array_equal(dead_zone(x, 0.0), x)


@pytest.mark.parametrize("region", [-1, 0, 1])
def test_branch_equals_dead_zone_on_its_interval(region):
    b = 0.5
    lo, hi = {-1: (-4, -b), 0: (-b, b), 1: (b, 4)}[region]
    x = np.linspace(lo, hi, 101)
    np.testing.assert_allclose(dead_zone_branch(x, b, region), dead_zone(x, b), atol=1e-15)
    assert np.all(contact_region(x[1:-1], b) == region)


def test_slope_is_derivative():
    b = 0.5
    x = np.array([-2.0, -0.2, 0.3, 1.7])
    h = 1e-6
    fd = (dead_zone(x + h, b) - dead_zone(x - h, b)) / (2 * h)
    np.testing.assert_allclose(dead_zone_slope(x, b), fd, atol=1e-9)
