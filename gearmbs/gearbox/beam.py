"""Timoshenko shaft element: mass, stiffness and gyroscopic matrices (plain NumPy).

A two-node element along +z with six coordinates per node in the order of exudyn's
``NodeRigidBodyRxyz``, ``[ux, uy, uz, rx, ry, rz]`` (small tilts rx, ry about the global
axes, rz the torsion angle). Bending in the xz plane uses (ux, ry) with
``ux' = ry`` without shear; in the yz plane (uy, rx) with ``uy' = -rx``.

The transverse fields use the interdependent interpolation of Friedman and Kosmatka
(1993), the exact static solution of the Timoshenko beam, so the stiffness matrix is
exact for any shear parameter ``Phi = 12 E I / (kappa G A L^2)`` and the element is free
of shear locking. Mass (translational and rotary inertia) and the gyroscopic matrix are
integrated from the same shape functions by Gauss quadrature (exact for these
polynomials); axial and torsional fields are linear. The gyroscopic matrix ``G`` is per
unit spin speed: the equations read ``M q'' + (C + Omega G) q' + K q = f``.
"""

import math

import numpy as np

# 6-point Gauss-Legendre on [0, 1]: exact to degree 11 (the products here are degree 6)
_XG, _WG = np.polynomial.legendre.leggauss(6)
_XG = 0.5 * (_XG + 1.0)
_WG = 0.5 * _WG


def cowper_shear_coefficient(outer_diameter, inner_diameter=0.0, poisson=0.3):
    """Cowper's (1966) shear coefficient of a hollow circular section.

    ``kappa = 6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2)``,
    ``m = d_i / d_o``; ``6 (1 + nu) / (7 + 6 nu)`` for a solid section.
    """
    m2 = (inner_diameter / outer_diameter) ** 2
    nu = poisson
    return 6 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)


def section(outer_diameter, inner_diameter=0.0):
    """Area, diametral second moment and polar moment ``(A, I, J)`` of a circular tube (m)."""
    do, di = outer_diameter, inner_diameter
    A = math.pi / 4 * (do**2 - di**2)
    I_ = math.pi / 64 * (do**4 - di**4)
    return A, I_, 2 * I_


def _shape(xi, L, phi):
    """Transverse field w and cross-section rotation psi of one bending plane.

    Coefficients of (w1, psi1, w2, psi2) for w, psi and their z-derivatives, with
    ``psi = w'`` in the absence of shear.
    """
    c = 1.0 / (1.0 + phi)
    x2, x3 = xi * xi, xi**3
    w = c * np.array([
        2 * x3 - 3 * x2 - phi * xi + 1 + phi,
        L * (x3 - (2 + phi / 2) * x2 + (1 + phi / 2) * xi),
        -(2 * x3 - 3 * x2 - phi * xi),
        L * (x3 - (1 - phi / 2) * x2 - (phi / 2) * xi),
    ])  # fmt: skip
    dw = c / L * np.array([
        6 * x2 - 6 * xi - phi,
        L * (3 * x2 - (4 + phi) * xi + (1 + phi / 2)),
        -(6 * x2 - 6 * xi - phi),
        L * (3 * x2 - (2 - phi) * xi - phi / 2),
    ])  # fmt: skip
    psi = c * np.array([
        6 / L * (x2 - xi),
        3 * x2 - (4 + phi) * xi + 1 + phi,
        -6 / L * (x2 - xi),
        3 * x2 - (2 - phi) * xi,
    ])  # fmt: skip
    dpsi = c / L * np.array([
        6 / L * (2 * xi - 1),
        6 * xi - (4 + phi),
        -6 / L * (2 * xi - 1),
        6 * xi - (2 - phi),
    ])  # fmt: skip
    return w, dw, psi, dpsi


