"""Backlash nonlinearity of the mesh: the symmetric dead zone of Eq. 10 / Eq. 14.

The formula is written once, in :func:`make_dead_zone`, with the ``minimum`` and
``maximum`` primitives passed in. That single definition serves NumPy arrays
(:func:`dead_zone`), the compiled SDOF kernel (builtin ``min``/``max`` under
numba), the Python exudyn connector (``math``-free builtins) and the exudyn
symbolic connector (``exudyn.symbolic.min``/``max``).
"""

import numpy as np


def make_dead_zone(minimum, maximum):
    """Return the dead-zone function ``f(x, b)`` built from the given primitives.

    ``f(x) = x - clip(x, -b, b)``, which is Eq. 10: ``x - b`` for ``x >= b``,
    ``0`` for ``|x| <= b`` and ``x + b`` for ``x <= -b``.

    Parameters
    ----------
    minimum, maximum : callable
        Two-argument minimum and maximum valid for the argument type used
        (``np.minimum``/``np.maximum``, builtins, or ``exudyn.symbolic.min``/``max``).
    """

    def f(x, b):
        return x - minimum(maximum(x, -b), b)

    return f


def dead_zone_slope(x, b):
    """Derivative of Eq. 10: 1 in contact (``|x| > b``), 0 inside the gap.

    It is also the contact indicator that switches the mesh damper off in the gap when
    ``gap_damping=False`` (:func:`gearmbs.mesh.make_contact_force`); for exudyn's symbolic
    expressions use :func:`contact_indicator_symbolic`.

    Works unchanged on floats, NumPy arrays and inside numba kernels; the tangent
    (variational) equation of the Lyapunov exponent uses it. ``f`` is continuous,
    so the tangent flow needs no saltation at the kinks.
    """
    # without backlash f is the identity, slope 1 at x = 0 too (the trivial orbit)
    return ((abs(x) > b) | (b <= 0.0)) * 1.0


dead_zone = make_dead_zone(np.minimum, np.maximum)
dead_zone.__doc__ = """Symmetric backlash dead zone, Eq. 10 (and Eq. 14 with b/l).

Parameters
----------
x : float or array_like
    Mesh deflection (m, or dimensionless u).
b : float
    Half backlash, in the units of `x` (the paper's total backlash is 2b).

Returns
-------
ndarray or float
    ``x - b`` where ``x >= b``, ``0`` where ``|x| <= b``, ``x + b`` where ``x <= -b``.

Examples
--------
>>> dead_zone(np.array([-2.0, 0.5, 3.0]), 1.0)
array([-1.,  0.,  2.])
"""


def contact_region(x, b):
    """Which branch of Eq. 10 `x` lies on: +1 drive-side contact, 0 gap, -1 back side."""
    return np.sign(dead_zone(x, b)).astype(int)


def dead_zone_branch(x, b, region):
    """The smooth extension of one branch of Eq. 10 beyond its interval.

    An event-locating integrator integrates each contact region with the
    branch's own smooth formula (``f = x - region*b`` in contact, ``0`` in the
    gap) so that no step straddles a kink; inside its interval the branch
    equals :func:`dead_zone`, which the tests check.
    """
    return abs(region) * (x - region * b)


def make_flank_contact(maximum):
    """Return ``g(x, b) = max(x - b, 0)``, the contact of one flank (two-flank mesh model).

    The symmetric dead zone is ``f(x) = g(x) - g(-x)``: a mesh with a drive and a coast
    line of action applies ``k g(q_d)`` on the one and ``k g(q_c)`` on the other, which in
    pure torsion (``q_c = -q_d``) is exactly Eq. 10.
    """

    def g(x, b):
        return maximum(x - b, 0.0)

    return g


def make_radial_dead_zone(sqrt, maximum):
    """Return ``h(x, y, c)``: the part ``s (x, y)`` of a journal deflection beyond a radial
    clearance `c`, with ``s = max(r - c, 0) / r`` (a bearing clearance, the second dead
    zone of geared rotor-bearing models). Returns the scale s (0 inside the clearance)."""

    def h(x, y, c):
        r = sqrt(x * x + y * y)
        return maximum(r - c, 0.0) / r if r > c else 0.0

    return h


def contact_indicator_symbolic(esym):
    """:func:`dead_zone_slope` for exudyn symbolic expressions (``esym = exudyn.symbolic``)."""

    def g(x, b):
        return esym.IfThenElse(esym.abs(x) > b, esym.Real(1.0), esym.Real(0.0))

    return g