# element coordinate indices: node 0 -> 0..5, node 1 -> 6..11, [ux, uy, uz, rx, ry, rz]
_XZ = (0, 4, 6, 10)  # (ux0, ry0, ux1, ry1): psi = ry
_YZ = (1, 3, 7, 9)  # (uy0, rx0, uy1, rx1): psi = -rx
_YZ_SIGN = np.array([1.0, -1.0, 1.0, -1.0])


def _row(indices, coeffs, signs=None):
    r = np.zeros(12)
    r[list(indices)] = coeffs if signs is None else coeffs * signs
    return r


def timoshenko_element(length, outer_diameter, inner_diameter=0.0, E=2.1e11, G=8.077e10,
                       density=7850.0, shear=True, rotary_inertia=True, poisson=None):  # fmt: skip
    """Mass, stiffness and gyroscopic matrices (12x12) of a circular Timoshenko element.

    Parameters
    ----------
    length, outer_diameter, inner_diameter : float
        m.
    E, G, density : float
        Pa, Pa, kg/m^3.
    shear, rotary_inertia : bool
        Switch off shear deformation (Euler-Bernoulli stiffness) or rotary inertia.
    poisson : float, optional
        Poisson's ratio for Cowper's coefficient; default ``E / (2 G) - 1`` (consistent
        with E and G; it tends to -1 for a very large G, so give it when G is not the
        material's, as :class:`gearmbs.gearbox.Shaft` does with its ``poisson`` key).

    Returns
    -------
    M, K, Gy : ndarray
        ``Gy`` per unit spin speed (skew-symmetric).
    """
    L = float(length)
    A, I_, J = section(outer_diameter, inner_diameter)
    nu = E / (2 * G) - 1 if poisson is None else poisson
    kappa = cowper_shear_coefficient(outer_diameter, inner_diameter, nu)
    phi = 12 * E * I_ / (kappa * G * A * L * L) if shear else 0.0
    M = np.zeros((12, 12))
    K = np.zeros((12, 12))
    Gy = np.zeros((12, 12))
    for xi, wg in zip(_XG, _WG):
        w, dw, psi, dpsi = _shape(xi, L, phi)
        ux, uy = _row(_XZ, w), _row(_YZ, w, _YZ_SIGN)
        beta = _row(_XZ, psi)  # ry
        alpha = -_row(_YZ, psi, _YZ_SIGN)  # rx = -psi of the yz plane
        dbeta, dalpha = _row(_XZ, dpsi), -_row(_YZ, dpsi, _YZ_SIGN)
        gx = _row(_XZ, dw) - beta  # shear strain ux' - ry
        gy = _row(_YZ, dw, _YZ_SIGN) + alpha  # uy' + rx
        dz = wg * L
        M += density * A * (np.outer(ux, ux) + np.outer(uy, uy)) * dz
        if rotary_inertia:
            M += density * I_ * (np.outer(alpha, alpha) + np.outer(beta, beta)) * dz
        K += E * I_ * (np.outer(dalpha, dalpha) + np.outer(dbeta, dbeta)) * dz
        if shear:
            K += kappa * G * A * (np.outer(gx, gx) + np.outer(gy, gy)) * dz
        # spin: Ip (alpha' beta - beta' alpha) per unit length -> rows alpha: +J beta'
        Gy += density * J * (np.outer(alpha, beta) - np.outer(beta, alpha)) * dz
    # axial (uz) and torsion (rz): linear fields
    for i, (stiff, inertia) in ((2, (E * A, density * A)), (5, (G * J, density * J))):
        idx = [i, 6 + i]
        K[np.ix_(idx, idx)] += stiff / L * np.array([[1, -1], [-1, 1]])
        M[np.ix_(idx, idx)] += inertia * L / 6 * np.array([[2, 1], [1, 2]])
    return M, K, Gy


def shaft_matrices(shaft, stations):
    """Mass, stiffness and gyroscopic matrices (per unit spin) of a whole shaft.

    The Timoshenko elements between consecutive axial `stations` (m) of `shaft` (a
    :class:`gearmbs.gearbox.Shaft`: diameters, E, G, density, poisson) assembled over the
    stations' 6 coordinates each (x, y, z, rx, ry, rz), in station order. The numpy
    assembly and the exudyn builder both take them from here.
    """
    n = 6 * len(stations)
    M, K, G = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    for e in range(len(stations) - 1):
        Me, Ke, Ge = timoshenko_element(stations[e + 1] - stations[e], shaft.outer_diameter,
                                        shaft.inner_diameter, shaft.E, shaft.G, shaft.density,
                                        poisson=shaft.poisson)  # fmt: skip
        sl = slice(6 * e, 6 * e + 12)
        M[sl, sl] += Me
        K[sl, sl] += Ke
        G[sl, sl] += Ge
    return M, K, G


def disc_matrices(mass, polar_inertia, diametral_inertia):
    """Mass and gyroscopic matrices (6x6) of a rigid disc on a node (``[ux..rz]``)."""
    M = np.diag([mass, mass, mass, diametral_inertia, diametral_inertia, polar_inertia])
    Gy = np.zeros((6, 6))
    Gy[3, 4] = polar_inertia
    Gy[4, 3] = -polar_inertia
    return M, Gy


def simply_supported_frequencies(n, length, outer_diameter, inner_diameter=0.0, E=2.1e11,
                                 G=8.077e10, density=7850.0, shear=True, rotary_inertia=True,
                                 poisson=None):  # fmt: skip
    """Closed-form bending frequencies (rad/s) of a simply supported shaft, modes 1..n.

    Timoshenko's frequency equation with ``k = j pi / L``:
    ``(rho^2 I / (kappa G)) w^4 - (rho A + rho I k^2 (1 + E / (kappa G))) w^2
    + E I k^4 = 0`` (lower root); Euler-Bernoulli ``w = k^2 sqrt(E I / (rho A))`` with
    neither shear nor rotary inertia. `poisson` as in :func:`timoshenko_element`.
    """
    A, I_, _ = section(outer_diameter, inner_diameter)
    nu = E / (2 * G) - 1 if poisson is None else poisson
    kappa = cowper_shear_coefficient(outer_diameter, inner_diameter, nu)
    out = []
    for j in range(1, n + 1):
        k = j * math.pi / length
        ri = density * I_ if rotary_inertia else 0.0
        s = E / (kappa * G) if shear else 0.0
        a = ri * density / (kappa * G) if shear else 0.0
        bq = density * A + ri * k * k + density * I_ * k * k * s
        c = E * I_ * k**4
        if a == 0.0:
            out.append(math.sqrt(c / bq))
        else:
            disc = bq * bq - 4 * a * c
            out.append(math.sqrt((bq - math.sqrt(disc)) / (2 * a)))
    return np.array(out)


def pinned_shaft_frequencies(elements, length, outer_diameter, inner_diameter=0.0, modes=4,
                             shear=True, rotary_inertia=True, **material):  # fmt: skip
    """Bending frequencies (rad/s) of a uniform shaft of `elements` equal elements, pinned
    at both ends, from the element matrices alone (axial and torsion left out; each
    bending mode counted once). Compare with :func:`simply_supported_frequencies`."""
    import scipy.linalg as sla

    ne = int(elements)
    n = 6 * (ne + 1)
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    Me, Ke, _ = timoshenko_element(length / ne, outer_diameter, inner_diameter, shear=shear,
                                   rotary_inertia=rotary_inertia, **material)  # fmt: skip
    for e in range(ne):
        s = slice(6 * e, 6 * e + 12)
        M[s, s] += Me
        K[s, s] += Ke
    fixed = {0, 1, 6 * ne, 6 * ne + 1} | {6 * j + i for j in range(ne + 1) for i in (2, 5)}
    free = [i for i in range(n) if i not in fixed]
    w2 = sla.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], eigvals_only=True)
    # the two bending planes give equal pairs
    return np.sqrt(np.sort(w2))[: 2 * modes : 2]
